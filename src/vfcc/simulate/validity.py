"""Validity of a simulation: every Dataset of :func:`vfcc.simulate.run.simulate` carries a status.

Status per record (most severe first): ``"diverged"``, ``"under-resolved"``, ``"out of model range"``,
``"ok"``; with a one-line reason. They are stored as the coordinates ``status`` and ``status_reason``
on the ``record`` dimension and, for the whole Dataset (the worst record), in ``ds.attrs["status"]``
and ``ds.attrs["status_reason"]``. Consumers report no number for a record that is not ``"ok"``
(:func:`require_ok`, :func:`record_statuses`).

Checks (defaults in :data:`DEFAULT_LIMITS`, all ASSUMED and documented):

1. **The step against the devices' dynamics they excite.** Device forces are held over a step
   (explicit coupling), so a device stiffness k on a node mass m needs ω dt ≤ 0.25 with ω = sqrt(k/m):
   the bristle stiffness σ0 × (largest commanded level / F_cp) of the LuGre element (stick phase), and
   the tangent stiffness n k_r x_r^(n−1) of a bumper at the largest indentation reached. The bound 0.25
   comes from dt-scans of sac9 ON against dt = 1 ms. Under CHY093-N (stick, σ0 = 27.2 MN/m, ω = 29.5
   rad/s) the peak cladding displacement is 1.7 % off at ω dt = 0.12, 5 % at 0.24 and 38 % at 0.30;
   under a 0.2 g decaying 0.6 Hz sine with bumper contact (ω = 61 rad/s) the peak acceleration is 2 %
   off at ω dt = 0.24 and 7.7 % at 0.61.
2. **The step against the load's sampling.** Ground motions and wind fields (random loads) may be
   integrated at a step coarser than their own sampling only if the step still resolves the model's
   fastest mode (T_min / dt ≥ 10); blast pulses (node loads) need dt ≤ t_p / 10 always (their impulse
   is lost otherwise). The load's own step is :attr:`vfcc.simulate.loads.Excitation.sampling_dt`.
3. **Energy balance** (with the energy histories): the closure error of
   E_in + E_k(0) + E_s(0) = E_k + E_s + E_visc + E_dev (:func:`vfcc.metrics.energy_balance`) is at most
   2 % (above 100 %: diverged).
4. **Bumper indentation** within the rubber's ultimate compression capacity x_r,u = 0.8 l_r (PAPER);
   beyond it eq. 1 has no meaning (out of model range).
5. **Finite, physically bounded peaks**: a peak interstory drift ratio above 10 % is out of the range
   of the linear shear-building model (steel frames collapse well before, FEMA P-695), above 100 % the
   run has diverged. Non-finite states raise :class:`~vfcc.errors.SimulationError` in the integrator.

The checks cost a few array maxima per record (well under 3 % of a simulation).
"""

from __future__ import annotations

import functools
import inspect
import weakref
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, TypeVar

import numpy as np
import xarray as xr

from vfcc.errors import InvalidResultError
from vfcc.metrics import energy_balance, time_peaks

if TYPE_CHECKING:
    from vfcc.devices.connectors import DeviceSet
    from vfcc.structure.model import StructureModel

    from .loads import Excitation

OK, DIVERGED, UNDER_RESOLVED, OUT_OF_RANGE = "ok", "diverged", "under-resolved", "out of model range"
#: Statuses from the most to the least severe.
STATUSES: tuple[str, ...] = (DIVERGED, UNDER_RESOLVED, OUT_OF_RANGE, OK)


@dataclass(frozen=True)
class ValidityLimits:
    """Bounds of the validity checks (all ASSUMED; see the module docstring for their basis).

    Attributes
    ----------
    device_step:
        Largest ω dt of a device stiffness held over a step [-].
    steps_per_period:
        Smallest T_min / dt when a random load is integrated coarser than its sampling [-].
    energy_tolerance:
        Largest relative energy-balance error of a valid run [-].
    energy_diverged:
        Relative energy-balance error above which a run has diverged [-].
    max_drift:
        Largest peak interstory drift ratio inside the model's range [-].
    diverged_drift:
        Peak interstory drift ratio above which a run has diverged [-].
    """

    device_step: float = 0.25
    steps_per_period: float = 10.0
    energy_tolerance: float = 0.02
    energy_diverged: float = 1.0
    max_drift: float = 0.10
    diverged_drift: float = 1.0


DEFAULT_LIMITS = ValidityLimits()


@dataclass(frozen=True)
class Validity:
    """Status and reason of one record."""

    status: str
    reason: str = ""

    @property
    def ok(self) -> bool:
        """True for a valid run."""
        return self.status == OK


_SHORTEST_PERIOD: weakref.WeakKeyDictionary[Any, float] = weakref.WeakKeyDictionary()


def shortest_period(model: StructureModel) -> float:
    """Shortest undamped period of the structure–cladding model [s] (cached per model)."""
    if model not in _SHORTEST_PERIOD:
        import scipy.linalg

        eig = scipy.linalg.eigh(model.K, model.M, eigvals_only=True)
        _SHORTEST_PERIOD[model] = float(2.0 * np.pi / np.sqrt(max(float(eig.max()), 1e-300)))
    return _SHORTEST_PERIOD[model]


def _peaks_of(ds: xr.Dataset, name: str) -> np.ndarray:
    """(record, column) peaks |·| of the (record, time, column) variable ``name`` over every step."""
    return time_peaks(ds, name)


def _worst(findings: list[tuple[str, str]]) -> Validity:
    if not findings:
        return Validity(OK, "")
    findings.sort(key=lambda f: STATUSES.index(f[0]))
    status = findings[0][0]
    reason = "; ".join(r for s, r in findings if s == status)
    others = [f"{s}: {r}" for s, r in findings if s != status]
    return Validity(status, reason + ("" if not others else "; also " + "; ".join(others)))


def _device_findings(
    ds: xr.Dataset,
    b: int,
    model: StructureModel,
    devices: DeviceSet,
    limits: ValidityLimits,
    peaks: dict[str, np.ndarray],
) -> list[tuple[str, str]]:
    """Checks 1 and 4 for record ``b`` (``peaks``: the (record, node) peaks of command and indentation)."""
    out: list[tuple[str, str]] = []
    dt = float(ds.attrs["dt"])
    node_mass = np.diag(model.M)[model.n :]
    omega = 0.0
    which = ""
    if "command" in peaks:
        level = peaks["command"][b]
        for j, p in enumerate(devices.friction):
            if p is None:
                continue
            scale = min(max(level[j], p.min_level), p.capacity) / p.capacity if p.level_scaling else 1.0
            w = float(np.sqrt(p.sigma0 * scale / node_mass[j]))
            if w > omega:
                omega, which = w, f"friction bristles of node {j + 1} (sigma0 = {p.sigma0 * scale:.3g} N/m)"
    if "bumper_indentation" in peaks:
        x_max = peaks["bumper_indentation"][b]
        beyond = [j for j, bp in enumerate(devices.bumpers) if bp is not None and x_max[j] > bp.ultimate_indentation]
        if beyond:
            j = max(beyond, key=lambda i: x_max[i] / devices.bumpers[i].ultimate_indentation)  # type: ignore[union-attr]
            capacity = devices.bumpers[j].ultimate_indentation  # type: ignore[union-attr]
            out.append((
                OUT_OF_RANGE,
                f"bumper indentation {x_max[j]:.3g} m at node {j + 1} ({len(beyond)} node(s) beyond) exceeds the "
                f"rubber's capacity x_r,u = 0.8 l_r = {capacity:.3g} m (the bumper model is invalid beyond)",
            ))  # fmt: skip
        for j, bp in enumerate(devices.bumpers):
            if bp is None or x_max[j] <= 0.0:
                continue
            x = min(float(x_max[j]), bp.ultimate_indentation)
            k_t = bp.exponent * bp.stiffness * x ** (bp.exponent - 1.0)
            w = float(np.sqrt(k_t / node_mass[j]))
            if w > omega:
                omega, which = w, f"bumper contact of node {j + 1} (tangent stiffness {k_t:.3g} N/m)"
    if omega * dt > limits.device_step:
        out.append((
            UNDER_RESOLVED,
            f"dt = {dt:g} s is too coarse for the {which}: omega dt = {omega * dt:.2g} > {limits.device_step:g}; "
            f"use dt <= {limits.device_step / omega:.2g} s",
        ))  # fmt: skip
    return out


def _load_findings(
    dt: float, excitation: Excitation, model: StructureModel, limits: ValidityLimits
) -> list[tuple[str, str]]:
    """Check 2 for one excitation."""
    sampling = excitation.sampling_dt
    if sampling is None or dt <= sampling * (1.0 + 1e-6):
        return []
    if excitation.node_loads is not None:
        return [(UNDER_RESOLVED, f"dt = {dt:g} s is coarser than the load's pulses need (<= {sampling:.3g} s)")]
    t_min = shortest_period(model)
    if dt * limits.steps_per_period <= t_min:
        return []
    return [(
        UNDER_RESOLVED,
        f"dt = {dt:g} s skips samples of the load (sampled every {sampling:g} s) and resolves the model's "
        f"shortest period {t_min:.3g} s with fewer than {limits.steps_per_period:g} steps; use "
        f"dt <= {max(sampling, t_min / limits.steps_per_period):.2g} s",
    )]  # fmt: skip


def _energy_errors(ds: xr.Dataset) -> np.ndarray | None:
    if "input_energy" not in ds:
        return None
    try:
        return np.asarray(energy_balance(ds).relative_error, dtype=float)
    except ValueError:  # no load and no initial energy: nothing to check
        return None


def assess(
    ds: xr.Dataset,
    model: StructureModel,
    excitations: Sequence[Excitation],
    *,
    devices: DeviceSet | None = None,
    limits: ValidityLimits = DEFAULT_LIMITS,
) -> list[Validity]:
    """The validity of every record of ``ds`` (the Dataset of a simulation of ``model``)."""
    dt = float(ds.attrs["dt"])
    peak_drift = _peaks_of(ds, "drift_ratio").max(axis=1)
    peaks = {} if devices is None else {n: _peaks_of(ds, n) for n in ("command", "bumper_indentation") if n in ds}
    errors = _energy_errors(ds)
    out = []
    for b in range(ds.sizes["record"]):
        findings: list[tuple[str, str]] = []
        if b < len(excitations):
            findings += _load_findings(dt, excitations[b], model, limits)
        if devices is not None:
            findings += _device_findings(ds, b, model, devices, limits, peaks)
        if errors is not None and errors[b] > limits.energy_tolerance:
            status = DIVERGED if errors[b] > limits.energy_diverged else UNDER_RESOLVED
            findings.append((status, f"energy balance error {errors[b]:.2g} > {limits.energy_tolerance:g}"))
        d = float(peak_drift[b])
        if d > limits.diverged_drift:
            findings.append((DIVERGED, f"peak interstory drift {100 * d:.3g} % is not physical"))
        elif d > limits.max_drift:
            findings.append((
                OUT_OF_RANGE,
                f"peak interstory drift {100 * d:.3g} % exceeds the model's range ({100 * limits.max_drift:g} %)",
            ))  # fmt: skip
        out.append(_worst(findings))
    return out


def annotate(ds: xr.Dataset, validities: Sequence[Validity]) -> xr.Dataset:
    """``ds`` with the ``status`` / ``status_reason`` coordinates (per record) and attributes (worst).

    ``ds`` is updated in place and returned: the placeholders of
    :func:`vfcc.simulate.response.response_dataset` are overwritten (no merge), other Datasets get the
    coordinates by one merge (no copy of their variables).
    """
    status, reason = [v.status for v in validities], [v.reason for v in validities]
    placeholder = ds.variables.get("status") if "status" in ds.coords else None  # a Variable: no DataArray built
    if placeholder is not None and placeholder.dtype == object and ds.sizes.get("record") == len(validities):
        placeholder.values[:] = status
        ds.variables["status_reason"].values[:] = reason
    else:
        ds.coords.update({"status": ("record", status), "status_reason": ("record", reason)})
    worst = min(validities, key=lambda v: STATUSES.index(v.status))
    ds.attrs.update(status=worst.status, status_reason=worst.reason)
    return ds


def record_statuses(ds: xr.Dataset) -> list[Validity]:
    """The validity of each record stored in ``ds`` (``"ok"`` for a Dataset without a status)."""
    if "status" not in ds.coords:
        n = ds.sizes.get("record", 1)
        return [Validity(str(ds.attrs.get("status", OK)), str(ds.attrs.get("status_reason", "")))] * n
    status = np.atleast_1d(ds["status"].values)
    reason = np.atleast_1d(ds["status_reason"].values)
    return [Validity(str(s), str(r)) for s, r in zip(status, reason, strict=True)]


def require_ok(ds: xr.Dataset) -> xr.Dataset:
    """``ds`` if every record is ``"ok"``; else :class:`~vfcc.errors.InvalidResultError` (first bad record)."""
    for v in record_statuses(ds):
        if not v.ok:
            raise InvalidResultError(v.status, v.reason)
    return ds


_F = TypeVar("_F", bound=Callable[..., Any])


def checked(simulate: _F) -> _F:
    """Decorator of :func:`vfcc.simulate.run.simulate`: the returned Dataset carries its status."""
    signature = inspect.signature(simulate)

    @functools.wraps(simulate)
    def wrapper(*args: Any, **kwargs: Any) -> xr.Dataset | list[xr.Dataset]:
        ds = simulate(*args, **kwargs)
        bound = signature.bind(*args, **kwargs)
        model = bound.arguments["model"]
        exc = bound.arguments["excitations"]
        batch = list(exc) if isinstance(exc, list | tuple) else [exc]
        devices = bound.arguments.get("devices")
        if isinstance(ds, list):  # ``separate``: one Dataset per excitation
            return [annotate(one, assess(one, model, [e], devices=devices)) for one, e in zip(ds, batch, strict=True)]
        return annotate(ds, assess(ds, model, batch, devices=devices))

    return wrapper  # type: ignore[return-value]
