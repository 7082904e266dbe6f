"""Benchmark: the machine's ceiling for the nonlinear loop's work, beside the loop itself, in one run.

Run on demand (not a test)::

    python benchmarks/bench_ceiling.py [--repeat 9]

The sac20 ON and LQR stepping loops (60 s at dt = 5 ms, 12 000 steps; see ``bench_nonlinear.py``) spend
most of their time in two products per step: the exact step s_{k+1} = [Φ | Γ_f | G0 | G1] w_k and, for
LQR, the gain read-out F_req = −G_f X_k. This benchmark times, in the same run and on the same data:

- the step product 12 000 times in five forms: vfcc's column-banded product (``band_matvec_plus``, the one
  the loop uses), the row-segmented product of the same entries (``seg_matvec``, the loop's form before),
  a dense compiled row-dot product of the full matrix, and BLAS ``dgemv`` called from compiled code
  (``np.dot`` inside numba; OpenBLAS on one thread) on the matrix stored by rows and by columns. The
  fastest is the machine's ceiling for that product;
- the LQR gain product (40 × 120) 12 000 times, column-banded (the loop's), row-segmented and BLAS;
- the whole loop (``simulate_devices_compiled``, one thread) for ON and LQR;
- the step product on one thread, then on two threads at once (one copy of the data each): the
  throughput ratio is the most two cores give this kind of work on this machine.

From these, the *floor* of each loop is the fastest step product (+ the fastest gain product for LQR) at
12 000 steps, with the device laws, bookkeeping and Dataset left out: no formulation that keeps the
exact step can be faster than it on this machine. The floors are compared with issue 12's goals
(ON loop ≤ 30 ms, LQR loop ≤ 35 ms, 2 threads ≥ 1.8×). CPU time (``time.thread_time``) is the measure,
best of ``--repeat``; the load average is recorded before and after. Writes ``results/bench_ceiling.json``.
"""

from __future__ import annotations

import argparse
import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import concurrent.futures
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
from numba import njit

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from _record import Record
from vfcc.control.cases import paper_case
from vfcc.simulate import _kernels as sk
from vfcc.simulate import discretize
from vfcc.simulate._nonlinear import _controller_maps, _loop_maps, simulate_devices_compiled

DT, STEPS = 0.005, 12_000
_FASTMATH = sk.dkn.FASTMATH


@njit(nogil=True, fastmath=_FASTMATH, error_model="numpy")
def _repeat_segmented(matrix: sk.SegArrays, w: np.ndarray, out: np.ndarray, steps: int) -> float:  # pragma: no cover
    acc = 0.0
    for _ in range(steps):
        sk.seg_matvec(matrix, w, out)
        acc += out[0]  # keeps the products live
    return acc


@njit(nogil=True, fastmath=_FASTMATH, error_model="numpy")
def _repeat_banded(
    matrix: sk.BandArrays, w: np.ndarray, add: np.ndarray, out: np.ndarray, steps: int
) -> float:  # pragma: no cover
    acc = 0.0
    for _ in range(steps):
        sk.band_matvec_plus(matrix, w, add, out)
        acc += out[0]
    return acc


@njit(nogil=True, fastmath=_FASTMATH, error_model="numpy")
def _repeat_dense(a: np.ndarray, w: np.ndarray, out: np.ndarray, steps: int) -> float:  # pragma: no cover
    acc = 0.0
    n_rows, n_cols = a.shape
    for _ in range(steps):
        for i in range(n_rows):
            s = 0.0
            for j in range(n_cols):
                s += a[i, j] * w[j]
            out[i] = s
        acc += out[0]
    return acc


@njit(nogil=True)
def _repeat_blas(a: np.ndarray, w: np.ndarray, steps: int) -> float:  # pragma: no cover
    acc = 0.0
    for _ in range(steps):
        acc += np.dot(a, w)[0]
    return acc


def _cpu_best(fn: Callable[[], object], repeat: int) -> float:
    """Smallest CPU time of ``repeat`` calls [s]."""
    times = []
    for _ in range(repeat):
        t0 = time.thread_time()
        fn()
        times.append(time.thread_time() - t0)
    return min(times)


def _two_threads(fns: tuple[Callable[[], object], Callable[[], object]], repeat: int) -> float:
    """Best wall time [s] of the two calls ``fns`` run at once (give each its own data: a shared output
    array bounces between the cores' caches)."""
    best = np.inf
    with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
        for _ in range(repeat):
            t0 = time.perf_counter()
            for f in [pool.submit(fn) for fn in fns]:
                f.result()
            best = min(best, time.perf_counter() - t0)
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeat", type=int, default=9)
    args = parser.parse_args()
    record = Record("bench_ceiling", "machine ceiling of the sac20 loop's products vs the loops, one run")
    setups = {case: paper_case("sac20", case) for case in ("on", "lqr")}
    model = setups["lqr"].model
    n_inputs = 1 + 3 * model.n
    active = np.zeros(n_inputs, dtype=bool)
    active[0] = True
    disc = discretize(model.state_space(), DT, active_inputs=active, include_devices=True)
    maps = _loop_maps(disc, active, None, model.n, model.n_nodes)
    gain, _, _ = _controller_maps(maps, setups["lqr"].controller, 6 * model.n)
    step_dense = np.ascontiguousarray(maps.step.dense())
    step_rows = sk.segmented(step_dense, tolerance=0.0, merge_gap=16)  # the same entries, row runs
    gain_dense = np.ascontiguousarray(gain.dense())
    step_f = np.asfortranarray(step_dense)
    rng = np.random.default_rng(1)
    w = rng.standard_normal(max(maps.size, maps.step.width))
    w[step_dense.shape[1] :] = 0.0
    no_drive = np.zeros(step_dense.shape[0])
    x = rng.standard_normal(6 * model.n)
    out_s, out_g = np.empty(step_dense.shape[0]), np.empty(gain_dense.shape[0])
    gain_rows = sk.segmented(gain_dense, tolerance=0.0, merge_gap=10**9)
    x_pad, no_gain = np.zeros(gain.width), np.zeros(gain_dense.shape[0])
    x_pad[: x.size] = x
    products: dict[str, tuple[Callable[[], object], int]] = {
        "step column-banded": (lambda: _repeat_banded(maps.step.arrays(), w, no_drive, out_s, STEPS),
                               maps.step.stored),
        "step segmented": (lambda: _repeat_segmented(step_rows.arrays(), w, out_s, STEPS), step_rows.stored),
        "step dense compiled": (lambda: _repeat_dense(step_dense, w[: step_dense.shape[1]], out_s, STEPS),
                                step_dense.size),
        "step BLAS dgemv": (lambda: _repeat_blas(step_dense, w[: step_dense.shape[1]], STEPS), step_dense.size),
        "step BLAS dgemv, by columns": (lambda: _repeat_blas(step_f, w[: step_dense.shape[1]], STEPS), step_dense.size),
        "gain column-banded": (lambda: _repeat_banded(gain.arrays(), x_pad, no_gain, out_g, STEPS), gain.stored),
        "gain segmented": (lambda: _repeat_segmented(gain_rows.arrays(), x, out_g, STEPS), gain_rows.stored),
        "gain BLAS dgemv": (lambda: _repeat_blas(gain_dense, x, STEPS), gain_dense.size),
    }
    inputs = np.zeros((1, STEPS, n_inputs))
    inputs[0, :, 0] = 2.0 * np.sin(2.0 * np.pi * 0.5 * DT * np.arange(STEPS))  # any drive: only the work is timed
    x0 = np.zeros((1, 6 * model.n))
    loops = {
        f"{case} loop": lambda s=s: simulate_devices_compiled(
            s.model, disc, inputs, x0, s.devices, s.controller, threads=1
        )
        for case, s in setups.items()
    }
    for fn, _ in products.values():
        fn()  # compile
    for fn in loops.values():
        fn()
    for _ in range(3):  # interleaved rounds
        for label, (fn, _) in products.items():
            record.time(f"{label} (cpu)", _cpu_best(fn, args.repeat))
        for label, fn in loops.items():
            record.time(f"{label} (cpu)", _cpu_best(fn, max(3, args.repeat // 3)))
    for label, (_, macs) in products.items():
        t = record.best(f"{label} (cpu)")
        record.result(f"{label}: multiply-adds per step", macs)
        record.result(f"{label}: GMAC/s", macs * STEPS / t / 1e9)
        print(f"{label:28s} {1e3 * t:7.1f} ms for {STEPS} products of {macs} MAC: {macs * STEPS / t / 1e9:5.2f} GMAC/s")
    step_floor = min(record.best(f"{k} (cpu)") for k in products if k.startswith("step"))
    gain_floor = min(record.best(f"{k} (cpu)") for k in products if k.startswith("gain"))
    floors = {"on loop": (step_floor, 0.030), "lqr loop": (step_floor + gain_floor, 0.035)}
    for label, (floor, goal) in floors.items():
        t = record.best(f"{label} (cpu)")
        record.result(f"{label}: floor of the products [ms]", 1e3 * floor)
        record.result(f"{label}: measured [ms]", 1e3 * t)
        record.ratio(f"{label} floor of the products / goal", floor / goal, "< 1 for the goal to be reachable")
        record.ratio(f"{label} measured / floor", t / floor, "")
        print(f"{label}: {1e3 * t:6.1f} ms; products alone: {1e3 * floor:6.1f} ms; goal {1e3 * goal:.0f} ms")
    twins = [(maps.step.arrays(), w.copy(), no_drive.copy(), out_s.copy()) for _ in range(2)]
    alone, other = (lambda t=t: _repeat_banded(*t, STEPS) for t in twins)
    for _ in range(args.repeat):  # interleaved: one thread, then two at once (wall time both)
        t0 = time.perf_counter()
        alone()
        record.time("step column-banded, 1 thread (wall)", time.perf_counter() - t0)
        record.time("step column-banded, 2 threads at once (wall)", _two_threads((alone, other), 1))
    one = record.best("step column-banded, 1 thread (wall)")
    pair = record.best("step column-banded, 2 threads at once (wall)")
    record.ratio("2 threads / 1 thread throughput, step product", 2.0 * one / pair, ">= 1.8 (issue 12 batch goal)")
    print(f"two threads at once: {1e3 * pair:.1f} ms for 2 x {STEPS} products vs {1e3 * one:.1f} ms for one: "
          f"{2.0 * one / pair:.2f}x the throughput")
    record.write()


if __name__ == "__main__":
    main()
