"""Your own building from a TOML file: modal properties, a blast history, a CF netCDF file and figures.

Run:  python examples/own_building.py [OUTPUT_FOLDER]
"""

from __future__ import annotations

import sys
from pathlib import Path

from vfcc.design.summary import model_summary
from vfcc.config import load_model
from vfcc.hazards.blast import blast_preset
from vfcc.hazards.excitations import blast_excitation
from vfcc.plot import plot_history, plot_profile
from vfcc.report.figures import save_figure
from vfcc.report.netcdf import write_history
from vfcc.simulate import simulate

HERE = Path(__file__).resolve().parent


def main(out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    model = load_model(str(HERE / "building_office5.toml"))
    summary = model_summary(model)
    print(f"{summary['name']}: T1 = {summary['periods'][0]:.3f} s, mass ratio mu = {summary['mass_ratio']:.4f}")
    # linear connections (no friction devices): the blast pulse of the paper's preset, 1 s
    excitation = blast_excitation(blast_preset("paper"), model, dt=5e-4, duration=1.0)
    ds = simulate(model, excitation)
    path = write_history(ds, out / "office5_blast.nc", decimate=0.002)
    print(f"peak drift {100 * float(abs(ds.drift_ratio).max()):.3f} %; history: {path.name}")
    save_figure(plot_profile(ds, "accel"), out / "office5_blast_profile", ("png", "pdf"))
    save_figure(plot_history(path, "cladding_displacement"), out / "office5_blast_cladding")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("example-output"))
