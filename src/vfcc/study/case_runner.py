"""The one case runner: a control case (model, devices, controller) under hazard loadings → peaks.

The pipeline (:mod:`vfcc.study.pipeline`), the paper's study (:mod:`vfcc.study.runner`) and the
sweeps (:mod:`vfcc.study.sweep`) all simulate through :func:`run_case_batch`; where batches execute
(this process, a process pool, Dask workers) is the caller's choice, not a second engine.

- Loadings come from the one hazard factory :func:`vfcc.hazards.excitations.hazard_loading`; wind runs
  start from the static equilibrium under the mean wind on the case's own model.
- Linear cases (UN: no friction element, no bumper) take the faster linear path.
- Peaks and profiles come from :mod:`vfcc.metrics`.
- A batch whose simulation fails (:class:`~vfcc.errors.SimulationError`) is retried record by record,
  so one diverging record costs only its own cell: its result carries ``error`` and NaN peaks.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import xarray as xr

from vfcc._validation import positive_float, positive_int
from vfcc.control.cases import CaseSetup
from vfcc.errors import InvalidInputError, SimulationError
from vfcc.hazards.excitations import Loading
from vfcc.metrics import PEAK_VARIABLES, PROFILE_VARIABLES, peak_and_profile_values
from vfcc.report.netcdf import decimate_history
from vfcc.simulate import simulate
from vfcc.simulate.validity import record_statuses

#: Variables kept in decimated histories (those that exist in a run).
HISTORY_VARIABLES: tuple[str, ...] = (
    "floor_displacement", "drift_ratio", "floor_acceleration", "cladding_displacement", "cladding_velocity",
    "ground_acceleration", "device_force", "command", "bumper_indentation",
)  # fmt: skip


@dataclass(frozen=True, eq=False)
class CaseResult:
    """One control case under one loading.

    Attributes
    ----------
    case:
        Case name (``un``, ``on``, ``lqr``…).
    hazard:
        Hazard name of the loading.
    peaks:
        ``drift_max`` [-], ``accel_max`` [m/s²], ``cladding_max`` [m], ``indentation_max`` [m],
        ``force_max`` [N] (:data:`vfcc.metrics.PEAK_VARIABLES`; NaN when absent or failed).
    profiles:
        Peak ``drift`` per story [-], ``accel`` per floor [m/s²], ``cladding`` per node [m].
    history:
        The response Dataset of this record (decimated and float32 when asked), or None.
    seconds:
        Wall time of the simulation call divided by the records in it [s].
    error:
        Why the simulation failed or is not valid ("" when it is valid).
    status, status_reason:
        ``ok``, ``diverged``, ``under-resolved`` or ``out of model range`` and why
        (:func:`vfcc.simulate.validity.record_statuses`); a non-ok run carries no peak.
    """

    case: str
    hazard: str
    peaks: dict[str, float]
    profiles: dict[str, np.ndarray]
    history: xr.Dataset | None = None
    seconds: float = 0.0
    error: str = ""
    status: str = "ok"
    status_reason: str = ""
    attrs: dict[str, Any] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        """True when the simulation ran, is valid (:mod:`vfcc.simulate.validity`) and its peaks are numbers."""
        return not self.error


#: Significant bits kept in the saved histories (ASSUMED): each sample within 2^-20 ≈ 9.5e-7 of itself,
#: so within the 1e-6-of-peak bar of the histories (float32 keeps 24 bits); the zeroed low bits let
#: zlib compress the study's histories ≈ 13 % more.
HISTORY_SIGNIFICANT_BITS = 19

#: Steps between the samples a run keeps when only its peaks are used (ASSUMED: any value
#: gives the same peaks, taken over every step; 500 keeps a 600-s wind run at 2 ms to 601 samples, and
#: divides the chunks of :func:`vfcc.simulate.chunks.simulate_decimated` so their memory stays bounded).
PEAK_RUN_KEEP_EVERY = 500


def round_significant_bits(values: np.ndarray, bits: int = HISTORY_SIGNIFICANT_BITS) -> np.ndarray:
    """``values`` (float64) rounded to the nearest number with ``bits`` bits after the leading one (ties
    away from zero): relative error ≤ 2^-(bits+1); exactly representable in float32 for bits ≤ 23."""
    if not 1 <= bits <= 51:
        raise InvalidInputError("bits", bits, "1 … 51 significant bits after the leading one")
    raw = np.ascontiguousarray(values, dtype=np.float64).view(np.uint64)
    drop = 52 - bits
    mask = np.uint64((2**64 - 1) ^ (2**drop - 1))
    return ((raw + np.uint64(2 ** (drop - 1))) & mask).view(np.float64)


def decimate(ds: xr.Dataset, history_dt: float) -> xr.Dataset:
    """The :data:`HISTORY_VARIABLES` of ``ds`` every ``history_dt`` seconds [s], as float32 rounded to
    :data:`HISTORY_SIGNIFICANT_BITS` significant bits.

    The result says its sampling (attributes ``decimation_step``, ``history_dt`` [s] and ``decimation``)
    and its precision (``significant_bits``); peaks are taken from ``ds`` (every step) before this is
    called, never from the sampled history.
    """
    keep = [v for v in HISTORY_VARIABLES if v in ds]
    sampled = _sampled(ds[keep], history_dt)
    small = sampled.copy(data={n: round_significant_bits(v.values).astype(np.float32) if v.dtype.kind == "f"
                               else v.values for n, v in sampled.data_vars.items()})  # fmt: skip
    small.attrs["decimation"] = (f"every {small.attrs['decimation_step']} steps of the integration step; peaks "
                                 "are taken over every step before sampling")  # fmt: skip
    small.attrs["significant_bits"] = HISTORY_SIGNIFICANT_BITS
    return small


def _sampled(ds: xr.Dataset, history_dt: float) -> xr.Dataset:
    """Every k-th step of ``ds``, k = round(history_dt / dt) (:func:`vfcc.report.netcdf.decimate_history`),
    also when the run kept only every ``keep_every``-th step already (attribute ``keep_every``: then only
    the kept samples that fall on k-th steps are taken; the result is the same samples either way)."""
    done = int(ds.attrs.get("keep_every", 1))
    if done == 1:
        return decimate_history(ds, history_dt)
    dt = float(ds.attrs["dt"])
    k = max(1, round(positive_float("history_dt", history_dt, unit="s") / dt))
    if k % done:
        raise InvalidInputError("history_dt", history_dt, f"a multiple of the kept sampling {done * dt:g} s")
    out = ds.isel(time=slice(None, None, k // done))
    out.attrs.update(ds.attrs)
    del out.attrs["keep_every"]
    out.attrs.update(decimation_step=int(k), history_dt=float(k * dt))
    return out


def keep_every_of(setup: CaseSetup, loading: Loading, history: str | float | None) -> int:
    """Steps between the samples a run keeps (``keep_every`` of :func:`vfcc.simulate.simulate`), linear or
    not: for a run whose history is saved every ``history`` seconds, k = round(history / dt); for one of
    which only peaks are used (``history`` None), :data:`PEAK_RUN_KEEP_EVERY`; for a full history
    (``"full"``), 1."""
    if history == "full":
        return 1
    if history is None:
        return PEAK_RUN_KEEP_EVERY
    return max(1, round(float(history) / loading.excitation.dt))


def _failed(setup: CaseSetup, loading: Loading, message: str, status: str = "diverged", reason: str = "") -> CaseResult:
    n = setup.model.n
    sizes = {"story": n, "floor": n, "node": 2 * n}
    return CaseResult(
        case=setup.name,
        hazard=loading.hazard.name,
        peaks=dict.fromkeys(PEAK_VARIABLES, np.nan),
        profiles={name: np.full(sizes[dim], np.nan) for name, (_, dim) in PROFILE_VARIABLES.items()},
        error=message,
        status=status,
        status_reason=reason or message,
    )


def _simulate(
    setup: CaseSetup, loadings: Sequence[Loading], duration: float | None, energy: bool, method: Any,
    keep_every: int = 1,
) -> tuple[list[xr.Dataset], float]:  # fmt: skip
    """The Datasets of the ``loadings`` (one of the batch, or one per loading when their lengths differ:
    each record then runs for its own length, never padded with free vibration) and the wall time per
    record [s]."""
    model = setup.model
    starts = [ld.initial_state(model) for ld in loadings]
    initial = None
    if any(x is not None for x in starts):
        initial = np.zeros((len(loadings), 6 * model.n))
        for b, x in enumerate(starts):
            if x is not None:
                initial[b] = x
    separate = duration is None and len({ld.excitation.n_samples for ld in loadings}) > 1
    t0 = time.perf_counter()
    out = simulate(
        model,
        [ld.excitation for ld in loadings],
        duration=duration,
        initial_state=initial,
        devices=None if setup.is_linear else setup.devices,
        controller=None if setup.is_linear else setup.controller,
        energy=energy,
        method=method,
        keep_every=keep_every,
        separate=separate,
    )
    return out if isinstance(out, list) else [out], (time.perf_counter() - t0) / len(loadings)


def _results(
    setup: CaseSetup, loadings: Sequence[Loading], datasets: Sequence[xr.Dataset], seconds: float,
    history: str | float | None,
) -> list[CaseResult]:  # fmt: skip
    """One result per loading from the run's Datasets (one for the batch, or one per loading)."""
    out = []
    b0 = 0
    for ds in datasets:
        peaks, profiles = peak_and_profile_values(ds)
        statuses = record_statuses(ds)
        for b in range(len(statuses)):
            ld = loadings[b0 + b]
            if not statuses[b].ok:  # never a number for a run that is not valid
                v = statuses[b]
                out.append(_failed(setup, ld, f"{v.status}: {v.reason}", v.status, v.reason))
                continue
            hist = None
            if history is not None:
                one = ds.isel(record=b)
                hist = one if history == "full" else decimate(one, float(history))
            out.append(
                CaseResult(
                    case=setup.name,
                    hazard=ld.hazard.name,
                    peaks={k: float(v[b]) for k, v in peaks.items()},
                    profiles={k: v[b] for k, v in profiles.items()},
                    history=hist,
                    seconds=seconds,
                )
            )
        b0 += len(statuses)
    return out


def run_case_batch(
    setup: CaseSetup,
    loadings: Sequence[Loading],
    *,
    duration: float | None = None,
    history: str | float | None = None,
    energy: bool = False,
    method: Any = "auto",
    keep_every: int | None = None,
) -> list[CaseResult]:
    """Simulate one case under several loadings sharing one time step (one batched call).

    Parameters
    ----------
    setup:
        The case (:meth:`vfcc.control.cases.CaseBuilder.setup`).
    loadings:
        From :func:`vfcc.hazards.excitations.hazard_loading`, all with the same ``dt``.
    duration:
        Simulated time [s]; default the longest excitation.
    history:
        None (no histories), ``"full"`` (every step) or a decimation step [s] (float32 histories).
    energy:
        Also compute the energy histories of nonlinear runs.
    method:
        Integration method of :func:`vfcc.simulate.simulate`.
    keep_every:
        Steps between the samples the simulation keeps (peaks are over every step regardless); None
        (default): ``history`` decides (:func:`keep_every_of`) when ``history`` is a sampling step, else 1.
        A nonlinear run then runs in time chunks (:func:`vfcc.simulate.chunks.simulate_decimated`), a
        linear one in one modal pass: bounded memory, the same numbers.

    Returns
    -------
    list of CaseResult
        One per loading, in order; a failed record has ``error`` set and NaN peaks.
    """
    if not loadings:
        return []
    if keep_every is None:
        keep = keep_every_of(setup, loadings[0], history) if isinstance(history, float | int) else 1
    else:
        keep = positive_int("keep_every", keep_every, meaning="1 keeps every step")
    try:
        ds, seconds = _simulate(setup, loadings, duration, energy, method, keep)
        return _results(setup, loadings, ds, seconds, history)
    except SimulationError as exc:
        if len(loadings) == 1:
            return [_failed(setup, loadings[0], str(exc))]
    out: list[CaseResult] = []
    for ld in loadings:  # find the failing record(s)
        out.extend(run_case_batch(setup, [ld], duration=duration, history=history, energy=energy, method=method,
                                  keep_every=keep_every))  # fmt: skip
    return out
