"""Shared helpers of the benchmarks: the machine record, raw-timing JSON files, the common test problem.

Every benchmark writes ``benchmarks/results/<name>.json`` with its raw timings (every repeat, in
seconds), the machine (CPU model, cores, load average before and after), the versions of Python and of
the packages involved, the date (UTC) and the git commit. The machine is shared: compare only ratios
measured in one run (``benchmarks/run_all.py`` collects the ratios into ``results/summary.md``).
"""

from __future__ import annotations

import datetime as _dt
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results"
DEFAULT_RECORDS = HERE.parents[1] / "shared" / "ground-motions"
PACKAGES = ("numpy", "scipy", "numba", "llvmlite", "xarray", "openseespy", "vfcc")


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def _version(name: str) -> str | None:
    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return None


def _commit() -> str | None:
    try:
        out = subprocess.run(["git", "-C", str(HERE), "rev-parse", "HEAD"], capture_output=True, text=True, check=True)
    except (OSError, subprocess.CalledProcessError):
        return None
    return out.stdout.strip()


def machine() -> dict[str, Any]:
    """CPU model, core counts, load average now, platform."""
    return {
        "cpu": _cpu_model(),
        "cpus": os.cpu_count(),
        "cpus_usable": len(os.sched_getaffinity(0)),
        "load_average": list(os.getloadavg()),
        "platform": platform.platform(),
        "python": sys.version.split()[0],
    }


class Record:
    """Raw timings and results of one benchmark run, written as JSON by :meth:`write`."""

    def __init__(self, name: str, description: str) -> None:
        self.name = name
        self.data: dict[str, Any] = {
            "benchmark": name,
            "description": description,
            "date_utc": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
            "commit": _commit(),
            "versions": {p: _version(p) for p in PACKAGES},
            "machine_before": machine(),
            "timings_s": {},
            "results": {},
            "ratios": {},
        }

    def time(self, label: str, seconds: float) -> None:
        """Append one measured time [s] under ``label``."""
        self.data["timings_s"].setdefault(label, []).append(float(seconds))

    def best(self, label: str) -> float:
        """Smallest recorded time of ``label`` [s]."""
        return min(self.data["timings_s"][label])

    def result(self, key: str, value: Any) -> None:
        self.data["results"][key] = value

    def ratio(self, key: str, value: float, goal: str = "") -> None:
        self.data["ratios"][key] = {"value": float(value), "goal": goal}

    def write(self) -> Path:
        self.data["machine_after"] = machine()
        RESULTS.mkdir(exist_ok=True)
        path = RESULTS / f"{self.name}.json"
        path.write_text(json.dumps(self.data, indent=1, default=_jsonable) + "\n")
        print(f"raw timings written to {path.relative_to(HERE.parent)}")
        return path


def _jsonable(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")


def timed(fn: Callable[[], Any]) -> tuple[float, Any]:
    """(wall seconds, result) of one call."""
    t0 = time.perf_counter()
    out = fn()
    return time.perf_counter() - t0, out


def ground_motion(records: Path | None, dt: float, duration: float) -> tuple[np.ndarray, str]:
    """60 s of CHY093-N resampled to ``dt`` when available, else a seeded synthetic record [m/s2]."""
    t = np.arange(0.0, duration + 1e-9, dt)
    path = records / "CHY093-N.AT2" if records else None
    if path is not None and path.exists():
        from vfcc.hazards.records import read_at2

        motion = read_at2(path)
        values = np.interp(t, motion.time, motion.acceleration, right=0.0)
        return values, f"{path.name} (first {duration:g} s, resampled)"
    rng = np.random.default_rng(1)
    envelope = np.clip(t / 5.0, 0, 1) * np.exp(-np.clip(t - 25.0, 0, None) / 10.0)
    return 0.5 * envelope * rng.standard_normal(t.size), "synthetic white noise (records folder absent)"


def run_in_checkout(src: Path, script: str, record: np.ndarray, *args: object) -> Any:
    """The JSON that ``script`` prints last, run by a fresh interpreter on the checkout ``src`` (its ``src/``
    folder first on the path) with argv = [the saved ``record`` (.npy), *args]: the same inputs timed
    on another version of the code (``--reference-src``)."""
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "record.npy"
        np.save(path, record)
        env = {**os.environ, "PYTHONPATH": str(src)}
        done = subprocess.run([sys.executable, "-c", script, str(path), *map(str, args)],
                              capture_output=True, text=True, env=env, check=True)  # fmt: skip
    return json.loads(done.stdout.strip().splitlines()[-1])
