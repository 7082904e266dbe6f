"""Benchmark: linear uncontrolled response of sac20 with cladding, vfcc against OpenSeesPy.

Run on demand (not a test)::

    python benchmarks/bench_linear.py [--records DIR] [--repeat 5]

Builds ``sac20`` with the paper's VFCC connection stiffness (k_c = k_ce/2 per node, no friction), drives it
with 60 s of ground motion at dt = 5 ms (CHY093-N from ../shared/ground-motions when present, else a
synthetic record), and runs:

- vfcc ``simulate`` (exact matrix exponential, FOH; methods ``modal`` and ``compiled``), and
- OpenSeesPy: the same model as zeroLength springs (floors, panel nodes) with stiffness-proportional
  Rayleigh damping on the story springs only, Newmark average acceleration, ``UniformExcitation``.

It checks that the peak roof displacements agree within 1e-3 and prints the time ratios. OpenSeesPy's
Linux wheel needs ``apt-get install libblas3 liblapack3``.
"""

from __future__ import annotations

import argparse
import os

# Small dense matrices: one BLAS thread avoids thread spin-up noise (set before numpy is imported).
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

from vfcc.simulate import Excitation, simulate
from vfcc.structure import StructureModel, preset_model


def ground_motion(records: Path | None, dt: float, duration: float) -> tuple[np.ndarray, str]:
    """60 s of CHY093-N resampled to ``dt`` when available, else a seeded synthetic record [m/s2]."""
    t = np.arange(0.0, duration + 1e-9, dt)
    path = records / "CHY093-N.AT2" if records else None
    if path is not None and path.exists():
        from vfcc.hazards.records import read_at2

        motion = read_at2(path)
        values = np.interp(t, motion.time, motion.acceleration, right=0.0)
        return values, f"{path.name} (first {duration:g} s, resampled)"
    rng = np.random.default_rng(1)
    envelope = np.clip(t / 5.0, 0, 1) * np.exp(-np.clip(t - 25.0, 0, None) / 10.0)
    return 0.5 * envelope * rng.standard_normal(t.size), "synthetic white noise (records folder absent)"


def build_opensees_model(model: StructureModel, *, connection_damping: bool = True) -> dict[str, object]:
    """Build ``model`` in OpenSeesPy (1-D, one DOF per node); returns node tags.

    Node 0 is the ground; nodes 1..n the floors; nodes 1001.. the 2n cladding nodes. Story springs carry
    the building's stiffness-proportional Rayleigh damping (region), connection springs their k_c and
    (if any) a parallel viscous dashpot c_c0.
    """
    import openseespy.opensees as ops

    ops.wipe()
    ops.model("basic", "-ndm", 1, "-ndf", 1)
    n = model.n
    ops.node(0, 0.0)
    ops.fix(0, 1)
    for i in range(1, n + 1):
        ops.node(i, 0.0)
        ops.mass(i, float(model.building.floor_masses[i - 1]))
    cladding_nodes = []
    for j in range(2 * n):
        tag = 1001 + j
        panel = j // 2
        ops.node(tag, 0.0)
        ops.mass(tag, float(model.cladding.panel_masses[panel] / 2.0))
        cladding_nodes.append(tag)
    story_elements = []
    for i in range(1, n + 1):
        ops.uniaxialMaterial("Elastic", i, float(model.building.story_stiffnesses[i - 1]))
        ops.element("zeroLength", i, i - 1, i, "-mat", i, "-dir", 1, "-doRayleigh", 1)
        story_elements.append(i)
    for j, tag in enumerate(cladding_nodes):
        panel = j // 2
        floor = panel if j % 2 == 0 else panel + 1  # bottom node: floor below (0 = ground)
        mat = 5000 + j
        k_c = float(model.connection.stiffness[j])
        c_c = float(model.connection.damping[j])
        if connection_damping and c_c > 0:
            ops.uniaxialMaterial("Elastic", mat, k_c, c_c)
        else:
            ops.uniaxialMaterial("Elastic", mat, k_c)
        ops.element("zeroLength", 5000 + j, floor, tag, "-mat", mat, "-dir", 1)
    _, a1 = model.building.rayleigh_coefficients()
    ops.region(1, "-ele", *story_elements, "-rayleigh", 0.0, float(a1), 0.0, 0.0)
    return {"roof": n, "cladding": cladding_nodes}


def run_opensees(model: StructureModel, ag: np.ndarray, dt: float) -> tuple[np.ndarray, float]:
    """Roof displacement history from OpenSeesPy and the analysis time [s]."""
    import openseespy.opensees as ops

    tags = build_opensees_model(model)
    ops.timeSeries("Path", 1, "-dt", dt, "-values", *ag.tolist())
    ops.pattern("UniformExcitation", 1, 1, "-accel", 1)
    ops.constraints("Plain")
    ops.numberer("Plain")
    ops.system("BandGeneral")
    ops.algorithm("Linear")
    ops.integrator("Newmark", 0.5, 0.25)
    ops.analysis("Transient")
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "roof.txt")
        ops.recorder("Node", "-file", out, "-precision", 12, "-node", tags["roof"], "-dof", 1, "disp")
        t0 = time.perf_counter()
        ops.analyze(ag.size - 1, dt)
        elapsed = time.perf_counter() - t0
        ops.wipe()  # flushes the recorder
        roof = np.loadtxt(out)
    return np.concatenate([[0.0], roof]), elapsed


def main() -> None:
    formatter = argparse.RawDescriptionHelpFormatter
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=formatter)
    default_records = Path(__file__).resolve().parents[2] / "shared" / "ground-motions"
    parser.add_argument("--records", type=Path, default=default_records)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()

    dt, duration = 0.005, 60.0
    model = preset_model("sac20")
    ag, label = ground_motion(args.records if args.records.exists() else None, dt, duration)
    exc = Excitation(dt=dt, ground_acceleration=ag, name="bench")
    print(f"model: sac20 + cladding ({model.n_dof} DOF, {2 * model.n_dof} states); record: {label}")
    print(f"steps: {ag.size - 1} at dt = {dt} s")

    results = {}
    for method in ("modal", "compiled"):
        simulate(model, exc, method=method)  # compile / warm caches
        times = []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            ds = simulate(model, exc, method=method)
            times.append(time.perf_counter() - t0)
        results[method] = (min(times), ds.floor_displacement.values[0, :, -1])

    try:
        ops_times = []
        for _ in range(args.repeat):
            roof_ops, elapsed = run_opensees(model, ag, dt)
            ops_times.append(elapsed)
        t_ops = min(ops_times)
    except (ImportError, RuntimeError) as exc_info:
        print(f"OpenSeesPy unavailable ({exc_info}); install libblas3 liblapack3 and openseespy")
        for method, (t, _) in results.items():
            print(f"vfcc {method:9s}: {1e3 * t:8.1f} ms")
        return

    peak = np.abs(roof_ops).max()
    print(f"OpenSeesPy Newmark  : {1e3 * t_ops:8.1f} ms (analyze only), peak roof {peak:.5f} m")
    for method, (t, roof) in results.items():
        diff = np.abs(roof - roof_ops).max() / peak
        flag = "OK" if diff < 1e-3 else "MISMATCH"
        print(
            f"vfcc {method:15s}: {1e3 * t:8.1f} ms (whole simulate call), ratio {t_ops / t:6.1f}x, "
            f"max |roof diff| / peak = {diff:.2e} [{flag}]"
        )


if __name__ == "__main__":
    main()
