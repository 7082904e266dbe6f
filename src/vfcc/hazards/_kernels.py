"""Compiled inner loops of vfcc.hazards (numba) and their plain-Python twins (used by the tests).

Kernels take arrays and scalars only.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from vfcc._validation import FloatArray


@njit(cache=True)
def sdof_peaks_nb(
    acc: np.ndarray,
    phi: np.ndarray,
    b0: np.ndarray,
    b1: np.ndarray,
    substeps: np.ndarray,
    omega: np.ndarray,
    damping: float,
) -> np.ndarray:
    """Peak |u|, |v|, |ü + a_g| of damped oscillators under a piecewise-linear ground acceleration.

    ``phi[j]`` (2×2), ``b0[j]``, ``b1[j]`` (2,) are the exact first-order-hold coefficients of
    oscillator j for the sub-step dt/substeps[j]: x⁺ = phi x + b0 a_k + b1 a_{k+1}. Returns (n_osc, 3).
    """
    n_osc = phi.shape[0]
    nt = acc.shape[0]
    out = np.zeros((n_osc, 3))
    for j in range(n_osc):
        k = substeps[j]
        p00 = phi[j, 0, 0]
        p01 = phi[j, 0, 1]
        p10 = phi[j, 1, 0]
        p11 = phi[j, 1, 1]
        c0u = b0[j, 0]
        c0v = b0[j, 1]
        c1u = b1[j, 0]
        c1v = b1[j, 1]
        w2 = omega[j] * omega[j]
        cw = 2.0 * damping * omega[j]
        u = 0.0
        v = 0.0
        mu = 0.0
        mv = 0.0
        ma = 0.0
        for i in range(nt - 1):
            a_start = acc[i]
            slope = (acc[i + 1] - acc[i]) / k
            for s in range(k):
                a0 = a_start + slope * s
                a1 = a0 + slope
                un = p00 * u + p01 * v + c0u * a0 + c1u * a1
                vn = p10 * u + p11 * v + c0v * a0 + c1v * a1
                u = un
                v = vn
                au = abs(u)
                if au > mu:
                    mu = au
                av = abs(v)
                if av > mv:
                    mv = av
                aa = abs(cw * v + w2 * u)
                if aa > ma:
                    ma = aa
        out[j, 0] = mu
        out[j, 1] = mv
        out[j, 2] = ma
    return out


def sdof_peaks_py(
    acc: FloatArray,
    phi: FloatArray,
    b0: FloatArray,
    b1: FloatArray,
    substeps: np.ndarray,
    omega: FloatArray,
    damping: float,
) -> FloatArray:
    """Plain-numpy twin of :func:`sdof_peaks_nb` (vectorised over time with an explicit sub-step grid)."""
    out = np.zeros((phi.shape[0], 3))
    for j in range(phi.shape[0]):
        k = int(substeps[j])
        n_sub = (acc.size - 1) * k + 1
        a = np.interp(np.arange(n_sub) / k, np.arange(acc.size), acc)
        x = np.zeros(2)
        mu = mv = ma = 0.0
        for i in range(n_sub - 1):
            x = phi[j] @ x + b0[j] * a[i] + b1[j] * a[i + 1]
            mu = max(mu, abs(x[0]))
            mv = max(mv, abs(x[1]))
            ma = max(ma, abs(2.0 * damping * omega[j] * x[1] + omega[j] ** 2 * x[0]))
        out[j] = (mu, mv, ma)
    return out
