"""Wind hazard: mean profile, turbulence spectra, coherence, Deodatis simulation, drag loads.

Paper §5.1.4.2 and §5.2.1; formulas in REFERENCE.md section 5. The paper's spectrum and coherence come
from "Li et al. (2011)", which could not be found (searched for this module; not available here), so the
models below are PUBLISHED stand-ins, selected by name on :class:`WindSite`:

- spectra (``spectrum``): ``"kaimal"`` (default; Kaimal et al. 1972), ``"simiu"`` (the Kaimal shape
  normalised to the variance beta v*², Simiu & Scanlan 1996 §2.3), ``"davenport"`` (Davenport 1961),
  ``"harris"`` (Harris 1968), ``"von_karman"`` (with the EN 1991-1-4 Annex B length scale) and
  ``"asce7"`` (ASCE 7-16 §26.11: the along-wind spectrum, length scale and turbulence intensity of its
  flexible-building gust factor, Exposure B = suburban);
- coherence (``coherence_model``): ``"davenport"`` exp(−C_z n Δz/V̄) with C_z = ``coherence_decay``
  (default 10), ``"iec"`` (IEC 61400-1 Ed. 3 exponential model, with a low-frequency decay) or
  ``"krenk"`` (Krenk 1996, isotropic-turbulence model with the integral length scale);
  the vertical decay (``coherence_decay``, over the height) and the horizontal decay over the facade
  width (``lateral_decay``, ``facade_width``) are separate;
- gust-to-mean conversions: :data:`GUST_TO_MEAN` (``"hourly"`` 1.52, ``"ten_minute"`` 1.43, ``"none"``).

Default (Kaimal spectrum, Davenport coherence with C_z = 10, full coherence over the facade width, 3-s gust
converted to the hourly mean): Simiu & Scanlan (1996, §2.3), the source of the paper's own suburban
terrain values (z* = 0.3 m, beta = 5.25) and drag coefficients, recommend the Kaimal-type spectrum and
C_z ≈ 10 (C_y ≈ 16) for the along-wind response of tall buildings; ASCE 7-16 (the paper's hazard
standard), whose flexible-building gust factor uses η_h = 4.6 n h/V̄ for the height, implies the same
exponential coherence with C_z = 9.2. The paper lumps both facades into one panel per floor (full lateral
coherence). Krenk's model is not the default: it was derived for isotropic turbulence and calibrated on
bridge and wind-turbine (horizontal, low-height) separations; the tall-building references above use
Davenport's form for vertical separations in suburban terrain. The alternatives are shown in the report's
sensitivity section (:mod:`vfcc.study.sensitivity`).

Conventions:

- Heights z [m] are floor elevations above ground (``ShearBuilding.floor_elevations``); areas A_i [m²]
  are the facade areas lumped on each floor (the paper: A_i = L h_i, both facades as one panel).
- Spectra are TWO-SIDED in circular frequency Ω [rad/s]: the variance is ∫_{−∞}^{∞} S(Ω) dΩ
  = 2 ∫_0^∞ S(Ω) dΩ. (One-sided in Hz: S_1(n) = 4π S(Ω = 2πn).)
- The simulated fluctuations v_i(t) [m/s] are zero-mean; the loads of eq. 38 add the mean speed V_i.
"""

from __future__ import annotations

import math
import threading
from collections import OrderedDict
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from vfcc._validation import FloatArray, as_float_array, positive_array, positive_float, same_length
from vfcc.errors import InvalidInputError
from vfcc.hazards.seismic import _make_rng

__all__ = [
    "COHERENCE_DECAYS",
    "COHERENCE_MODELS",
    "GUST_TO_MEAN",
    "SPECTRA",
    "WindField",
    "WindLoadHistory",
    "WindSite",
    "coherence",
    "coherence_distance",
    "lateral_admittance",
    "mean_wind_loads",
    "mean_wind_speed",
    "one_sided_wind_psd",
    "shear_velocity",
    "simulate_wind_field",
    "turbulence_length_scale",
    "turbulence_variance",
    "wind_cross_spectral_matrix",
    "wind_floor_loads",
    "wind_load_components",
    "wind_load_cross_spectrum",
    "wind_load_cross_spectrum_products",
    "wind_speed_psd",
    "wind_speed_variance",
]

SpectrumScaling = Literal["none", "beta"]
SpectrumName = Literal["kaimal", "simiu", "davenport", "harris", "von_karman", "asce7"]
CoherenceName = Literal["davenport", "iec", "krenk"]

#: The spectra of :func:`wind_speed_psd`.
SPECTRA: tuple[str, ...] = ("kaimal", "simiu", "davenport", "harris", "von_karman", "asce7")
#: The coherence models of :func:`coherence`.
COHERENCE_MODELS: tuple[str, ...] = ("davenport", "iec", "krenk")
#: Named conversions V_3s / V_mean of the design gust (Durst curve, ASCE 7-16 commentary Fig. C26.5-1).
GUST_TO_MEAN: dict[str, float] = {"hourly": 1.52, "ten_minute": 1.43, "none": 1.0}
#: PUBLISHED decay coefficients C_z of Davenport's coherence: Simiu & Scanlan (1996) design value, the
#: value implied by ASCE 7-16's η_h = 4.6 n h/V̄, and the ends of the range measured on tall structures.
COHERENCE_DECAYS: dict[str, float] = {"simiu_scanlan": 10.0, "asce7": 9.2, "low": 7.0, "high": 20.0}

# ASCE 7-16 Table 26.11-1, Exposure B (suburban): turbulence intensity factor c, integral length scale l [m]
# at 10 m and its exponent ε̄ (PUBLISHED; 320 ft = 97.54 m, heights referred to 33 ft ≈ 10 m).
_ASCE7_EXPOSURE_B = {"c": 0.30, "l": 97.54, "epsilon": 1.0 / 3.0}
# EN 1991-1-4 Annex B: L(z) = L_t (z/z_t)^α, α = 0.67 + 0.05 ln z0 (PUBLISHED).
_EN_LENGTH = {"L_t": 300.0, "z_t": 200.0}
# IEC 61400-1 Ed. 3 coherence: exp(−a sqrt((n r/V)² + (b r/L_c)²)), L_c = 8.1 Λ1, Λ1 = 42 m above 60 m.
_IEC_COHERENCE = {"a": 12.0, "b": 0.12, "L_c": 8.1 * 42.0}


@dataclass(frozen=True)
class WindSite:
    """Design wind and terrain of a site (PAPER §5.2.1 unless tagged).

    Parameters
    ----------
    gust_speed:
        Design 3-s gust speed V_0 at the reference height [m/s] (PAPER: 33 m/s, Q = 50 yr).
    reference_height:
        Height of V_0 [m] (10 m).
    roughness_length:
        Roughness length z* of the site [m] (PAPER: suburban, 0.3 m).
    reference_roughness:
        Roughness length z*0 of the reference (open) terrain of V_0 [m]. ASSUMED 0.05 m.
    shear_velocity_ratio:
        v*/v*0 [-] (PAPER: 1.15).
    beta:
        Friction-velocity variance factor beta = sigma_v²/v*² [-] (PAPER: 5.25); only used when
        ``spectrum_scaling="beta"``.
    gust_to_mean:
        Conversion V_3s / V_mean of the reference speed [-]. ASSUMED 1.52 (hourly mean, Durst curve);
        1.43 gives a 10-min mean; 1.0 uses the gust speed as the mean speed (no conversion). The paper
        does not say; only a conversion reproduces its design values (REFERENCE §5).
    air_density:
        rho [kg/m³] (PAPER: 1.225).
    coherence_decay:
        Davenport decay coefficient C_z [-]. ASSUMED 10 (PUBLISHED typical value).
    spectrum_scaling:
        ``"none"``: the Kaimal spectrum as published (variance 6 v*²); ``"beta"``: scaled by beta/6 so
        that the variance is beta v*² (ASSUMED option; the same as ``spectrum="simiu"``).
    spectrum:
        Turbulence spectrum, one of :data:`SPECTRA` (default ``"kaimal"``, see the module notes).
    coherence_model:
        ``"davenport"`` (default, vertical decay ``coherence_decay``), ``"iec"`` (IEC 61400-1) or
        ``"krenk"`` (Krenk 1996, with the length scale of :func:`turbulence_length_scale`); see
        :func:`coherence`.
    lateral_decay:
        Davenport decay C_y across the facade width [-]; 0 (default) = full lateral coherence (the paper's
        one panel per floor). PUBLISHED values: 16 (Simiu & Scanlan 1996), 9.2 (ASCE 7-16 η_B = 4.6 n B/V̄).
    facade_width:
        Facade width B over which the lateral decay averages the gusts [m] (needed when lateral_decay > 0).
    """

    gust_speed: float = 33.0
    reference_height: float = 10.0
    roughness_length: float = 0.3
    reference_roughness: float = 0.05
    shear_velocity_ratio: float = 1.15
    beta: float = 5.25
    gust_to_mean: float = 1.52
    air_density: float = 1.225
    coherence_decay: float = 10.0
    spectrum_scaling: SpectrumScaling = "none"
    spectrum: SpectrumName = "kaimal"
    coherence_model: CoherenceName = "davenport"
    lateral_decay: float = 0.0
    facade_width: float = 0.0

    def __post_init__(self) -> None:
        positive_float("gust_speed", self.gust_speed, unit="m/s")
        positive_float("reference_height", self.reference_height, unit="m")
        positive_float("roughness_length", self.roughness_length, unit="m")
        positive_float("reference_roughness", self.reference_roughness, unit="m")
        positive_float("shear_velocity_ratio", self.shear_velocity_ratio)
        positive_float("beta", self.beta)
        positive_float("air_density", self.air_density, unit="kg/m3")
        positive_float("coherence_decay", self.coherence_decay, allow_zero=True)
        if positive_float("gust_to_mean", self.gust_to_mean) < 1.0:
            raise InvalidInputError("gust_to_mean", self.gust_to_mean, ">= 1 (a gust is not below the mean)")
        if self.reference_height <= self.reference_roughness:
            raise InvalidInputError(
                "reference_height",
                self.reference_height,
                f"> reference_roughness = {self.reference_roughness} m",
            )
        if self.spectrum_scaling not in ("none", "beta"):
            raise InvalidInputError("spectrum_scaling", self.spectrum_scaling, "'none' | 'beta'")
        if self.spectrum not in SPECTRA:
            raise InvalidInputError("spectrum", self.spectrum, " | ".join(f"'{x}'" for x in SPECTRA))
        if self.coherence_model not in COHERENCE_MODELS:
            raise InvalidInputError(
                "coherence_model", self.coherence_model, " | ".join(f"'{x}'" for x in COHERENCE_MODELS)
            )
        positive_float("lateral_decay", self.lateral_decay, allow_zero=True)
        positive_float("facade_width", self.facade_width, unit="m", allow_zero=True)
        if self.lateral_decay > 0 and self.facade_width <= 0:
            raise InvalidInputError(
                "facade_width", self.facade_width, "> 0 m when lateral_decay > 0 (the width the gusts average over)"
            )

    @classmethod
    def with_gust_conversion(cls, name: str, **fields: object) -> WindSite:
        """A site whose gust-to-mean ratio is one of :data:`GUST_TO_MEAN` (``"hourly"``, ``"ten_minute"``…)."""
        if name not in GUST_TO_MEAN:
            raise InvalidInputError("gust conversion", name, " | ".join(f"'{k}'" for k in GUST_TO_MEAN))
        return cls(gust_to_mean=GUST_TO_MEAN[name], **fields)  # type: ignore[arg-type]

    @property
    def reference_mean_speed(self) -> float:
        """Mean speed at the reference height in the reference terrain, V_0 / gust_to_mean [m/s]."""
        return self.gust_speed / self.gust_to_mean


def shear_velocity(site: WindSite) -> float:
    """Shear (friction) velocity v* = 1.15 v*0 of the site [m/s].

    v*0 = V_10 / (2.5 ln(z_ref/z*0)) from the logarithmic law in the reference terrain (REFERENCE §5).
    """
    v0 = site.reference_mean_speed / (2.5 * math.log(site.reference_height / site.reference_roughness))
    return site.shear_velocity_ratio * v0


def _heights(site: WindSite, heights: ArrayLike) -> FloatArray:
    z = positive_array("heights", np.atleast_1d(np.asarray(heights, dtype=float)).ravel(), unit="m")
    low = z <= site.roughness_length
    if np.any(low):
        i = int(np.flatnonzero(low)[0])
        raise InvalidInputError(
            f"heights[{i}]", float(z[i]), f"> roughness_length = {site.roughness_length} m"
        )
    return z


def mean_wind_speed(site: WindSite, heights: ArrayLike) -> FloatArray:
    """Mean wind speed V(z) = 2.5 v* ln(z/z*) [m/s] at ``heights`` [m] (REFERENCE §5)."""
    z = _heights(site, heights)
    return np.asarray(2.5 * shear_velocity(site) * np.log(z / site.roughness_length), dtype=np.float64)


def _spectrum_factor(site: WindSite) -> float:
    """beta/6 for the variance-normalised Kaimal shape (``"simiu"`` or ``spectrum_scaling="beta"``)."""
    return site.beta / 6.0 if site.spectrum_scaling == "beta" or site.spectrum == "simiu" else 1.0


def _frequencies(omega: ArrayLike) -> FloatArray:
    w = np.abs(as_float_array("omega", np.atleast_1d(np.asarray(omega, dtype=float)).ravel()))
    return np.asarray(w / (2 * np.pi), dtype=np.float64)


def turbulence_length_scale(site: WindSite, heights: ArrayLike) -> FloatArray:
    """Integral length scale L(z) [m] of the spectra that need one.

    ``"asce7"``: L = l (z/10 m)^ε̄ (ASCE 7-16 eq. 26.11-9, Exposure B: l = 97.54 m, ε̄ = 1/3); otherwise
    EN 1991-1-4 eq. B.1: L = 300 m (z/200 m)^α, α = 0.67 + 0.05 ln z* (z* [m]).
    """
    z = _heights(site, heights)
    if site.spectrum == "asce7":
        e = _ASCE7_EXPOSURE_B
        return np.asarray(e["l"] * (z / 10.0) ** e["epsilon"], dtype=np.float64)
    alpha = 0.67 + 0.05 * math.log(site.roughness_length)
    return np.asarray(_EN_LENGTH["L_t"] * (z / _EN_LENGTH["z_t"]) ** alpha, dtype=np.float64)


def turbulence_variance(site: WindSite, heights: ArrayLike) -> FloatArray:
    """The variance σ_v² [(m/s)²] a spectrum is normalised to (before its own shape's integral).

    v*² for the shear-velocity spectra (Kaimal, Davenport, Harris), beta v*² for ``"simiu"`` and
    ``"von_karman"`` (Simiu & Scanlan 1996: σ_v² = beta v*²), (I_z V(z))² with I_z = 0.30 (10/z)^(1/6)
    for ``"asce7"`` (eq. 26.11-7, Exposure B).
    """
    z = _heights(site, heights)
    u2 = shear_velocity(site) ** 2
    if site.spectrum == "asce7":
        intensity = _ASCE7_EXPOSURE_B["c"] * (10.0 / z) ** (1.0 / 6.0)
        return np.asarray((intensity * mean_wind_speed(site, z)) ** 2, dtype=np.float64)
    if site.spectrum == "von_karman":
        return np.asarray(site.beta * u2 * np.ones_like(z), dtype=np.float64)
    return np.asarray(u2 * np.ones_like(z), dtype=np.float64)


def one_sided_wind_psd(site: WindSite, heights: ArrayLike, frequency: ArrayLike) -> FloatArray:
    """ONE-SIDED PSD S_1(z, n) [(m/s)²/Hz] in Hz of the along-wind fluctuation, shape (n_freq, n).

    With f = n z/V(z), N = n L(z)/V(z), x_D = 1200 n/V_10, x_H = 1800 n/V_10 (V_10 the site's mean speed
    at 10 m) and σ² of :func:`turbulence_variance`:

    - kaimal:     n S/v*² = 200 f/(1 + 50 f)^(5/3)             (Kaimal et al. 1972; ∫ = 6 v*²)
    - simiu:      the same × beta/6                            (variance beta v*², Simiu & Scanlan 1996)
    - davenport:  n S/v*² = 4 x_D²/(1 + x_D²)^(4/3)            (Davenport 1961; ∫ = 6 v*², no height)
    - harris:     n S/v*² = 4 x_H/(2 + x_H²)^(5/6)             (Harris 1968; ∫ = 6.68 v*², no height)
    - von_karman: n S/σ² = 4 N/(1 + 70.8 N²)^(5/6)             (von Kármán; ∫ = σ²)
    - asce7:      n S/σ² = 7.47 N/(1 + 10.3 N)^(5/3)           (ASCE 7-16 eq. 26.11-13; ∫ = 1.088 σ²)

    Each is multiplied by the lateral admittance of :func:`lateral_admittance` (1 by default).
    """
    z = _heights(site, heights)
    n = np.abs(as_float_array("frequency", np.atleast_1d(np.asarray(frequency, dtype=float)).ravel()))[:, None]
    v = mean_wind_speed(site, z)[None, :]
    var = turbulence_variance(site, z)[None, :]
    kind = site.spectrum
    if kind in ("kaimal", "simiu"):
        zv = z[None, :] / v
        s = 200.0 * var * zv / (1.0 + 50.0 * n * zv) ** (5.0 / 3.0) * _spectrum_factor(site)
    elif kind in ("davenport", "harris"):
        v10 = float(mean_wind_speed(site, [10.0])[0])
        scale = (1200.0 if kind == "davenport" else 1800.0) / v10
        x = scale * n
        s = (4.0 * var * scale * x / (1.0 + x * x) ** (4.0 / 3.0) if kind == "davenport"
             else 4.0 * var * scale / (2.0 + x * x) ** (5.0 / 6.0)) * np.ones_like(v)  # fmt: skip
    else:
        lv = turbulence_length_scale(site, z)[None, :] / v
        big_n = n * lv
        s = (4.0 * var * lv / (1.0 + 70.8 * big_n**2) ** (5.0 / 6.0) if kind == "von_karman"
             else 7.47 * var * lv / (1.0 + 10.3 * big_n) ** (5.0 / 3.0))  # fmt: skip
    return np.asarray(s * lateral_admittance(site, z, n[:, 0]), dtype=np.float64)


def lateral_admittance(site: WindSite, heights: ArrayLike, frequency: ArrayLike) -> FloatArray:
    """Averaging of the gusts over the facade width B, χ(n) = 1/η − (1 − e^(−2η))/(2η²) [-], (n_freq, n).

    η = C_y n B/(2 V(z)): the double integral over the width of Davenport's exp(−C_y n Δy/V), divided by B²
    (the same function as ASCE 7-16 eq. 26.11-15 with 4.6 = C_y/2). 1 when ``lateral_decay`` is 0.
    """
    z = _heights(site, heights)
    n = np.abs(np.atleast_1d(np.asarray(frequency, dtype=float)).ravel())[:, None]
    if site.lateral_decay == 0.0:
        return np.ones((n.shape[0], z.size))
    eta = site.lateral_decay * n * site.facade_width / (2.0 * mean_wind_speed(site, z)[None, :])
    small = eta < 1e-6
    safe = np.where(small, 1.0, eta)
    chi = 1.0 / safe - (1.0 - np.exp(-2.0 * safe)) / (2.0 * safe**2)
    return np.asarray(np.where(small, 1.0 - 2.0 * eta / 3.0, chi), dtype=np.float64)


def wind_speed_psd(site: WindSite, heights: ArrayLike, omega: ArrayLike) -> FloatArray:
    """TWO-SIDED PSD of the along-wind fluctuation S_v(z, Ω) [(m/s)² s/rad], shape (n_freq, n).

    S_v(z, Ω) = S_1(z, n = |Ω|/2π)/(4π) with the one-sided spectrum of :func:`one_sided_wind_psd` (the
    site's ``spectrum``). For the default Kaimal spectrum, S0(z, Ω) = ½ (1/2π) 200 v*² (z/V) /
    (1 + 50 |Ω| z/(2π V))^(5/3) (PUBLISHED stand-in for the paper's unavailable Li et al. 2011 model), whose
    integral over −∞ < Ω < ∞ is 6 v*² (or beta v*²).

    Parameters
    ----------
    site:
        Wind site.
    heights:
        Heights z [m] (> z*).
    omega:
        Circular frequencies Ω [rad/s] (any sign; |Ω| is used).
    """
    return np.asarray(one_sided_wind_psd(site, heights, _frequencies(omega)) / (4 * np.pi), dtype=np.float64)


def wind_speed_variance(
    site: WindSite, heights: ArrayLike, cutoff_frequency: float | None = None
) -> FloatArray:
    """Variance of v(z) [(m/s)²], or the part below ``cutoff_frequency`` Ω_c [rad/s].

    Closed forms without lateral averaging: Kaimal ∫_{−Ωc}^{Ωc} S0 dΩ = 6 v*² [1 − (1 + 50 n_c z/V)^(−2/3)]
    (× beta/6 for ``"simiu"``); Davenport 6 v*² [1 − (1 + x_c²)^(−1/3)]. Other spectra (and lateral
    averaging) are integrated numerically (scipy ``quad``).
    """
    z = _heights(site, heights)
    wc = None if cutoff_frequency is None else positive_float("cutoff_frequency", cutoff_frequency, unit="rad/s")
    u2 = shear_velocity(site) ** 2
    if site.lateral_decay == 0.0 and site.spectrum in ("kaimal", "simiu", "davenport"):
        total = 6.0 * u2 * _spectrum_factor(site) * np.ones_like(z)
        if wc is None:
            return np.asarray(total, dtype=np.float64)
        nc = wc / (2 * np.pi)
        if site.spectrum == "davenport":
            xc = 1200.0 * nc / float(mean_wind_speed(site, [10.0])[0])
            return np.asarray(total * (1.0 - (1.0 + xc * xc) ** (-1.0 / 3.0)) * np.ones_like(z), dtype=np.float64)
        x = 50.0 * nc * z / mean_wind_speed(site, z)
        return np.asarray(total * (1.0 - (1.0 + x) ** (-2.0 / 3.0)), dtype=np.float64)
    import scipy.integrate

    upper = np.inf if wc is None else wc / (2 * np.pi)
    out = np.empty(z.size)
    for i, zi in enumerate(z):
        out[i] = scipy.integrate.quad(
            lambda n, zi=zi: float(one_sided_wind_psd(site, [zi], [n])[0, 0]), 0.0, upper, limit=400
        )[0]
    return out


def coherence(site: WindSite, heights: ArrayLike, omega: ArrayLike) -> FloatArray:
    """Coherence Coh(z_i, z_l, Ω) [-] of the site's ``coherence_model``, shape (n_freq, n, n).

    - ``"davenport"``: exp(−C_z n |z_i − z_l| / (½(V_i + V_l))), n = |Ω|/2π, C_z = ``coherence_decay``;
    - ``"iec"``: exp(−12 sqrt((n Δz/V̄)² + (0.12 Δz/L_c)²)), L_c = 8.1 × 42 m (IEC 61400-1 Ed. 3, with the
      pair's mean speed V̄ for the hub speed);
    - ``"krenk"``: (1 − ½ κ Δz) exp(−κ Δz), κ = sqrt((Ω/V̄)² + 1/L̄²), L̄ the pair's mean integral length
      scale of :func:`turbulence_length_scale` (Krenk, S., 1996, "Wind field coherence and dynamic wind
      forces", IUTAM Symposium on Advances in Nonlinear Stochastic Mechanics, Kluwer, pp. 269–278; also
      cited as Krenk 1995. The primary text was not available here: the form is the one the wind-
      engineering literature quotes, RECONSTRUCTED, and checked by its two limits). At Ω = 0 it is
      the transverse correlation (1 − r/2L) e^(−r/L) of isotropic turbulence with an exponential
      longitudinal correlation; at high frequency it decays like Davenport's with C ≈ 1.5 × 2π ≈ 9.4
      and becomes slightly negative (co-coherence) for κ Δz > 2.
    """
    z = _heights(site, heights)
    i, l = np.divmod(np.arange(z.size * z.size), z.size)  # every pair (i, l), row by row
    coh = _pair_coherence(site, _PairGeometry.of(site, z, i, l), _frequencies(omega))
    return np.asarray(coh.reshape(-1, z.size, z.size), dtype=np.float64)


@dataclass(frozen=True, eq=False)
class _PairGeometry:
    """Separations |z_i − z_l| [m], mean speeds ½(V_i + V_l) [m/s] and (Krenk) mean length scales
    ½(L_i + L_l) [m] of the height pairs (i, l) the coherence is evaluated for, each (1, P)."""

    dz: FloatArray
    vm: FloatArray
    lm: FloatArray | None

    @classmethod
    def of(cls, site: WindSite, z: FloatArray, i: np.ndarray, l: np.ndarray) -> _PairGeometry:
        """The geometry of the pairs ``i``, ``l`` (P,) of the (checked) heights ``z`` [m]."""
        v = mean_wind_speed(site, z)
        lm = None
        if site.coherence_model == "krenk":
            length = turbulence_length_scale(site, z)
            lm = (0.5 * (length[i] + length[l]))[None]
        return cls(dz=np.abs(z[i] - z[l])[None], vm=(0.5 * (v[i] + v[l]))[None], lm=lm)


def _pair_coherence(site: WindSite, pairs: _PairGeometry, frequency: FloatArray) -> FloatArray:
    """The coherence of :func:`coherence` at the frequencies n (N,) [Hz] for the height pairs ``pairs``:
    (N, P) [-] (the one implementation of the three models' formulas)."""
    n, dz, vm = frequency[:, None], pairs.dz, pairs.vm
    if site.coherence_model == "iec":
        c = _IEC_COHERENCE
        arg = c["a"] * np.sqrt((n * dz / vm) ** 2 + (c["b"] * dz / c["L_c"]) ** 2)
    elif site.coherence_model == "krenk":
        assert pairs.lm is not None
        kd = np.sqrt((2 * np.pi * n / vm) ** 2 + 1.0 / pairs.lm**2) * dz  # κ Δz, κ = sqrt((Ω/V̄)² + 1/L̄²)
        return np.asarray((1.0 - 0.5 * kd) * np.exp(-kd), dtype=np.float64)
    else:
        arg = site.coherence_decay * n * dz / vm
    return np.asarray(np.exp(-arg), dtype=np.float64)


def coherence_distance(site: WindSite, heights: ArrayLike) -> FloatArray:
    """|z_i − z_l| / (½(V_i + V_l)) [s], (n, n): the Davenport coherence is exp(−C_z n × this), n = |Ω|/2π."""
    z = _heights(site, heights)
    v = mean_wind_speed(site, z)
    return np.asarray(np.abs(z[:, None] - z[None, :]) / (0.5 * (v[:, None] + v[None, :])), dtype=np.float64)


def wind_cross_spectral_matrix(site: WindSite, heights: ArrayLike, omega: ArrayLike) -> FloatArray:
    """Two-sided cross-spectral matrix S_il(Ω) = sqrt(S_i S_l) Coh_il [(m/s)² s/rad] (eq. 37).

    Shape (n_freq, n, n).
    """
    z = _heights(site, heights)
    i, l = np.divmod(np.arange(z.size * z.size), z.size)
    root = np.sqrt(wind_speed_psd(site, z, omega))
    pairs = _PairGeometry.of(site, z, i, l)
    return np.asarray(_pair_cross_spectra(site, pairs, root, _frequencies(omega), i, l).reshape(-1, z.size, z.size))


def _pair_cross_spectra(
    site: WindSite, pairs: _PairGeometry, root: FloatArray, frequency: FloatArray, i: np.ndarray, l: np.ndarray
) -> FloatArray:
    """S_il = sqrt(S_i S_l) Coh_il [(m/s)² s/rad] (eq. 37) of the pairs (i, l) (P,) from sqrt(S_v)
    ``root`` (N, n) at the frequencies n (N,) [Hz]: (N, P)."""
    return np.asarray(root[:, i] * root[:, l] * _pair_coherence(site, pairs, frequency), dtype=np.float64)


def _areas(areas: ArrayLike, z: FloatArray) -> FloatArray:
    a = positive_array("areas", np.atleast_1d(np.asarray(areas, dtype=float)).ravel(), unit="m2")
    same_length(["heights", "areas"], [z, a])
    return a


def _drag(drag_coefficient: float) -> float:
    return positive_float("drag_coefficient", drag_coefficient)


def mean_wind_loads(
    site: WindSite, heights: ArrayLike, areas: ArrayLike, drag_coefficient: float
) -> FloatArray:
    """Static wind loads P̄_i = ½ rho C_d A_i V_i² [N] per floor (eq. 38 with v = 0), shape (n,).

    Parameters
    ----------
    heights:
        Floor elevations z_i [m].
    areas:
        Facade area lumped on each floor A_i [m²].
    drag_coefficient:
        C_d [-] (PAPER: 1.4 for the 9-story, 1.3 for the 20-story building).
    """
    z = _heights(site, heights)
    a = _areas(areas, z)
    v = mean_wind_speed(site, z)
    return np.asarray(0.5 * site.air_density * _drag(drag_coefficient) * a * v**2, dtype=np.float64)


def wind_load_cross_spectrum(
    site: WindSite, heights: ArrayLike, areas: ArrayLike, drag_coefficient: float, omega: ArrayLike
) -> FloatArray:
    """Cross-spectral matrix of the linearised fluctuating loads [N² s/rad], TWO-SIDED in Ω [rad/s].

    p_i(t) = rho C_d A_i V_i v_i(t) (eq. 38 linearised, v² dropped), so
    S_pipl(Ω) = (rho C_d)² A_i A_l V_i V_l S_vivl(Ω) (REFERENCE §4). Shape (n_freq, n, n).
    Multiply by 2 for the one-sided density on Ω ≥ 0.
    """
    z = _heights(site, heights)
    k = _load_factor(site, z, areas, drag_coefficient)
    return np.asarray(
        k[None, :, None] * k[None, None, :] * wind_cross_spectral_matrix(site, z, omega), dtype=np.float64
    )


def _load_factor(site: WindSite, z: FloatArray, areas: ArrayLike, drag_coefficient: float) -> FloatArray:
    """rho C_d A_i V_i [kg/s]: p_i = this × v_i (eq. 38 linearised)."""
    a = _areas(areas, z)
    return np.asarray(site.air_density * _drag(drag_coefficient) * a * mean_wind_speed(site, z), dtype=np.float64)


#: Frequencies after which :func:`wind_load_cross_spectrum_products` recomputes the coherence directly
#: instead of by its recurrence (bounds the round-off of the recurrence to ~1e-14).
COHERENCE_REFRESH = 64


def wind_load_cross_spectrum_products(
    site: WindSite,
    heights: ArrayLike,
    areas: ArrayLike,
    drag_coefficient: float,
    omega: ArrayLike,
    vector: ArrayLike,
) -> tuple[FloatArray, FloatArray]:
    """diag S(Ω) and S(Ω) v of :func:`wind_load_cross_spectrum` without forming the (n_freq, n, n) matrix.

    S_il = d_i d_l Coh_il with d_i = rho C_d A_i V_i sqrt(S_v,i) [N (s/rad)^½], so S v = d ∘ (Coh (d ∘ v)).
    Memory is O(n_freq n + n²). On runs of equally spaced frequencies the coherence matrix follows the
    recurrence Coh(Ω + ΔΩ) = Coh(Ω) ∘ exp(−C_z ΔΩ/2π R) (R of :func:`coherence_distance`), recomputed
    directly every :data:`COHERENCE_REFRESH` frequencies; one n × n product per frequency instead of
    n² exponentials.

    Returns ``(diag, product)``, both (n_freq, n) [N² s/rad] and [N² s/rad × unit of v], TWO-SIDED.
    """
    z = _heights(site, heights)
    w = np.abs(as_float_array("omega", np.atleast_1d(np.asarray(omega, dtype=float)).ravel()))
    v = as_float_array("vector", vector, ndim=1)
    same_length(["heights", "vector"], [z, v])
    d = _load_factor(site, z, areas, drag_coefficient)[None, :] * np.sqrt(wind_speed_psd(site, z, w))
    rate = -site.coherence_decay * coherence_distance(site, z) / (2 * np.pi)  # Coh = exp(rate |Ω|)
    product = np.empty_like(d)
    if site.coherence_model == "davenport":  # the recurrence, compiled
        from vfcc.hazards._kernels import davenport_products_nb

        davenport_products_nb(np.ascontiguousarray(d), np.ascontiguousarray(v), np.ascontiguousarray(rate), w,
                              COHERENCE_REFRESH, product)  # fmt: skip
        return np.asarray(d * d, dtype=np.float64), product
    for j in range(w.size):  # no recurrence for the other models: direct, frequency by frequency
        product[j] = d[j] * (coherence(site, z, w[j : j + 1])[0] @ (d[j] * v))
    return np.asarray(d * d, dtype=np.float64), product


@dataclass(frozen=True, eq=False)
class WindField:
    """A simulated wind-speed fluctuation field.

    Attributes
    ----------
    time:
        Sample times [s], shape (nt,).
    heights:
        Heights [m], shape (n,).
    mean_speed:
        Mean speeds V_i [m/s], shape (n,).
    fluctuation:
        v_i(t) [m/s], shape (nt, n).
    dt:
        Time step [s].
    cutoff_frequency:
        Upper cut-off frequency Ω_u [rad/s] actually used.
    n_frequencies:
        N, the number of frequency intervals below the cut-off.
    period:
        Period of the simulated (ergodic) process T0 = 2π n/ΔΩ [s].
    """

    time: FloatArray
    heights: FloatArray
    mean_speed: FloatArray
    fluctuation: FloatArray
    dt: float
    cutoff_frequency: float
    n_frequencies: int
    period: float


def _frequency_plan(
    n: int, duration: float, dt: float, cutoff_frequency: float | None, n_frequencies: int | None
) -> tuple[int, int, float]:
    """Choose N, M and ΔΩ so that M ΔΩ dt = 2π exactly, M ≥ 2N and the period covers the duration."""
    wu = (
        math.pi / dt
        if cutoff_frequency is None
        else positive_float("cutoff_frequency", cutoff_frequency, unit="rad/s")
    )
    if wu > math.pi / dt * (1 + 1e-12):
        raise InvalidInputError(
            "dt",
            dt,
            f"<= pi/cutoff_frequency = {math.pi / wu:.4g} s (Deodatis: dt <= pi/w_u)",
            hint="reduce dt or the cut-off frequency",
        )
    if n_frequencies is None:
        need = math.ceil(duration * wu / (2 * math.pi * n))
        n_freq = max(2048, 1 << max(0, math.ceil(math.log2(max(need, 1)))))
    else:
        if (
            isinstance(n_frequencies, bool)
            or not isinstance(n_frequencies, int | np.integer)
            or n_frequencies < 16
        ):
            raise InvalidInputError("n_frequencies", n_frequencies, "an integer >= 16")
        n_freq = int(n_frequencies)
    m = math.ceil(2 * math.pi * n_freq / (dt * wu) - 1e-9)
    m = max(m, 2 * n_freq)
    dw = 2 * math.pi / (m * dt)
    period = 2 * math.pi * n / dw
    if period < duration * (1 - 1e-12):
        need = math.ceil(duration * n_freq * dw / (2 * math.pi * n))
        raise InvalidInputError(
            "n_frequencies",
            n_freq,
            f">= {need}, so that the process period 2 pi n/dw = {period:.4g} s covers the duration "
            f"{duration:.4g} s",
        )
    return n_freq, m, dw


def simulate_wind_field(
    site: WindSite,
    heights: ArrayLike,
    *,
    duration: float,
    dt: float,
    seed: int | np.random.SeedSequence | None = None,
    rng: np.random.Generator | None = None,
    cutoff_frequency: float | None = 2 * math.pi * 5.0,
    n_frequencies: int | None = None,
) -> WindField:
    """Simulate the along-wind fluctuations v_i(t) [m/s] (Deodatis 1996, ergodic, FFT form).

    S0(Ω) = H(Ω) H(Ω)ᵀ (Cholesky of eq. 37 at each frequency), and for component j

        f_j(t) = 2 Σ_{m≤j} Σ_l |H_jm(Ω_ml)| sqrt(ΔΩ) cos(Ω_ml t − θ_jm(Ω_ml) + Φ_ml),

    with the double-indexed frequencies Ω_ml = l ΔΩ + m ΔΩ/n (l = 0…N−1, m = 1…n), ΔΩ = Ω_u/N and
    independent uniform phases Φ_ml. Evaluated with one FFT of M ≥ 2N points per (j, m) pair
    (REFERENCE §5). The field is Gaussian for many frequencies, ergodic in mean and correlation over
    its period T0 = 2π n/ΔΩ, and its temporal variance over T0 equals the target's (below Ω_u).

    Parameters
    ----------
    site:
        Wind site.
    heights:
        Heights z_i [m] (> z*), n of them.
    duration:
        Length [s]; samples at 0, dt, …, duration (rounded to a whole number of steps).
    dt:
        Time step [s]; must satisfy dt ≤ π/Ω_u.
    seed, rng:
        Explicit seed or numpy Generator (exactly one).
    cutoff_frequency:
        Ω_u [rad/s]; default 2π·5 Hz (REFERENCE §5). None uses the Nyquist frequency π/dt.
    n_frequencies:
        N; default max(2048, the power of two that makes T0 ≥ duration).

    Returns
    -------
    WindField
        With ``fluctuation`` of shape (nt, n).
    """
    z = _heights(site, heights)
    dur = positive_float("duration", duration, unit="s")
    step = positive_float("dt", dt, unit="s")
    nt = round(dur / step) + 1
    generator = _make_rng(seed, rng)
    n = z.size
    n_freq, m_fft, dw = _frequency_plan(n, dur, step, cutoff_frequency, n_frequencies)
    time = step * np.arange(nt, dtype=np.float64)
    field = _deodatis_fft(site, z, n_freq, m_fft, dw, step, nt, generator)
    return WindField(
        time=time,
        heights=z,
        mean_speed=mean_wind_speed(site, z),
        fluctuation=field,
        dt=step,
        cutoff_frequency=n_freq * dw,
        n_frequencies=n_freq,
        period=2 * math.pi * n / dw,
    )


def _deodatis_fft(
    site: WindSite,
    z: FloatArray,
    n_freq: int,
    m_fft: int,
    dw: float,
    dt: float,
    nt: int,
    generator: np.random.Generator,
) -> FloatArray:
    """The fluctuations (nt, n) of eq. 38 [m/s]: per column m, the inverse FFT of B_jm(l ΔΩ) (each j's
    transform contiguous), then Re(h_jm(q dt) e^{i (m+1) ΔΩ t/n}) added for every step, q = k mod M (the
    rows of the FFT again every M steps), in :func:`vfcc.hazards._kernels.deodatis_rows_nb` and
    :func:`~vfcc.hazards._kernels.deodatis_add_nb` (no transposed copies, no (nt, n − m) complex
    temporaries; round-off only against the numpy form of the same sums, ≈ 1e-15 of the field's peak)."""
    from vfcc.hazards._kernels import deodatis_add_nb, deodatis_rows_nb

    n = z.size
    phases = generator.uniform(0.0, 2.0 * np.pi, size=(n, n_freq))  # Φ_ml, m = 1..n, l = 0..N-1
    out = np.zeros((nt, n))
    for m, h in enumerate(factor_columns(site, z, n_freq, dw)):  # h (N, n − m): H_jm(Ω_ml), j ≥ m
        b = np.empty((n - m, m_fft), dtype=np.complex128)
        deodatis_rows_nb(h, phases[m], 2.0 * math.sqrt(dw), b)  # B_jm(l ΔΩ), zero for l ≥ N
        g = np.fft.ifft(b, axis=1)  # h_jm(q dt) / M = Σ_l B_jm(l dw) exp(i l dw q dt) / M, (n − m, M)
        deodatis_add_nb(g, float(m_fft), (m + 1) * dw / n, dt, m, out)
    return out


#: Factor sets kept by :func:`factor_columns` (ASSUMED: 8 sets of ≤ 3.4 MB each for 20 heights and
#: N = 2048; the study simulates ≤ 3 sites per building, each for several seeds).
FACTOR_ENTRIES = 8
_FACTORS: OrderedDict[tuple[object, ...], tuple[FloatArray, ...]] = OrderedDict()
_FACTORS_LOCK = threading.Lock()


def factor_columns(site: WindSite, z: FloatArray, n_freq: int, dw: float) -> tuple[FloatArray, ...]:
    """Column m of the Cholesky factor H(Ω) of eq. 37, S0 = H Hᵀ, at the double-indexed frequencies
    Ω_ml = l ΔΩ + (m + 1) ΔΩ/n (l < N) of the Deodatis simulation: for each m, H_jm(Ω_ml) (N, n − m),
    rows j ≥ m (the entries above are 0).

    They depend only on the site, the heights z [m], N = ``n_freq`` and ΔΩ = ``dw`` [rad/s], not on
    the seed: memoised on those exact values (the key holds the frozen ``site`` and the bytes of z, so
    a changed input never meets a stale entry; the arrays are read-only; :data:`FACTOR_ENTRIES` sets,
    least recently used dropped). Where a matrix of column m is not numerically positive semi-definite
    enough to factor (e.g. full coherence: S0 of rank one), every matrix of that column gets a diagonal
    jitter of 1e-12 × its own mean diagonal.
    """
    key = (site, z.tobytes(), int(n_freq), float(dw))
    with _FACTORS_LOCK:
        cached = _FACTORS.get(key)
        if cached is not None:
            _FACTORS.move_to_end(key)
            return cached
    cols = _factor_columns(site, z, n_freq, dw)
    with _FACTORS_LOCK:
        _FACTORS[key] = cols
        while len(_FACTORS) > FACTOR_ENTRIES:
            _FACTORS.popitem(last=False)
    return cols


def _factor_columns(site: WindSite, z: FloatArray, n_freq: int, dw: float) -> tuple[FloatArray, ...]:
    """:func:`factor_columns` computed: for each column m, the coherence of the lower triangle's pairs at
    its N frequencies (:func:`_pair_coherence`, numpy), then the cross-spectra of eq. 37 and their
    Cholesky factors in the compiled :func:`vfcc.hazards._kernels.cholesky_column_nb` (no (N, n, n)
    stack; the same S as :func:`_pair_cross_spectra`, factored in a loop of its own instead of LAPACK's:
    round-off only: H within 7e-14 of each column's peak, the field within ≈ 1e-15 of its peak)."""
    from vfcc.hazards._kernels import cholesky_column_nb

    n = z.size
    i, l = np.tril_indices(n)
    w = dw * np.arange(n_freq)[None, :] + (np.arange(n)[:, None] + 1) * dw / n  # Ω_ml (n, N)
    root = np.sqrt(wind_speed_psd(site, z, w.ravel())).reshape(n, n_freq, n)
    hz = _frequencies(w.ravel()).reshape(n, n_freq)
    pairs = _PairGeometry.of(site, z, i, l)
    cols = []
    for m in range(n):
        coh = np.ascontiguousarray(_pair_coherence(site, pairs, hz[m]))
        col = np.empty((n_freq, n - m))
        if not cholesky_column_nb(root[m], coh, m, False, col):
            if not cholesky_column_nb(root[m], coh, m, True, col):
                raise np.linalg.LinAlgError(f"wind cross-spectral matrices of column {m} are not positive definite")
        col.flags.writeable = False
        cols.append(col)
    return tuple(cols)


@dataclass(frozen=True, eq=False)
class WindLoadHistory:
    """Wind loads on the floors (eq. 38).

    Attributes
    ----------
    time:
        Sample times [s] (nt,).
    total:
        P_w,i(t) = ½ rho C_d A_i (V_i + v_i(t))² [N], (nt, n).
    mean:
        P̄_i = ½ rho C_d A_i V_i² [N], (n,).
    fluctuating:
        total − mean [N], (nt, n) (includes the quadratic term ½ rho C_d A_i v_i²).
    field:
        The wind field that produced them.
    """

    time: FloatArray
    total: FloatArray
    mean: FloatArray
    fluctuating: FloatArray
    field: WindField


def wind_load_components(
    site: WindSite,
    heights: ArrayLike,
    areas: ArrayLike,
    drag_coefficient: float,
    *,
    duration: float,
    dt: float,
    seed: int | np.random.SeedSequence | None = None,
    rng: np.random.Generator | None = None,
    cutoff_frequency: float | None = 2 * math.pi * 5.0,
    n_frequencies: int | None = None,
) -> WindLoadHistory:
    """Simulate a wind field and its floor loads of eq. 38, with mean and fluctuating parts [N]."""
    z = _heights(site, heights)
    a = _areas(areas, z)
    cd = _drag(drag_coefficient)
    wf = simulate_wind_field(
        site,
        z,
        duration=duration,
        dt=dt,
        seed=seed,
        rng=rng,
        cutoff_frequency=cutoff_frequency,
        n_frequencies=n_frequencies,
    )
    k = 0.5 * site.air_density * cd * a
    total = k[None, :] * (wf.mean_speed[None, :] + wf.fluctuation) ** 2  # eq. 38
    mean = k * wf.mean_speed**2
    return WindLoadHistory(time=wf.time, total=total, mean=mean, fluctuating=total - mean[None, :], field=wf)


def wind_floor_loads(
    site: WindSite,
    heights: ArrayLike,
    areas: ArrayLike,
    drag_coefficient: float,
    *,
    duration: float,
    dt: float,
    seed: int | np.random.SeedSequence | None = None,
    rng: np.random.Generator | None = None,
    cutoff_frequency: float | None = 2 * math.pi * 5.0,
    n_frequencies: int | None = None,
) -> FloatArray:
    """Total floor wind loads P_w,i(t) = ½ rho C_d A_i (V_i + v_i(t))² [N] (eq. 38), shape (nt, n).

    For ``Excitation.floor_loads``. See :func:`wind_load_components` for the mean and fluctuating parts.
    """
    return wind_load_components(
        site,
        heights,
        areas,
        drag_coefficient,
        duration=duration,
        dt=dt,
        seed=seed,
        rng=rng,
        cutoff_frequency=cutoff_frequency,
        n_frequencies=n_frequencies,
    ).total
