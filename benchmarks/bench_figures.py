"""Benchmark: the study report's figures (``vfcc reproduce``'s last step) on one study result.

Run on demand (not a test)::

    python benchmarks/bench_figures.py [--reference-src OLD/src] [--repeats 2] [--result FILE.pkl]
                                       [--records DIR | --records none]

1. A short study (both buildings, the shared records at their full length when present, 5 s of wind,
   0.5 s of blast, no sensitivity re-runs, no histories) is run once by the reference code (or this
   code without ``--reference-src``) and pickled to ``--result`` (kept: a second run reuses it). Its
   figures are the figures of ``vfcc reproduce`` (the same functions and data shapes; the profiles come
   from shorter wind and blast runs, which changes the numbers drawn, not the work of drawing them).
2. ``write_report`` of that result is timed in a fresh subprocess per run (after the result is read
   and the LuGre kernel of Figure 2 is loaded from numba's cache): wall time, CPU of the process
   (``time.process_time``), CPU of its helper processes (``getrusage(RUSAGE_CHILDREN)``), peak resident
   memory of the process and of its largest helper. Runs alternate reference / this (helpers, the
   default) / this with its renderer entered before (``write_report(renderer=...)``, the helpers started
   :data:`PRESTART_WAIT` s before ``write_report``, as beside a study; their start-up CPU is counted,
   not its wall) / this with ``figure_processes=1`` / ``figure_processes=0`` (every figure drawn in the
   calling process) for ``--repeats`` rounds; ratios are of the best of each in this one run.
3. The PNG files of each side are compared with the reference's: same names, pixel sizes, and the
   share of pixels that differ.

With ``--reproduce``, instead: ``python -m vfcc reproduce --records DIR --workers 2 --json`` of the reference
and of this code, interleaved (``--repeats`` pairs): wall, CPU of the process tree, peak resident memory of
the tree (psutil, every 50 ms), the head before the study (``wall − elapsed``: start-up, imports, set-up of
the folder), the study's runtime and the tail after it (``elapsed − runtime``: the report, whose figures this
code draws partly beside the study), the figures' pixels and the tables compared.
Writes ``results/bench_figures_reproduce.json``.

With ``--overlap``, instead (this tree only): a fresh process imports what ``vfcc reproduce`` imports before its
study and starts a figure helper, the helper first (as ``vfcc reproduce`` does now) or after the imports (as it
did), interleaved (``--repeats`` pairs), until the helper has drawn a small figure: the wall until both are
ready. Writes ``results/bench_figures_overlap.json``.

Writes ``results/bench_figures.json``.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
SRC = HERE.parent / "src"

#: The study whose figures are timed (see the module docstring).
QUICK_STUDY = dict(buildings=("sac9", "sac20"), record_duration=None, synthetic_duration=4.0, wind_duration=5.0,
                   blast_duration=0.5, sensitivity=False, save_histories=False)  # fmt: skip


#: Seconds between entering the renderer and ``write_report`` in the "entered before" runs (a stand-in for
#: the study the helpers start beside; the helpers need ≈ 1.5–2 s of CPU to be ready).
PRESTART_WAIT = 4.0


def _build(result: Path, records: str) -> None:
    """Child: run :data:`QUICK_STUDY` and pickle its result to ``result``."""
    import pickle

    from vfcc.study.runner import StudyConfig, run_study

    record_dir = None if records == "none" or not Path(records).is_dir() else Path(records)
    res = run_study(StudyConfig(record_dir=record_dir, **QUICK_STUDY), workers=2)  # type: ignore[arg-type]
    result.write_bytes(pickle.dumps(res, protocol=pickle.HIGHEST_PROTOCOL))
    print(json.dumps({"built": str(result)}))  # (the parent reads the last line)


def _report(result: Path, out: Path, processes: int | None, prestart: bool = False) -> None:
    """Child: time ``write_report`` of the pickled result; prints one JSON line."""
    import contextlib
    import pickle

    from vfcc.devices.figures import harmonic_loops
    from vfcc.devices.lugre import LuGreParameters
    from vfcc.study.report import write_report

    with contextlib.ExitStack() as stack:
        kwargs: dict[str, object] = {} if processes is None else {"figure_processes": processes}
        if prestart:
            from vfcc.report.html import FIGURE_DPI
            from vfcc.report.render import FIGURE_PROCESSES, FigureRenderer

            kwargs["renderer"] = stack.enter_context(FigureRenderer(FIGURE_PROCESSES, ("png",), FIGURE_DPI))
            t_start = time.perf_counter()
        res = pickle.loads(result.read_bytes())
        harmonic_loops(parameters=LuGreParameters.from_capacity(capacity=1e4, mass=1e3), steps_per_cycle=10)
        if prestart:
            time.sleep(max(0.0, PRESTART_WAIT - (time.perf_counter() - t_start)))
        t0, c0 = time.perf_counter(), time.process_time()
        write_report(res, out, **kwargs)  # type: ignore[arg-type]
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    own, helpers = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    print(json.dumps({"wall": wall, "cpu": cpu, "helpers_cpu": helpers.ru_utime + helpers.ru_stime,
                      "rss_MB": own.ru_maxrss / 1024, "helper_rss_MB": helpers.ru_maxrss / 1024}))  # fmt: skip


def _overlap(order: str) -> None:
    """Child: the study's imports and the figure helper's start in ``order`` (``"helper first"``, as ``vfcc
    reproduce`` does now, or ``"imports first"``, as it did), until the helper has drawn a small figure; prints
    one JSON line: wall until the imports are done and until both are ready [s], CPU of this process [s]."""
    t0, c0 = time.perf_counter(), time.process_time()
    from vfcc.report.render import FIGURE_DPI, FigureRenderer

    renderer = FigureRenderer(1, ("png",), FIGURE_DPI)
    if order == "helper first":
        renderer.__enter__()
    import vfcc.study.report  # (what `vfcc reproduce` imports before its study)
    import vfcc.study.runner  # noqa: F401

    imports = time.perf_counter() - t0
    if order != "helper first":
        renderer.__enter__()
    from matplotlib.figure import Figure

    renderer.submit("probe", Figure(figsize=(1.0, 1.0)))
    list(renderer.results())  # the helper has imported matplotlib, warmed up and drawn it
    ready = time.perf_counter() - t0
    renderer.__exit__(None, None, None)
    print(json.dumps({"imports": imports, "ready": ready, "cpu": time.process_time() - c0}))


def overlap_main(args: argparse.Namespace, record: Any) -> None:
    """``--overlap``: the helper started before or after the study's imports, interleaved, this tree only."""
    orders = ("imports first", "helper first")
    runs: dict[str, list[dict[str, float]]] = {o: [] for o in orders}
    for i in range(args.repeats):
        for order in orders:
            m = json.loads(_child(SRC, "--overlap-child", order))
            m["load"] = os.getloadavg()[0]
            runs[order].append(m)
            record.time(f"overlap {order} ready", m["ready"])
            print(f"{order} #{i + 1}: " + ", ".join(f"{k} {v:.2f}" for k, v in m.items()), flush=True)
    best = {o: min(m["ready"] for m in ms) for o, ms in runs.items()}
    record.result("runs", runs)
    record.ratio("imports and helper ready: imports first / helper first", best["imports first"] / best["helper first"])
    print(f"ready, best: {best}; imports first / helper first = {best['imports first'] / best['helper first']:.2f}")
    record.write()


def _child(src: Path, *args: str) -> str:
    env = dict(os.environ, PYTHONPATH=str(src))
    proc = subprocess.run([sys.executable, __file__, *args], env=env, capture_output=True, text=True)
    if proc.returncode:
        raise SystemExit(f"child {args[:2]} on {src} failed:\n{proc.stderr}")
    return proc.stdout.strip().splitlines()[-1]


def measure_reproduce(src: Path, records: str, out: Path, extra: Sequence[str] = ()) -> dict[str, float]:
    """Wall, tree CPU [s], peak tree RSS [MB], study runtime, head and tail [s] of one ``vfcc reproduce`` of
    ``src`` (``extra``: more of its options)."""
    import psutil

    cmd = [sys.executable, "-m", "vfcc", "reproduce", "--out", str(out), "--workers", "2", "--json", *extra]
    cmd += [] if records == "none" else ["--records", records]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    load, t0 = os.getloadavg()[0], time.perf_counter()
    proc = subprocess.Popen(cmd, env=dict(os.environ, PYTHONPATH=str(src)), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)  # fmt: skip
    root, peak = psutil.Process(proc.pid), 0
    while proc.poll() is None:
        try:
            peak = max(peak, sum(p.memory_info().rss for p in [root, *root.children(recursive=True)]))
        except psutil.Error:
            pass
        time.sleep(0.05)
    wall = time.perf_counter() - t0
    stdout, stderr = proc.communicate()
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode not in (0, 1):  # (1: a finding of the paper that does not hold)
        why = f"{stderr[-3000:]}{stdout[-3000:]}"  # (under --json an error is printed on stdout)
        raise SystemExit(f"vfcc reproduce on {src} failed (exit status {proc.returncode}):\n{why}")
    summary = json.loads(stdout[stdout.index("{"):])
    return {"wall": wall, "cpu": after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime,
            "peak_rss_MB": peak / 1e6, "runtime": summary["runtime"], "tail": summary["elapsed"] - summary["runtime"],
            "head": wall - summary["elapsed"],
            "load": load, "load_after": os.getloadavg()[0]}  # fmt: skip


def reproduce_main(args: argparse.Namespace, record: Any) -> None:
    """``--reproduce``: ``vfcc reproduce`` of the reference and this code, interleaved (see the module docstring)."""
    from bench_reproduce import compare_tables

    sides = [("reference", args.reference_src), ("this", SRC)] if args.reference_src else [("this", SRC)]
    runs: dict[str, list[dict[str, float]]] = {label: [] for label, _ in sides}
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(args.repeats):
            for label, src in sides:
                m = measure_reproduce(src, args.records, Path(tmp) / f"{label}{i}", args.reproduce_args.split())
                runs[label].append(m)
                for key in ("wall", "cpu", "head", "tail"):
                    record.time(f"reproduce {label} {key}", m[key])
                print(f"{label} #{i + 1}: " + ", ".join(f"{k} {v:.1f}" for k, v in m.items()), flush=True)
        if args.reference_src:
            same = compare_figures(Path(tmp) / "reference0", Path(tmp) / "this0")
            tables = compare_tables(Path(tmp) / "reference0", Path(tmp) / "this0")
            record.result("figures of 'this' vs 'reference'", same)
            record.result("tables of 'this' vs 'reference'", tables)
            print(f"figures: {json.dumps(same)}\ntables: {json.dumps(tables)}")
    record.result("runs", runs)
    record.result("reproduce args", args.reproduce_args)
    if args.reference_src:
        best = {label: {k: min(m[k] for m in ms) for k in ("wall", "cpu", "head", "tail", "peak_rss_MB")}
                for label, ms in runs.items()}  # fmt: skip
        record.result("best", best)
        for key in ("wall", "cpu", "head", "tail"):
            record.ratio(f"vfcc reproduce {key}: reference / this", best["reference"][key] / best["this"][key])
            print(f"{key}: reference / this = {best['reference'][key] / best['this'][key]:.2f}")
    record.write()


def compare_figures(reference: Path, new: Path) -> dict[str, object]:
    """Names, pixel sizes and the share of differing pixels of ``new``'s PNG figures against ``reference``'s."""
    import numpy as np
    from PIL import Image

    ref = {p.name: p for p in (reference / "figures").glob("*.png")}
    got = {p.name: p for p in (new / "figures").glob("*.png")}
    out: dict[str, object] = {"same_names": sorted(ref) == sorted(got)}
    for name in sorted(set(ref) & set(got)):
        with Image.open(ref[name]) as a, Image.open(got[name]) as b:
            row: dict[str, object] = {"reference_px": list(a.size), "px": list(b.size)}
            if a.size == b.size:
                pa, pb = np.asarray(a.convert("RGBA"), dtype=int), np.asarray(b.convert("RGBA"), dtype=int)
                row["differing_pixels"] = float(np.any(pa != pb, axis=-1).mean())
            out[name] = row
    return out


def main() -> None:
    sys.path.insert(0, str(HERE))
    from _record import DEFAULT_RECORDS, Record

    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--reference-src", type=Path, default=None, help="src/ of the code to compare with")
    parser.add_argument("--repeats", type=int, default=2, help="interleaved rounds")
    parser.add_argument("--records", default=str(DEFAULT_RECORDS), help="record folder, or 'none' (synthetic)")
    parser.add_argument("--result", type=Path, default=Path(tempfile.gettempdir()) / "vfcc_bench_figures.pkl",
                        help="pickled study result (built once, then reused)")  # fmt: skip
    parser.add_argument("--reproduce", action="store_true", help="time `vfcc reproduce` of both trees instead")
    parser.add_argument("--overlap", action="store_true", help="time the study's imports and the figure helper's "
                        "start, helper first (as `vfcc reproduce` now) or after them (as before), this tree only")
    parser.add_argument("--reproduce-args", default="", help="more options of `vfcc reproduce`, e.g. a short study "
                        "('--building sac9 --wind-duration 2 --record-duration 2 --no-histories': its head and "
                        "figures weigh more)")  # fmt: skip
    args = parser.parse_args()
    if args.overlap:
        overlap_main(args, Record("bench_figures_overlap", "the figure helper started before / after vfcc "
                                                           "reproduce's study imports: wall until both are ready"))
        return
    if args.reproduce:
        reproduce_main(args, Record("bench_figures_reproduce", "vfcc reproduce, reference vs this: wall, CPU, peak "
                                                               "RSS, the tail after the study"))  # fmt: skip
        return
    record = Record("bench_figures", "write_report of one study result (the figures): reference vs this, CPU and wall")
    builder = args.reference_src or SRC
    if not args.result.exists():
        t0 = time.perf_counter()
        _child(builder, "--build", str(args.result), args.records)
        print(f"study result built by {builder} in {time.perf_counter() - t0:.0f} s: {args.result}")
    record.result("study", {**QUICK_STUDY, "records": args.records, "built_by": str(builder)})
    sides: list[tuple[str, Path, int | str | None]] = []
    if args.reference_src:
        sides.append(("reference", args.reference_src, None))
    sides += [("this", SRC, None), ("this, renderer entered before", SRC, "prestart"),
              ("this, figure_processes=1", SRC, 1), ("this, figure_processes=0", SRC, 0)]  # fmt: skip
    runs: dict[str, list[dict[str, float]]] = {label: [] for label, _, _ in sides}
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(args.repeats):
            for label, src, processes in sides:
                out = Path(tmp) / f"{label}{i}".replace(" ", "_").replace(",", "").replace("=", "")
                extra = [] if processes is None else ["--processes", str(processes)]
                m = json.loads(_child(src, "--report", str(args.result), str(out), *extra))
                m["load"] = os.getloadavg()[0]
                runs[label].append(m)
                for key in ("wall", "cpu", "helpers_cpu"):
                    record.time(f"{label} {key}", m[key])
                print(f"{label} #{i + 1}: wall {m['wall']:.2f} s, CPU {m['cpu']:.2f} s + helpers "
                      f"{m['helpers_cpu']:.2f} s, RSS {m['rss_MB']:.0f} MB (largest helper "
                      f"{m['helper_rss_MB']:.0f} MB), load {m['load']:.1f}", flush=True)  # fmt: skip
        first = sides[0][0]
        folder = Path(tmp) / first.replace(" ", "_").replace(",", "").replace("=", "")
        for label, _, _ in sides[1:]:
            other = Path(tmp) / label.replace(" ", "_").replace(",", "").replace("=", "")
            same = compare_figures(Path(f"{folder}0"), Path(f"{other}0"))
            record.result(f"figures of '{label}' vs '{first}'", same)
            print(f"figures of '{label}' vs '{first}': {json.dumps(same)}")
    record.result("runs", runs)
    best = {label: {k: min(m[k] for m in ms) for k in ("wall", "cpu", "helpers_cpu")} for label, ms in runs.items()}
    record.result("best", best)
    base = best[first]
    for label in best:
        if label == first:
            continue
        for key in ("wall",):
            record.ratio(f"write_report wall: {first} / {label}", base[key] / best[label][key])
        total = best[label]["cpu"] + best[label]["helpers_cpu"]
        record.ratio(f"write_report CPU (with helpers): {first} / {label}", (base["cpu"] + base["helpers_cpu"]) / total)
    for key, r in record.data["ratios"].items():
        print(f"{key}: {r['value']:.2f}")
    record.write()


if __name__ == "__main__":
    if sys.argv[1:2] == ["--build"]:
        _build(Path(sys.argv[2]), sys.argv[3])
    elif sys.argv[1:2] == ["--overlap-child"]:
        _overlap(sys.argv[2])
    elif sys.argv[1:2] == ["--report"]:
        option = sys.argv[5] if sys.argv[4:5] == ["--processes"] else None
        _report(Path(sys.argv[2]), Path(sys.argv[3]), None if option in (None, "prestart") else int(option),
                prestart=option == "prestart")
    else:
        main()
