"""Peak responses of the reduced model under wind and earthquake (paper §4, response factors).

The response factors R_s,w, R_a,w, R_c,w (wind) and R_s,s, R_c,s (seismic) of the paper are "the ratio
of the maximum dynamic response to the static response". The papers that define them (Gong et al.
2019a, b) are not available; this module follows REFERENCE §4 (RECONSTRUCTED), random-vibration style:

Wind (loads linearised about the mean, p_i = rho C_d A_i V_i v_i):

- static roof displacement q̄_s = P̄_e/k_se, P̄_e = sum alpha_i P̄_i;
- sigma_q^2 = k_se^-2 ∫ |H_sw|^2 S_pe dOmega with S_pe = sum_il alpha_i alpha_l S_pipl (eq. 21);
- peak = q̄_s + g sigma_q with Davenport's g = sqrt(2 ln nu T) + 0.5772/sqrt(2 ln nu T),
  nu = sqrt(m2/m0)/2pi [Hz], T = 3600 s;
- acceleration sigma_a^2 = m_se^-2 ∫ |lambda^2 H_sw|^2 S_pe dOmega (eq. 26), a_max = g_a sigma_a;
- cladding (eq. 22 with the full load cross-spectrum): q_c = G p/k_se, peak_i = P̄_i/k_ce + g_i sigma_i.

Seismic (one-sided ground-acceleration PSD G):

- sigma_q^2 = (m_se/k_se)^2 ∫ |H_ss|^2 G dOmega (eq. 23), peak = eta sigma_q with the Vanmarcke (1975)
  peak factor (REFERENCE §6 form) evaluated, by default, with the response's own spectral moments:
  mean frequency sqrt(m2/m0) and bandwidth delta = sqrt(1 − m1^2/(m0 m2)) (RECONSTRUCTED choice;
  ``seismic_peak="oscillator"`` uses the structure's omega_s and xi_s in the oscillator formula);
- likewise for each H_cs,i (eq. 24).

Drift ratio = peak roof displacement × max_i (phi_i − phi_{i−1})/h_i (first mode, roof-normalised).

All spectra here are in circular frequency Omega [rad/s]; ``wind_*`` takes a TWO-SIDED load
cross-spectrum S(Omega) given for Omega >= 0 (variance = 2 ∫_0^∞ S dOmega), ``seismic_*`` a ONE-SIDED
ground PSD G(Omega) (variance = ∫_0^∞ G dOmega).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vfcc._validation import as_float_array, float_in_range, positive_array, positive_float
from vfcc.errors import InvalidInputError, ShapeMismatchError

from .transfer import TransferParameters, h_cs, h_ss, h_sw

if TYPE_CHECKING:
    from vfcc.structure import Cladding, ShearBuilding

FloatArray = NDArray[np.float64]
EULER_GAMMA = 0.5772156649015329


@dataclass(frozen=True)
class ReducedModel:
    """First-mode structure plus one lumped cladding per story (paper eqs. 8–10).

    Attributes
    ----------
    phi: (n,) first mode shape normalised to 1 at the roof [-].
    alpha: (n,) panel modal displacements alpha_i [-].
    gamma1, gamma2, gamma_m: modal participation sums [-] (eqs. 21–25).
    m_se [kg], k_se [N/m], xi_s [-]: modal structure (eq. 10).
    m_ce [kg]: cladding modal mass (mean panel mass per story, erratum I-2).
    m_b [kg]: nodal cladding mass for blast (story-1 panel / 2).
    story_heights [m] (n,), floor_elevations [m] (n,), panel_areas [m2] (n,), panel_masses [kg] (n,).
    name: label.
    """

    phi: FloatArray
    alpha: FloatArray
    gamma1: float
    gamma2: float
    gamma_m: float
    m_se: float
    k_se: float
    xi_s: float
    m_ce: float
    m_b: float
    story_heights: FloatArray
    floor_elevations: FloatArray
    panel_areas: FloatArray
    panel_masses: FloatArray
    name: str = "custom"

    def __post_init__(self) -> None:
        for key in ("m_se", "k_se", "m_ce", "m_b", "gamma1", "gamma2", "gamma_m"):
            object.__setattr__(self, key, positive_float(key, getattr(self, key)))
        object.__setattr__(self, "xi_s", float_in_range("xi_s", self.xi_s, 0.0, 1.0, high_inclusive=False))
        phi = as_float_array("phi", self.phi, ndim=1)
        n = phi.size
        arrays = {
            "alpha": as_float_array("alpha", self.alpha, ndim=1),
            "story_heights": positive_array("story_heights", self.story_heights, unit="m"),
            "floor_elevations": positive_array("floor_elevations", self.floor_elevations, unit="m"),
            "panel_areas": positive_array("panel_areas", self.panel_areas, unit="m2"),
            "panel_masses": positive_array("panel_masses", self.panel_masses, unit="kg"),
        }
        for key, arr in arrays.items():
            if arr.size != n:
                raise ShapeMismatchError(key, f"length {arr.size}", f"length {n} (one per story, as phi)")
            arr.setflags(write=False)
            object.__setattr__(self, key, arr)
        phi.setflags(write=False)
        object.__setattr__(self, "phi", phi)

    @classmethod
    def from_structure(cls, building: ShearBuilding, cladding: Cladding, *, name: str | None = None) -> ReducedModel:
        """The reduced model of a shear building with its cladding panels (modal quantities of eqs. 8–10).

        Uses :meth:`vfcc.structure.StructureModel.modal_quantities` (the connection does not enter).
        """
        from vfcc.structure import Connection, StructureModel

        n = building.n_stories
        model = StructureModel(building, cladding, Connection.uniform(2 * n, stiffness=1.0))
        q = model.modal_quantities()
        return cls(
            phi=q.phi,
            alpha=q.alpha,
            gamma1=q.gamma1,
            gamma2=q.gamma2,
            gamma_m=q.gamma_m,
            m_se=q.m_se,
            k_se=q.k_se,
            xi_s=q.xi_s,
            m_ce=q.m_ce,
            m_b=q.m_b,
            story_heights=building.story_heights,
            floor_elevations=building.floor_elevations,
            panel_areas=cladding.panel_areas,
            panel_masses=cladding.panel_masses,
            name=name or building.name,
        )

    @classmethod
    def from_preset(cls, name: str) -> ReducedModel:
        """The reduced model of a building preset (``"sac9"``, ``"sac20"``) with the paper's panels."""
        from vfcc.structure import Cladding, get_preset

        preset = get_preset(name)
        cladding = Cladding.from_facade(preset.building, facade_length=preset.facade_length)
        return cls.from_structure(preset.building, cladding, name=preset.name)

    @property
    def n(self) -> int:
        """Number of stories."""
        return int(self.phi.size)

    @property
    def omega_s(self) -> float:
        """First structural circular frequency sqrt(k_se/m_se) [rad/s] (eq. 25)."""
        return math.sqrt(self.k_se / self.m_se)

    @property
    def mu(self) -> float:
        """Mass ratio m_ce/m_se [-] (eq. 25)."""
        return self.m_ce / self.m_se

    @property
    def drift_shape(self) -> float:
        """max_i (phi_i − phi_{i−1})/h_i [1/m]: drift ratio per unit roof displacement (first mode)."""
        d = np.diff(np.concatenate(([0.0], self.phi))) / self.story_heights
        return float(np.max(np.abs(d)))

    def transfer_parameters(self, *, f: float, xi_c: float) -> TransferParameters:
        """The dimensionless parameters of eqs. 21–26 for tuning ratio f and damping ratio xi_c."""
        return TransferParameters(
            mu=self.mu,
            f=f,
            xi_c=xi_c,
            xi_s=self.xi_s,
            gamma1=self.gamma1,
            gamma2=self.gamma2,
            gamma_m=self.gamma_m,
        )


def design_frequency_grid(omega_s: float, *, max_frequency: float, points: int = 6000) -> FloatArray:
    """Frequency grid [rad/s] dense around the structural and cladding resonances (0 < Omega <= max)."""
    w_s = positive_float("omega_s", omega_s, unit="rad/s")
    w_max = positive_float("max_frequency", max_frequency, unit="rad/s")
    lam_hi = w_max / w_s
    dense = np.linspace(1e-4, min(6.0, lam_hi), points)
    tail = np.geomspace(6.0, lam_hi, points // 4) if lam_hi > 6.0 else np.empty(0)
    return np.unique(np.concatenate((dense, tail))) * w_s


def _moments(omega: FloatArray, psd: FloatArray, scale: float) -> tuple[float, float, float]:
    """One-sided spectral moments m0, m1, m2 of a (possibly two-sided, scale=2) PSD."""
    m0 = scale * float(np.trapezoid(psd, omega))
    m1 = scale * float(np.trapezoid(omega * psd, omega))
    m2 = scale * float(np.trapezoid(omega**2 * psd, omega))
    return m0, m1, m2


def davenport_peak_factor(*, m0: float, m2: float, duration: float = 3600.0) -> float:
    """Davenport (1964) peak factor g = sqrt(2 ln nu T) + 0.5772/sqrt(2 ln nu T) [-].

    nu = sqrt(m2/m0)/2pi [Hz] is the mean up-crossing rate; T the averaging time [s] (3600 s).
    Returns sqrt(2)·... floor of 1 when nu T <= e (very short records).
    """
    if m0 <= 0:
        return 0.0
    nu = math.sqrt(m2 / m0) / (2.0 * math.pi)
    x = 2.0 * math.log(max(nu * duration, math.e))
    return math.sqrt(x) + EULER_GAMMA / math.sqrt(x)


def vanmarcke_peak_factor_moments(*, m0: float, m1: float, m2: float, duration: float = 20.0, p: float = 0.5) -> float:
    """Vanmarcke (1975) peak factor from spectral moments (REFERENCE §6 form) [-].

    eta = sqrt(2 ln{2N [1 − exp(−delta^1.2 sqrt(pi ln 2N))]}), N = (T_s/2pi) Omega̅ (−ln p)^−1,
    Omega̅ = sqrt(m2/m0) [rad/s], delta = sqrt(1 − m1^2/(m0 m2)); T_s the stationary duration [s],
    p the non-exceedance probability. With the moments of a white-noise-driven oscillator this is the
    oscillator formula of :func:`vfcc.hazards.seismic.vanmarcke_peak_factor`.
    """
    if m0 <= 0:
        return 0.0
    w_bar = math.sqrt(m2 / m0)
    delta = math.sqrt(max(0.0, 1.0 - m1**2 / (m0 * m2)))
    two_n = 2.0 * (duration / (2.0 * math.pi)) * w_bar / (-math.log(p))
    if two_n <= 1.0:
        return math.sqrt(2.0)
    arg = two_n * (1.0 - math.exp(-(delta**1.2) * math.sqrt(math.pi * math.log(two_n))))
    return math.sqrt(2.0 * math.log(arg)) if arg > 1.0 else math.sqrt(2.0)


@dataclass(frozen=True)
class PeakEstimate:
    """One predicted peak: mean part [unit], r.m.s. of the fluctuation [unit], peak factor [-], peak."""

    mean: float
    rms: float
    peak_factor: float
    peak: float
    frequency: float  # mean frequency sqrt(m2/m0) of the fluctuation [rad/s]


@dataclass(frozen=True)
class WindResponse:
    """Predicted peak wind responses of the reduced model.

    roof: roof displacement [m]; drift: peak drift ratio [-]; accel: peak roof acceleration [m/s2];
    cladding: per-story peak cladding displacement relative to its floor [m] (n,); cladding_max [m];
    governing_story (0-based) of cladding_max; R_sw, R_aw, R_cw: response factors (peak/static) [-]
    (R_aw is normalised by P̄_e/m_se, R_cw by the static P̄_i/k_ce of the governing story).
    """

    roof: PeakEstimate
    drift: float
    accel: PeakEstimate
    cladding: tuple[PeakEstimate, ...]
    cladding_max: float
    governing_story: int
    R_sw: float
    R_aw: float
    R_cw: float


@dataclass(frozen=True)
class SeismicResponse:
    """Predicted peak seismic responses: roof [m], drift [-], cladding per story [m], factors [-].

    R_ss = peak roof / (m_se sigma_ag/k_se) and R_cs likewise, with sigma_ag the r.m.s. ground
    acceleration (the seismic "static response" is not defined in the paper; RECONSTRUCTED).
    """

    roof: PeakEstimate
    drift: float
    cladding: tuple[PeakEstimate, ...]
    cladding_max: float
    governing_story: int
    R_ss: float
    R_cs: float
    notes: tuple[str, ...] = field(default=())


def _check_f_xi(f: float, xi_c: float) -> None:
    positive_float("f", f)
    float_in_range("xi_c", xi_c, 0.0, 10.0)


@dataclass(frozen=True, eq=False)
class WindProjections:
    """f-independent projections of a load cross-spectrum S (nw, n, n) on the modal vector alpha.

    s_pe = alpha^T S alpha (equivalent-load PSD), s_diag = S_ii, a_s = (alpha^T S)_i, s_a = (S alpha)_i.
    """

    s_pe: FloatArray
    s_diag: FloatArray
    a_s: NDArray[np.complex128]
    s_a: NDArray[np.complex128]


def wind_projections(alpha: ArrayLike, load_cross_spectrum: ArrayLike) -> WindProjections:
    """Precompute :class:`WindProjections` (the costly, f-independent part of :func:`wind_response`)."""
    a = as_float_array("alpha", alpha, ndim=1)
    s = np.asarray(load_cross_spectrum)
    return WindProjections(
        s_pe=np.real(np.einsum("i,wij,j->w", a, s, a)),
        s_diag=np.real(np.einsum("wii->wi", s)),
        a_s=np.einsum("l,wli->wi", a, s).astype(np.complex128),
        s_a=np.einsum("wil,l->wi", s, a).astype(np.complex128),
    )


def wind_response(
    model: ReducedModel,
    *,
    f: float,
    xi_c: float,
    omega: ArrayLike,
    mean_loads: ArrayLike,
    load_cross_spectrum: ArrayLike,
    duration: float = 3600.0,
    projections: WindProjections | None = None,
) -> WindResponse:
    """Peak wind responses (drift, roof acceleration, cladding displacement) of the reduced model.

    Parameters
    ----------
    model: the reduced structure–cladding model.
    f: tuning ratio [-]; xi_c: connection damping ratio [-].
    omega: (nw,) increasing frequencies [rad/s] >= 0 (see :func:`design_frequency_grid`).
    mean_loads: (n,) mean story loads P̄_i [N] (both facades, eq. 38 mean part).
    load_cross_spectrum: (nw, n, n) TWO-SIDED cross-spectral density of the fluctuating story loads
        [N^2 s/rad] at ``omega`` (variance = 2 ∫_0^∞ S dOmega).
    duration: averaging time T of Davenport's peak factor [s] (3600 s).
    projections: :func:`wind_projections` of ``load_cross_spectrum`` (computed when not given; pass
        it to reuse the f-independent part across a sweep).
    """
    _check_f_xi(f, xi_c)
    w = as_float_array("omega", omega, ndim=1)
    if w.size < 3 or np.any(np.diff(w) <= 0) or w[0] < 0:
        raise InvalidInputError("omega", f"array of {w.size}", "at least 3 increasing frequencies >= 0 rad/s")
    pbar = as_float_array("mean_loads", mean_loads, ndim=1)
    s = np.asarray(load_cross_spectrum)
    n = model.n
    if pbar.size != n:
        raise ShapeMismatchError("mean_loads", f"length {pbar.size}", f"length {n} (one per story)")
    if s.shape != (w.size, n, n):
        raise ShapeMismatchError("load_cross_spectrum", f"shape {s.shape}", f"shape {(w.size, n, n)}")
    t = positive_float("duration", duration, unit="s")
    params = model.transfer_parameters(f=f, xi_c=xi_c)
    lam = w / model.omega_s
    alpha = model.alpha
    proj = projections if projections is not None else wind_projections(alpha, s)
    s_pe = proj.s_pe  # equivalent load PSD
    h2 = np.abs(h_sw(params, lam)) ** 2
    psd_q = h2 * s_pe / model.k_se**2
    m0, _m1, m2 = _moments(w, psd_q, 2.0)
    g = davenport_peak_factor(m0=m0, m2=m2, duration=t)
    p_e = float(alpha @ pbar)
    q_bar = p_e / model.k_se
    roof = PeakEstimate(q_bar, math.sqrt(m0), g, q_bar + g * math.sqrt(m0), math.sqrt(m2 / m0) if m0 else 0.0)
    psd_a = lam**4 * h2 * s_pe / model.m_se**2  # eq. 26
    a0, _, a2 = _moments(w, psd_a, 2.0)
    ga = davenport_peak_factor(m0=a0, m2=a2, duration=t)
    accel = PeakEstimate(0.0, math.sqrt(a0), ga, ga * math.sqrt(a0), math.sqrt(a2 / a0) if a0 else 0.0)
    # cladding: G = (I + c alpha alpha^T)/(mu D k_se), c = mu lam^2 H_sw (eq. 22, see
    # wind_cladding_gains); diag(G S G^H) expanded so that the cost is O(n^2) per frequency
    hs = h_sw(params, lam)
    c = (model.mu * lam**2 * hs)[:, None]
    den2 = np.abs(model.mu * (params.f**2 - lam**2 + 2j * params.xi_c * params.f * lam) * model.k_se) ** 2
    psd_c = (
        proj.s_diag
        + np.real(c * alpha * proj.a_s + np.conj(c) * alpha * proj.s_a)
        + np.abs(c) ** 2 * alpha**2 * s_pe[:, None]
    ) / den2[:, None]
    k_ce = model.mu * f**2 * model.k_se  # eq. 28
    clad = []
    for i in range(n):
        c0, _, c2 = _moments(w, psd_c[:, i], 2.0)
        gc = davenport_peak_factor(m0=c0, m2=c2, duration=t)
        mean_i = pbar[i] / k_ce
        clad.append(
            PeakEstimate(mean_i, math.sqrt(c0), gc, abs(mean_i) + gc * math.sqrt(c0), math.sqrt(c2 / c0) if c0 else 0.0)
        )
    peaks = np.array([c.peak for c in clad])
    gov = int(np.argmax(peaks))
    return WindResponse(
        roof=roof,
        drift=roof.peak * model.drift_shape,
        accel=accel,
        cladding=tuple(clad),
        cladding_max=float(peaks[gov]),
        governing_story=gov,
        R_sw=roof.peak / q_bar if q_bar else math.nan,
        R_aw=accel.peak / (p_e / model.m_se) if p_e else math.nan,
        R_cw=float(peaks[gov] / (pbar[gov] / k_ce)) if pbar[gov] else math.nan,
    )


def seismic_response(
    model: ReducedModel,
    *,
    f: float,
    xi_c: float,
    omega: ArrayLike,
    psd: ArrayLike,
    duration: float = 20.0,
    p: float = 0.5,
    seismic_peak: Literal["moments", "oscillator"] = "moments",
) -> SeismicResponse:
    """Peak seismic responses (drift, cladding displacement) of the reduced model.

    Parameters
    ----------
    omega: (nw,) increasing frequencies [rad/s] of ``psd``.
    psd: (nw,) ONE-SIDED ground-acceleration PSD G [(m/s2)^2 s/rad] (e.g. from
        :func:`vfcc.hazards.seismic.spectrum_compatible_psd`); it is interpolated linearly onto a grid
        that resolves the resonances.
    duration: stationary duration T_s [s] of Vanmarcke's peak factor (20 s, as for the PSD).
    p: non-exceedance probability of the peak [-] (0.5: median peak).
    seismic_peak: ``"moments"`` (default) evaluates the peak factor with each response's own spectral
        moments; ``"oscillator"`` uses omega_s and xi_s in the oscillator formula for every response.
    """
    _check_f_xi(f, xi_c)
    w_in = as_float_array("omega", omega, ndim=1)
    g_in = as_float_array("psd", psd, ndim=1)
    if g_in.shape != w_in.shape:
        raise ShapeMismatchError("psd", f"length {g_in.size}", f"length {w_in.size} (same as omega)")
    if np.any(g_in < 0):
        raise InvalidInputError("psd", float(g_in.min()), ">= 0 (a PSD is non-negative)")
    if w_in.size < 3 or np.any(np.diff(w_in) <= 0):
        raise InvalidInputError("omega", f"array of {w_in.size}", "at least 3 increasing frequencies")
    ts = positive_float("duration", duration, unit="s")
    pp = float_in_range("p", p, 0.0, 1.0, low_inclusive=False, high_inclusive=False)
    if seismic_peak not in ("moments", "oscillator"):
        raise InvalidInputError("seismic_peak", seismic_peak, "'moments' or 'oscillator'")
    w = design_frequency_grid(model.omega_s, max_frequency=float(w_in[-1]))
    w = w[w >= w_in[0]]
    g = np.interp(w, w_in, g_in)
    params = model.transfer_parameters(f=f, xi_c=xi_c)
    lam = w / model.omega_s
    scale = model.m_se / model.k_se

    def _peak(psd_r: FloatArray) -> PeakEstimate:
        m0, m1, m2 = _moments(w, psd_r, 1.0)
        if seismic_peak == "moments":
            eta = vanmarcke_peak_factor_moments(m0=m0, m1=m1, m2=m2, duration=ts, p=pp)
        else:
            osc = _oscillator_moments(model.omega_s, max(model.xi_s, 1e-3))
            eta = vanmarcke_peak_factor_moments(m0=osc[0], m1=osc[1], m2=osc[2], duration=ts, p=pp)
        return PeakEstimate(0.0, math.sqrt(m0), eta, eta * math.sqrt(m0), math.sqrt(m2 / m0) if m0 else 0.0)

    roof = _peak(np.abs(h_ss(params, lam)) ** 2 * g * scale**2)
    hc = h_cs(params, lam, alpha=model.alpha)
    clad = tuple(_peak(np.abs(hc[:, i]) ** 2 * g * scale**2) for i in range(model.n))
    peaks = np.array([c.peak for c in clad])
    gov = int(np.argmax(peaks))
    sigma_ag = math.sqrt(float(np.trapezoid(g_in, w_in)))
    static = scale * sigma_ag
    return SeismicResponse(
        roof=roof,
        drift=roof.peak * model.drift_shape,
        cladding=clad,
        cladding_max=float(peaks[gov]),
        governing_story=gov,
        R_ss=roof.peak / static if static else math.nan,
        R_cs=float(peaks[gov]) / static if static else math.nan,
    )


def _oscillator_moments(omega: float, xi: float) -> tuple[float, float, float]:
    """Spectral moments (up to a common factor) of a white-noise-driven SDOF's displacement."""
    w = np.linspace(1e-4, 20 * omega, 200_001)
    h2 = 1.0 / ((omega**2 - w**2) ** 2 + (2 * xi * omega * w) ** 2)
    return _moments(w, h2, 1.0)
