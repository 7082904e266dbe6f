"""Exact discretisation of the linear state space (REFERENCE §10).

For Ẋ = A X + B u with u linear between samples (first-order hold, FOH) the exact solution over one step
is

    X_{k+1} = Φ X_k + (Γ1 − Γ2) u_k + Γ2 u_{k+1},
    Φ = e^{A dt},  Γ1 = ∫_0^dt e^{Aσ} dσ B,  Γ2 = ∫_0^dt e^{Aσ} (dt − σ)/dt dσ B,

and for a force held constant over the step (zero-order hold, ZOH) the input matrix is Γ1. All three come
from one matrix exponential of the augmented matrix [[A dt, B dt, 0], [0, 0, I], [0, 0, 0]] (Franklin,
Powell & Workman, *Digital Control*, §6.3), so A is never inverted — the paper's eq. 33 needs A⁻¹, which
fails for singular A and loses accuracy for stiff connectors. The paper's eq. 33 is the ZOH special case.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from vfcc._validation import FloatArray, positive_float
from vfcc.structure.model import StateSpace


@dataclass(frozen=True, eq=False)
class DiscreteModel:
    """One-step maps of the linear model for a fixed step ``dt`` [s].

    Attributes
    ----------
    Ad:
        State transition Φ = e^{A dt} (N × N).
    G0, G1:
        FOH input matrices for the exogenous inputs ``u = [a_g, p_w (n), p_b (2n)]`` at the start and
        end of a step: X_{k+1} = Φ X_k + G0 u_k + G1 u_{k+1} (N × m).
    Gf:
        ZOH input matrix of the device forces F held over the step (N × 2n).
    dt:
        Step [s].
    """

    Ad: FloatArray
    G0: FloatArray
    G1: FloatArray
    Gf: FloatArray
    dt: float
    _cache: dict[object, object] = field(default_factory=dict, repr=False, compare=False)


def foh_zoh_matrices(a: FloatArray, b: FloatArray, dt: float) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Φ, Γ1 (ZOH) and Γ2 (ramp) for ``Ẋ = a X + b u`` over a step ``dt`` [s]."""
    n, m = b.shape
    aug = np.zeros((n + 2 * m, n + 2 * m))
    aug[:n, :n] = a * dt
    aug[:n, n : n + m] = b * dt
    aug[n : n + m, n + m :] = np.eye(m)
    e = scipy.linalg.expm(aug)
    phi = e[:n, :n]
    gamma1 = e[:n, n : n + m]
    gamma2 = e[:n, n + m :]
    return phi, gamma1, gamma2


def discretize(
    state_space: StateSpace,
    dt: float,
    *,
    active_inputs: FloatArray | None = None,
    include_devices: bool = True,
) -> DiscreteModel:
    """Exact FOH (exogenous loads) / ZOH (device forces) discretisation of ``state_space``.

    Parameters
    ----------
    state_space:
        The continuous model (eq. 32).
    dt:
        Step [s].
    active_inputs:
        Boolean mask over the exogenous inputs ``u = [a_g, p_w (n), p_b (2n)]``; columns that are
        False are known to be zero, get zero matrices and cost nothing. Default: all active.
    include_devices:
        Compute the device-force matrix ``Gf`` (not needed for purely linear runs; zeros otherwise).

    The result is memoised on ``state_space`` (the same model and step are discretised once).
    """
    dt = positive_float("dt", dt, unit="s")
    b_exo = np.hstack([state_space.B_g, state_space.B_w, state_space.B_b])
    m = b_exo.shape[1]
    mask = np.ones(m, dtype=bool) if active_inputs is None else np.asarray(active_inputs, dtype=bool)
    key = ("discrete", dt, mask.tobytes(), bool(include_devices))
    cached = state_space._cache.get(key)
    if cached is None:
        cached = _discretize(state_space, dt, b_exo, mask, include_devices)
        state_space._cache[key] = cached
    return cached  # type: ignore[return-value]


def _discretize(
    state_space: StateSpace, dt: float, b_exo: FloatArray, mask: np.ndarray, include_devices: bool
) -> DiscreteModel:
    n_states, m = b_exo.shape
    g0 = np.zeros((n_states, m))
    g1 = np.zeros((n_states, m))
    if mask.any():
        phi, gamma1, gamma2 = foh_zoh_matrices(state_space.A, b_exo[:, mask], dt)
        g1[:, mask] = gamma2
        g0[:, mask] = gamma1 - gamma2
    else:
        phi = scipy.linalg.expm(state_space.A * dt)
    if include_devices:
        n_f = state_space.B_f.shape[1]
        aug = np.zeros((n_states + n_f, n_states + n_f))
        aug[:n_states, :n_states] = state_space.A * dt
        aug[:n_states, n_states:] = state_space.B_f * dt
        gf = scipy.linalg.expm(aug)[:n_states, n_states:]
    else:
        gf = np.zeros_like(state_space.B_f)
    return DiscreteModel(
        Ad=np.ascontiguousarray(phi),
        G0=np.ascontiguousarray(g0),
        G1=np.ascontiguousarray(g1),
        Gf=np.ascontiguousarray(gf),
        dt=dt,
    )
