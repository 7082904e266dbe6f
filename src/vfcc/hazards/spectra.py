"""Elastic response spectra of acceleration records (exact piecewise-linear recursion).

The ground acceleration is taken as linear between samples and each damped oscillator is advanced
exactly over every (sub-)step (Nigam & Jennings 1969; coefficients from the matrix exponential of the
augmented first-order-hold system, so they are exact for any damping < 1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy.linalg import expm

from vfcc._validation import FloatArray, as_float_array, float_in_range, positive_array, positive_float
from vfcc.errors import InvalidInputError

__all__ = ["SpectralResponse", "response_spectrum", "spectral_response"]

SAMPLES_PER_PERIOD = 20
"""Minimum number of (sub-)steps per oscillator period; coarser records are sub-stepped."""


@dataclass(frozen=True)
class SpectralResponse:
    """Peak responses of 5 %-damped (or other) oscillators.

    Attributes
    ----------
    periods:
        Oscillator periods [s].
    damping:
        Damping ratio [-].
    sd:
        Peak relative displacement Sd [m].
    sv:
        Peak relative velocity [m/s].
    sa:
        Peak absolute acceleration [m/s²].
    psa:
        Pseudo-spectral acceleration w² Sd [m/s²].
    psv:
        Pseudo-spectral velocity w Sd [m/s].
    """

    periods: FloatArray
    damping: float
    sd: FloatArray
    sv: FloatArray
    sa: FloatArray
    psa: FloatArray
    psv: FloatArray


#: Exact first-order-hold coefficients per (omega, damping, h) (:func:`_foh_coefficients`): a
#: spectrum-matching loop asks for the same 4 × 4 matrix exponentials for every record and iteration.
_FOH_CACHE: dict[tuple[float, float, float], tuple[FloatArray, FloatArray, FloatArray]] = {}
#: Entries beyond which :data:`_FOH_CACHE` is emptied (ASSUMED: the study asks for a few hundred).
FOH_CACHE_SIZE = 4096


def _foh_coefficients(
    omegas: FloatArray, damping: float, steps: FloatArray
) -> list[tuple[FloatArray, FloatArray, FloatArray]]:
    """Exact coefficients x⁺ = Φ x + B0 a_k + B1 a_{k+1} for ü + 2ξωu̇ + ω²u = −a_g, a_g linear in a step
    ``h``, for each (omega [rad/s], h [s]) pair: (Φ, B0, B1) from the matrix exponential of the augmented
    system, the ones not in :data:`_FOH_CACHE` in one stacked ``expm`` (bit-identical to one call each,
    30× faster for 68 oscillators). The arrays are read-only (callers copy them out).
    """
    keys = [(float(w), float(damping), float(h)) for w, h in zip(omegas, steps, strict=True)]
    got = {k: v for k in set(keys) if (v := _FOH_CACHE.get(k)) is not None}
    missing = list(dict.fromkeys(k for k in keys if k not in got))
    if missing:
        w, h = np.array([k[0] for k in missing]), np.array([k[2] for k in missing])
        m = np.zeros((len(missing), 4, 4))
        m[:, 0, 1] = 1.0
        m[:, 1, 0] = -w * w
        m[:, 1, 1] = -2.0 * damping * w
        m[:, 1, 2] = -1.0  # input a_g
        m[:, 2, 3] = 1.0  # a_g grows with slope r
        e = expm(m * h[:, None, None])
        for key, ek, hk in zip(missing, e, h, strict=True):
            g2 = ek[:2, 3]  # response to the slope r = (a_{k+1} − a_k)/h
            got[key] = (ek[:2, :2], ek[:2, 2] - g2 / hk, g2 / hk)
            for a in got[key]:
                a.setflags(write=False)
        if len(_FOH_CACHE) + len(missing) > FOH_CACHE_SIZE:
            _FOH_CACHE.clear()
        _FOH_CACHE.update({k: got[k] for k in missing})
    return [got[k] for k in keys]


def spectral_response(
    acceleration: ArrayLike,
    dt: float,
    periods: ArrayLike,
    damping: float = 0.05,
    *,
    tail: float | None = None,
    compiled: bool = True,
) -> SpectralResponse:
    """Peak oscillator responses (Sd, Sv, Sa, PSA, PSV) to a ground acceleration record.

    Parameters
    ----------
    acceleration:
        Ground acceleration a_g [m/s²] (1-D, uniform step).
    dt:
        Time step [s] (> 0).
    periods:
        Oscillator periods [s] (> 0).
    damping:
        Damping ratio [-] (0 ≤ ξ < 1).
    tail:
        Zero-acceleration free-vibration time appended after the record [s]; default (None) is the
        longest period, so that a peak in the free vibration after the record ends is captured.
    compiled:
        Use the numba kernel (True) or its plain-numpy twin (False, slow; for tests).

    Notes
    -----
    Oscillators whose period is shorter than 20 dt are integrated with dt/k sub-steps (input still
    linear between samples), so that the sampled peak is within about 1 % of the continuous one.
    """
    from vfcc.hazards import _kernels

    acc = as_float_array("acceleration", acceleration, ndim=1)
    if acc.size < 2:
        raise InvalidInputError("acceleration", f"{acc.size} samples", "at least 2 samples")
    step = positive_float("dt", dt, unit="s")
    t = positive_array("periods", np.atleast_1d(np.asarray(periods, dtype=float)).ravel(), unit="s")
    xi = float_in_range("damping", damping, 0.0, 1.0, high_inclusive=False)
    pad = float(t.max()) if tail is None else positive_float("tail", tail, unit="s", allow_zero=True)
    if pad > 0:
        from vfcc.budget import check_memory

        n_pad = math.ceil(pad / step)
        check_memory("the free-vibration tail of the response spectrum", 16.0 * (acc.size + n_pad),
                     {"periods": float(t.max()), "dt": step})  # fmt: skip
        acc = np.concatenate([acc, np.zeros(n_pad)])
    omega = 2.0 * np.pi / t
    substeps = np.maximum(1, np.ceil(SAMPLES_PER_PERIOD * step / t)).astype(np.int64)
    phi = np.empty((t.size, 2, 2))
    b0 = np.empty((t.size, 2))
    b1 = np.empty((t.size, 2))
    for j, coefficients in enumerate(_foh_coefficients(omega, xi, step / substeps.astype(float))):
        phi[j], b0[j], b1[j] = coefficients
    kernel = _kernels.sdof_peaks_nb if compiled else _kernels.sdof_peaks_py
    peaks = kernel(np.ascontiguousarray(acc), phi, b0, b1, substeps, omega, xi)
    sd = peaks[:, 0]
    return SpectralResponse(
        periods=t, damping=xi, sd=sd, sv=peaks[:, 1], sa=peaks[:, 2], psa=omega**2 * sd, psv=omega * sd
    )


def response_spectrum(
    acceleration: ArrayLike,
    dt: float,
    periods: ArrayLike,
    damping: float = 0.05,
    *,
    tail: float | None = None,
) -> FloatArray:
    """Pseudo-spectral acceleration PSA(T) = ω² Sd [m/s²] of a record (see :func:`spectral_response`).

    Parameters
    ----------
    acceleration:
        Ground acceleration [m/s²].
    dt:
        Time step [s].
    periods:
        Oscillator periods [s].
    damping:
        Damping ratio [-], 0.05 by default.
    tail:
        Free-vibration time appended [s]; default the longest period.
    """
    return spectral_response(acceleration, dt, periods, damping, tail=tail).psa
