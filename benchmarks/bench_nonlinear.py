"""Benchmark: nonlinear sac20 run (LQR with LuGre on all 40 connections) against OpenSeesPy's linear run.

Run on demand (not a test)::

    python benchmarks/bench_nonlinear.py [--records DIR] [--repeat 5]

The vfcc run is the paper's semi-active case (:func:`vfcc.control.cases.paper_case` ``"sac20", "lqr"``:
LuGre friction at Table 2's F_cp on all 40 nodes, rubber bumpers, clipped LQR of eq. 36) under 60 s of
ground motion at dt = 5 ms (CHY093-N × 1.64 when the records folder is present, else a seeded synthetic
record). The reference is OpenSeesPy's *linear* Newmark analysis of the same structure (the model
builder of ``benchmarks/bench_linear.py``), timed in the same run. Prints both times and the ratio
(goal ≥ 10×; REFERENCE §10 quotes 7–10× for a plain compiled loop with LuGre).

Timings: "kernel" is the compiled stepping loop alone; "simulate" is the whole public call (exact
discretisation, modal transformation, stepping, xarray Dataset with device and energy variables).
"""

from __future__ import annotations

import argparse
import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "src"))
sys.path.insert(0, str(HERE))

from bench_linear import ground_motion, run_opensees  # noqa: E402
from vfcc.control.cases import paper_case  # noqa: E402
from vfcc.simulate import Excitation, discretize, simulate  # noqa: E402
from vfcc.simulate._nonlinear import simulate_devices_compiled  # noqa: E402
from vfcc.structure import preset_model  # noqa: E402


def main() -> None:
    formatter = argparse.RawDescriptionHelpFormatter
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=formatter)
    default_records = HERE.parents[1] / "shared" / "ground-motions"
    parser.add_argument("--records", type=Path, default=default_records)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()

    dt, duration = 0.005, 60.0
    setup = paper_case("sac20", "lqr")
    model = setup.model
    ag, label = ground_motion(args.records if args.records.exists() else None, dt, duration)
    ag = 1.64 * ag  # Table 1 scale factor of EQ5 for the 20-story building
    exc = Excitation(dt=dt, ground_acceleration=ag, name="bench")
    n_fric = int(setup.devices.has_friction.sum())
    print(f"model: sac20 + cladding ({model.n_dof} DOF, {2 * model.n_dof} states), LQR + LuGre on {n_fric} nodes")
    print(f"record: {label} x 1.64; steps: {ag.size - 1} at dt = {dt} s")

    ss = model.state_space()
    inputs = np.zeros((1, ag.size, 1 + 3 * model.n))
    inputs[0, :, 0] = ag
    active = np.zeros(inputs.shape[2], dtype=bool)
    active[0] = True
    disc = discretize(ss, dt, active_inputs=active, include_devices=True)
    x0 = np.zeros((1, 6 * model.n))
    linear_model = preset_model("sac20")  # same structure and k_c, no devices (OpenSees is linear)

    def run_vfcc() -> float:
        t0 = time.perf_counter()
        simulate(model, exc, devices=setup.devices, controller=setup.controller)
        return time.perf_counter() - t0

    def run_loop() -> float:
        t0 = time.perf_counter()
        simulate_devices_compiled(model, disc, inputs, x0, setup.devices, setup.controller)
        return time.perf_counter() - t0

    ds = simulate(model, exc, devices=setup.devices, controller=setup.controller)  # compile / warm caches
    run_loop()
    peak_drift = float(np.abs(ds.drift_ratio).max())
    print(
        f"vfcc result: peak drift {100 * peak_drift:.3f} %, "
        f"peak cladding {float(np.abs(ds.cladding_displacement).max()):.3f} m"
    )
    # interleaved repeats, so that a change of machine load affects both programs alike
    t_sim, t_loop, t_ops = [], [], []
    opensees = True
    for _ in range(args.repeat):
        t_sim.append(run_vfcc())
        t_loop.append(run_loop())
        if opensees:
            try:
                t_ops.append(run_opensees(linear_model, ag, dt)[1])
            except (ImportError, RuntimeError) as exc_info:
                print(f"OpenSeesPy unavailable ({exc_info}); install libblas3 liblapack3 and openseespy")
                opensees = False
    print(f"vfcc nonlinear LQR   : simulate {1e3 * min(t_sim):8.1f} ms, stepping loop {1e3 * min(t_loop):8.1f} ms")
    if not t_ops:
        return
    best = min(t_ops)
    print(f"OpenSeesPy linear    : {1e3 * best:8.1f} ms (analyze only)")
    print(
        f"ratio OpenSeesPy / vfcc: {best / min(t_sim):5.1f}x (whole simulate call), "
        f"{best / min(t_loop):5.1f}x (stepping loop); goal >= 10x"
    )


if __name__ == "__main__":
    main()
