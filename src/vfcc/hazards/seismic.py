"""Seismic hazard: ASCE 7-16 design spectrum, spectrum-compatible PSD and synthetic ground motions.

Paper sections 4.1 and 5.2.1; formulas in REFERENCE.md section 6.

- :class:`DesignSpectrum` — the ASCE 7-16 two-parameter design spectrum (S_DS, S_D1, T_L).
- :func:`vanmarcke_peak_factor` — the peak factor eta(omega) of Vanmarcke (1975) in the form used by
  Cacciola, Colajanni & Muscolino (2004) (PUBLISHED).
- :func:`spectrum_compatible_psd` — the one-sided PSD G(omega) [(m/s2)^2 s/rad] from the Cacciola
  recursion, refined by the iterative correction of Giaralis & Spanos (2010) (the paper's "updated
  G_new", §5.2.1).
- :func:`psd_response_spectrum` — the 5 %-damped pseudo-acceleration spectrum implied by a PSD
  (random-vibration route), used for the compatibility check.
- :func:`synthetic_ground_motion` — seeded, enveloped, spectrum-compatible acceleration histories.

Units: accelerations in m/s² inside; the design spectrum's parameters are in g (as ASCE 7 gives them)
and :meth:`DesignSpectrum.sa` returns g; :meth:`DesignSpectrum.sa_si` returns m/s².
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from vfcc import G  # standard gravity [m/s²], one definition for every g ↔ m/s² conversion
from vfcc._validation import (
    FloatArray,
    as_float_array,
    float_in_range,
    positive_array,
    positive_float,
)
from vfcc.errors import InvalidInputError

if TYPE_CHECKING:
    from vfcc.hazards.records import GroundMotion

__all__ = [
    "PAPER_DESIGN_SPECTRUM",
    "DesignSpectrum",
    "Envelope",
    "G",
    "default_psd_frequencies",
    "psd_response_spectrum",
    "scale_factor_to_spectrum",
    "spectrum_compatible_psd",
    "synthetic_ground_motion",
    "vanmarcke_peak_factor",
]



@dataclass(frozen=True)
class DesignSpectrum:
    """ASCE 7-16 design response spectrum (5 % damping), section 11.4.6.

    Parameters
    ----------
    sds:
        Design spectral acceleration at short periods S_DS [g] (PAPER §5.2.1: 0.667 g).
    sd1:
        Design spectral acceleration at 1 s S_D1 [g] (PAPER §5.2.1: 0.267 g).
    tl:
        Long-period transition period T_L [s]. ASSUMED 8 s (the paper does not give it).

    Sa(T) = S_DS (0.4 + 0.6 T/T_0) for T < T_0; S_DS for T_0 ≤ T ≤ T_S; S_D1/T for T_S < T ≤ T_L;
    S_D1 T_L / T² beyond, with T_S = S_D1/S_DS and T_0 = 0.2 T_S.
    """

    sds: float = 0.667
    sd1: float = 0.267
    tl: float = 8.0

    def __post_init__(self) -> None:
        positive_float("sds", self.sds, unit="g")
        positive_float("sd1", self.sd1, unit="g")
        positive_float("tl", self.tl, unit="s")
        if self.tl <= self.ts:
            raise InvalidInputError("tl", self.tl, f"> T_S = S_D1/S_DS = {self.ts:.4g} s")

    @property
    def ts(self) -> float:
        """T_S = S_D1/S_DS [s]."""
        return self.sd1 / self.sds

    @property
    def t0(self) -> float:
        """T_0 = 0.2 S_D1/S_DS [s]."""
        return 0.2 * self.sd1 / self.sds

    def sa(self, periods: ArrayLike) -> FloatArray:
        """Design spectral acceleration Sa(T) [g] at ``periods`` [s] (T ≥ 0; T = 0 gives 0.4 S_DS)."""
        t = as_float_array("periods", periods)
        if np.any(t < 0):
            raise InvalidInputError("periods", float(t[t < 0].ravel()[0]), ">= 0 s")
        out = np.empty_like(t)
        t_safe = np.where(t > 0, t, 1.0)
        out = np.where(t < self.t0, self.sds * (0.4 + 0.6 * t / self.t0), self.sds)
        out = np.where(t > self.ts, self.sd1 / t_safe, out)
        out = np.where(t > self.tl, self.sd1 * self.tl / t_safe**2, out)
        return np.asarray(out, dtype=np.float64)

    def sa_si(self, periods: ArrayLike) -> FloatArray:
        """Design spectral acceleration Sa(T) [m/s²] at ``periods`` [s]."""
        return self.sa(periods) * G

    def sa_at_omega(self, omega: ArrayLike) -> FloatArray:
        """Design spectral acceleration [m/s²] at circular frequencies ``omega`` [rad/s] (> 0)."""
        w = positive_array("omega", np.atleast_1d(np.asarray(omega, dtype=float)).ravel(), unit="rad/s")
        return self.sa_si(2.0 * np.pi / w)


PAPER_DESIGN_SPECTRUM = DesignSpectrum()
"""The paper's spectrum: S_DS = 0.667 g, S_D1 = 0.267 g (PAPER §5.2.1), T_L = 8 s (ASSUMED)."""


def _bandwidth_delta(damping: float) -> float:
    """Vanmarcke's spectral bandwidth factor of a white-noise-driven oscillator [-]."""
    xi = damping
    s = math.sqrt(1.0 - xi * xi)
    return math.sqrt(1.0 - (1.0 / (1.0 - xi * xi)) * (1.0 - (2.0 / math.pi) * math.atan(xi / s)) ** 2)


def vanmarcke_peak_factor(
    omega: ArrayLike, damping: float = 0.05, duration: float = 20.0, p: float = 0.5
) -> FloatArray:
    """Peak factor eta(omega) [-] of a damped oscillator's stationary response (Vanmarcke 1975).

    eta = sqrt(2 ln{2N [1 − exp(−delta^1.2 sqrt(pi ln 2N))]}), N = (T_s/2pi) omega (−ln p)^−1,
    delta = sqrt(1 − (1−xi²)^−1 (1 − (2/pi) atan(xi/sqrt(1−xi²)))²)  (PUBLISHED, Cacciola et al. 2004).

    Parameters
    ----------
    omega:
        Oscillator circular frequency [rad/s] (> 0).
    damping:
        Oscillator damping ratio xi [-] (0 < xi < 1), 0.05 for design spectra.
    duration:
        Duration T_s of the stationary strong-motion phase [s]; 20 s (PUBLISHED default of the method).
    p:
        Non-exceedance probability of the peak [-] (0 < p < 1); 0.5 gives the median peak.

    Returns
    -------
    ndarray
        eta at each omega. Where the logarithm's argument is ≤ 1 (very low frequencies, for the
        defaults below about 0.36 rad/s) the peak factor is undefined and NaN is returned.
    """
    w = positive_array("omega", np.atleast_1d(np.asarray(omega, dtype=float)).ravel(), unit="rad/s")
    xi = float_in_range("damping", damping, 0.0, 1.0, low_inclusive=False, high_inclusive=False)
    ts = positive_float("duration", duration, unit="s")
    pp = float_in_range("p", p, 0.0, 1.0, low_inclusive=False, high_inclusive=False)
    delta = _bandwidth_delta(xi)
    two_n = 2.0 * (ts / (2.0 * np.pi)) * w / (-math.log(pp))
    out = np.full_like(w, np.nan)
    ok = two_n > 1.0
    ln2n = np.log(two_n[ok])
    arg = two_n[ok] * (1.0 - np.exp(-(delta**1.2) * np.sqrt(np.pi * ln2n)))
    good = arg > 1.0
    vals = np.full(arg.shape, np.nan)
    vals[good] = np.sqrt(2.0 * np.log(arg[good]))
    out[ok] = vals
    return out


def default_psd_frequencies(*, max_frequency: float = 100.0, step: float = 0.05) -> FloatArray:
    """Default uniform frequency grid of the spectrum-compatible PSD [rad/s]: step, 2 step, … ≤ max.

    ASSUMED: 0.05 rad/s spacing up to 100 rad/s (≈ 16 Hz, periods down to 0.063 s).
    """
    mx = positive_float("max_frequency", max_frequency, unit="rad/s")
    dw = positive_float("step", step, unit="rad/s")
    n = math.floor(mx / dw + 1e-9)
    if n < 10:
        raise InvalidInputError("step", dw, f"<= max_frequency/10 = {mx / 10:.4g} rad/s")
    return dw * np.arange(1, n + 1, dtype=np.float64)


def _check_grid(omega: ArrayLike) -> tuple[FloatArray, float]:
    w = positive_array("omega", omega, unit="rad/s")
    if w.size < 10:
        raise InvalidInputError("omega", f"{w.size} frequencies", "at least 10 uniformly spaced frequencies")
    d = np.diff(w)
    dw = float(d.mean())
    if np.any(d <= 0) or np.max(np.abs(d - dw)) > 1e-6 * dw + 1e-12:
        raise InvalidInputError("omega", "non-uniform grid", "a strictly increasing, uniformly spaced grid")
    return w, dw


def _oscillator_variance_factor(
    omega_grid: FloatArray, g_vals: FloatArray, w_osc: FloatArray, damping: float
) -> FloatArray:
    """∫ G(w) |H(w; w_j)|² dw [m²] for each oscillator frequency w_j, |H|² = 1/((w_j²−w²)²+(2xi w_j w)²).

    G is interpolated linearly (zero outside the grid) onto a grid fine enough to resolve the
    half-power band xi w_j of the lowest oscillator, then integrated by the trapezoid rule (compiled:
    :func:`vfcc.hazards._kernels.oscillator_variance_nb`).
    """
    from vfcc.hazards import _kernels

    w0, w1 = float(omega_grid[0]), float(omega_grid[-1])
    dw = float(omega_grid[1] - omega_grid[0])
    h = min(dw, 0.25 * damping * float(np.min(w_osc)))
    n_fine = math.ceil((w1 - w0) / h) + 1
    wf = np.linspace(w0, w1, n_fine)
    gf = np.interp(wf, omega_grid, g_vals)
    weights = np.full(n_fine, wf[1] - wf[0])
    weights[0] *= 0.5
    weights[-1] *= 0.5
    gw = gf * weights
    return _kernels.oscillator_variance_nb(wf, gw, np.ascontiguousarray(w_osc, dtype=np.float64), float(damping))


def psd_response_spectrum(
    omega: ArrayLike,
    psd: ArrayLike,
    periods: ArrayLike,
    damping: float = 0.05,
    duration: float = 20.0,
    p: float = 0.5,
) -> FloatArray:
    """Pseudo-acceleration spectrum [m/s²] implied by a one-sided ground-acceleration PSD.

    Sa(T) = eta(w) w² sigma_u(w), w = 2pi/T, sigma_u² = ∫ G(Ω) |H(Ω; w)|² dΩ, with the peak factor
    :func:`vanmarcke_peak_factor`. The integral is evaluated on a refined grid (G interpolated
    linearly), independently of the recursion that builds the PSD.

    Parameters
    ----------
    omega:
        Uniform frequency grid [rad/s] of the PSD.
    psd:
        One-sided PSD G(omega) [(m/s²)² s/rad].
    periods:
        Oscillator periods [s] (> 0).
    damping, duration, p:
        Oscillator damping [-], strong-motion duration [s] and non-exceedance probability [-] of the
        peak factor.
    """
    w, _ = _check_grid(omega)
    g_vals = as_float_array("psd", psd, ndim=1)
    if g_vals.shape != w.shape:
        raise InvalidInputError("psd", f"length {g_vals.size}", f"the length of omega ({w.size})")
    if np.any(g_vals < 0):
        raise InvalidInputError("psd", float(g_vals.min()), ">= 0 (a PSD is non-negative)")
    t = positive_array("periods", np.atleast_1d(np.asarray(periods, dtype=float)).ravel(), unit="s")
    xi = float_in_range("damping", damping, 0.0, 1.0, low_inclusive=False, high_inclusive=False)
    wj = 2.0 * np.pi / t
    eta = vanmarcke_peak_factor(wj, damping=xi, duration=duration, p=p)
    var = _oscillator_variance_factor(w, g_vals, wj, xi)
    return np.asarray(eta * wj**2 * np.sqrt(var), dtype=np.float64)


def spectrum_compatible_psd(
    spectrum: DesignSpectrum,
    omega: ArrayLike | None = None,
    *,
    damping: float = 0.05,
    duration: float = 20.0,
    p: float = 0.5,
    iterations: int = 5,
    lowest_frequency: float = 0.36,
) -> tuple[FloatArray, FloatArray]:
    """One-sided ground-acceleration PSD compatible with a design spectrum (REFERENCE §6).

    Step 1 (Cacciola, Colajanni & Muscolino 2004, PUBLISHED): G(w_i) = 0 for w_i ≤ w_0, else

        G(w_i) = 4 xi / (w_i pi − 4 xi w_{i−1}) · [Sa(w_i)²/eta(w_i)² − dw Σ_{k<i} G(w_k)]

    (negative values clipped to 0). Step 2 (Giaralis & Spanos 2010, PUBLISHED): ``iterations`` passes of
    G ← G (Sa_target/Sa_G)², with Sa_G from :func:`psd_response_spectrum` — the paper's "updated
    discrete design spectrum compatible PSDF G_new" (§5.2.1).

    Parameters
    ----------
    spectrum:
        Target design spectrum (values in g; converted to m/s² here).
    omega:
        Uniform frequency grid [rad/s]; default :func:`default_psd_frequencies` (0.05 … 100 rad/s).
    damping:
        Damping ratio of the spectrum [-] (0.05).
    duration:
        Strong-motion duration T_s [s] of the peak factor; 20 s (PUBLISHED default).
    p:
        Non-exceedance probability of the peak factor [-]; 0.5.
    iterations:
        Number of correction passes (≥ 0); five bring the mismatch below about 1 %.
    lowest_frequency:
        w_0 [rad/s] below which G = 0 (≈ 0.36 rad/s, where the peak factor ceases to exist).

    Returns
    -------
    (omega, G):
        omega [rad/s] and the ONE-SIDED PSD G [(m/s²)² s/rad] (variance = ∫_0^∞ G dw).
    """
    if not isinstance(spectrum, DesignSpectrum):
        raise InvalidInputError("spectrum", type(spectrum).__name__, "a DesignSpectrum")
    w, dw = _check_grid(default_psd_frequencies() if omega is None else omega)
    xi = float_in_range("damping", damping, 0.0, 1.0, low_inclusive=False, high_inclusive=False)
    w_low = positive_float("lowest_frequency", lowest_frequency, unit="rad/s", allow_zero=True)
    if isinstance(iterations, bool) or not isinstance(iterations, int | np.integer) or iterations < 0:
        raise InvalidInputError("iterations", iterations, "an integer >= 0")
    eta = vanmarcke_peak_factor(w, damping=xi, duration=duration, p=p)
    sa = spectrum.sa_at_omega(w)
    active = (w > w_low) & np.isfinite(eta) & (eta > 0.1)
    g_vals = np.zeros_like(w)
    cumulative = 0.0
    for i in range(w.size):  # eq. of Cacciola et al. (2004): sequential by construction
        if active[i]:
            w_prev = w[i - 1] if i > 0 else 0.0
            factor = 4.0 * xi / (w[i] * np.pi - 4.0 * xi * w_prev)
            value = factor * (sa[i] ** 2 / eta[i] ** 2 - dw * cumulative)
            g_vals[i] = max(value, 0.0)
        cumulative += g_vals[i]
    # Giaralis & Spanos (2010) iterative correction, evaluated on a log-spaced set of periods
    t_lo = 2.0 * np.pi / w[-1]
    t_hi = 2.0 * np.pi / max(w_low, w[0]) if w_low > 0 else 2.0 * np.pi / w[0]
    w_check = 2.0 * np.pi / np.geomspace(t_lo, t_hi, 240)
    w_check = w_check[(w_check >= w[0]) & (w_check <= w[-1])]
    ok = np.isfinite(vanmarcke_peak_factor(w_check, damping=xi, duration=duration, p=p))
    w_check = np.sort(w_check[ok])
    target = spectrum.sa_at_omega(w_check)
    for _ in range(iterations):
        implied = psd_response_spectrum(w, g_vals, 2.0 * np.pi / w_check, damping=xi, duration=duration, p=p)
        ratio = np.where(implied > 0, (target / np.where(implied > 0, implied, 1.0)) ** 2, 1.0)
        g_vals = g_vals * np.interp(w, w_check, ratio)
    g_vals[~active] = 0.0
    return w, g_vals


@dataclass(frozen=True)
class Envelope:
    """Trapezoidal amplitude envelope of Jennings, Housner & Tsai (1968) (PUBLISHED form).

    e(t) = (t/rise)² for t < rise; 1 up to rise + strong_duration; exp(−decay_rate (t − t_2)) beyond.

    Parameters
    ----------
    rise:
        Build-up time [s]. ASSUMED 2 s.
    strong_duration:
        Duration of the stationary strong phase [s]. ASSUMED 20 s (= T_s of the peak factor).
    decay_rate:
        Exponential decay rate of the coda [1/s]. ASSUMED 0.5 /s.
    """

    rise: float = 2.0
    strong_duration: float = 20.0
    decay_rate: float = 0.5

    def __post_init__(self) -> None:
        positive_float("rise", self.rise, unit="s", allow_zero=True)
        positive_float("strong_duration", self.strong_duration, unit="s")
        positive_float("decay_rate", self.decay_rate, unit="1/s")

    def __call__(self, time: ArrayLike) -> FloatArray:
        """Envelope value [-] at ``time`` [s]."""
        t = as_float_array("time", time)
        t2 = self.rise + self.strong_duration
        rise = np.clip(t / self.rise, 0.0, 1.0) ** 2 if self.rise > 0 else np.ones_like(t)
        decay = np.exp(-self.decay_rate * np.clip(t - t2, 0.0, None))
        return np.asarray(rise * decay, dtype=np.float64)


def synthetic_ground_motion(
    spectrum: DesignSpectrum,
    *,
    duration: float,
    dt: float,
    seed: int | np.random.SeedSequence | None = None,
    rng: np.random.Generator | None = None,
    envelope: Envelope | None = None,
    damping: float = 0.05,
    match_iterations: int = 6,
    match_periods: ArrayLike | None = None,
    psd: tuple[ArrayLike, ArrayLike] | None = None,
    name: str = "synthetic",
) -> GroundMotion:
    """A seeded, enveloped, spectrum-compatible synthetic acceleration history.

    1. A stationary Gaussian history is drawn from the spectrum-compatible one-sided PSD G
       (:func:`spectrum_compatible_psd`) by spectral representation, a(t) = Σ sqrt(2 G(w_k) dw)
       cos(w_k t + phi_k) with iid uniform phases (FFT, frequency grid 2pi/(4 × duration)).
    2. It is multiplied by the envelope e(t) (:class:`Envelope`).
    3. ``match_iterations`` passes of frequency-domain spectral matching (Fourier amplitudes scaled by
       Sa_target/Sa at the corresponding period, the SIMQKE approach, PUBLISHED) bring the motion's own
       5 % spectrum close to the target over ``match_periods`` (default 0.05–10 s); 0 skips matching.

    Parameters
    ----------
    spectrum:
        Target design spectrum.
    duration, dt:
        Record length [s] and time step [s] (dt ≤ 0.02 s recommended).
    seed, rng:
        Explicit seed (int or SeedSequence) or numpy Generator — exactly one of them.
    envelope:
        Amplitude envelope; default :class:`Envelope` ().
    damping:
        Damping ratio of the target spectrum [-].
    match_iterations:
        Number of spectral-matching passes (≥ 0).
    match_periods:
        Periods [s] at which the motion is matched.
    psd:
        Precomputed ``(omega [rad/s], G)`` to avoid recomputing the PSD for many motions.
    name:
        Name of the returned motion.

    Returns
    -------
    GroundMotion
        ``source="synthetic"``, acceleration [m/s²].
    """
    from vfcc.hazards.records import GroundMotion
    from vfcc.hazards.spectra import response_spectrum

    if not isinstance(spectrum, DesignSpectrum):
        raise InvalidInputError("spectrum", type(spectrum).__name__, "a DesignSpectrum")
    dur = positive_float("duration", duration, unit="s")
    step = positive_float("dt", dt, unit="s")
    if step > 0.05:
        raise InvalidInputError("dt", step, "<= 0.05 s (the PSD extends to 100 rad/s)")
    nt = round(dur / step) + 1
    if nt < 16:
        raise InvalidInputError("duration", dur, f">= 15 dt = {15 * step:.4g} s")
    generator = _make_rng(seed, rng)
    env = Envelope() if envelope is None else envelope
    if (
        isinstance(match_iterations, bool)
        or not isinstance(match_iterations, int | np.integer)
        or match_iterations < 0
    ):
        raise InvalidInputError("match_iterations", match_iterations, "an integer >= 0")
    if psd is None:
        w_psd, g_psd = spectrum_compatible_psd(spectrum, damping=damping)
    else:
        w_psd = as_float_array("psd[0]", psd[0], ndim=1)
        g_psd = as_float_array("psd[1]", psd[1], ndim=1)
    n_fft = 1 << math.ceil(math.log2(4 * nt))
    freqs = np.fft.rfftfreq(n_fft, d=step) * 2.0 * np.pi  # rad/s
    dw = freqs[1] - freqs[0]
    g_fft = np.interp(freqs, w_psd, g_psd, left=0.0, right=0.0)
    amp = np.sqrt(2.0 * g_fft * dw)
    phases = generator.uniform(0.0, 2.0 * np.pi, size=freqs.size)
    coeffs = 0.5 * n_fft * amp * np.exp(1j * phases)
    coeffs[0] = 0.0
    stationary = np.fft.irfft(coeffs, n=n_fft)[:nt]
    time = step * np.arange(nt)
    acc = stationary * env(time)
    periods = (
        np.geomspace(0.05, 10.0, 60)
        if match_periods is None
        else positive_array("match_periods", match_periods, unit="s")
    )
    periods = np.sort(periods)
    target = spectrum.sa_si(periods)
    for _ in range(int(match_iterations)):
        sa = response_spectrum(acc, dt=step, periods=periods, damping=damping)
        ratio = target / np.maximum(sa, 1e-12)
        spec = np.fft.rfft(acc, n=n_fft)
        f_osc = 2.0 * np.pi / periods[::-1]
        r = np.interp(freqs, f_osc, ratio[::-1], left=1.0, right=1.0)
        acc = np.fft.irfft(spec * r, n=n_fft)[:nt] * np.where(env(time) > 0, 1.0, 0.0)
    return GroundMotion(acceleration=acc, dt=step, name=name, source="synthetic")


def _make_rng(
    seed: int | np.random.SeedSequence | None, rng: np.random.Generator | None
) -> np.random.Generator:
    """A numpy Generator from exactly one of ``seed`` / ``rng`` (never the global RNG)."""
    if rng is not None and seed is not None:
        raise InvalidInputError("seed", seed, "either seed or rng, not both")
    if rng is not None:
        if not isinstance(rng, np.random.Generator):
            raise InvalidInputError("rng", type(rng).__name__, "a numpy.random.Generator")
        return rng
    if seed is None:
        raise InvalidInputError(
            "seed",
            None,
            "an int, a numpy SeedSequence, or pass rng=Generator",
            hint="vfcc never draws from the global random state",
        )
    if isinstance(seed, np.random.SeedSequence):
        return np.random.default_rng(seed)
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or int(seed) < 0:
        raise InvalidInputError("seed", seed, "a non-negative integer or a SeedSequence")
    return np.random.default_rng(int(seed))


def scale_factor_to_spectrum(
    motion: GroundMotion,
    spectrum: DesignSpectrum,
    period: float | ArrayLike,
    damping: float = 0.05,
) -> float | FloatArray:
    """Scale factor SF = Sa_design(T1) / PSA_record(T1) [-] (PAPER §5.1.4.3: scaling at T1, 5 %).

    Parameters
    ----------
    motion:
        The (unscaled) motion.
    spectrum:
        Target design spectrum.
    period:
        Period(s) T1 [s]; a scalar gives a float, an array gives an array.
    damping:
        Damping ratio of both spectra [-].
    """
    from vfcc.hazards.records import GroundMotion
    from vfcc.hazards.spectra import response_spectrum

    if not isinstance(motion, GroundMotion):
        raise InvalidInputError("motion", type(motion).__name__, "a GroundMotion")
    scalar = np.ndim(period) == 0
    t = positive_array("period", np.atleast_1d(np.asarray(period, dtype=float)).ravel(), unit="s")
    psa = response_spectrum(motion.acceleration, motion.dt, t, damping)
    if np.any(psa <= 0):
        raise InvalidInputError("motion", motion.name, "a record with non-zero response at the period")
    sf = spectrum.sa_si(t) / psa
    return float(sf[0]) if scalar else sf
