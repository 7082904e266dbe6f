"""Benchmark: a batch of 64 sac20 LQR simulations of 60 s in one call, on 1 and on 2 threads.

Run on demand (not a test)::

    python benchmarks/bench_batch.py [--records DIR] [--batch 64] [--repeat 2]

The batch: the paper's sac20 LQR case under CHY093-N (60 s at dt = 5 ms; a seeded synthetic record when
the records folder is absent) at ``batch`` scale factors from 0.5 to 2.0. The compiled loop releases
the GIL and ``simulate`` shares the records of one call among threads (``VFCC_THREADS``, default: the
CPUs this process may use); the records advance in lockstep groups (one matrix-matrix product per step
and one device pass over the group's lanes, ``vfcc.simulate._kernels.nonlinear_kernel_lockstep``; 16
records per group in a batch of 64, ``lockstep_group``). Timed in the same run, interleaved: the loop on
1 and on 2 threads (goal ≥ 1.8×), the one-record-at-a-time loop on 1 thread (``lockstep=False``, the
reference for what the groups gain), the loop on 1 thread with groups of 4, 8 and 16 (the choice of
``lockstep_group``), and the whole ``simulate`` call on 2 threads (goal ≤ 30 ms per simulation), with
every step kept, with ``keep_every=4`` (histories at 20 ms, peaks over every step) and with the response
pass (accelerations, drifts) on one thread instead of shared among the threads. On a shared
machine the load average is recorded before and after. Writes ``results/bench_batch.json``.
"""

from __future__ import annotations

import argparse
import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from _record import DEFAULT_RECORDS, Record, ground_motion
from vfcc.control.cases import paper_case
from vfcc.simulate import Excitation, _kernels, discretize, response, simulate
from vfcc.simulate._nonlinear import simulate_devices_compiled

DT, DURATION = 0.005, 60.0
GROUPS = (4, 8, 16)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--records", type=Path, default=DEFAULT_RECORDS)
    parser.add_argument("--batch", type=int, default=64)
    parser.add_argument("--repeat", type=int, default=2)
    args = parser.parse_args()

    ag, label = ground_motion(args.records if args.records.exists() else None, DT, DURATION)
    scales = np.linspace(0.5, 2.0, args.batch)
    setup = paper_case("sac20", "lqr")
    model = setup.model
    record = Record("bench_batch", f"{args.batch} sac20 LQR runs of 60 s at 5 ms in one call: 1 vs 2 threads")
    record.result("record", f"{label} x {scales[0]:g} … {scales[-1]:g} ({args.batch} scale factors)")
    inputs = np.zeros((args.batch, ag.size, 1 + 3 * model.n))
    inputs[:, :, 0] = scales[:, None] * ag
    active = np.zeros(inputs.shape[2], dtype=bool)
    active[0] = True
    disc = discretize(model.state_space(), DT, active_inputs=active, include_devices=True)
    x0 = np.zeros((args.batch, 6 * model.n))
    excitations = [Excitation(dt=DT, ground_acceleration=s * ag, name=f"x{s:.3f}") for s in scales]
    loop = (model, disc, inputs, x0, setup.devices, setup.controller)
    simulate_devices_compiled(model, disc, inputs[:2, :200], x0[:2], setup.devices, setup.controller, threads=2)  # warm
    print(f"{args.batch} x sac20 LQR, {ag.size - 1} steps each; cpus usable: {len(os.sched_getaffinity(0))}")
    for _ in range(args.repeat):
        for threads in (1, 2):
            t0 = time.perf_counter()
            simulate_devices_compiled(*loop, threads=threads)
            record.time(f"loop {threads} thread", time.perf_counter() - t0)
        t0 = time.perf_counter()
        simulate_devices_compiled(*loop, threads=1, lockstep=False)
        record.time("loop 1 thread, one record at a time", time.perf_counter() - t0)
        default_group = _kernels.lockstep_group
        for group in GROUPS:
            _kernels.lockstep_group = lambda n, g=group: g  # type: ignore[assignment]
            t0 = time.perf_counter()
            simulate_devices_compiled(*loop, threads=1)
            record.time(f"loop 1 thread, groups of {group}", time.perf_counter() - t0)
        _kernels.lockstep_group = default_group
        os.environ["VFCC_THREADS"] = "2"
        for keep in (1, 4):
            t0 = time.perf_counter()
            simulate(model, excitations, devices=setup.devices, controller=setup.controller, energy=False,
                     keep_every=keep)  # fmt: skip
            record.time(f"simulate 2 threads energy=False keep_every={keep}", time.perf_counter() - t0)
        shared = response.run_parallel  # the reference: the response pass on one thread (as before 21:55)
        response.run_parallel = lambda run, n, threads=None: run(0, n)  # type: ignore[assignment]
        t0 = time.perf_counter()
        simulate(model, excitations, devices=setup.devices, controller=setup.controller, energy=False)
        record.time("simulate 2 threads energy=False, response pass on 1 thread", time.perf_counter() - t0)
        response.run_parallel = shared
    t1, t2 = record.best("loop 1 thread"), record.best("loop 2 thread")
    t_sim = record.best("simulate 2 threads energy=False keep_every=1")
    t_kept = record.best("simulate 2 threads energy=False keep_every=4")
    t_single = record.best("loop 1 thread, one record at a time")
    record.ratio("loop 1 thread / 2 threads", t1 / t2, ">= 1.8")
    record.ratio("loop 1 thread: one record at a time / lockstep groups", t_single / t1, "")
    record.result("ms per simulation, loop on 2 threads", 1e3 * t2 / args.batch)
    record.result("ms per simulation, simulate on 2 threads", 1e3 * t_sim / args.batch)
    record.result("ms per simulation, simulate on 2 threads, keep_every=4", 1e3 * t_kept / args.batch)
    t_serial = record.best("simulate 2 threads energy=False, response pass on 1 thread")
    record.ratio("simulate: response pass on 1 thread / shared among the threads", t_serial / t_sim, "")
    for group in GROUPS:
        t_g = record.best(f"loop 1 thread, groups of {group}")
        record.result(f"ms per simulation, loop 1 thread, groups of {group}", 1e3 * t_g / args.batch)
        print(f"loop, 1 thread, groups of {group}: {1e3 * t_g / args.batch:.1f} ms per simulation")
    print(f"loop: 1 thread {t1:.2f} s, 2 threads {t2:.2f} s: {t1 / t2:.2f}x (goal >= 1.8x)")
    print(f"loop, 1 thread, one record at a time: {t_single:.2f} s ({t_single / t1:.2f}x the lockstep groups)")
    print(f"simulate (2 threads, energy=False): {t_sim:.2f} s = {1e3 * t_sim / args.batch:.1f} ms per simulation")
    print(f"  with keep_every=4: {t_kept:.2f} s = {1e3 * t_kept / args.batch:.1f} ms per simulation")
    print(f"  with the response pass on one thread: {1e3 * t_serial / args.batch:.1f} ms per simulation")
    record.write()


if __name__ == "__main__":
    main()
