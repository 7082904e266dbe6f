"""Compiled inner loops of vfcc.hazards (numba) and their plain-Python twins (used by the tests).

Kernels take arrays and scalars only.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from vfcc._validation import FloatArray


@njit(cache=True, nogil=True)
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
    Releases the GIL (the study's set-up runs the buildings' suites on two threads).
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


@njit(cache=True, nogil=True)
def oscillator_variance_nb(wf: np.ndarray, gw: np.ndarray, w_osc: np.ndarray, damping: float) -> np.ndarray:
    """Σ_i gw_i |H(wf_i; w_j)|² for each oscillator frequency w_j [rad/s], |H|² = 1/((w_j²−w²)²+(2ξ w_j w)²).

    ``wf`` [rad/s] and ``gw`` (PSD × trapezoid weight) are the fine grid of
    :func:`vfcc.hazards.seismic._oscillator_variance_factor`; four interleaved partial sums (the terms are
    positive: the round-off stays ≈ 1e-15 relative). Releases the GIL.
    """
    out = np.empty(w_osc.size)
    n = wf.size
    for j in range(w_osc.size):
        wj = w_osc[j]
        wj2 = wj * wj
        c = 2.0 * damping * wj
        s0 = 0.0
        s1 = 0.0
        s2 = 0.0
        s3 = 0.0
        i = 0
        while i + 3 < n:
            d0 = wj2 - wf[i] * wf[i]
            e0 = c * wf[i]
            d1 = wj2 - wf[i + 1] * wf[i + 1]
            e1 = c * wf[i + 1]
            d2 = wj2 - wf[i + 2] * wf[i + 2]
            e2 = c * wf[i + 2]
            d3 = wj2 - wf[i + 3] * wf[i + 3]
            e3 = c * wf[i + 3]
            s0 += gw[i] / (d0 * d0 + e0 * e0)
            s1 += gw[i + 1] / (d1 * d1 + e1 * e1)
            s2 += gw[i + 2] / (d2 * d2 + e2 * e2)
            s3 += gw[i + 3] / (d3 * d3 + e3 * e3)
            i += 4
        while i < n:
            d0 = wj2 - wf[i] * wf[i]
            e0 = c * wf[i]
            s0 += gw[i] / (d0 * d0 + e0 * e0)
            i += 1
        out[j] = (s0 + s1) + (s2 + s3)
    return out


def oscillator_variance_py(wf: FloatArray, gw: FloatArray, w_osc: FloatArray, damping: float) -> FloatArray:
    """Plain-numpy twin of :func:`oscillator_variance_nb` (the |H|² matrix in chunks, times ``gw``)."""
    out = np.empty(w_osc.size)
    chunk = max(1, int(4_000_000 // wf.size))
    for start in range(0, w_osc.size, chunk):
        wj = w_osc[start : start + chunk, None]
        h2 = 1.0 / ((wj**2 - wf[None, :] ** 2) ** 2 + (2.0 * damping * wj * wf[None, :]) ** 2)
        out[start : start + chunk] = h2 @ gw
    return out


@njit(cache=True, nogil=True)
def cholesky_column_nb(root: np.ndarray, coherence: np.ndarray, m: int, jitter: bool, out: np.ndarray) -> bool:
    """Column m of the lower Cholesky factor L of S = L Lᵀ at each of N frequencies: out[f, j − m] = L_jm,
    rows j ≥ m (``out`` (N, n − m)). Returns False if a matrix is not positive definite (a pivot ≤ 0 or
    NaN: LAPACK ``potrf``'s test), when ``out`` is incomplete.

    S_jk = root[f, j] root[f, k] coherence[f, p] on the pairs (j, k), k <= j, of the lower triangle in the
    order of ``numpy.tril_indices(n)`` (p = j(j + 1)/2 + k; P = n(n + 1)/2 columns of ``coherence``; the
    product in the order of :func:`vfcc.hazards.wind._pair_cross_spectra`); with ``jitter`` each matrix
    gets 1e-12 × its mean diagonal (at least the smallest normal number) on its diagonal. Every matrix
    is factored whole (all n columns), so that whether it factors does not depend on m:
    L_kk = sqrt(S_kk − Σ_{q<k} L_kq²), L_jk = (S_jk − Σ_{q<k} L_jq L_kq) / L_kk, the sums subtracted in
    the order q = 0, 1, … (column by column, each column's updates of the later ones along contiguous
    rows). Releases the GIL.
    """
    nf = root.shape[0]
    n = root.shape[1]
    st = np.zeros((n, n))  # st[k, j] = S_jk (j >= k), overwritten by L_jk: row k holds column k
    tiny = np.finfo(np.float64).tiny
    for f in range(nf):
        p = 0
        for j in range(n):
            rj = root[f, j]
            for k in range(j + 1):
                st[k, j] = rj * root[f, k] * coherence[f, p]
                p += 1
        if jitter:
            trace = 0.0
            for j in range(n):
                trace += st[j, j]
            add = 1e-12 * max(trace / n, tiny)
            for j in range(n):
                st[j, j] += add
        for k in range(n):
            d = st[k, k]
            if not d > 0.0:
                return False
            pivot = np.sqrt(d)
            st[k, k] = pivot
            for j in range(k + 1, n):
                st[k, j] /= pivot
            for c in range(k + 1, n):
                lck = st[k, c]
                for j in range(c, n):
                    st[c, j] -= st[k, j] * lck
        for j in range(m, n):
            out[f, j - m] = st[m, j]
    return True


@njit(cache=True, nogil=True)
def deodatis_rows_nb(h: np.ndarray, phase: np.ndarray, scale: float, b: np.ndarray) -> None:
    """The spectral rows of one column m of the Deodatis sum: b[j, l] = scale h[l, j] e^{i phase[l]} for
    l < N, 0 beyond (``h`` (N, n − m) the factors H_jm, ``phase`` (N,) [rad], ``b`` (n − m, M) complex,
    M ≥ N). Releases the GIL."""
    n_freq, n_col = h.shape
    b[:] = 0.0
    for l in range(n_freq):
        e = scale * complex(math.cos(phase[l]), math.sin(phase[l]))
        for j in range(n_col):
            b[j, l] = h[l, j] * e


@njit(cache=True, nogil=True)
def deodatis_add_nb(g: np.ndarray, m_fft: float, rate: float, dt: float, m: int, out: np.ndarray) -> None:
    """out[k, m + j] += Re(M g[j, k mod M] e^{i rate k dt}) for every step k of ``out`` (nt, n) and column
    j of ``g`` (n − m, M), numpy's inverse FFT (scaled by 1/M, which the product with M = ``m_fft`` undoes;
    exactly when M is a power of two) of the rows of :func:`deodatis_rows_nb`; ``rate`` = (m + 1) ΔΩ/n
    [rad/s], ``dt`` [s]. Releases the GIL."""
    n_col, n_rows = g.shape
    for k in range(out.shape[0]):
        theta = rate * (dt * k)
        c = math.cos(theta)
        s = math.sin(theta)
        q = k % n_rows
        for j in range(n_col):
            v = g[j, q]
            out[k, m + j] += (v.real * c - v.imag * s) * m_fft


@njit(cache=True, nogil=True)
def davenport_products_nb(
    d: np.ndarray, v: np.ndarray, rate: np.ndarray, w: np.ndarray, refresh: int, product: np.ndarray
) -> None:  # fmt: skip
    """product[j] = d[j] ∘ (Coh(Ω_j) (d[j] ∘ v)) with the Davenport coherence Coh_il = exp(rate_il |Ω_j|)
    (``d`` (N, n), ``v`` (n,), ``rate`` (n, n) [s/rad], ``w`` (N,) = |Ω| [rad/s], ``product`` (N, n)) by
    the recurrence of :func:`vfcc.hazards.wind.wind_load_cross_spectrum_products`: Coh(Ω + ΔΩ) =
    Coh(Ω) ∘ exp(rate ΔΩ) while the steps ΔΩ stay equal (within 1e-9 relative), computed directly every
    ``refresh`` frequencies and after a change of step. Releases the GIL."""
    n_w, n = d.shape
    coh = np.empty((n, n))
    factor = np.empty((n, n))
    dv = np.empty(n)
    has_factor = False
    last_step = math.nan
    for j in range(n_w):
        step = w[j] - w[j - 1] if j else math.nan
        if has_factor and j % refresh != 0 and abs(step - last_step) <= 1e-9 * abs(step):
            for a in range(n):
                for b in range(n):
                    coh[a, b] *= factor[a, b]
        else:
            for a in range(n):
                for b in range(n):
                    coh[a, b] = math.exp(rate[a, b] * w[j])
            if j:
                for a in range(n):
                    for b in range(n):
                        factor[a, b] = math.exp(rate[a, b] * step)
                has_factor = True
            last_step = step
        for b in range(n):
            dv[b] = d[j, b] * v[b]
        for a in range(n):
            acc = 0.0
            for b in range(n):
                acc += coh[a, b] * dv[b]
            product[j, a] = d[j, a] * acc
