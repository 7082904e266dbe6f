"""Start-up cost: what a process pays before any work (issue 12; the import contract of docs/architecture.md).

    python benchmarks/bench_startup.py [--reference-src OLD/src] [--repeats 3] [--modes source cached]

Each case is a fresh interpreter (``sys.executable``) timed from spawn to exit: wall (``perf_counter``)
and CPU (user + system of the child, ``RUSAGE_CHILDREN``):

- ``help``: ``python -m vfcc --help``;
- ``import cli``: ``python -c "import vfcc.cli"``;
- ``reproduce imports``: the modules ``vfcc reproduce`` imports before its study starts
  (``vfcc.cli``, ``vfcc.report.figures``, ``vfcc.study.report``, ``vfcc.study.runner``, ``vfcc.outputs``);
- ``figure helper``: ``python -m vfcc.report.render 300`` as ``FigureRenderer`` starts it (imports and
  its warm-up figure), its stdin closed at once so it exits after the warm-up;
- ``history writer``: ``python -m vfcc.report.netcdf`` as ``HistoryWriter`` starts it (imports, netCDF4),
  stdin closed.

With ``--reference-src`` the same cases run on that tree too, interleaved (case by case, the order of
the two trees alternating between repeats). Two byte-code modes: ``source`` runs with the
environment as it is (on this machine ``PYTHONDONTWRITEBYTECODE=1`` is set, so every process compiles
vfcc's ≈ 1.3 MB of source again); ``cached`` gives each tree a byte-code cache of its own
(``PYTHONPYCACHEPREFIX`` in a temporary folder, warmed by one untimed run of every case), as an
installed package has. Best and median of the repeats; raw JSON in ``results/bench_startup.json``.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _record import Record

SRC = Path(__file__).resolve().parents[1] / "src"

CASES: dict[str, list[str]] = {
    "help": ["-m", "vfcc", "--help"],
    "import cli": ["-c", "import vfcc.cli"],
    "reproduce imports": ["-c", "import vfcc.cli, vfcc.report.figures, vfcc.study.report, vfcc.study.runner, "
                                "vfcc.outputs"],
    "figure helper": ["-m", "vfcc.report.render", "300"],
    "history writer": ["-m", "vfcc.report.netcdf"],
}


def _env(src: Path, mode: str, cache: Path) -> dict[str, str]:
    env = dict(os.environ, PYTHONPATH=str(src))
    if mode == "cached":
        env.pop("PYTHONDONTWRITEBYTECODE", None)
        env["PYTHONPYCACHEPREFIX"] = str(cache)
    return env


def run_once(args: list[str], env: dict[str, str]) -> tuple[float, float]:
    """(wall [s], CPU of the child: user + system [s]) of one fresh interpreter running ``args``."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, *args], env=env, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                          stderr=subprocess.PIPE, check=False)  # fmt: skip
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        raise RuntimeError(f"{args} failed ({proc.returncode}): {proc.stderr.decode(errors='replace')[-2000:]}")
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--reference-src", type=Path, default=None, help="src/ of the code to compare with")
    parser.add_argument("--repeats", type=int, default=3, help="timed runs of each case and tree")
    parser.add_argument("--modes", nargs="+", choices=("source", "cached"), default=["source", "cached"])
    parser.add_argument("--cases", nargs="+", choices=tuple(CASES), default=list(CASES))
    args = parser.parse_args()
    trees = [("this", SRC)] + ([("reference", args.reference_src.resolve())] if args.reference_src else [])
    record = Record("bench_startup", "wall and CPU of fresh vfcc processes from spawn to exit (see docstring)")
    record.result("trees", {name: str(src) for name, src in trees})
    record.result("cases", CASES)
    with tempfile.TemporaryDirectory(prefix="vfcc-pyc-") as tmp:
        caches = {name: Path(tmp) / name for name, _ in trees}
        if "cached" in args.modes:  # warm each tree's byte-code cache (not timed)
            for name, src in trees:
                for case in args.cases:
                    run_once(CASES[case], _env(src, "cached", caches[name]))
        for i in range(args.repeats):
            order = trees if i % 2 == 0 else trees[::-1]
            for mode in args.modes:
                for case in args.cases:
                    for name, src in order:
                        wall, cpu = run_once(CASES[case], _env(src, mode, caches[name]))
                        record.time(f"{case} | {mode} | {name} | wall", wall)
                        record.time(f"{case} | {mode} | {name} | cpu", cpu)
    _report(record, trees, args.modes, args.cases)
    record.write()


def _report(record: Record, trees: list[tuple[str, Path]], modes: list[str], cases: list[str]) -> None:
    t = record.data["timings_s"]
    load = record.data["machine_before"]["load_average"]
    print(f"load average before: {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")
    print(f"{'case':20s} {'mode':7s} " + " ".join(f"{n + ' wall best/med':>22s} {'cpu best':>9s}" for n, _ in trees)
          + ("   ref/this wall, cpu (best)" if len(trees) > 1 else ""))  # fmt: skip
    for mode in modes:
        for case in cases:
            cells, best = [], {}
            for name, _ in trees:
                wall, cpu = t[f"{case} | {mode} | {name} | wall"], t[f"{case} | {mode} | {name} | cpu"]
                best[name] = (min(wall), min(cpu))
                cells.append(f"{min(wall):10.3f}/{statistics.median(wall):<11.3f} {min(cpu):9.3f}")
            line = f"{case:20s} {mode:7s} " + " ".join(cells)
            if len(trees) > 1:
                rw, rc = best["reference"][0] / best["this"][0], best["reference"][1] / best["this"][1]
                record.ratio(f"{case} ({mode}): reference / this, wall", rw)
                record.ratio(f"{case} ({mode}): reference / this, cpu", rc)
                line += f"   {rw:5.2f}x {rc:5.2f}x"
            print(line)
    load = os.getloadavg()
    print(f"load average after: {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")


if __name__ == "__main__":
    main()
