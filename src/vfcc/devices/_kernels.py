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


# ---------------------------------------------------------------------------------------------------
# Coupled nonlinear stepping: exact linear step + device forces held over the step (ZOH).

KIND_PASSIVE_ON = 0
KIND_PASSIVE_OFF = 1
KIND_CLIPPED_LQR = 2


@njit(cache=True)
def device_forces(
    xc: np.ndarray,
    vc: np.ndarray,
    f_req: np.ndarray,
    kind: int,
    lugre: np.ndarray,
    has_lugre: np.ndarray,
    bump: np.ndarray,
    has_bump: np.ndarray,
    z: np.ndarray,
    level: np.ndarray,
    v_imp: np.ndarray,
    dt: float,
    force: np.ndarray,
    command: np.ndarray,
    indent: np.ndarray,
) -> None:
    """Device forces of one step from the node motion; updates the bristle, level and impact states.

    ``command`` receives F_act (eq. 36, signed) for the clipped LQR, F_cp for passive-on, 0 for
    passive-off. The friction level used over the step is |command| (clamped at the minimum), or the
    lagged actuator level when the time constant is > 0.
    """
    for j in range(xc.shape[0]):
        f = 0.0
        cmd = 0.0
        if has_lugre[j]:
            row = lugre[j]
            cap = row[_CAP]
            if kind == KIND_PASSIVE_ON:
                cmd = cap
            elif kind == KIND_CLIPPED_LQR:
                fr = f_req[j]
                if fr * vc[j] > 0.0:  # eq. 36: dissipative
                    if abs(fr) < cap:
                        cmd = fr
                    else:
                        cmd = cap if fr > 0.0 else -cap
            target = abs(cmd)
            if target < row[_MIN]:
                target = row[_MIN]
            tau = row[_TAU]
            lev = level[j] if tau > 0.0 else target
            fj, z[j] = lugre_step(z[j], vc[j], lev, row, dt)
            f += fj
            level[j] = target + (lev - target) * math.exp(-dt / tau) if tau > 0.0 else target
        if has_bump[j]:
            fb, xr, v_imp[j] = bumper_step(xc[j], vc[j], v_imp[j], bump[j])
            f += fb
            indent[j] = xr
        else:
            indent[j] = 0.0
        force[j] = f
        command[j] = cmd


@njit(cache=True, fastmath=True)
def _matvec(a: np.ndarray, x: np.ndarray, out: np.ndarray) -> None:
    for i in range(a.shape[0]):
        s = 0.0
        for j in range(a.shape[1]):
            s += a[i, j] * x[j]
        out[i] = s


@njit(cache=True, fastmath=True)
def _add_matvec(a: np.ndarray, x: np.ndarray, out: np.ndarray) -> None:
    for i in range(a.shape[0]):
        s = 0.0
        for j in range(a.shape[1]):
            s += a[i, j] * x[j]
        out[i] += s


@njit(cache=True)
def nonlinear_kernel(
    ad: np.ndarray,
    gf: np.ndarray,
    out_map: np.ndarray,
    drive: np.ndarray,
    s0: np.ndarray,
    pair_index: np.ndarray,
    pair_coef: np.ndarray,
    single_index: np.ndarray,
    single_coef: np.ndarray,
    modal: bool,
    kind: int,
    lugre: np.ndarray,
    has_lugre: np.ndarray,
    bump: np.ndarray,
    has_bump: np.ndarray,
    level0: np.ndarray,
    dt: float,
    states: np.ndarray,
    forces: np.ndarray,
    commands: np.ndarray,
    indents: np.ndarray,
) -> None:
    """Nonlinear time stepping of a batch of records.

    Coordinates s are either the physical state X (``modal=False``; transition ``ad`` dense) or the
    real modal coordinates z = T⁻¹ X (``modal=True``; transition given by the 2×2 and 1×1 blocks,
    ``ad`` unused). Per step k::

        y_k = out_map s_k             (y = [x_c (nc); ẋ_c (nc); F_req (nc)], F_req only for the LQR)
        F_k = devices(y_k)            (held over the step)
        s_{k+1} = Φ s_k + drive_k + gf F_k

    Shapes: drive (B, nt-1, N), s0 (B, N), out_map (2nc or 3nc, N), gf (N, nc); outputs states
    (B, nt, N), forces / commands / indents (B, nt, nc).
    """
    n_rec = drive.shape[0]
    nt = drive.shape[1] + 1
    n_s = s0.shape[1]
    nc = gf.shape[1]
    n_out = out_map.shape[0]
    y = np.empty(n_out)
    z = np.empty(nc)
    level = np.empty(nc)
    v_imp = np.empty(nc)
    f_req = np.zeros(nc)
    for b in range(n_rec):
        for i in range(n_s):
            states[b, 0, i] = s0[b, i]
        z[:] = 0.0
        v_imp[:] = 0.0
        level[:] = level0
        for k in range(nt):
            sk = states[b, k]
            _matvec(out_map, sk, y)
            if n_out > 2 * nc:
                for j in range(nc):
                    f_req[j] = y[2 * nc + j]
            device_forces(
                y[:nc], y[nc : 2 * nc], f_req, kind, lugre, has_lugre, bump, has_bump,
                z, level, v_imp, dt, forces[b, k], commands[b, k], indents[b, k],
            )  # fmt: skip
            if k == nt - 1:
                break
            sn = states[b, k + 1]
            if modal:
                q = drive[b, k]
                for p in range(pair_index.shape[0]):
                    i = pair_index[p]
                    u = sk[i]
                    w = sk[i + 1]
                    sn[i] = pair_coef[p, 0] * u + pair_coef[p, 1] * w + q[i]
                    sn[i + 1] = pair_coef[p, 2] * u + pair_coef[p, 3] * w + q[i + 1]
                for s in range(single_index.shape[0]):
                    i = single_index[s]
                    sn[i] = single_coef[s] * sk[i] + q[i]
            else:
                _matvec(ad, sk, sn)
                for i in range(n_s):
                    sn[i] += drive[b, k, i]
            _add_matvec(gf, forces[b, k], sn)
