"""Benchmark: peak memory and time of one long nonlinear run, whole histories vs every k-th step kept.

Run on demand (not a test)::

    python benchmarks/bench_memory.py [--duration 600] [--keep 50] [--load wind|ground] [--reference-src OLD/src]

The case is the longest run of ``vfcc reproduce``: sac20 passive-on (40 LuGre connections, bumpers)
under a 600-s load at the wind step dt = 2 ms (300 000 steps): the study's own wind load (``--load wind``,
the default: 20 floor loads of the paper site, seed 1, on the static mean state) or a seeded band-limited
ground motion of the same length (``--load ground``: one input column). Each variant runs in its own fresh
process, which reports its peak resident memory (``resource.getrusage``, kB) and the wall and CPU time of
the ``simulate`` call after a short warm-up run (numba compilation excluded), in the same benchmark run:

- ``keep_every = 1``: every step in the Dataset (today's default);
- ``keep_every = k``: histories every k-th step (0.1 s for k = 50), peaks over every step
  (``vfcc.simulate.chunks``).

The peaks of the two runs are compared (they must be equal). With ``--reference-src OLD/src`` (another
checkout's ``src``) the ``keep_every = k`` run is repeated on that code in the same benchmark run, for
the ratio reference / this of its peak memory and time. Writes ``results/bench_memory.json``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from _record import Record

DT = 0.002

_CHILD = r"""
import json, resource, sys, time
import numpy as np, scipy.signal
from vfcc import metrics
from vfcc.control.cases import paper_case
from vfcc.simulate import Excitation, simulate

duration, keep, load = float(sys.argv[1]), int(sys.argv[2]), sys.argv[3]
dt = {dt}
setup = paper_case("sac20", "on")
rng = np.random.default_rng(5)
def motion(seconds):
    if load == "wind":
        from vfcc.hazards.excitations import static_wind_state, wind_excitation
        from vfcc.hazards.wind import WindSite
        from vfcc.structure.presets import get_preset
        drag = get_preset("sac20").paper.drag_coefficient
        exc, mean = wind_excitation(WindSite(), setup.model, drag, duration=seconds, dt=dt, seed=1)
        return exc, static_wind_state(setup.model, mean)
    t = np.arange(0.0, seconds, dt)
    b, a = scipy.signal.butter(2, [0.1, 2.0], btype="band", fs=1 / dt)
    x = scipy.signal.lfilter(b, a, rng.standard_normal(t.size))
    return Excitation(dt=dt, ground_acceleration=1.5 * x / np.abs(x).max(), name="load"), None
kw = dict(devices=setup.devices, controller=setup.controller, keep_every=keep)
exc, x0 = motion(2.0)
simulate(setup.model, exc, initial_state=x0, **kw)  # compile
exc, x0 = motion(duration)
t0, c0 = time.perf_counter(), time.process_time()
ds = simulate(setup.model, exc, initial_state=x0, **kw)
wall, cpu = time.perf_counter() - t0, time.process_time() - c0
peaks = {{k: float(v[0]) for k, v in metrics.peak_values(ds).items()}}
rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(json.dumps({{"wall_s": wall, "cpu_s": cpu, "peak_rss_mb": rss,
                  "samples": int(ds.sizes["time"]), "peaks": peaks, "status": str(ds.attrs["status"])}}))
"""


def _run(duration: float, keep: int, load: str, src: Path | None = None) -> dict[str, object]:
    code = _CHILD.format(dt=DT)
    env = {**os.environ, "PYTHONPATH": str(src or Path(__file__).resolve().parents[1] / "src")}
    out = subprocess.run([sys.executable, "-c", code, str(duration), str(keep), load], capture_output=True,
                         text=True, env=env, check=True)  # fmt: skip
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--duration", type=float, default=600.0)
    parser.add_argument("--keep", type=int, default=50)
    parser.add_argument("--load", choices=("wind", "ground"), default="wind", help="the study's wind, a ground motion")
    parser.add_argument("--reference-src", type=Path, default=None, help="src/ of the code to compare with")
    args = parser.parse_args()
    record = Record("bench_memory", f"sac20 ON, {args.duration:g} s of {args.load} load at {DT} s: "
                                    "whole histories vs every k-th step")  # fmt: skip
    runs = {}
    for keep in (1, args.keep):
        runs[keep] = _run(args.duration, keep, args.load)
        record.time(f"simulate keep_every={keep}", float(runs[keep]["wall_s"]))  # type: ignore[arg-type]
        record.time(f"simulate keep_every={keep} (cpu)", float(runs[keep]["cpu_s"]))  # type: ignore[arg-type]
        record.result(f"keep_every={keep}", runs[keep])
        print(f"keep_every={keep:3d}: {runs[keep]['wall_s']:.1f} s ({runs[keep]['cpu_s']:.1f} s CPU), "
              f"peak RSS {runs[keep]['peak_rss_mb']:.0f} MB, "
              f"{runs[keep]['samples']} samples, status {runs[keep]['status']}")  # fmt: skip
    whole, kept = runs[1], runs[args.keep]
    record.ratio("peak RSS whole / kept", float(whole["peak_rss_mb"]) / float(kept["peak_rss_mb"]), "")  # type: ignore[arg-type]
    record.ratio("wall whole / kept", float(whole["wall_s"]) / float(kept["wall_s"]), "")  # type: ignore[arg-type]
    gaps = {k: abs(kept["peaks"][k] - v) / abs(v) for k, v in whole["peaks"].items() if v == v and v != 0.0}  # type: ignore[index, union-attr]
    record.result("max relative difference of the peaks", max(gaps.values()))
    print(f"peaks equal within {max(gaps.values()):.1e} (relative)")
    if args.reference_src is not None:
        ref = _run(args.duration, args.keep, args.load, args.reference_src.resolve())
        record.time(f"reference simulate keep_every={args.keep}", float(ref["wall_s"]))  # type: ignore[arg-type]
        record.time(f"reference simulate keep_every={args.keep} (cpu)", float(ref["cpu_s"]))  # type: ignore[arg-type]
        record.result(f"reference keep_every={args.keep}", {**ref, "src": str(args.reference_src)})
        ratio = float(ref["peak_rss_mb"]) / float(kept["peak_rss_mb"])  # type: ignore[arg-type]
        record.ratio(f"peak RSS reference / this, keep_every={args.keep}", ratio, "")
        record.ratio(f"wall reference / this, keep_every={args.keep}", float(ref["wall_s"]) / float(kept["wall_s"]), "")  # type: ignore[arg-type]
        cpu_ratio = float(ref["cpu_s"]) / float(kept["cpu_s"])  # type: ignore[arg-type]
        record.ratio(f"cpu reference / this, keep_every={args.keep}", cpu_ratio, "")
        ref_peaks, this_peaks = ref["peaks"], kept["peaks"]
        assert isinstance(ref_peaks, dict) and isinstance(this_peaks, dict)
        gap = max(abs(ref_peaks[k] - v) / abs(v) for k, v in this_peaks.items() if v == v and v != 0.0)
        record.result("max relative difference of the peaks, reference vs this", gap)
        print(f"reference keep_every={args.keep}: {ref['wall_s']:.1f} s ({ref['cpu_s']:.1f} s CPU, reference / this "
              f"{cpu_ratio:.2f}), peak RSS {ref['peak_rss_mb']:.0f} MB (reference / this {ratio:.2f}); "
              f"peaks within {gap:.1e} relative")  # fmt: skip
    record.write()


if __name__ == "__main__":
    main()
