"""Benchmark: where the one-record nonlinear loop's time goes, part by part (sac20 ON and LQR, 12 000 steps).

Run on demand (not a test)::

    python benchmarks/bench_loop_parts.py [--records DIR] [--repeat 7]

The inputs are ``bench_nonlinear.py``'s (CHY093-N × 1.64, 60 s at dt = 5 ms; a seeded synthetic record when
the records folder is absent). The loop's per-record kernel (``vfcc.simulate._kernels._record_steps``) is
compiled again from its source in variants that each leave one part out, and every variant is timed on the
same inputs, interleaved, CPU time (``time.thread_time``), best of ``--repeat``. The cost of a part is the
time the loop saves without it (µs per step); "skeleton" is the loop with every listed part left out. A
part left out changes the trajectory (e.g. no friction), but the device passes and products are
branch-free, so their cost does not depend on it (the bumper law runs only in contact: see the record's
contact steps). Timing only: the variants' results are not used. Writes ``results/bench_loop_parts.json``.
"""

from __future__ import annotations

import argparse
import inspect
import os
import textwrap

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
from numba import njit

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from _record import DEFAULT_RECORDS, Record, ground_motion
from vfcc.control.cases import paper_case
from vfcc.simulate import _kernels as sk
from vfcc.simulate import _nonlinear, discretize

DT, DURATION, SCALE = 0.005, 60.0, 1.64

_I = " " * 8
_OFF = _I + "if False:\n"  # what leaves the next line out


#: part → (its line of _record_steps, the same line left out)
PARTS = {
    "step product": (_I + "band_matvec_plus(step, w_cur,", _OFF + _I + "    band_matvec_plus(step, w_cur,"),
    "gain product": (_I + "if control:\n", _OFF),
    "controller law": (_I + "    dkn.controller_commands(kind, q, vc,",
                       "    " + _OFF + _I + "        dkn.controller_commands(kind, q, vc,"),
    "friction": (_I + "dkn.friction_pass(", _OFF + _I + "    dkn.friction_pass("),
    "bumpers": (_I + "dkn.bumper_pass(", _OFF + _I + "    dkn.bumper_pass("),
    "state store": (_I + "for r in range(n_s):\n", _I + "for r in range(0):\n"),
    "read-out y": (_I + "if gather:\n", _OFF + _I + "    pass\n" + _I + "elif gather:\n"),
}


def variant(leave_out: tuple[str, ...]) -> Callable[..., None]:
    """nonlinear_kernel with the parts ``leave_out`` left out of its per-record kernel (compiled here)."""
    inner = textwrap.dedent(inspect.getsource(sk._record_steps.py_func))
    inner = inner[inner.index("def ") :]
    for part in leave_out:
        line, replacement = PARTS[part]
        if inner.count(line) != 1:
            raise RuntimeError(f"bench_loop_parts: the line of {part!r} is not in _record_steps once")
        inner = inner.replace(line, replacement)
    outer = textwrap.dedent(inspect.getsource(sk.nonlinear_kernel.py_func))
    outer = outer[outer.index("def ") :].replace("_record_steps(maps", "_variant_steps(maps")
    scope = dict(vars(sk))
    exec(inner.replace("def _record_steps(", "def _variant_steps(", 1), scope)  # the kernel's own source
    scope["_variant_steps"] = njit(nogil=True, fastmath=sk._FASTMATH, error_model="numpy", **sk.dkn.UNCOUNTED)(
        scope["_variant_steps"]
    )
    exec(outer, scope)
    return njit(nogil=True, fastmath=sk._FASTMATH, error_model="numpy")(scope["nonlinear_kernel"])


def kernel_arguments(case: str, ag: np.ndarray) -> tuple:
    """The arguments nonlinear_kernel receives for the sac20 ``case`` loop under ``ag`` (one record)."""
    s = paper_case("sac20", case)
    n = s.model.n
    inputs = np.zeros((1, ag.size, 1 + 3 * n))
    inputs[0, :, 0] = ag
    active = np.zeros(inputs.shape[2], dtype=bool)
    active[0] = True
    disc = discretize(s.model.state_space(), DT, active_inputs=active, include_devices=True)
    captured = []
    real = sk.nonlinear_kernel

    def spy(*args: object) -> None:
        captured.append(args)
        real(*args)

    sk.nonlinear_kernel = spy
    try:
        x0 = np.zeros((1, 6 * n))
        _nonlinear.simulate_devices_compiled(s.model, disc, inputs, x0, s.devices, s.controller, threads=1)
    finally:
        sk.nonlinear_kernel = real
    return captured[0]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--records", type=Path, default=DEFAULT_RECORDS)
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args()
    ag, label = ground_motion(args.records if args.records.exists() else None, DT, DURATION)
    ag = SCALE * ag
    record = Record("bench_loop_parts", "sac20 ON/LQR loop, 12 000 steps: the time each part of a step takes")
    record.result("record", f"{label} x {SCALE}")
    steps = ag.size - 1
    for case in ("on", "lqr"):
        a = list(kernel_arguments(case, ag))
        record.result(f"{case}: steps with bumper contact", int((a[26][0] > 0).any(axis=1).sum()))
        device_state = a[11].copy()  # the kernel overwrites it with the last step's state
        parts = [p for p in PARTS if case == "lqr" or p != "gain product"]
        kernels = {"whole": variant(()), **{p: variant((p,)) for p in parts}, "skeleton": variant(tuple(parts))}
        for _ in range(args.repeat):
            for name, kernel in kernels.items():
                a[11] = device_state.copy()
                t0 = time.thread_time()
                kernel(*a)
                record.time(f"{case} {name} (cpu)", time.thread_time() - t0)
        whole = record.best(f"{case} whole (cpu)")
        line = [f"{case}: whole {1e6 * whole / steps:.2f} us/step"]
        for name in [*parts, "skeleton"]:
            t = record.best(f"{case} {name} (cpu)")
            cost = (whole - t if name != "skeleton" else t) / steps
            record.result(f"{case} {name} us/step", 1e6 * cost)
            line.append(f"{name} {1e6 * cost:.2f}")
        print("; ".join(line), flush=True)
    record.write()


if __name__ == "__main__":
    main()
