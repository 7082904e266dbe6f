"""Compiled (numba) kernels of the device laws and of the nonlinear stepping loop.

Arrays and scalars only. Each kernel has a plain-numpy twin that the tests compare it with:

- :func:`lugre_step` ↔ :func:`vfcc.devices.lugre.lugre_force` + :func:`vfcc.devices.lugre.lugre_update`
- :func:`bumper_step` ↔ :func:`vfcc.devices.bumper.indentation` + :func:`vfcc.devices.bumper.rubber_force`
- :func:`lugre_response_kernel` ↔ :func:`vfcc.devices.lugre.lugre_response`
- :func:`nonlinear_kernel` ↔ :func:`vfcc.simulate._nonlinear.step_numpy`

Parameter rows follow the ``P_*`` columns of :mod:`vfcc.devices.lugre` and the ``B_*`` columns of
:mod:`vfcc.devices.bumper` (the literal indices below must match them).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# LuGre columns (vfcc.devices.lugre.P_*)
_CAP, _S0, _S1, _S2, _RATIO, _VS, _VD, _MIN, _TAU, _SCALE = 0, 1, 2, 3, 4, 5, 6, 7, 8, 9
# Bumper columns (vfcc.devices.bumper.B_*)
_GAP, _KR, _EXP, _XU, _KRY, _CR0, _DAMPED, _POS, _NEG = 0, 1, 2, 3, 4, 5, 6, 7, 8
_MIN_IMPACT_VELOCITY = 1e-6


@njit(cache=True)
def lugre_step(z: float, v: float, level: float, p: np.ndarray, dt: float) -> tuple[float, float]:
    """LuGre force at the start of a step and the exact bristle update with v held (REFERENCE §8).

    Returns (force [N], z after the step [m]).
    """
    fc = abs(level)
    if fc < p[_MIN]:
        fc = p[_MIN]
    r = v / p[_VS]
    g = fc * (1.0 + (p[_RATIO] - 1.0) * math.exp(-r * r)) if abs(r) < 40.0 else fc
    scale = fc / p[_CAP] if p[_SCALE] > 0.0 else 1.0
    s0 = p[_S0] * scale
    s1 = p[_S1] * scale
    if p[_VD] > 0.0:
        rd = v / p[_VD]
        s1 = s1 * math.exp(-rd * rd) if abs(rd) < 40.0 else 0.0
    av = abs(v)
    zdot = v - s0 * av * z / g
    force = s0 * z + s1 * zdot + p[_S2] * v
    if av > 0.0:
        z_ss = g / s0 if v > 0.0 else -g / s0
        z_new = z_ss + (z - z_ss) * math.exp(-s0 * av * dt / g)
    else:
        z_new = z
    return force, z_new


@njit(cache=True)
def bumper_step(x: float, v: float, v_imp: float, b: np.ndarray) -> tuple[float, float, float]:
    """Bumper force in the device convention (positive opposes positive x_c) [N] (eqs. 1–2).

    Parameters: relative displacement x [m] and velocity v [m/s] of the node, the remembered impact
    velocity v_imp [m/s] (0 when not in contact), the bumper row ``b``.
    Returns (force [N], indentation x_r ≥ 0 [m], updated impact velocity [m/s]; 0 when out of contact).
    """
    gap = b[_GAP]
    side = 0.0
    if x > gap and b[_POS] > 0.0:
        side = 1.0
    elif x < -gap and b[_NEG] > 0.0:
        side = -1.0
    if side == 0.0:
        return 0.0, 0.0, 0.0
    x_r = side * x - gap
    xd = side * v
    if v_imp == 0.0:  # a new impact: remember its velocity
        v_imp = max(abs(xd), _MIN_IMPACT_VELOCITY)
    n = b[_EXP]
    elastic = b[_KR] * x_r**n
    if xd < 0.0:
        if b[_DAMPED] > 0.0:
            c_r = 3.0 * (1.0 - b[_CR0] * b[_CR0]) / (2.0 * b[_CR0] * v_imp)  # eq. 2
            factor = 1.0 + c_r * xd
            f_r = elastic * factor if factor > 0.0 else 0.0
        else:
            f_r = elastic
    elif x_r > b[_XU]:
        f_r = b[_KR] * b[_XU] ** n + b[_KRY] * (x_r - b[_XU])
    else:
        f_r = elastic
    return side * f_r, x_r, v_imp


@njit(cache=True)
def lugre_response_kernel(
    velocity: np.ndarray, level: np.ndarray, dt: float, p: np.ndarray, z0: float
) -> tuple[np.ndarray, np.ndarray]:
    """Friction force under a prescribed velocity held over each step; level per step [N]."""
    nt = velocity.shape[0]
    force = np.empty(nt)
    zs = np.empty(nt)
    z = z0
    for k in range(nt):
        f, z = lugre_step(z, velocity[k], level[k], p, dt)
        force[k] = f
        zs[k] = z
    return force, zs
