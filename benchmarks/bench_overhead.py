"""Benchmark: the time of one public ``simulate`` call outside the compiled stepping loop (issue 12, item 3).

Run on demand (not a test)::

    PYTHONPATH=src python benchmarks/bench_overhead.py [--repeat 7] [--rounds 3] [--against DIR]

Cases (sac20 + cladding, 60 s of CHY093-N at dt = 5 ms, 12 000 steps; a seeded synthetic record when the
records folder is absent), each timed in wall time (``perf_counter``) and CPU time of the calling thread
(``thread_time``), interleaved:

- ``linear``: the whole ``simulate`` call of the uncontrolled linear model (modal; goal ≤ 8 ms), and
  ``linear + read all``: the call plus reading every (record, time, ...) history of the Dataset (the
  linear histories other than the floor displacements and drifts are computed when first read);
- ``wind 600 s``: the whole ``simulate`` call of the uncontrolled sac20 under the study's 600-s wind
  field (``StudyConfig`` defaults: dt = 2 ms, 300 001 steps, 20 floor loads, from the static
  deflection; the linear modal path with many load columns), timed on every third repeat;
- ``lqr``: the whole ``simulate`` call of ``paper_case("sac20", "lqr")`` under the record × 1.64, with and
  without the energy histories, and ``lqr loop``: the compiled loop alone
  (:func:`vfcc.simulate._nonlinear.simulate_devices_compiled`, one thread, same inputs); the overhead is
  whole − loop (goal ≈ 15 ms, so that the whole call is ≤ 50 ms with a 35 ms loop).

Each measurement runs in a fresh worker process (``--worker``); with ``--against DIR`` (another checkout,
e.g. the commit before) the workers alternate between this tree's ``src`` and ``DIR/src``, so that every
before/after ratio is of two times measured in the same run. Writes ``results/bench_overhead.json``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
HISTORIES = ("floor_displacement", "drift_ratio", "floor_acceleration", "cladding_displacement", "cladding_velocity")
DT, DURATION, SCALE = 0.005, 60.0, 1.64
CASES = ("linear", "linear + read all", "wind 600 s", "lqr", "lqr energy=False", "lqr loop")


def _worker(repeat: int) -> dict[str, list[float]]:
    """Raw (wall, cpu) seconds of every case in this process's vfcc (warmed up first)."""
    import numpy as np

    sys.path.insert(0, str(HERE))
    from _record import DEFAULT_RECORDS, ground_motion
    from vfcc.control.cases import paper_case
    from vfcc.hazards.excitations import static_wind_state, wind_excitation
    from vfcc.simulate import Excitation, discretize, simulate
    from vfcc.simulate._nonlinear import simulate_devices_compiled
    from vfcc.structure import get_preset
    from vfcc.study.runner import StudyConfig

    ag, _ = ground_motion(DEFAULT_RECORDS if DEFAULT_RECORDS.exists() else None, DT, DURATION)
    linear = paper_case("sac20", "un").model
    exc = Excitation(dt=DT, ground_acceleration=ag, name="bench")
    lqr = paper_case("sac20", "lqr")
    exc_lqr = Excitation(dt=DT, ground_acceleration=SCALE * ag, name="bench")
    inputs = np.zeros((1, ag.size, 1 + 3 * lqr.model.n))
    inputs[0, :, 0] = SCALE * ag
    active = np.zeros(inputs.shape[2], dtype=bool)
    active[0] = True
    disc = discretize(lqr.model.state_space(), DT, active_inputs=active, include_devices=True)
    x0 = np.zeros((1, 6 * lqr.model.n))
    kw = {"devices": lqr.devices, "controller": lqr.controller}
    loop_args = (lqr.model, disc, inputs, x0, lqr.devices, lqr.controller)

    cfg = StudyConfig()
    wind, mean = wind_excitation(
        cfg.wind_site, linear, get_preset("sac20").paper.drag_coefficient, duration=cfg.wind_duration,
        dt=cfg.wind_dt, seed=cfg.wind_seed, field_dt=cfg.wind_field_dt,
    )  # fmt: skip
    wind_x0 = static_wind_state(linear, mean)

    def read_all() -> None:
        ds = simulate(linear, exc)
        for name in HISTORIES:
            ds[name].values  # noqa: B018 - reading is the point

    cases: dict[str, Callable[[], Any]] = {
        "linear": lambda: simulate(linear, exc),
        "linear + read all": read_all,
        "lqr": lambda: simulate(lqr.model, exc_lqr, **kw),
        "lqr energy=False": lambda: simulate(lqr.model, exc_lqr, energy=False, **kw),
        "lqr loop": lambda: simulate_devices_compiled(*loop_args, threads=1),
        "wind 600 s": lambda: simulate(linear, wind, initial_state=wind_x0),
    }
    for fn in cases.values():  # compile, fill the caches
        fn()
    out: dict[str, list[float]] = {}
    for i in range(repeat):
        for name, fn in cases.items():
            if name == "wind 600 s" and i % 3:
                continue
            w0, c0 = time.perf_counter(), time.thread_time()
            fn()
            out.setdefault(f"{name} wall", []).append(time.perf_counter() - w0)
            out.setdefault(f"{name} cpu", []).append(time.thread_time() - c0)
    return out


def _run_worker(src: Path, repeat: int) -> dict[str, list[float]]:
    env = {**os.environ, "PYTHONPATH": str(src.resolve()), "OPENBLAS_NUM_THREADS": "1"}
    proc = subprocess.run(
        [sys.executable, str(Path(__file__).resolve()), "--worker", "--repeat", str(repeat)],
        env=env, capture_output=True, text=True, check=True,
    )  # fmt: skip
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main() -> None:
    formatter = argparse.RawDescriptionHelpFormatter
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=formatter)
    parser.add_argument("--repeat", type=int, default=7, help="repeats per worker")
    parser.add_argument("--rounds", type=int, default=3, help="workers per tree")
    parser.add_argument("--against", type=Path, help="another checkout to time in the same run (before)")
    parser.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        print(json.dumps(_worker(args.repeat)))
        return

    sys.path.insert(0, str(HERE))
    from _record import Record

    rec = Record("bench_overhead", "sac20 60 s at 5 ms: one simulate call outside the stepping loop (linear, LQR)")
    trees = {"now": HERE.parent / "src"}
    if args.against is not None:
        trees["before"] = args.against / "src"
    for _ in range(args.rounds):  # interleaved: a change of machine load affects both trees alike
        for tree, src in trees.items():
            for key, values in _run_worker(src, args.repeat).items():
                for v in values:
                    rec.time(f"{tree}: {key}", v)
    t = rec.data["timings_s"]

    def best(tree: str, key: str) -> float:
        return min(t[f"{tree}: {key}"])

    def med(tree: str, key: str) -> float:
        return statistics.median(t[f"{tree}: {key}"])

    print("| tree | case | wall best [ms] | wall median [ms] | CPU best [ms] |")
    print("|---|---|---:|---:|---:|")
    for tree in trees:
        for case in CASES:
            print(f"| {tree} | {case} | {1e3 * best(tree, case + ' wall'):.1f} | {1e3 * med(tree, case + ' wall'):.1f} "
                  f"| {1e3 * best(tree, case + ' cpu'):.1f} |")  # fmt: skip
        for kind in ("wall", "cpu"):
            over = best(tree, f"lqr {kind}") - best(tree, f"lqr loop {kind}")
            rec.result(f"{tree}: lqr whole - loop, best {kind} [s]", over)
            over_ne = best(tree, f"lqr energy=False {kind}") - best(tree, f"lqr loop {kind}")
            rec.result(f"{tree}: lqr whole (energy=False) - loop, best {kind} [s]", over_ne)
            print(f"{tree}: LQR whole − loop ({kind}): {1e3 * over:.1f} ms; without energies {1e3 * over_ne:.1f} ms")
        rec.ratio(f"{tree}: linear whole call / 8 ms (cpu)", best(tree, "linear cpu") / 0.008, "≤ 1")
    if "before" in trees:
        for case in CASES:
            for kind in ("wall", "cpu"):
                ratio = best("before", f"{case} {kind}") / best("now", f"{case} {kind}")
                rec.ratio(f"before / now: {case} ({kind}, best)", ratio)
            print(f"before / now, {case}: {best('before', case + ' cpu') / best('now', case + ' cpu'):.2f}x (CPU)")
        for kind in ("wall", "cpu"):
            before = best("before", f"lqr {kind}") - best("before", f"lqr loop {kind}")
            now = best("now", f"lqr {kind}") - best("now", f"lqr loop {kind}")
            rec.ratio(f"before / now: lqr whole - loop ({kind}, best)", before / now)
    rec.write()


if __name__ == "__main__":
    main()
