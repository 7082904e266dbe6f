"""Benchmark: the netCDF history files of ``vfcc reproduce`` (the writer's CPU, wall and bytes).

Run on demand (not a test)::

    python benchmarks/bench_histories.py [--reference-src OLD/src] [--repeats 2] [--datasets FILE.pkl]
                                         [--records DIR | --records none]

1. The study of ``vfcc reproduce`` (both buildings, the shared records when present, histories on, 2
   workers) is run once by this code with its history writer replaced by a recorder, and the 46
   ``(Dataset, file name, options)`` it submits are pickled to ``--datasets`` (kept: a second run reuses
   it; the datasets are data, the same for both sides).
2. Each side writes all of them in a fresh subprocess (the pickle is read before the clock starts), for
   ``--repeats`` interleaved rounds (reference, this, reference, this, ...):

   - ``helper``: as the study does, through :class:`vfcc.report.netcdf.HistoryWriter` (its helper process
     started inside the timing, so its imports count): wall from entering the writer to leaving it (all
     files written), CPU of the calling process (``time.process_time``: the submits and the thread feeding
     the pipe) and of the helper (``getrusage(RUSAGE_CHILDREN)``);
   - ``inprocess``: :func:`vfcc.report.netcdf.write_history` in a loop (netCDF4 and xarray imported
     before the clock: a study has them already), wall and ``time.thread_time``.
3. The files of this side are compared with the reference's: per file the dimensions, global attributes,
   and per variable dtype, dimensions, chunks, filters, attributes and the stored bytes of its values (with
   netCDF4, masking off), plus the total bytes written.

Ratios are of the best of each in this one run. Writes ``results/bench_histories.json``.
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
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
SRC = HERE.parent / "src"
sys.path.insert(0, str(HERE))

from _record import DEFAULT_RECORDS, Record  # noqa: E402


def _capture(datasets: Path, records: str) -> None:
    """Child: run the study of ``vfcc reproduce`` and pickle what it submits to its history writer."""
    import pickle

    import vfcc.report.netcdf as netcdf
    from vfcc.study.runner import StudyConfig, run_study

    jobs: list[tuple[Any, str, dict[str, Any]]] = []

    class Recorder:
        def __enter__(self) -> Recorder:
            return self

        def __exit__(self, *exc: object) -> None:
            return None

        def submit(self, ds: Any, path: str | Path, **options: Any) -> Path:
            jobs.append((ds, Path(path).name, options))
            return Path(path)

    netcdf.HistoryWriter = Recorder  # type: ignore[misc,assignment]
    record_dir = None if records == "none" or not Path(records).is_dir() else Path(records)
    with tempfile.TemporaryDirectory() as tmp:
        run_study(StudyConfig(record_dir=record_dir, history_dir=Path(tmp) / "histories"), workers=2)
    datasets.write_bytes(pickle.dumps(jobs, protocol=pickle.HIGHEST_PROTOCOL))
    print(json.dumps({"captured": len(jobs)}))


def _write(datasets: Path, out: Path, mode: str) -> None:
    """Child: write every captured history into ``out`` (``mode`` helper or inprocess); one JSON line."""
    import pickle

    import netCDF4  # noqa: F401  (a study has it imported)
    import xarray  # noqa: F401

    from vfcc.report.netcdf import HistoryWriter, write_history

    jobs = pickle.loads(datasets.read_bytes())
    out.mkdir(parents=True, exist_ok=True)
    t0, c0, th0 = time.perf_counter(), time.process_time(), time.thread_time()
    if mode == "helper":
        with HistoryWriter() as writer:
            for ds, name, options in jobs:
                writer.submit(ds, out / name, **options)
    else:
        for ds, name, options in jobs:
            write_history(ds, out / name, **options)
    wall, cpu, thread = time.perf_counter() - t0, time.process_time() - c0, time.thread_time() - th0
    helper = resource.getrusage(resource.RUSAGE_CHILDREN)
    written = list(out.glob("*.nc"))
    print(json.dumps({"wall": wall, "cpu": cpu, "thread_cpu": thread, "helper_cpu": helper.ru_utime + helper.ru_stime,
                      "bytes": sum(p.stat().st_size for p in written), "files": len(written)}))  # fmt: skip


def _child(src: Path, *args: str) -> dict[str, Any]:
    env = dict(os.environ, PYTHONPATH=str(src))
    proc = subprocess.run([sys.executable, __file__, *args], env=env, capture_output=True, text=True)
    if proc.returncode:
        raise SystemExit(f"child {args[:2]} on {src} failed:\n{proc.stderr}")
    return dict(json.loads(proc.stdout.strip().splitlines()[-1]))


def _dump(path: Path) -> list[object]:
    """Everything a reader gets from one file (see the module docstring, step 3)."""
    import netCDF4
    import numpy as np

    out: list[object] = []
    with netCDF4.Dataset(path) as nc:
        out.append([(d, len(v)) for d, v in nc.dimensions.items()])
        out.append([(k, repr(nc.getncattr(k))) for k in nc.ncattrs()])
        for name in sorted(nc.variables):
            var = nc[name]
            var.set_auto_maskandscale(False)
            out.append((name, str(var.dtype), var.dimensions, var.chunking(), var.filters(),
                        [(k, repr(var.getncattr(k))) for k in var.ncattrs()]))  # fmt: skip
            values = var[...]
            out.append(repr(values) if var.dtype is str else np.asarray(values).tobytes())
    return out


def compare_files(reference: Path, new: Path) -> dict[str, object]:
    """How many of ``new``'s files equal ``reference``'s in everything a reader gets (:func:`_dump`)."""
    names = sorted(p.name for p in reference.glob("*.nc"))
    same = [n for n in names if (new / n).is_file() and _dump(reference / n) == _dump(new / n)]
    return {"files": len(names), "identical": len(same), "differ": sorted(set(names) - set(same)),
            "same_names": names == sorted(p.name for p in new.glob("*.nc"))}  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reference-src", type=Path, default=None, help="src/ of the code to compare with")
    parser.add_argument("--repeats", type=int, default=2, help="interleaved rounds")
    parser.add_argument("--records", default=str(DEFAULT_RECORDS), help="record folder, or 'none' (synthetic)")
    parser.add_argument("--datasets", type=Path, default=Path(tempfile.gettempdir()) / "vfcc_bench_histories.pkl",
                        help="pickle of the study's datasets (captured by this code when absent)")  # fmt: skip
    args = parser.parse_args()
    record = Record("bench_histories", "the 46 netCDF histories of vfcc reproduce: reference vs this, CPU, wall, bytes")
    if not args.datasets.is_file():
        print(f"capturing the study's histories into {args.datasets} (one study) ...", flush=True)
        record.result("capture", _child(SRC, "--capture", str(args.datasets), args.records))
    record.result("datasets", str(args.datasets))
    sides = [("reference", args.reference_src)] if args.reference_src else []
    sides.append(("this", SRC))
    with tempfile.TemporaryDirectory() as tmp:
        for rnd in range(args.repeats):
            for mode in ("helper", "inprocess"):
                for side, src in sides:
                    out = Path(tmp) / f"{side}_{mode}_{rnd}"
                    row = _child(src, "--write", str(args.datasets), str(out), mode)
                    row["total_cpu"], row["load"] = row["cpu"] + row["helper_cpu"], os.getloadavg()[0]
                    print(side, mode, rnd, {k: round(v, 3) for k, v in row.items()}, flush=True)
                    record.data["results"].setdefault(f"{side} {mode}", []).append(row)
                    for key in ("wall", "cpu", "helper_cpu", "total_cpu", "thread_cpu"):
                        record.time(f"{side} {mode} {key}", row[key])
        if args.reference_src:
            files = compare_files(Path(tmp) / "reference_helper_0", Path(tmp) / "this_helper_0")
            record.result("files vs reference", files)
            print(files)
            _ratios(record)
    record.write()


def _ratios(record: Record) -> None:
    """Reference / this of the best CPU (caller + helper, the helper alone, in-process) and wall."""

    def best(side: str, *keys: str) -> float:
        return sum(record.best(f"{side} {key}") for key in keys)

    rows = {"helper: CPU of caller + helper": ("helper total_cpu",),
            "helper: CPU of the helper": ("helper helper_cpu",), "helper: wall": ("helper wall",),
            "in-process: CPU": ("inprocess thread_cpu",), "in-process: wall": ("inprocess wall",)}  # fmt: skip
    for label, keys in rows.items():
        record.ratio(f"{label}, reference / this", best("reference", *keys) / best("this", *keys))
        print(f"{label}: {best('reference', *keys):.2f} s / {best('this', *keys):.2f} s, "
              f"{best('reference', *keys) / best('this', *keys):.2f}x")  # fmt: skip


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "--capture":
        _capture(Path(sys.argv[2]), sys.argv[3])
    elif len(sys.argv) > 1 and sys.argv[1] == "--write":
        _write(Path(sys.argv[2]), Path(sys.argv[3]), sys.argv[4])
    else:
        main()
