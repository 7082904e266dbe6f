"""Benchmark: ``vfcc reproduce`` end to end (wall, CPU, peak memory, output size) and where its time goes.

Run on demand (not a test)::

    python benchmarks/bench_reproduce.py [--records DIR | --records none] [--workers 2]
                                         [--reference-src OLD/src] [--repeats 1] [--no-profile]

1. ``python -m vfcc reproduce --out TMP --records DIR --workers W`` as a subprocess: wall time, CPU time
   of the whole process tree (getrusage of the waited children), peak resident memory of the tree
   (sampled every 50 ms with psutil) and the bytes written (goals: ≤ 25 s on 2 cores, ≤ 1 GB, ≤ 60 MB).
2. With ``--reference-src`` (the ``src`` folder of another checkout, e.g. ``git worktree add /tmp/ref
   <commit>``), the same command on that code, interleaved with this one (``--repeats`` pairs): the
   ratios reference / this of wall, CPU, memory and output in one run, and the report's tables
   compared — every ``tables/*.md`` (the printed cells) identical, every ``tables/*.csv`` number within
   a relative 1e-9 (the full-precision CSVs differ in round-off only: ~1e-15 in a peak, more in a
   difference of two close numbers such as a relative difference near zero).
3. The same study in-process on one worker under cProfile (own CPU time of the calling thread, BLAS on
   one thread, dask marked absent: as a task of ``vfcc reproduce``; the figure helpers' CPU is not in
   it): the time per stage (compiled stepping loops, discretisation and modal forms, Dataset assembly,
   ground-motion suites, wind fields, design, report), as the profile table of ``benchmarks/README.md``,
   and the 15 largest own times of what no stage names ("other").

Writes ``results/bench_reproduce.json`` (``results/bench_reproduce_synthetic.json`` with ``--records none``).
"""

from __future__ import annotations

import argparse
import cProfile
import math
import os
import pstats
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from _record import DEFAULT_RECORDS, Record

SRC = Path(__file__).resolve().parents[1] / "src"

#: profile stages: (label, substrings of "file:function" whose own time counts for the stage)
STAGES: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("compiled stepping loops", ("nonlinear_kernel", "_modal_core", "_modal_kept_core", "advance_modal",
                                 "advance_linear")),
    ("energy histories", ("energy_kernel",)),
    ("discretisation, modal forms, loop maps", ("expm", "discretize", "modal.py", "_loop_maps", "Segmented",
                                                "ColumnBands", "banded", "eig")),
    ("response Dataset assembly", ("response.py",)),
    ("peaks, validity, decimation", ("metrics.py", "validity.py", "case_runner.py", "netcdf.py:decimate")),
    ("LQR gains", ("control/lqr", "solve_continuous_are", "solve_discrete_are", "_decomp_qz", "ordqz")),
    ("ground-motion suites, spectra", ("hazards/suite", "hazards/seismic", "spectra", "records.py", "sdof")),
    ("wind fields", ("hazards/wind",)),
    ("design", ("vfcc/design/",)),
    ("netCDF histories", ("netCDF4", "backends", "h5netcdf", "h5py", "deflate")),
    ("report, figures, files", ("report", "matplotlib", "figures", "plot", "PIL", "ImagingEncoder", "ft2font")),
    ("xarray, pandas", ("xarray", "pandas")),
)


def measure_cli(
    src: Path, records: Path | None, workers: int, out: Path, executor: str | None = None
) -> dict[str, float]:
    """Wall [s], CPU of the process tree [s], peak tree RSS [bytes] and output bytes of one ``vfcc reproduce``
    (``executor``: its ``--executor``; None: the command's default, e.g. for a checkout without the option)."""
    import psutil

    cmd = [sys.executable, "-m", "vfcc", "reproduce", "--out", str(out), "--workers", str(workers)]
    if records is not None:
        cmd += ["--records", str(records)]
    if executor is not None:
        cmd += ["--executor", executor]
    env = dict(os.environ, PYTHONPATH=str(src))
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    root = psutil.Process(proc.pid)
    peak = 0
    while proc.poll() is None:
        try:
            tree = [root, *root.children(recursive=True)]
            peak = max(peak, sum(p.memory_info().rss for p in tree if p.is_running()))
        except psutil.Error:
            pass
        time.sleep(0.05)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        raise RuntimeError(f"vfcc reproduce failed: {proc.stderr.read().decode() if proc.stderr else ''}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    size = sum(f.stat().st_size for f in out.rglob("*") if f.is_file())
    return {"wall": wall, "cpu": cpu, "peak_rss": float(peak), "output_bytes": float(size)}


def compare_tables(reference: Path, new: Path) -> dict[str, object]:
    """The report tables of two runs: names of ``*.md`` that differ, the largest relative difference of
    the CSV numbers, and the CSVs whose shape, columns or text cells differ."""
    import numpy as np
    import pandas as pd

    def differs(p: Path) -> bool:
        q = new / "tables" / p.name
        return not q.is_file() or q.read_text() != p.read_text()

    md_diff = [p.name for p in sorted((reference / "tables").glob("*.md")) if differs(p)]
    worst, csv_diff = 0.0, []
    for p in sorted((reference / "tables").glob("*.csv")):
        q = new / "tables" / p.name
        a = pd.read_csv(p)
        b = pd.read_csv(q) if q.is_file() else None
        if b is None or a.shape != b.shape or list(a.columns) != list(b.columns):
            csv_diff.append(p.name)
            continue
        for col in a.columns:
            x, y = a[col], b[col]
            if pd.api.types.is_numeric_dtype(x) and pd.api.types.is_numeric_dtype(y):
                xv, yv = x.to_numpy(float), y.to_numpy(float)
                same_nan = np.isnan(xv) == np.isnan(yv)
                finite = ~np.isnan(xv) & ~np.isnan(yv)
                scale = np.maximum(np.abs(xv[finite]), 1e-300)
                rel = float(np.max(np.abs(xv[finite] - yv[finite]) / scale)) if finite.any() else 0.0
                worst = max(worst, rel)
                if not same_nan.all():
                    csv_diff.append(f"{p.name}:{col}")
            elif not x.fillna("").astype(str).equals(y.fillna("").astype(str)):
                csv_diff.append(f"{p.name}:{col}")
    return {"md_files_differing": md_diff, "csv_max_rel_diff": worst, "csv_cells_differing": csv_diff,
            "identical_to_printed_digits": not md_diff and not csv_diff and worst <= 1e-9}  # fmt: skip


#: Functions of the "other" stage listed by name in the profile (the largest own times).
OTHER_LISTED = 15


def profile_study(records: Path | None) -> tuple[list[tuple[str, float]], list[tuple[str, float, int]]]:
    """Own CPU time per stage [s] of the study + report on one worker (cProfile with a thread-CPU timer,
    BLAS on one thread and dask marked absent, as in ``vfcc reproduce``'s tasks), and the
    :data:`OTHER_LISTED` largest own times of the "other" stage: (function, s, calls)."""
    from threadpoolctl import threadpool_limits

    from vfcc.cli._common import without_dask

    without_dask()
    from vfcc.study.report import write_report
    from vfcc.study.runner import StudyConfig, run_study

    prof = cProfile.Profile(time.thread_time)
    with tempfile.TemporaryDirectory() as tmp, threadpool_limits(limits=1):
        prof.enable()
        result = run_study(StudyConfig(record_dir=records), workers=1)
        write_report(result, Path(tmp))
        prof.disable()
    stats = pstats.Stats(prof).stats  # type: ignore[attr-defined]
    totals = {label: 0.0 for label, _ in STAGES}
    other: list[tuple[str, float, int]] = []
    for (file, line, func), (_, calls, tottime, _, _) in stats.items():
        key = f"{file}:{func}"
        for label, needles in STAGES:
            if any(n in key for n in needles):
                totals[label] += tottime
                break
        else:
            where = file.split("site-packages/")[-1].split("/src/")[-1]
            other.append((f"{where}:{line}({func})", tottime, calls))
    rows = sorted(totals.items(), key=lambda kv: -kv[1])
    other.sort(key=lambda row: -row[1])
    return [*rows, ("other (Python glue, numpy, scipy)", sum(t for _, t, _ in other))], other[:OTHER_LISTED]


def _line(label: str, m: dict[str, float]) -> str:
    return (f"{label}: {m['wall']:.1f} s wall, {m['cpu']:.1f} s CPU (tree), peak RSS {m['peak_rss'] / 1e6:.0f} MB, "
            f"output {m['output_bytes'] / 1e6:.1f} MB")  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--records", default=str(DEFAULT_RECORDS), help="record folder, or 'none' (synthetic)")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--reference-src", type=Path, default=None, help="src/ of the code to compare with")
    parser.add_argument("--repeats", type=int, default=1, help="interleaved (reference, this) pairs")
    parser.add_argument("--executors", default="", help="comma-separated --executor values of this tree to "
                        "run interleaved (e.g. threads,processes; default: the command's default only)")
    parser.add_argument("--no-profile", action="store_true")
    args = parser.parse_args()
    records = None if args.records == "none" or not Path(args.records).is_dir() else Path(args.records)
    name = "bench_reproduce" if records is not None else "bench_reproduce_synthetic"
    record = Record(name, "vfcc reproduce end to end: wall, CPU, peak memory, output; tables vs a reference; profile")
    record.result("records", str(records) if records else "none (synthetic motions)")
    record.result("workers", args.workers)
    executors = [e for e in args.executors.split(",") if e] or [None]
    mine = [("this" if e is None or e == executors[0] else f"this ({e})", SRC, e) for e in executors]
    runs: dict[str, list[dict[str, float]]] = {"reference": [], **{label: [] for label, _, _ in mine}}
    record.result("executors", executors)
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(args.repeats):
            order = [("reference", args.reference_src, None)] if args.reference_src else []
            for label, src, executor in [*order, *mine]:
                m = measure_cli(src, records, args.workers, Path(tmp) / f"{label}{i}".replace(" ", "_"), executor)
                print(_line(f"{label} #{i + 1} (load {os.getloadavg()[0]:.1f})", m), flush=True)
                runs[label].append(m)
                for key, value in m.items():
                    record.time(f"{label} {key}", value)
        if args.reference_src:
            for label, _, _ in mine:
                same = compare_tables(Path(tmp) / "reference0", Path(tmp) / f"{label}0".replace(" ", "_"))
                record.result("tables_vs_reference" + label[4:], same)
                print(f"tables of {label} vs the reference: {same}")
    best = {label: {k: min(m[k] for m in ms) for k in ms[0]} for label, ms in runs.items() if ms}
    this = best["this"]
    record.result("best", best)
    record.result("peak_rss_MB", this["peak_rss"] / 1e6)
    record.result("output_MB", this["output_bytes"] / 1e6)
    print(f"{_line('this, best', this)} (goals: <= 25 s, <= 1000 MB, <= 60 MB)")
    for label, m in best.items():
        if label == "this" or (label == "reference" and "this" not in best):
            continue
        base = m if label == "reference" else best["this"]
        other = this if label == "reference" else m
        name = "reference / this" if label == "reference" else f"this / {label}"
        for key in ("wall", "cpu", "peak_rss", "output_bytes"):
            ratio = base[key] / other[key] if other[key] else math.nan
            record.ratio(f"reproduce {key}: {name}", ratio, "")
            print(f"{name}, {key}: {ratio:.2f}")
    if not args.no_profile:
        rows, other = profile_study(records)
        total = sum(t for _, t in rows)
        record.result("profile_s", dict(rows))
        record.result("profile_other_top", [{"function": f, "s": t, "calls": n} for f, t, n in other])
        print("\n| stage (one worker, cProfile own CPU time) | s | share |\n|---|---:|---:|")
        for label, t in rows:
            print(f"| {label} | {t:.1f} | {100 * t / total:.0f} % |")
        print(f"\n| the {len(other)} largest own times of \"other\" | s | calls |\n|---|---:|---:|")
        for function, t, n in other:
            print(f"| `{function}` | {t:.2f} | {n} |")
    record.write()


if __name__ == "__main__":
    main()
