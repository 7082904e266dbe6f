"""Benchmark: the Deodatis wind field (not a test).

Run::

    PYTHONPATH=src python benchmarks/bench_wind.py [--repeat 3] [--against DIR]

Cases, CPU time of the calling thread (``thread_time``) beside wall time, best of the repeats:

- ``3600 s``: 20 floors, 3600 s at dt = 0.1 s (goal: < 2 s), against the straightforward double sum of
  Deodatis (1996) (no FFT; cos evaluated for every time, frequency and (j, m) pair) on a short window,
  scaled linearly to 3600 s (its cost is proportional to the number of time samples), in the same run;
- ``study field, new site``: the field of ``vfcc reproduce``'s wind runs (sac20 floor elevations, 600 s at
  the field step 0.05 s, cut-off 5 Hz, N = 2048), with the memo of the Cholesky factors emptied first;
- ``study field, same site``: the same site and heights with another seed (the study's repeated
  segments), so the memoised factors are reused.

With ``--against DIR`` (another checkout, e.g. the commit before) the study-field cases also run in a
worker process on ``DIR/src``, alternating with this tree's, so before/after ratios are of one run, and the
two trees' fields for the same seeds are compared. Writes ``results/bench_wind.json``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

HERE = Path(__file__).resolve().parent
SAC20_FLOORS = 5.49 + 3.96 * np.arange(20)  # 20-story floor elevations [m] (the bench's 3600-s case)


def direct_double_sum(site: Any, z: np.ndarray, n_freq: int, dw: float, t: np.ndarray, seed: int) -> np.ndarray:
    """f_j(t) = 2 Σ_m Σ_l |H_jm(w_ml)| sqrt(dw) cos(w_ml t − θ_jm + Φ_ml), evaluated term by term."""
    from vfcc.hazards.wind import wind_cross_spectral_matrix

    n = z.size
    phases = np.random.default_rng(seed).uniform(0.0, 2 * np.pi, size=(n, n_freq))
    out = np.zeros((t.size, n))
    for m in range(n):
        w_ml = dw * np.arange(n_freq) + (m + 1) * dw / n
        h = np.linalg.cholesky(wind_cross_spectral_matrix(site, z, w_ml))
        arg = np.cos(np.outer(t, w_ml) + phases[m])  # θ = 0 or π is carried by the sign of H
        for j in range(m, n):
            out[:, j] += arg @ (2.0 * h[:, j, m] * math.sqrt(dw))
    return out


def _timed(fn: Callable[[], Any]) -> tuple[float, float, Any]:
    w0, c0 = time.perf_counter(), time.thread_time()
    out = fn()
    return time.perf_counter() - w0, time.thread_time() - c0, out


def _study_worker(repeat: int, out_file: str) -> dict[str, list[float]]:
    """(wall, cpu) of the study-field cases in this process's vfcc; the fields of seeds 1, 2 saved to ``out_file``."""
    from vfcc.control.cases import paper_case
    from vfcc.hazards import wind
    from vfcc.study.runner import StudyConfig

    cfg = StudyConfig()
    z = np.asarray(paper_case("sac20", "un").model.building.floor_elevations, dtype=float)

    def field(seed: int) -> np.ndarray:
        return wind.simulate_wind_field(cfg.wind_site, z, duration=cfg.wind_duration, dt=cfg.wind_field_dt,
                                        seed=seed).fluctuation  # fmt: skip

    def forget() -> None:
        cache = getattr(wind, "_FACTORS", None)
        if cache is not None:
            cache.clear()

    field(0)  # warm-up
    times: dict[str, list[float]] = {}
    kept = {}
    for r in range(repeat):
        forget()
        wall, cpu, f1 = _timed(lambda: field(1))
        times.setdefault("study field, new site wall", []).append(wall)
        times.setdefault("study field, new site cpu", []).append(cpu)
        wall, cpu, f2 = _timed(lambda r=r: field(2 + r))
        times.setdefault("study field, same site wall", []).append(wall)
        times.setdefault("study field, same site cpu", []).append(cpu)
        if r == 0:
            kept = {"seed1": f1, "seed2": f2}
    np.savez(out_file, **kept)
    return times


def _run_worker(src: Path, repeat: int, out_file: str) -> dict[str, list[float]]:
    env = {**os.environ, "PYTHONPATH": str(src.resolve()), "OPENBLAS_NUM_THREADS": "1"}
    cmd = [sys.executable, str(Path(__file__).resolve()), "--worker", out_file, "--repeat", str(repeat)]
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True, check=True)
    return json.loads(proc.stdout.strip().splitlines()[-1])


def _long_field(rec: Any) -> None:
    from vfcc.hazards.wind import WindSite, simulate_wind_field

    site = WindSite()
    z = SAC20_FLOORS
    duration, dt = 3600.0, 0.1
    simulate_wind_field(site, z, duration=10.0, dt=dt, seed=0)  # warm-up
    runs = []
    field = None
    for k in range(3):
        wall, cpu, field = _timed(lambda k=k: simulate_wind_field(site, z, duration=duration, dt=dt, seed=k))
        runs.append(wall)
        rec.time("3600 s field wall", wall)
        rec.time("3600 s field cpu", cpu)
    fft_time = min(runs)
    n_freq = field.n_frequencies
    dw = field.cutoff_frequency / n_freq
    window = 30.0
    t = dt * np.arange(round(window / dt) + 1)
    t0 = time.perf_counter()
    ref = direct_double_sum(site, z, n_freq, dw, t, seed=0)
    direct_time = (time.perf_counter() - t0) * (duration / window)
    rec.time("direct double sum, scaled to 3600 s wall", direct_time)
    check = simulate_wind_field(site, z, duration=duration, dt=dt, seed=0).fluctuation[: t.size]
    err = float(np.max(np.abs(check - ref)) / np.max(np.abs(ref)))
    rec.result("3600 s: max |FFT - direct| / max |direct| over the window", err)
    rec.ratio("3600 s: direct / FFT (wall)", direct_time / fft_time)
    shape = field.fluctuation.shape
    print(f"wind field: {z.size} floors, {duration:.0f} s at dt = {dt} s, N = {n_freq}, shape {shape}")
    print(f"  FFT (Deodatis 1996, vfcc): {fft_time:.3f} s (best of 3; goal < 2 s)")
    print(f"  direct double sum ({window:.0f} s window scaled to {duration:.0f} s): {direct_time:.1f} s")
    print(f"  speed-up vs reference: {direct_time / fft_time:.0f}x")
    print(f"  max |FFT - direct| / max |direct| over the window: {err:.1e}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeat", type=int, default=3, help="repeats of the study-field cases per worker")
    parser.add_argument("--rounds", type=int, default=2, help="workers per tree")
    parser.add_argument("--against", type=Path, help="another checkout to time in the same run (before)")
    parser.add_argument("--worker", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        print(json.dumps(_study_worker(args.repeat, args.worker)))
        return
    sys.path.insert(0, str(HERE))
    from _record import Record

    rec = Record("bench_wind", "Deodatis wind field: 3600 s of 20 floors; the study's 600-s sac20 field")
    _long_field(rec)
    trees = {"now": HERE.parent / "src"}
    if args.against is not None:
        trees["before"] = args.against / "src"
    fields: dict[str, dict[str, np.ndarray]] = {}
    for r in range(args.rounds):
        for tree, src in trees.items():
            out_file = f"/tmp/bench_wind_{os.getpid()}_{tree}.npz"
            for key, values in _run_worker(src, args.repeat, out_file).items():
                for v in values:
                    rec.time(f"{tree}: {key}", v)
            if r == 0:
                with np.load(out_file) as data:
                    fields[tree] = {k: data[k] for k in data.files}
            os.unlink(out_file)
    t = rec.data["timings_s"]
    for tree in trees:
        for case in ("study field, new site", "study field, same site"):
            print(f"{tree}: {case}: {1e3 * min(t[f'{tree}: {case} wall']):.0f} ms wall, "
                  f"{1e3 * min(t[f'{tree}: {case} cpu']):.0f} ms CPU (best)")  # fmt: skip
    if "before" in trees:
        for case in ("study field, new site", "study field, same site"):
            ratio = min(t[f"before: {case} cpu"]) / min(t[f"now: {case} cpu"])
            rec.ratio(f"before / now: {case} (cpu, best)", ratio)
            print(f"before / now, {case}: {ratio:.2f}x (CPU)")
        for seed, a in fields["before"].items():
            b = fields["now"][seed]
            gap = float(np.max(np.abs(a - b)) / np.max(np.abs(a)))
            rec.result(f"max |now - before| / max |before|, {seed}", gap)
            print(f"field {seed}: now vs before {gap:.1e} of the peak (bit-identical: {np.array_equal(a, b)})")
    rec.write()


if __name__ == "__main__":
    main()
