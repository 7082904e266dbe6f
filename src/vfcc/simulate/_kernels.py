"""Compiled inner loops of the time stepping (numba), each with a plain-numpy twin.

Only arrays and scalars cross this boundary. The building blocks are shaped so that a nonlinear driver
(devices, controllers) can reuse them: one exact linear step is

    X_{k+1} = Φ X_k + r_k + Γ_f F_k,

where ``r_k = G0 u_k + G1 u_{k+1}`` is the exogenous drive of step k (precomputed for all steps with one
matrix product, :func:`exogenous_drive`) and ``F_k`` are device forces held over the step.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from vfcc._validation import FloatArray


def exogenous_drive(g0: FloatArray, g1: FloatArray, inputs: FloatArray) -> FloatArray:
    """r_k = G0 u_k + G1 u_{k+1} for every step: inputs (nt, m) → drive (nt-1, N).

    Input columns that are zero throughout cost nothing.
    """
    active = np.flatnonzero(np.any(inputs != 0.0, axis=0))
    if active.size == 0:
        return np.zeros((inputs.shape[0] - 1, g0.shape[0]))
    u = inputs[:, active]
    return u[:-1] @ g0[:, active].T + u[1:] @ g1[:, active].T


@njit(cache=True, fastmath=True)
def matvec_into(a: FloatArray, x: FloatArray, r: FloatArray, out: FloatArray) -> None:  # pragma: no cover
    """out = a @ x + r (one exact linear step with its drive r)."""
    n_rows, n_cols = a.shape
    for i in range(n_rows):
        s = r[i]
        for j in range(n_cols):
            s += a[i, j] * x[j]
        out[i] = s


@njit(cache=True, fastmath=True)
def add_matvec(a: FloatArray, x: FloatArray, out: FloatArray) -> None:  # pragma: no cover
    """out += a @ x (adds a held device force Γ_f F to a step)."""
    n_rows, n_cols = a.shape
    for i in range(n_rows):
        s = 0.0
        for j in range(n_cols):
            s += a[i, j] * x[j]
        out[i] += s


@njit(cache=True)
def advance_linear(
    ad: FloatArray, drive: FloatArray, x0: FloatArray, states: FloatArray
) -> None:  # pragma: no cover
    """Fill ``states`` (nt, N) with X_0 = x0 and X_{k+1} = Φ X_k + r_k."""
    states[0, :] = x0
    for k in range(drive.shape[0]):
        matvec_into(ad, states[k], drive[k], states[k + 1])


@njit(cache=True)
def advance_linear_batch(
    ad: FloatArray, drive: FloatArray, x0: FloatArray, states: FloatArray
) -> None:  # pragma: no cover
    """Batched :func:`advance_linear`: drive (B, nt-1, N), x0 (B, N), states (B, nt, N)."""
    for b in range(drive.shape[0]):
        advance_linear(ad, drive[b], x0[b], states[b])


def advance_linear_numpy(ad: FloatArray, drive: FloatArray, x0: FloatArray, states: FloatArray) -> None:
    """Plain-numpy twin of :func:`advance_linear`."""
    states[0, :] = x0
    for k in range(drive.shape[0]):
        states[k + 1, :] = ad @ states[k] + drive[k]


def advance_linear_batch_numpy(ad: FloatArray, drive: FloatArray, x0: FloatArray, states: FloatArray) -> None:
    """Plain-numpy twin of :func:`advance_linear_batch` (all records advance together)."""
    states[:, 0, :] = x0
    adt = np.ascontiguousarray(ad.T)
    for k in range(drive.shape[1]):
        states[:, k + 1, :] = states[:, k, :] @ adt + drive[:, k, :]
