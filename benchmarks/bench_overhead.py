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
- ``wind 600 s keep_every=50``: the same run keeping every 50th step (history_dt 0.1 s, the study's wind
  sampling) with the peaks over every step, and reading its peaks and profiles as the study does
  (``metrics.peak_and_profile_values``); ``wind 600 s + peaks`` is the full-step run with that same
  read (which computes the lazy histories). A tree whose linear runs refuse ``keep_every`` skips it;
- ``study UN wind re-run``: one of the study's sensitivity re-runs, as ``vfcc reproduce`` runs it
  (``study.runner._run_variant``): the wind loading of sac20 (``hazard_loading``, the Cholesky factors
  memoised as in the study) and ``run_case_batch(..., keep_every=PEAK_RUN_KEEP_EVERY)`` of the UN case
  with its peaks and profiles (goal ≤ 0.5 s of CPU); timed on every third repeat;
- ``lqr``: the whole ``simulate`` call of ``paper_case("sac20", "lqr")`` under the record × 1.64, with and
  without the energy histories, and ``lqr loop``: the compiled loop alone
  (:func:`vfcc.simulate._nonlinear.simulate_devices_compiled`, one thread, same inputs); the overhead is
  whole − loop (goal ≈ 15 ms, so that the whole call is ≤ 50 ms with a 35 ms loop).

With ``--memory``, the peak resident memory of one 600-s wind run with and without ``keep_every``
(peaks and profiles read as the study does) is measured instead, each in a fresh process (RSS before the
call and ``ru_maxrss`` after; the wind field is built before the call), for each tree.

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
CASES = ("linear", "linear + read all", "wind 600 s", "wind 600 s + peaks", "wind 600 s keep_every=50",
         "study UN wind re-run", "lqr", "lqr energy=False", "lqr loop")
WIND_KEEP = 50
LONG = ("wind 600 s", "wind 600 s + peaks", "wind 600 s keep_every=50", "study UN wind re-run")


def _worker(repeat: int) -> dict[str, list[float]]:
    """Raw (wall, cpu) seconds of every case in this process's vfcc (warmed up first)."""
    import numpy as np

    sys.path.insert(0, str(HERE))
    from _record import DEFAULT_RECORDS, ground_motion
    from vfcc.control.cases import paper_case
    from vfcc.errors import InvalidInputError
    from vfcc.metrics import peak_and_profile_values
    from vfcc.simulate import Excitation, discretize, simulate
    from vfcc.simulate._nonlinear import simulate_devices_compiled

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

    wind, wind_x0 = _study_wind(linear)
    rerun = _study_rerun()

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
        "wind 600 s + peaks": lambda: peak_and_profile_values(simulate(linear, wind, initial_state=wind_x0)),
        "study UN wind re-run": rerun,
        "wind 600 s keep_every=50": lambda: peak_and_profile_values(
            simulate(linear, wind, initial_state=wind_x0, keep_every=WIND_KEEP)
        ),
    }
    try:
        simulate(linear, exc, keep_every=WIND_KEEP)
    except InvalidInputError:  # a tree whose linear runs refuse keep_every
        del cases["wind 600 s keep_every=50"]
    for fn in cases.values():  # compile, fill the caches
        fn()
    out: dict[str, list[float]] = {}
    for i in range(repeat):
        for name, fn in cases.items():
            if name in LONG and i % 3:
                continue
            w0, c0 = time.perf_counter(), time.thread_time()
            fn()
            out.setdefault(f"{name} wall", []).append(time.perf_counter() - w0)
            out.setdefault(f"{name} cpu", []).append(time.thread_time() - c0)
    return out


def _study_wind(model: Any) -> tuple[Any, Any]:
    """The study's 600-s wind excitation on ``model`` (``StudyConfig`` defaults) and its static start."""
    from vfcc.hazards.excitations import static_wind_state, wind_excitation
    from vfcc.structure import get_preset
    from vfcc.study.runner import StudyConfig

    cfg = StudyConfig()
    wind, mean = wind_excitation(
        cfg.wind_site, model, get_preset("sac20").paper.drag_coefficient, duration=cfg.wind_duration,
        dt=cfg.wind_dt, seed=cfg.wind_seed, field_dt=cfg.wind_field_dt,
    )  # fmt: skip
    return wind, static_wind_state(model, mean)


def _study_rerun() -> Callable[[], Any]:
    """One sensitivity re-run of the study (``study.runner._run_variant``'s calls): sac20's wind loading
    (``StudyConfig`` defaults) and the UN case's ``run_case_batch`` with its peaks, keeping every
    ``PEAK_RUN_KEEP_EVERY``-th step."""
    from vfcc.control.cases import CaseBuilder
    from vfcc.hazards.excitations import WindHazard, hazard_loading
    from vfcc.structure import get_preset
    from vfcc.study.case_runner import PEAK_RUN_KEEP_EVERY, run_case_batch
    from vfcc.study.runner import StudyConfig

    cfg = StudyConfig()
    builder = CaseBuilder("sac20")
    hazard = WindHazard(site=cfg.wind_site, drag_coefficient=get_preset("sac20").paper.drag_coefficient,
                        duration=cfg.wind_duration, seed=cfg.wind_seed, field_dt=cfg.wind_field_dt)  # fmt: skip

    def run() -> Any:
        loading = hazard_loading(hazard, builder.vfcc_model, dt=cfg.wind_dt)
        (result,) = run_case_batch(builder.setup("un"), [loading], keep_every=PEAK_RUN_KEEP_EVERY)
        return result.peaks

    return run


def _memory_worker(keep: int) -> dict[str, Any]:
    """Peak RSS of one 600-s sac20 UN wind run (``keep_every=keep``) with its peaks read, in this process."""
    import resource

    import numpy as np

    from vfcc.control.cases import paper_case
    from vfcc.metrics import peak_and_profile_values
    from vfcc.simulate import Excitation, simulate

    model = paper_case("sac20", "un").model
    short = Excitation(dt=0.002, floor_loads=1e3 * np.ones((1000, model.n)))
    peak_and_profile_values(simulate(model, short, **({"keep_every": keep} if keep != 1 else {})))  # compile
    wind, x0 = _study_wind(model)
    before = int(Path("/proc/self/statm").read_text().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20
    w0, c0 = time.perf_counter(), time.thread_time()
    ds = simulate(model, wind, initial_state=x0, **({"keep_every": keep} if keep != 1 else {}))
    peaks, _ = peak_and_profile_values(ds)
    wall, cpu = time.perf_counter() - w0, time.thread_time() - c0
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return {"rss_before_mb": before, "peak_rss_mb": peak, "wall_s": wall, "cpu_s": cpu,
            "peaks": {k: float(v[0]) for k, v in peaks.items()}, "status": str(ds.attrs["status"])}  # fmt: skip


def _memory(trees: dict[str, Path]) -> None:
    sys.path.insert(0, str(HERE))
    from _record import Record

    rec = Record("bench_overhead_memory", "600-s sac20 UN wind run (dt 2 ms) + its peaks: peak RSS, keep_every 1 / 50")
    runs: dict[str, dict[str, Any]] = {}
    for tree, src in trees.items():
        for keep in (1, WIND_KEEP):
            env = {**os.environ, "PYTHONPATH": str(src.resolve()), "OPENBLAS_NUM_THREADS": "1"}
            cmd = [sys.executable, str(Path(__file__).resolve()), "--memory-worker", str(keep)]
            proc = subprocess.run(cmd, env=env, capture_output=True, text=True)
            if proc.returncode:
                print(f"{tree}, keep_every={keep}: failed ({proc.stderr.strip().splitlines()[-1]})")
                continue
            r = runs[f"{tree}: keep_every={keep}"] = json.loads(proc.stdout.strip().splitlines()[-1])
            rec.result(f"{tree}: keep_every={keep}", r)
            print(f"{tree}, keep_every={keep}: RSS {r['rss_before_mb']:.0f} MB before the call, peak "
                  f"{r['peak_rss_mb']:.0f} MB (+{r['peak_rss_mb'] - r['rss_before_mb']:.0f}); "
                  f"{r['wall_s']:.2f} s wall, {r['cpu_s']:.2f} s CPU; {r['status']}")  # fmt: skip
    whole, kept = runs.get("now: keep_every=1"), runs.get(f"now: keep_every={WIND_KEEP}")
    if whole and kept:
        grow = [(r["peak_rss_mb"] - r["rss_before_mb"]) for r in (whole, kept)]
        rec.ratio("now: growth of the peak RSS during the call, keep_every 1 / 50", grow[0] / grow[1])
        gap = max(abs(kept["peaks"][k] - v) / abs(v) for k, v in whole["peaks"].items() if v == v and v != 0.0)
        rec.result("now: max relative difference of the peaks, keep_every 50 vs 1", gap)
        print(f"peaks equal within {gap:.1e} (relative)")
    rec.write()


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
    parser.add_argument("--memory", action="store_true", help="peak RSS of the 600-s wind run, keep_every 1 / 50")
    parser.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--memory-worker", type=int, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        print(json.dumps(_worker(args.repeat)))
        return
    if args.memory_worker is not None:
        print(json.dumps(_memory_worker(args.memory_worker)))
        return
    trees = {"now": HERE.parent / "src"}
    if args.against is not None:
        trees["before"] = args.against / "src"
    if args.memory:
        _memory(trees)
        return

    sys.path.insert(0, str(HERE))
    from _record import Record

    rec = Record("bench_overhead", "sac20 60 s at 5 ms: one simulate call outside the stepping loop (linear, LQR)")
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
            if f"{tree}: {case} wall" not in t:
                continue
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
            if f"before: {case} wall" not in t:
                continue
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
