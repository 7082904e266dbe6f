"""The multi-hazard motion-based design procedure (paper §4, Figure 4).

Steps (paper §4, §4.3):

1. hazards are given as lists of events (several winds, earthquakes, blasts may be given; every check
   names the governing event);
2. performance objectives (:class:`Objectives`): wind drift, wind acceleration (eq. 27 with the return
   period Q as a parameter unless a value is given), seismic drift, the spacings l_c, l_cr, l_r and the
   bumper limit x_r,max <= 0.8 l_r;
3. sweep the tuning ratio f; at each f, k_ce = mu f^2 k_se (eq. 28), xi_c from eq. 29 (times the
   design-option-3 scale), peak responses from :mod:`vfcc.design.response`;
4. pick f by the documented rule :attr:`DesignOptions.f_rule` among the f's that meet every wind and
   seismic objective; when none does, apply design option 1 (enlarge l_c, keeping l_r, up to
   ``l_c_max``), then option 2 (enlarge l_cr with l_c fixed by thinning the bumper down to ``l_r_min``),
   then option 3 (re-scale xi_c), recording each attempt in the iteration trail;
5. F_cp from eq. 30 (reported per floor, as printed, and per connection, Table 2's convention,
   erratum I-4);
6. size the rubber bumper for blast: start at k_r = ``k_r_factor`` k_c (10^4 in the paper) and double
   k_r until x_r,max <= 0.8 l_r (or the budget is spent).

A failing objective shows up as a failed :class:`Check`; the procedure never raises for it.

The rule that reproduces the paper's choice of f (1.29, 1.94, "governed by the cladding–rubber spacing
l_cr"): RECONSTRUCTED as ``"smallest_passing"`` — the smallest f on the grid for which every objective
holds, which in practice is where the predicted wind/seismic cladding displacement l_cr,max falls below
``clearance_margin`` × l_cr (the drift and acceleration objectives hold over the whole range for the
paper's buildings).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vfcc._validation import as_float_array, float_in_range, positive_array, positive_float
from vfcc.errors import InvalidInputError, ShapeMismatchError

from .blast import BlastNodeResponse, blast_node_response
from .response import (
    ReducedModel,
    SeismicResponse,
    WindProjections,
    WindResponse,
    seismic_response,
    wind_projections,
    wind_response,
)

FloatArray = NDArray[np.float64]
MILLI_G = 9.80665e-3  # [m/s2]
COMFORT_DURATION = 3600.0  # T of eq. 27 [s]


# ---------------------------------------------------------------------------------------------- formulas
def comfort_acceleration_limit(
    *, natural_frequency: float, return_period: float = 50.0, duration: float = COMFORT_DURATION
) -> float:
    """Allowable peak acceleration for occupant comfort, eq. 27 [m/s2].

    a_p = (0.68 + 0.2 ln Q) sqrt(2 ln(f_s T)) exp(−3.65 − 0.41 ln f_s) (Melbourne & Palmer 1992 form).

    Parameters
    ----------
    natural_frequency: f_s [Hz]; return_period: Q [years] (50; erratum I-5: the paper's 22.8/27.3 mg
        need Q ≈ 100); duration: T [s] (3600 s).
    """
    fs = positive_float("natural_frequency", natural_frequency, unit="Hz")
    q = positive_float("return_period", return_period, unit="years")
    t = positive_float("duration", duration, unit="s")
    if fs * t <= 1.0:
        raise InvalidInputError("natural_frequency", fs, f"> {1 / t:.3g} Hz (f_s T > 1 in eq. 27)")
    return (0.68 + 0.2 * math.log(q)) * math.sqrt(2.0 * math.log(fs * t)) * math.exp(-3.65 - 0.41 * math.log(fs))


def damping_ratio_eq29(*, f: float, mu: float, gamma1: float, gamma2: float, gamma_m: float) -> float:
    """Connection damping ratio xi_c minimising the seismic drift with xi_s = 0, eq. 29 [-]."""
    f = positive_float("f", f)
    mu = positive_float("mu", mu)
    a = 1.0 + mu * positive_float("gamma2", gamma2)
    b = mu * positive_float("gamma1", gamma1) + positive_float("gamma_m", gamma_m)
    gm = gamma_m
    value = a * f**2 / 4 + gm**2 / (4 * a * b**2 * f**2) + (b * mu * gamma2 - 2 * gm * a) / (4 * a * b)
    if value <= 0:  # eq. 29 has no real root for this f (not reached for realistic mu and f)
        raise InvalidInputError("f", f, "a tuning ratio for which eq. 29 has a real xi_c")
    return math.sqrt(value)


def friction_capacity_eq30(
    *, m_ce: float, omega_c: float, omega_s: float, xi_c: float, l_cr: float, xi_c0: float = 0.0
) -> float:
    """Friction damping capacity F_cp = (pi/4) m_ce omega_c omega_s (xi_c − xi_c0) l_cr, eq. 30 [N].

    This is the value per floor (per cladding panel, modal mass m_ce). Table 2 lists half of it for the
    20-story building, i.e. per connection (two per panel) — erratum I-4.
    """
    m = positive_float("m_ce", m_ce, unit="kg")
    wc = positive_float("omega_c", omega_c, unit="rad/s")
    ws = positive_float("omega_s", omega_s, unit="rad/s")
    gap = positive_float("l_cr", l_cr, unit="m")
    xi0 = float_in_range("xi_c0", xi_c0, 0.0, 10.0)
    return 0.25 * math.pi * m * wc * ws * max(xi_c - xi0, 0.0) * gap


# ---------------------------------------------------------------------------------------------- inputs
@dataclass(frozen=True, eq=False)
class WindEvent:
    """A design wind for the reduced model.

    omega [rad/s] (nw,), mean_loads P̄_i [N] (n,), load_cross_spectrum (nw, n, n) TWO-SIDED
    [N^2 s/rad], duration T [s] of the peak factor.
    """

    name: str
    omega: FloatArray
    mean_loads: FloatArray
    load_cross_spectrum: NDArray[np.complex128]
    duration: float = 3600.0


@dataclass(frozen=True, eq=False)
class SeismicEvent:
    """A design earthquake: one-sided ground PSD G [(m/s2)^2 s/rad] on omega [rad/s]."""

    name: str
    omega: FloatArray
    psd: FloatArray
    duration: float = 20.0
    p: float = 0.5


@dataclass(frozen=True, eq=False)
class BlastEvent:
    """A design blast as triangular nodal pulses (eq. 4), one per cladding node (2n).

    peak_forces p̂_b [N] (2n,), durations t_p [s] (2n,); node_masses [kg] (2n,) default to half the
    panel of each node (node 2i and 2i+1 belong to panel i, 0-based).
    """

    name: str
    peak_forces: FloatArray
    durations: FloatArray
    node_masses: FloatArray | None = None

    def __post_init__(self) -> None:
        p = positive_array("peak_forces", self.peak_forces, unit="N", allow_zero=True)
        t = positive_array("durations", self.durations, unit="s")
        if p.size != t.size:
            raise ShapeMismatchError("durations", f"length {t.size}", f"length {p.size} (as peak_forces)")
        object.__setattr__(self, "peak_forces", p)
        object.__setattr__(self, "durations", t)
        if self.node_masses is not None:
            m = positive_array("node_masses", self.node_masses, unit="kg")
            if m.size != p.size:
                raise ShapeMismatchError("node_masses", f"length {m.size}", f"length {p.size}")
            object.__setattr__(self, "node_masses", m)


@dataclass(frozen=True)
class Objectives:
    """Performance objectives (paper §4.2, §5.2.2).

    wind_drift, seismic_drift: allowable peak interstory drift ratios [-] (0.4 %, 1 %).
    wind_accel: allowable peak acceleration [m/s2]; None → eq. 27 with ``return_period`` Q [years].
    l_c: structure–cladding spacing [m]; l_cr: cladding–rubber spacing [m]; l_r = l_c − l_cr [m].
    l_c_max: upper bound for l_c in design option 1 [m] (1 m, §4.2).
    bumper_ratio: x_r,max <= bumper_ratio · l_r (0.8, the ultimate compression of the rubber).
    """

    l_c: float
    l_cr: float
    wind_drift: float = 0.004
    seismic_drift: float = 0.01
    wind_accel: float | None = None
    return_period: float = 50.0
    l_c_max: float = 1.0
    bumper_ratio: float = 0.8

    def __post_init__(self) -> None:
        l_c = positive_float("l_c", self.l_c, unit="m")
        l_cr = positive_float("l_cr", self.l_cr, unit="m")
        if l_cr >= l_c:
            raise InvalidInputError("l_cr", l_cr, f"< l_c = {l_c} m (the bumper thickness l_r = l_c − l_cr > 0)")
        positive_float("wind_drift", self.wind_drift)
        positive_float("seismic_drift", self.seismic_drift)
        if self.wind_accel is not None:
            positive_float("wind_accel", self.wind_accel, unit="m/s2")
        positive_float("return_period", self.return_period, unit="years")
        if positive_float("l_c_max", self.l_c_max, unit="m") < l_c:
            raise InvalidInputError("l_c_max", self.l_c_max, f">= l_c = {l_c} m")
        float_in_range("bumper_ratio", self.bumper_ratio, 0.0, 1.0, low_inclusive=False)

    @property
    def l_r(self) -> float:
        """Rubber bumper thickness l_r = l_c − l_cr [m]."""
        return round(self.l_c - self.l_cr, 12)


ASSUMPTION_NOTES: tuple[str, ...] = (
    "RECONSTRUCTED response factors (REFERENCE §4): wind by Davenport's peak factor on the linearised "
    "load spectrum, seismic by Vanmarcke's peak factor on the spectrum-compatible PSD",
    "RECONSTRUCTED f rule 'smallest_passing': the paper's f is governed by the clearance l_cr,max <= l_cr",
    "F_cp: eq. 30 is per floor; the design uses half of it per connection, Table 2's convention (I-4)",
    "blast closed forms sign-corrected (x_eq = -F_c0 sgn(v)/k_c, eq. 14 corrected, eq. 15 with atan2; I-9)",
)


FRule = Literal["smallest_passing", "largest_passing", "min_seismic_drift", "min_wind_accel"]


@dataclass(frozen=True)
class DesignOptions:
    """Knobs of the procedure (all documented defaults; ASSUMED unless the paper gives them).

    f_min, f_max, f_step: the tuning-ratio sweep [-] (0.5–3.0 by 0.01).
    f_rule: how f is picked among the passing f's: ``"smallest_passing"`` (default, RECONSTRUCTED rule
        that reproduces the paper's choice: the clearance l_cr,max <= margin·l_cr governs),
        ``"largest_passing"``, ``"min_seismic_drift"``, ``"min_wind_accel"``.
    clearance_margin: the no-collision objective is l_cr,max <= clearance_margin · l_cr (1.0).
    xi_c0: inherent viscous damping ratio of the connection in eq. 30 (0).
    k_r_factor: initial bumper stiffness k_r = k_r_factor · k_c [N/m^2.65 per N/m] (10^4, paper).
    k_r_doublings: how many times k_r may be doubled to meet the bumper limit (8).
    l_c_step: increment of l_c in design option 1 [m] (0.05); l_r_min: thinnest bumper in option 2 [m]
        (0.05); xi_scales: xi_c multipliers tried in option 3.
    seismic_peak: peak-factor route of :func:`vfcc.design.response.seismic_response`.
    f_fixed: evaluate this tuning ratio only (verification mode: no sweep, no design options 1–3;
        failures show as failed checks). None (default) runs the procedure.
    """

    f_min: float = 0.5
    f_max: float = 3.0
    f_step: float = 0.01
    f_rule: FRule = "smallest_passing"
    clearance_margin: float = 1.0
    xi_c0: float = 0.0
    k_r_factor: float = 1.0e4
    k_r_doublings: int = 8
    l_c_step: float = 0.05
    l_r_min: float = 0.05
    xi_scales: tuple[float, ...] = (1.25, 1.5, 2.0, 0.75)
    seismic_peak: Literal["moments", "oscillator"] = "moments"
    f_fixed: float | None = None

    def __post_init__(self) -> None:
        f_min = positive_float("f_min", self.f_min)
        if positive_float("f_max", self.f_max) <= f_min:
            raise InvalidInputError("f_max", self.f_max, f"> f_min = {f_min}")
        positive_float("f_step", self.f_step)
        if self.f_rule not in ("smallest_passing", "largest_passing", "min_seismic_drift", "min_wind_accel"):
            raise InvalidInputError(
                "f_rule",
                self.f_rule,
                "'smallest_passing', 'largest_passing', 'min_seismic_drift' or 'min_wind_accel'",
            )
        float_in_range("clearance_margin", self.clearance_margin, 0.0, 1.0, low_inclusive=False)
        positive_float("k_r_factor", self.k_r_factor)
        positive_float("l_c_step", self.l_c_step, unit="m")
        positive_float("l_r_min", self.l_r_min, unit="m")
        if self.f_fixed is not None:
            positive_float("f_fixed", self.f_fixed)
        for i, s in enumerate(self.xi_scales):
            positive_float(f"xi_scales[{i}]", s)


# ---------------------------------------------------------------------------------------------- outputs
@dataclass(frozen=True)
class Check:
    """One objective check: value and limit in the same unit, passed = value <= limit.

    margin = (limit − value)/limit [-] (negative when failed); governing = the event (and story/node).
    """

    name: str
    value: float
    limit: float
    unit: str
    passed: bool
    margin: float
    governing: str


@dataclass(frozen=True)
class IterationStep:
    """One pass of the procedure: the design option applied and its outcome."""

    step: int
    option: str
    l_c: float
    l_cr: float
    l_r: float
    xi_scale: float
    f: float | None
    passed: bool
    note: str


@dataclass(frozen=True, eq=False)
class Sweep:
    """Predicted peak responses against f (Figures 6 and 7) for the final spacings.

    All arrays (nf,): f, xi_c, wind_drift [-], wind_accel [m/s2], wind_cladding [m], seismic_drift [-],
    seismic_cladding [m], passed (bool); the governing values are the maxima over the events.
    """

    f: FloatArray
    xi_c: FloatArray
    wind_drift: FloatArray
    wind_accel: FloatArray
    wind_cladding: FloatArray
    seismic_drift: FloatArray
    seismic_cladding: FloatArray
    passed: NDArray[np.bool_]


@dataclass(frozen=True, eq=False)
class Design:
    """The result of the motion-based design: every parameter, prediction, check and the trail.

    Parameters [SI]: f, xi_c, k_ce [N/m], c_ce [N s/m], k_c [N/m] per connection (k_ce/2),
    F_cp_eq30 [N] (eq. 30, per floor as printed), F_cp [N] per connection (eq. 30 / 2, Table 2's
    convention, I-4; used as the blast friction F_c0), mass_ratio mu, m_se [kg], k_se [N/m], m_ce [kg],
    m_b [kg], l_c, l_cr, l_r [m], k_r [N/m^2.65], k_eq [N/m], wind_accel_limit [m/s2].
    predicted: wind_drift, wind_accel [m/s2], seismic_drift, wind_cladding, seismic_cladding,
    blast_xc_max, blast_xr_max [m], H_cb, H_r1, H_r2 (governing events).
    """

    building: str
    f: float
    xi_c: float
    k_ce: float
    c_ce: float
    k_c: float
    F_cp_eq30: float
    F_cp: float
    mass_ratio: float
    m_se: float
    k_se: float
    m_ce: float
    m_b: float
    l_c: float
    l_cr: float
    l_r: float
    k_r: float
    k_eq: float
    wind_accel_limit: float
    predicted: dict[str, float]
    checks: tuple[Check, ...]
    trail: tuple[IterationStep, ...]
    sweep: Sweep
    objectives: Objectives
    options: DesignOptions
    governing: dict[str, str] = field(default_factory=dict)
    blast_nodes: tuple[BlastNodeResponse, ...] = ()
    notes: tuple[str, ...] = ()

    @property
    def passed(self) -> bool:
        """True when every check passes."""
        return all(c.passed for c in self.checks)

    def as_dict(self) -> dict[str, object]:
        """Plain-JSON view (the CLI's ``--json``)."""
        return {
            "building": self.building,
            "f": self.f,
            "xi_c": self.xi_c,
            "k_ce": self.k_ce,
            "c_ce": self.c_ce,
            "k_c": self.k_c,
            "F_cp": self.F_cp,
            "F_cp_eq30_per_floor": self.F_cp_eq30,
            "mass_ratio": self.mass_ratio,
            "m_se": self.m_se,
            "k_se": self.k_se,
            "m_ce": self.m_ce,
            "m_b": self.m_b,
            "k_r": self.k_r,
            "k_eq": self.k_eq,
            "l_c": self.l_c,
            "l_cr": self.l_cr,
            "l_r": self.l_r,
            "wind_accel_limit": self.wind_accel_limit,
            "predicted": dict(self.predicted),
            "governing": dict(self.governing),
            "checks": [
                {
                    "name": c.name,
                    "value": c.value,
                    "limit": c.limit,
                    "unit": c.unit,
                    "pass": c.passed,
                    "margin": c.margin,
                    "governing": c.governing,
                }
                for c in self.checks
            ],
            "passed": self.passed,
            "trail": [
                {
                    "step": s.step,
                    "option": s.option,
                    "l_c": s.l_c,
                    "l_cr": s.l_cr,
                    "l_r": s.l_r,
                    "xi_scale": s.xi_scale,
                    "f": s.f,
                    "passed": s.passed,
                    "note": s.note,
                }
                for s in self.trail
            ],
            "notes": list(self.notes),
        }


# ---------------------------------------------------------------------------------------------- engine
@dataclass(frozen=True)
class _Point:
    f: float
    xi_c: float
    wind: tuple[WindResponse, ...]
    seismic: tuple[SeismicResponse, ...]


def _evaluate(
    model: ReducedModel,
    f: float,
    xi_c: float,
    winds: Sequence[WindEvent],
    quakes: Sequence[SeismicEvent],
    options: DesignOptions,
    projections: Sequence[WindProjections] | None = None,
) -> _Point:
    proj = (
        projections
        if projections is not None
        else [wind_projections(model.alpha, e.load_cross_spectrum) for e in winds]
    )
    w = tuple(
        wind_response(
            model,
            f=f,
            xi_c=xi_c,
            omega=e.omega,
            mean_loads=e.mean_loads,
            load_cross_spectrum=e.load_cross_spectrum,
            duration=e.duration,
            projections=pr,
        )
        for e, pr in zip(winds, proj, strict=True)
    )
    s = tuple(
        seismic_response(
            model,
            f=f,
            xi_c=xi_c,
            omega=e.omega,
            psd=e.psd,
            duration=e.duration,
            p=e.p,
            seismic_peak=options.seismic_peak,
        )
        for e in quakes
    )
    return _Point(f, xi_c, w, s)


def _argmax(values: Sequence[float]) -> int:
    return int(np.argmax(values)) if len(values) else -1


def _check(name: str, value: float, limit: float, unit: str, governing: str) -> Check:
    return Check(
        name,
        float(value),
        float(limit),
        unit,
        bool(value <= limit),
        float((limit - value) / limit),
        governing,
    )


def _wind_seismic_checks(
    point: _Point,
    winds: Sequence[WindEvent],
    quakes: Sequence[SeismicEvent],
    obj: Objectives,
    accel_limit: float,
    l_cr: float,
    margin: float,
) -> list[Check]:
    checks: list[Check] = []
    if winds:
        i = _argmax([r.drift for r in point.wind])
        checks.append(_check("wind_drift", point.wind[i].drift, obj.wind_drift, "-", winds[i].name))
        i = _argmax([r.accel.peak for r in point.wind])
        checks.append(_check("wind_accel", point.wind[i].accel.peak, accel_limit, "m/s2", winds[i].name))
        i = _argmax([r.cladding_max for r in point.wind])
        r = point.wind[i]
        checks.append(
            _check(
                "wind_clearance",
                r.cladding_max,
                margin * l_cr,
                "m",
                f"{winds[i].name}, story {r.governing_story + 1}",
            )
        )
    if quakes:
        i = _argmax([r.drift for r in point.seismic])
        checks.append(_check("seismic_drift", point.seismic[i].drift, obj.seismic_drift, "-", quakes[i].name))
        i = _argmax([r.cladding_max for r in point.seismic])
        r2 = point.seismic[i]
        checks.append(
            _check(
                "seismic_clearance",
                r2.cladding_max,
                margin * l_cr,
                "m",
                f"{quakes[i].name}, story {r2.governing_story + 1}",
            )
        )
    return checks


def _sweep(
    model: ReducedModel,
    fs: FloatArray,
    xi_scale: float,
    winds: Sequence[WindEvent],
    quakes: Sequence[SeismicEvent],
    options: DesignOptions,
) -> list[_Point]:
    out = []
    proj = [wind_projections(model.alpha, e.load_cross_spectrum) for e in winds]
    for f in fs:
        xi = xi_scale * damping_ratio_eq29(
            f=float(f), mu=model.mu, gamma1=model.gamma1, gamma2=model.gamma2, gamma_m=model.gamma_m
        )
        out.append(_evaluate(model, float(f), min(xi, 10.0), winds, quakes, options, proj))
    return out


def _pick(points: list[_Point], passed: list[bool], rule: FRule) -> int | None:
    idx = [i for i, ok in enumerate(passed) if ok]
    if not idx:
        return None
    if rule == "smallest_passing":
        return idx[0]
    if rule == "largest_passing":
        return idx[-1]
    if rule == "min_seismic_drift":
        return min(idx, key=lambda i: max((r.drift for r in points[i].seismic), default=0.0))
    return min(idx, key=lambda i: max((r.accel.peak for r in points[i].wind), default=0.0))


def motion_based_design(
    model: ReducedModel,
    *,
    objectives: Objectives,
    winds: Sequence[WindEvent] = (),
    earthquakes: Sequence[SeismicEvent] = (),
    blasts: Sequence[BlastEvent] = (),
    options: DesignOptions | None = None,
) -> Design:
    """Run the multi-hazard MBD procedure of paper §4 (Figure 4) on a reduced model.

    Parameters
    ----------
    model: the reduced structure–cladding model (:meth:`ReducedModel.from_preset` /
        :meth:`ReducedModel.from_structure`).
    objectives: performance objectives and initial spacings.
    winds, earthquakes, blasts: the design events (each list may be empty or hold several events).
    options: sweep, selection rule and iteration knobs.

    Returns
    -------
    Design
        Never raises for an unmet objective: it is a failed :class:`Check`.
    """
    opts = options or DesignOptions()
    if not winds and not earthquakes:
        raise InvalidInputError("winds/earthquakes", "none", "at least one wind or seismic event to tune f")
    for e in blasts:
        if e.peak_forces.size != 2 * model.n:
            raise ShapeMismatchError(
                f"blast {e.name!r} peak_forces",
                f"length {e.peak_forces.size}",
                f"one per node (2n = {2 * model.n})",
            )
    f_s = model.omega_s / (2 * math.pi)
    accel_limit = (
        objectives.wind_accel
        if objectives.wind_accel is not None
        else comfort_acceleration_limit(natural_frequency=f_s, return_period=objectives.return_period)
    )
    if opts.f_fixed is not None:
        fs = np.array([float(opts.f_fixed)])
    else:
        fs = np.round(np.arange(opts.f_min, opts.f_max + 0.5 * opts.f_step, opts.f_step), 10)
    trail: list[IterationStep] = []
    obj = objectives
    xi_scale = 1.0
    sweep_cache: dict[float, list[_Point]] = {}

    def run(o: Objectives, scale: float) -> tuple[list[_Point], list[bool], int | None]:
        if scale not in sweep_cache:
            sweep_cache[scale] = _sweep(model, fs, scale, winds, earthquakes, opts)
        pts = sweep_cache[scale]
        ok = [
            all(
                c.passed
                for c in _wind_seismic_checks(p, winds, earthquakes, o, accel_limit, o.l_cr, opts.clearance_margin)
            )
            for p in pts
        ]
        return pts, ok, _pick(pts, ok, opts.f_rule)

    step = 0
    points, ok, chosen = run(obj, xi_scale)
    trail.append(
        IterationStep(
            step,
            "initial",
            obj.l_c,
            obj.l_cr,
            obj.l_r,
            xi_scale,
            None if chosen is None else points[chosen].f,
            chosen is not None,
            "eq. 28/29 sweep with the prescribed spacings",
        )
    )
    iterate = opts.f_fixed is None
    # design option 1: enlarge l_c (keep l_r, so l_cr grows)
    while iterate and chosen is None and obj.l_c + opts.l_c_step <= obj.l_c_max + 1e-12:
        step += 1
        new_l_c = round(obj.l_c + opts.l_c_step, 10)
        obj = replace(obj, l_c=new_l_c, l_cr=round(new_l_c - objectives.l_r, 10))
        points, ok, chosen = run(obj, xi_scale)
        trail.append(
            IterationStep(
                step,
                "option 1 (l_c)",
                obj.l_c,
                obj.l_cr,
                obj.l_r,
                xi_scale,
                None if chosen is None else points[chosen].f,
                chosen is not None,
                "enlarged the structure–cladding spacing",
            )
        )
    # design option 2: enlarge l_cr at fixed l_c (thinner bumper)
    while iterate and chosen is None and obj.l_r - opts.l_c_step >= opts.l_r_min - 1e-12:
        step += 1
        obj = replace(obj, l_cr=round(obj.l_cr + opts.l_c_step, 10))
        points, ok, chosen = run(obj, xi_scale)
        trail.append(
            IterationStep(
                step,
                "option 2 (l_cr)",
                obj.l_c,
                obj.l_cr,
                obj.l_r,
                xi_scale,
                None if chosen is None else points[chosen].f,
                chosen is not None,
                "enlarged the cladding–rubber spacing (thinner bumper)",
            )
        )
    # design option 3: re-scale the connection damping (k_ce is already swept through f)
    for scale in opts.xi_scales if iterate else ():
        if chosen is not None:
            break
        step += 1
        xi_scale = scale
        points, ok, chosen = run(obj, xi_scale)
        trail.append(
            IterationStep(
                step,
                "option 3 (xi_c)",
                obj.l_c,
                obj.l_cr,
                obj.l_r,
                xi_scale,
                None if chosen is None else points[chosen].f,
                chosen is not None,
                f"xi_c = {scale} × eq. 29",
            )
        )
    notes: list[str] = list(ASSUMPTION_NOTES)
    notes.append(f"f rule: {opts.f_rule} (clearance margin {opts.clearance_margin:g})")
    if chosen is None:  # nothing passes: the least-violating design, failures reported as checks

        def worst(p: _Point) -> float:
            cs = _wind_seismic_checks(p, winds, earthquakes, obj, accel_limit, obj.l_cr, opts.clearance_margin)
            return max(c.value / c.limit for c in cs)

        chosen = int(np.argmin([worst(p) for p in points]))
        notes.append(
            "the fixed tuning ratio does not meet every wind/seismic objective"
            if opts.f_fixed is not None
            else "no tuning ratio met every wind/seismic objective; the least-violating f is reported"
        )
    point = points[chosen]
    f, xi_c = point.f, point.xi_c
    k_ce = model.mu * f**2 * model.k_se  # eq. 28
    omega_c = f * model.omega_s
    c_ce = 2.0 * xi_c * model.m_ce * omega_c
    f_cp_floor = friction_capacity_eq30(
        m_ce=model.m_ce, omega_c=omega_c, omega_s=model.omega_s, xi_c=xi_c, l_cr=obj.l_cr, xi_c0=opts.xi_c0
    )
    f_cp = 0.5 * f_cp_floor  # per connection, Table 2's convention (I-4)
    k_c = 0.5 * k_ce
    checks = _wind_seismic_checks(point, winds, earthquakes, obj, accel_limit, obj.l_cr, opts.clearance_margin)
    predicted: dict[str, float] = {}
    governing: dict[str, str] = {}
    if winds:
        i = _argmax([r.drift for r in point.wind])
        predicted["wind_drift"], governing["wind_drift"] = point.wind[i].drift, winds[i].name
        i = _argmax([r.accel.peak for r in point.wind])
        predicted["wind_accel"], governing["wind_accel"] = point.wind[i].accel.peak, winds[i].name
        i = _argmax([r.cladding_max for r in point.wind])
        predicted["wind_cladding"], governing["wind_cladding"] = point.wind[i].cladding_max, winds[i].name
        predicted["R_sw"] = point.wind[i].R_sw
    if earthquakes:
        i = _argmax([r.drift for r in point.seismic])
        predicted["seismic_drift"], governing["seismic_drift"] = point.seismic[i].drift, earthquakes[i].name
        i = _argmax([r.cladding_max for r in point.seismic])
        predicted["seismic_cladding"] = point.seismic[i].cladding_max
        governing["seismic_cladding"] = earthquakes[i].name
    # blast: bumper sizing (paper §4.3 last paragraph)
    k_r = opts.k_r_factor * k_c
    nodes: tuple[BlastNodeResponse, ...] = ()
    k_eq = math.nan
    if blasts:
        for doubling in range(opts.k_r_doublings + 1):
            nodes, gov_name, gov_node = _blast_all(
                model, blasts, k_c=k_c, f_cp=f_cp, l_cr=obj.l_cr, l_r=obj.l_r, k_r=k_r
            )
            worst_node = max(nodes, key=lambda r: r.x_r_max)
            ok_bumper = worst_node.x_r_max <= obj.bumper_ratio * obj.l_r
            step += 1
            trail.append(
                IterationStep(
                    step,
                    "blast (k_r)",
                    obj.l_c,
                    obj.l_cr,
                    obj.l_r,
                    xi_scale,
                    f,
                    ok_bumper,
                    f"k_r = {k_r:.4g} N/m^2.65, x_r,max = {worst_node.x_r_max:.4g} m",
                )
            )
            if ok_bumper or doubling == opts.k_r_doublings:
                break
            k_r *= 2.0
        xc = max(nodes, key=lambda r: r.x_c_max)
        xr = max(nodes, key=lambda r: r.x_r_max)
        k_eq = xr.k_eq
        predicted.update(blast_xc_max=xc.x_c_max, blast_xr_max=xr.x_r_max, H_cb=xc.H_cb, H_r1=xr.H_r1, H_r2=xr.H_r2)
        governing["blast"] = f"{gov_name}, node {gov_node + 1}"
        if not xc.collides:
            notes.append("no collision under blast: the bumper is fail-safe only (minimum thickness suffices)")
        checks.append(_check("blast_bumper", xr.x_r_max, obj.bumper_ratio * obj.l_r, "m", governing["blast"]))
        checks.append(_check("blast_spacing", min(xc.x_c_max, obj.l_cr + xr.x_r_max), obj.l_c, "m", governing["blast"]))
        notes.extend(sorted({r.note for r in nodes if r.note}))
    checks.append(_check("l_c_bound", obj.l_c, obj.l_c_max, "m", "geometry"))
    sweep = _sweep_arrays(points, ok)
    return Design(
        building=model.name,
        f=f,
        xi_c=xi_c,
        k_ce=k_ce,
        c_ce=c_ce,
        k_c=k_c,
        F_cp_eq30=f_cp_floor,
        F_cp=f_cp,
        mass_ratio=model.mu,
        m_se=model.m_se,
        k_se=model.k_se,
        m_ce=model.m_ce,
        m_b=model.m_b,
        l_c=obj.l_c,
        l_cr=obj.l_cr,
        l_r=obj.l_r,
        k_r=k_r,
        k_eq=k_eq,
        wind_accel_limit=accel_limit,
        predicted=predicted,
        checks=tuple(checks),
        trail=tuple(trail),
        sweep=sweep,
        objectives=obj,
        options=opts,
        governing=governing,
        blast_nodes=nodes,
        notes=tuple(notes),
    )


def _blast_all(
    model: ReducedModel,
    blasts: Sequence[BlastEvent],
    *,
    k_c: float,
    f_cp: float,
    l_cr: float,
    l_r: float,
    k_r: float,
) -> tuple[tuple[BlastNodeResponse, ...], str, int]:
    """Closed-form response of every node of every blast; returns the governing event's nodes."""
    best: tuple[tuple[BlastNodeResponse, ...], str, int] | None = None
    best_val = -1.0
    default_masses = np.repeat(model.panel_masses / 2.0, 2)
    for e in blasts:
        masses = e.node_masses if e.node_masses is not None else default_masses
        rs = tuple(
            blast_node_response(
                mass=float(masses[j]),
                stiffness=k_c,
                friction=f_cp,
                peak_force=float(e.peak_forces[j]),
                duration=float(e.durations[j]),
                gap=l_cr,
                k_r=k_r,
                l_r=l_r,
                k_se=model.k_se,
                omega_s=model.omega_s,
            )
            for j in range(e.peak_forces.size)
        )
        j = int(np.argmax([max(r.x_r_max, 0.0) * 1e6 + r.x_c_max for r in rs]))
        val = rs[j].x_r_max * 1e6 + rs[j].x_c_max
        if val > best_val:
            best_val, best = val, (rs, e.name, j)
    assert best is not None
    return best


def _sweep_arrays(points: list[_Point], ok: list[bool]) -> Sweep:
    def mx(vals: list[float]) -> float:
        return max(vals) if vals else math.nan

    return Sweep(
        f=np.array([p.f for p in points]),
        xi_c=np.array([p.xi_c for p in points]),
        wind_drift=np.array([mx([r.drift for r in p.wind]) for p in points]),
        wind_accel=np.array([mx([r.accel.peak for r in p.wind]) for p in points]),
        wind_cladding=np.array([mx([r.cladding_max for r in p.wind]) for p in points]),
        seismic_drift=np.array([mx([r.drift for r in p.seismic]) for p in points]),
        seismic_cladding=np.array([mx([r.cladding_max for r in p.seismic]) for p in points]),
        passed=np.array(ok, dtype=bool),
    )


def as_array(name: str, values: ArrayLike) -> FloatArray:
    """Validated 1-D float array (helper for event builders)."""
    return as_float_array(name, values, ndim=1)
