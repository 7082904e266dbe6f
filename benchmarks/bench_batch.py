"""Benchmark: a batch of 64 sac20 LQR simulations of 60 s in one call, on 1 and on 2 threads.

Run on demand (not a test)::

    python benchmarks/bench_batch.py [--records DIR] [--batch 64] [--repeat 2] [--reference-src OLD/src]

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
pass (accelerations, drifts) on one thread instead of shared among the threads, and the Dataset of the
batch built from the loop's outputs from the compact loads (as ``simulate`` does) and from the full-width
inputs u (B, nt, 1 + 3n) (as it did before 17 Dec 08:43: 375 MB of mostly zeros for 64 records), and the
peaks over every step of those outputs (what a time chunk of a ``keep_every`` run needs) from one pass
(``response.step_peaks``) and from the floor pass plus one ``metrics._abs_peaks`` per history. With
``--reference-src`` the loop on 2 threads and the whole ``simulate`` (every step, ``keep_every=4``) are
timed for that checkout and for this tree in fresh processes on the same inputs, their rounds
interleaved (reference / this tree, wall and CPU of the process). Then the study's six sac20 earthquake records
of different lengths under ON and LQR, one record at a time against one batched call (each record for its
own steps; ``--suite-only`` runs just this part, ``time_suite``). On a shared machine the load average
is recorded before and after. Writes ``results/bench_batch.json``.
"""

from __future__ import annotations

import argparse
import os
import resource

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from _record import DEFAULT_RECORDS, Record, ground_motion, run_in_checkout
from vfcc.control.cases import CaseSetup, paper_case
from vfcc.metrics import _abs_peaks
from vfcc.simulate import Excitation, _kernels, chunks, discretize, response, simulate
from vfcc.simulate._nonlinear import _device_dataset, _prepare, simulate_devices_compiled
from vfcc.structure.model import StructureModel

DT, DURATION = 0.005, 60.0
GROUPS = (4, 8, 16)

#: One round of a checkout, run by ``python -c`` with its src/ first on the path: argv = ground motion (.npy),
#: dt, batch size; prints {label: [wall s, CPU s of the process]} for the loop on 2 threads and the whole
#: ``simulate`` (2 threads, energy=False) with every step and with keep_every=4, after a short warm-up.
_ROUND = """
import json, os, resource, sys, time
os.environ["VFCC_THREADS"] = "2"
import numpy as np
from vfcc.control.cases import paper_case
from vfcc.simulate import Excitation, discretize, simulate
from vfcc.simulate._nonlinear import simulate_devices_compiled
ag, dt, batch = np.load(sys.argv[1]), float(sys.argv[2]), int(sys.argv[3])
scales = np.linspace(0.5, 2.0, batch)
s = paper_case("sac20", "lqr")
n = s.model.n
inputs = np.zeros((batch, ag.size, 1 + 3 * n))
inputs[:, :, 0] = scales[:, None] * ag
active = np.zeros(inputs.shape[2], dtype=bool)
active[0] = True
disc = discretize(s.model.state_space(), dt, active_inputs=active, include_devices=True)
x0 = np.zeros((batch, 6 * n))
exc = [Excitation(dt=dt, ground_acceleration=f * ag, name=f"x{f:.3f}") for f in scales]
simulate_devices_compiled(s.model, disc, inputs[:2, :200], x0[:2], s.devices, s.controller, threads=2)
for keep in (1, 4):
    simulate(s.model, exc[:2], devices=s.devices, controller=s.controller, energy=False, duration=1.0, keep_every=keep)
def cpu():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime
out = {}
def timed(label, fn):
    t0, c0 = time.perf_counter(), cpu()
    fn()
    out[label] = [time.perf_counter() - t0, cpu() - c0]
loop = (s.model, disc, inputs, x0, s.devices, s.controller)
timed("loop 2 threads", lambda: simulate_devices_compiled(*loop, threads=2))
for keep in (1, 4):
    timed(f"simulate keep_every={keep}", lambda: simulate(s.model, exc, devices=s.devices, controller=s.controller,
                                                         energy=False, keep_every=keep))
print(json.dumps(out))
"""


def checkout_round(src: Path, ag: np.ndarray, batch: int) -> dict[str, list[float]]:
    """{label: [wall s, CPU s]} of one :data:`_ROUND` of the checkout ``src`` (a fresh process)."""
    return run_in_checkout(src, _ROUND, ag, DT, batch)


def time_datasets(record: Record, model: StructureModel, excitations: list[Excitation], setup: CaseSetup) -> None:
    """The response Dataset of one loop's outputs, from the compact loads and from the full-width inputs
    (wall and process CPU, the same outputs for both)."""
    run = _prepare(model, excitations, setup.devices, setup.controller, None, None)
    disc = discretize(model.state_space(), run.dt, active_inputs=run.active, include_devices=True)
    out = simulate_devices_compiled(model, disc, run.loads, run.x0, setup.devices, run.controller, columns=run.columns)
    sources = [exc.source for exc in excitations]
    for label in ("compact loads", "full inputs"):
        t0, c0 = time.perf_counter(), _process_cpu()
        if label == "compact loads":
            ds = _device_dataset(model, out, run.loads, run, excitations, setup.devices, energy=False)
        else:
            ds = response.response_dataset(model, model.state_space(), out[0], run.inputs(), run.dt, names=run.names,
                                           sources=sources, device_forces=out[1], columns=run.columns)  # fmt: skip
        record.time(f"dataset of the batch from the {label} (wall)", time.perf_counter() - t0)
        record.time(f"dataset of the batch from the {label} (cpu)", _process_cpu() - c0)
        del ds
    n, n3 = model.n, model.n_dof
    ss = model.state_space()
    for label in ("one pass", "floor pass + abs peaks"):
        t0, c0 = time.perf_counter(), _process_cpu()
        if label == "one pass":
            response.step_peaks(model, ss, out[0], run.loads, run.columns, out[1:])
        else:
            accel, drift = response.floor_histories(model, ss, out[0], run.loads, run.columns, out[1])
            for values in (accel, drift, out[0][:, :, n:n3], *out[1:]):
                _abs_peaks(values)
            del accel, drift
        record.time(f"peaks of the batch, {label} (wall)", time.perf_counter() - t0)
        record.time(f"peaks of the batch, {label} (cpu)", _process_cpu() - c0)


def time_suite(record: Record, records: Path, repeat: int) -> None:
    """The study's earthquake records of sac20 (EQ1–EQ6 of Table 1, 19 540 … 74 998 steps at 2 ms) under ON and
    LQR as the study runs them (``run_case_batch`` with histories every 20 ms, one thread): one record at a
    time against all six in one call (each for its own length, lockstep), and the same for the loop alone
    (``simulate_devices_compiled`` per record against ``n_steps``); thread CPU, rounds interleaved, best of
    ``repeat``; the largest relative difference of the peaks (round-off of the lockstep products)."""
    from vfcc.study.pipeline import task_loading
    from vfcc.study.runner import StudyConfig, _prepare_building

    os.environ["VFCC_THREADS"] = "1"
    cfg = StudyConfig(record_dir=records if records.exists() else None, buildings=("sac20",))
    _, _, tasks, _ = _prepare_building(("sac20", cfg), lambda label: None)
    quakes = [t for t in tasks if t.hazard.name.startswith("EQ")]
    loadings = [task_loading(t) for t in quakes]
    lengths = np.array([ld.excitation.n_samples for ld in loadings])
    record.result("suite: steps per record", lengths.tolist())
    builder = quakes[0].case_builder()
    for case in ("on", "lqr"):
        _time_suite_case(record, case, builder.setup(case), loadings, lengths, repeat)


def _time_suite_case(record: Record, case: str, setup: CaseSetup, loadings: list, lengths: np.ndarray,  # type: ignore[type-arg]
                     repeat: int) -> None:  # fmt: skip
    """:func:`time_suite` of one case."""
    from vfcc.study.case_runner import run_case_batch

    model = setup.model
    run = _prepare(model, [ld.excitation for ld in loadings], setup.devices, setup.controller, None, None)
    disc = discretize(model.state_space(), run.dt, active_inputs=run.active, include_devices=True)
    args = (setup.devices, setup.controller)

    def loops_alone() -> None:
        for b, n_b in enumerate(lengths):
            own = np.ascontiguousarray(run.loads[b : b + 1, :n_b])
            simulate_devices_compiled(model, disc, own, run.x0[b : b + 1], *args, columns=run.columns)

    rounds = {
        "loop, one record at a time": loops_alone,
        "loop, one call": lambda: simulate_devices_compiled(model, disc, run.loads, run.x0, *args,
                                                            columns=run.columns, n_steps=lengths),
        "run_case_batch, one record at a time": lambda: [run_case_batch(setup, [ld], history=0.02) for ld in loadings],
        "run_case_batch, one call": lambda: run_case_batch(setup, loadings, history=0.02),
    }
    run_case_batch(setup, loadings[:2], history=0.02)  # warm
    run_case_batch(setup, loadings[:1], history=0.02)
    for _ in range(repeat):
        for label, fn in rounds.items():
            t0 = time.thread_time()
            fn()
            record.time(f"suite {case}: {label} (thread cpu)", time.thread_time() - t0)
    singles = [run_case_batch(setup, [ld], history=0.02)[0] for ld in loadings]
    batch = run_case_batch(setup, loadings, history=0.02)
    worst = max(abs(g.peaks[k] - s.peaks[k]) / abs(s.peaks[k]) for s, g in zip(singles, batch, strict=True)
                for k in s.peaks if np.isfinite(s.peaks[k]) and s.peaks[k] != 0.0)  # fmt: skip
    record.result(f"suite {case}: largest relative peak difference, one call vs one at a time", worst)
    for what in ("loop", "run_case_batch"):
        one = record.best(f"suite {case}: {what}, one record at a time (thread cpu)")
        together = record.best(f"suite {case}: {what}, one call (thread cpu)")
        record.ratio(f"suite {case}, {what}: one record at a time / one call", one / together)
        print(f"suite sac20 {case.upper()} {what}: one at a time {one:.2f} s, one call {together:.2f} s "
              f"({one / together:.2f}x); peaks within {worst:.1e}")


def _process_cpu() -> float:
    """User + system CPU seconds of this process (all its threads)."""
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def compare_checkouts(record: Record, reference: Path, ag: np.ndarray, batch: int, repeat: int) -> None:
    """Rounds of the reference checkout and of this tree, interleaved; records each time and the ratios."""
    here = Path(__file__).resolve().parents[1] / "src"
    for _ in range(repeat):
        for tree, src in (("reference", reference), ("this tree", here)):
            for label, (wall, cpu) in checkout_round(src, ag, batch).items():
                record.time(f"{tree}: {label} (wall)", wall)
                record.time(f"{tree}: {label} (cpu)", cpu)
    for label in ("loop 2 threads", "simulate keep_every=1", "simulate keep_every=4"):
        for kind in ("wall", "cpu"):
            ref, new = record.best(f"reference: {label} ({kind})"), record.best(f"this tree: {label} ({kind})")
            record.ratio(f"{label} ({kind}): reference / this tree", ref / new)
            print(f"{label:22s} {kind:4s}: reference {1e3 * ref / batch:6.1f} ms per simulation, "
                  f"this tree {1e3 * new / batch:6.1f} ms ({ref / new:.2f}x)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--records", type=Path, default=DEFAULT_RECORDS)
    parser.add_argument("--batch", type=int, default=64)
    parser.add_argument("--repeat", type=int, default=2)
    parser.add_argument("--reference-src", type=Path, default=None, help="src/ of the code to compare with")
    parser.add_argument("--suite-only", action="store_true",
                        help="only the study's sac20 earthquake records, one at a time against one call")
    args = parser.parse_args()
    if args.suite_only:
        record = Record("bench_batch_suite", "sac20 EQ1-EQ6 (ON, LQR): one record at a time vs one call")
        record.result("load before", os.getloadavg())
        time_suite(record, args.records, args.repeat)
        record.result("load after", os.getloadavg())
        record.write()
        return

    ag, label = ground_motion(args.records if args.records.exists() else None, DT, DURATION)
    scales = np.linspace(0.5, 2.0, args.batch)
    setup = paper_case("sac20", "lqr")
    model = setup.model
    record = Record("bench_batch", f"{args.batch} sac20 LQR runs of 60 s at 5 ms in one call: 1 vs 2 threads")
    record.result("record", f"{label} x {scales[0]:g} … {scales[-1]:g} ({args.batch} scale factors)")
    record.result("reference src", None if args.reference_src is None else str(args.reference_src))
    if args.reference_src is not None:
        compare_checkouts(record, args.reference_src, ag, args.batch, args.repeat)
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
        for in_loop in (False, True):  # the k-th steps and the peaks kept by the loop itself, or not (same run)
            chunks.IN_LOOP_KEEP = in_loop
            t0 = time.perf_counter()
            simulate(model, excitations, devices=setup.devices, controller=setup.controller, energy=False,
                     keep_every=4)  # fmt: skip
            label = "in the loop" if in_loop else "every step written"
            record.time(f"simulate 2 threads energy=False keep_every=4, {label}", time.perf_counter() - t0)
        shared = response.run_parallel  # the reference: the response pass on one thread (as before 21:55)
        response.run_parallel = lambda run, n, threads=None: run(0, n)  # type: ignore[assignment]
        t0 = time.perf_counter()
        simulate(model, excitations, devices=setup.devices, controller=setup.controller, energy=False)
        record.time("simulate 2 threads energy=False, response pass on 1 thread", time.perf_counter() - t0)
        response.run_parallel = shared
        time_datasets(record, model, excitations, setup)
    time_suite(record, args.records, args.repeat)
    t1, t2 = record.best("loop 1 thread"), record.best("loop 2 thread")
    t_sim = record.best("simulate 2 threads energy=False keep_every=1")
    t_kept = record.best("simulate 2 threads energy=False keep_every=4")
    t_single = record.best("loop 1 thread, one record at a time")
    record.ratio("loop 1 thread / 2 threads", t1 / t2, ">= 1.8")
    record.ratio("loop 1 thread: one record at a time / lockstep groups", t_single / t1, "")
    record.result("ms per simulation, loop on 2 threads", 1e3 * t2 / args.batch)
    record.result("ms per simulation, simulate on 2 threads", 1e3 * t_sim / args.batch)
    record.result("ms per simulation, simulate on 2 threads, keep_every=4", 1e3 * t_kept / args.batch)
    t_written = record.best("simulate 2 threads energy=False keep_every=4, every step written")
    t_in_loop = record.best("simulate 2 threads energy=False keep_every=4, in the loop")
    record.ratio("simulate keep_every=4: every step written / kept in the loop", t_written / t_in_loop, "")
    record.result("ms per simulation, simulate on 2 threads, keep_every=4, kept in the loop",
                  1e3 * t_in_loop / args.batch)
    print(f"simulate keep_every=4 (2 threads): every step written {1e3 * t_written / args.batch:.1f} ms, kept in the "
          f"loop {1e3 * t_in_loop / args.batch:.1f} ms per simulation ({t_written / t_in_loop:.2f}x; goal <= 30 ms)")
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
    for kind in ("wall", "cpu"):
        t_new = record.best(f"dataset of the batch from the compact loads ({kind})")
        t_old = record.best(f"dataset of the batch from the full inputs ({kind})")
        record.ratio(f"dataset of the batch ({kind}): full inputs / compact loads", t_old / t_new)
        print(f"dataset of the batch ({kind}): compact loads {1e3 * t_new / args.batch:.1f} ms per simulation, "
              f"full inputs {1e3 * t_old / args.batch:.1f} ms ({t_old / t_new:.2f}x)")
        t_one = record.best(f"peaks of the batch, one pass ({kind})")
        t_sep = record.best(f"peaks of the batch, floor pass + abs peaks ({kind})")
        record.ratio(f"peaks of the batch ({kind}): floor pass + abs peaks / one pass", t_sep / t_one)
        print(f"peaks of the batch ({kind}): one pass {1e3 * t_one / args.batch:.1f} ms per simulation, "
              f"floor pass + abs peaks {1e3 * t_sep / args.batch:.1f} ms ({t_sep / t_one:.2f}x)")
    record.write()


if __name__ == "__main__":
    main()
