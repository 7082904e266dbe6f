"""Run every benchmark, then write ``results/summary.md``: the ratios of each run, with the machine's load.

    python benchmarks/run_all.py              # all of them (several minutes)
    python benchmarks/run_all.py --only bench_nonlinear bench_batch
    python benchmarks/run_all.py --summary    # only rebuild the summary from the JSON files

Each benchmark runs in its own process and writes ``results/<name>.json`` (raw timings, machine,
versions, date). Every ratio in the summary is of two times measured in one run.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
#: Every ``bench_*.py`` beside this file, with the arguments it runs with here (tests/test_benchmarks_listed.py
#: checks that none is missing).
BENCHMARKS: dict[str, list[str]] = {
    "bench_ceiling": [],
    "bench_loop_parts": [],
    "bench_linear": [],
    "bench_nonlinear": [],
    "bench_batch": [],
    "bench_memory": [],
    "bench_startup": [],
    "bench_reproduce": [],
    "bench_figures": [],
    "bench_histories": [],
    "bench_wind": [],
    "bench_sweep": ["--n", "100"],
    "bench_validity": [],
    "bench_overhead": [],
    "bench_design": [],
    "bench_study": [],
    "bench_probabilistic": [],
}


def summary() -> str:
    lines = ["| benchmark | date (UTC) | load before → after | ratio | value | goal |", "|---|---|---|---|---:|---|"]
    for name in BENCHMARKS:
        path = HERE / "results" / f"{name}.json"
        if not path.exists():
            continue
        data = json.loads(path.read_text())
        load = f"{data['machine_before']['load_average'][0]:.1f} → {data['machine_after']['load_average'][0]:.1f}"
        for key, r in data.get("ratios", {}).items():
            lines.append(f"| {name} | {data['date_utc']} | {load} | {key} | {r['value']:.2f} | {r['goal']} |")
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--only", nargs="+", choices=sorted(BENCHMARKS))
    parser.add_argument("--summary", action="store_true", help="only rebuild results/summary.md")
    args = parser.parse_args()
    if not args.summary:
        for name in args.only or BENCHMARKS:
            print(f"=== {name}", flush=True)
            subprocess.run([sys.executable, str(HERE / f"{name}.py"), *BENCHMARKS[name]], check=False)
    text = summary()
    (HERE / "results").mkdir(exist_ok=True)
    (HERE / "results" / "summary.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
