"""Benchmark: the paper's whole study (both buildings × 8 hazards × 3 cases) on this machine.

Run on demand (not a test)::

    python benchmarks/bench_study.py [--records DIR] [--workers 2]

Prints the wall time of ``run_study`` (goal: at most 60 s on 2 cores, issue 6) and of the report, and
as a reference measured in the same run, the time scipy's ``lsim`` needs for just the linear UN
seismic runs of the study (the cheapest part), so the ratio shows what the exact-discretisation
kernels buy.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import scipy.signal

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

from vfcc.control.cases import CaseBuilder
from vfcc.study.report import write_report
from vfcc.study.runner import StudyConfig, run_study


def lsim_reference(result: object) -> float:
    """Time scipy.signal.lsim on the UN seismic excitations of the study [s]."""
    total = 0.0
    for building, suite in result.suites.items():  # type: ignore[attr-defined]
        model = CaseBuilder(building).setup("UN").model
        ss = model.state_space()
        b = ss.B_g
        sys_ = scipy.signal.StateSpace(ss.A, b, np.eye(ss.A.shape[0])[: model.n], np.zeros((model.n, 1)))
        for entry in suite.entries:
            dt = result.config.seismic_dt  # type: ignore[attr-defined]
            t_rec = np.arange(entry.motion.acceleration.size) * entry.motion.dt
            t = np.arange(0.0, t_rec[-1], dt)
            ag = np.interp(t, t_rec, entry.motion.acceleration)
            t0 = time.perf_counter()
            scipy.signal.lsim(sys_, ag, t, interp=True)
            total += time.perf_counter() - t0
    return total


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    default_records = Path(__file__).resolve().parents[2] / "shared" / "ground-motions"
    parser.add_argument("--records", type=Path, default=default_records)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    records = args.records if args.records.is_dir() else None

    # warm the compiled kernels (numba caches) so that the timing is of the study, not of compilation
    run_study(StudyConfig(buildings=("sac9",), hazards=("Blast", "EQ5"), record_duration=1.0,
                          blast_duration=0.1, run_design=False, save_histories=False, sensitivity=False))  # fmt: skip

    t0 = time.perf_counter()
    result = run_study(StudyConfig(record_dir=records), workers=args.workers)
    t_study = time.perf_counter() - t0
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        write_report(result, Path(tmp))
        t_report = time.perf_counter() - t0
    n_sims = sum(len(r.peaks) for r in result.runs)
    print(f"records: {records or 'none (synthetic motions)'}; workers: {args.workers}")
    print(f"study: {n_sims} simulations in {t_study:.1f} s (goal <= 60 s); report: {t_report:.1f} s")
    for building in result.config.buildings:
        t_b = sum(r.runtime for r in result.runs if r.building == building)
        print(f"  {building}: {t_b:.1f} s of simulations")
    t_lsim = lsim_reference(result)
    print(f"reference: scipy.signal.lsim on the 12 linear UN seismic runs alone: {t_lsim:.1f} s")
    print(f"ratio (whole nonlinear study) / (lsim on the linear UN seismic runs): {t_study / t_lsim:.2f}")


if __name__ == "__main__":
    main()
