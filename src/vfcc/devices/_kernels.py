"""Compiled (numba) kernels of the device laws and of the nonlinear stepping loop.

Arrays and scalars only. Each kernel has a plain-numpy twin that the tests compare it with:

- :func:`lugre_step` ↔ :func:`vfcc.devices.lugre.lugre_force` + :func:`vfcc.devices.lugre.lugre_update`
- :func:`bumper_step` ↔ :func:`vfcc.devices.bumper.indentation` + :func:`vfcc.devices.bumper.rubber_force`
- :func:`lugre_response_kernel` ↔ :func:`vfcc.devices.lugre.lugre_response`
- :func:`friction_pass`, :func:`bumper_pass`, :func:`controller_commands` (one step of all nodes, used by
  :func:`vfcc.simulate._kernels.nonlinear_kernel`) ↔ :func:`vfcc.simulate._nonlinear.simulate_devices_numpy`;
  :func:`controller_commands` (the one dispatch of the control laws) ↔ :func:`vfcc.control.semiactive.law_command`
- :func:`energy_kernel` ↔ :func:`vfcc.simulate._nonlinear.energy_histories_numpy`

Parameter rows follow the ``P_*`` columns of :mod:`vfcc.devices.lugre` and the ``B_*`` columns of
:mod:`vfcc.devices.bumper` (the literal indices below must match them).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit

from vfcc.devices._contact import contact_force

# LuGre columns (vfcc.devices.lugre.P_*)
_CAP, _S0, _S1, _S2, _RATIO, _VS, _VD, _MIN, _TAU, _SCALE, _RATE = 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10
# Bumper columns (vfcc.devices.bumper.B_*)
_GAP, _KR, _EXP, _XU, _KRY, _CR0, _DAMPED, _POS, _NEG, _MODEL = 0, 1, 2, 3, 4, 5, 6, 7, 8, 9
_MIN_IMPACT_VELOCITY = 1e-6
#: numba options of kernels that allocate nothing, compiled without numba's reference counting: a call
#: then costs no atomic increment and decrement of each array argument (the per-step device passes,
#: ≈ 0.2 µs per step for the three of sac20's 40 nodes; the results are the same). A function they call
#: inherits this unless it sets its own (:data:`COUNTED`).
UNCOUNTED: dict[str, Any] = {"_nrt": False}
#: numba options of a kernel that needs the runtime (allocations, BLAS) even when called from an
#: :data:`UNCOUNTED` one.
COUNTED: dict[str, Any] = {"_nrt": True}
_EXP_CUT = 6.5


@njit(cache=True)
def _lugre_core(z: float, v: float, level: float, t: np.ndarray, j: int, dt: float) -> tuple[float, float]:
    """LuGre force and exact bristle update for row ``j`` of the parameter table ``t``."""
    fc = abs(level)
    if fc < t[j, _MIN]:
        fc = t[j, _MIN]
    # exp(−r²) < 1e-18 beyond |r| = 6.5: skipped (relative effect below round-off)
    vs = t[j, _VS]
    r = v / vs
    e_s = math.exp(-r * r) if abs(r) < _EXP_CUT else 0.0
    g = fc * (1.0 + (t[j, _RATIO] - 1.0) * e_s)
    scale = fc / t[j, _CAP] if t[j, _SCALE] > 0.0 else 1.0
    s0 = t[j, _S0] * scale
    s1 = t[j, _S1] * scale
    vd = t[j, _VD]
    if vd == vs:  # the default v_d = v_s: same exponential
        s1 = s1 * e_s
    elif vd > 0.0:
        rd = v / vd
        s1 = s1 * math.exp(-rd * rd) if abs(rd) < _EXP_CUT else 0.0
    av = abs(v)
    zdot = v - s0 * av * z / g
    force = s0 * z + s1 * zdot + t[j, _S2] * v
    if av > 0.0:
        z_ss = g / s0 if v > 0.0 else -g / s0
        rate = s0 * av * dt / g
        z_new = z_ss + (z - z_ss) * math.exp(-rate) if rate < 45.0 else z_ss
    else:
        z_new = z
    return force, z_new


@njit(cache=True)
def lugre_step(z: float, v: float, level: float, p: np.ndarray, dt: float) -> tuple[float, float]:
    """LuGre force at the start of a step and the exact bristle update with v held (REFERENCE §8).

    ``p`` is one parameter row (columns ``P_*`` of :mod:`vfcc.devices.lugre`).
    Returns (force [N], z after the step [m]).
    """
    return _lugre_core(z, v, level, p.reshape(1, p.shape[0]), 0, dt)


@njit(cache=True, **UNCOUNTED)
def _bumper_core(x: float, v: float, v_imp: float, t: np.ndarray, j: int) -> tuple[float, float, float]:
    """Bumper force, indentation and impact velocity for row ``j`` of the bumper table ``t``."""
    gap = t[j, _GAP]
    side = 0.0
    if x > gap and t[j, _POS] > 0.0:
        side = 1.0
    elif x < -gap and t[j, _NEG] > 0.0:
        side = -1.0
    if side == 0.0:
        return 0.0, 0.0, 0.0
    x_r = side * x - gap
    xd = side * v
    if v_imp == 0.0:  # a new impact: remember its velocity
        v_imp = max(abs(xd), _MIN_IMPACT_VELOCITY)
    if t[j, _MODEL] > 0.0:  # another contact law than eq. 1 (vfcc.devices._contact)
        return side * contact_force(x_r, xd, v_imp, t[j]), x_r, v_imp
    n = t[j, _EXP]
    k_r = t[j, _KR]
    elastic = k_r * x_r**n
    if xd < 0.0:
        if t[j, _DAMPED] > 0.0:
            cr0 = t[j, _CR0]
            c_r = 3.0 * (1.0 - cr0 * cr0) / (2.0 * cr0 * v_imp)  # eq. 2
            factor = 1.0 + c_r * xd
            f_r = elastic * factor if factor > 0.0 else 0.0
        else:
            f_r = elastic
    elif x_r > t[j, _XU]:
        x_u = t[j, _XU]
        f_r = k_r * x_u**n + t[j, _KRY] * (x_r - x_u)
    else:
        f_r = elastic
    return side * f_r, x_r, v_imp


@njit(cache=True)
def bumper_step(x: float, v: float, v_imp: float, b: np.ndarray) -> tuple[float, float, float]:
    """Bumper force in the device convention (positive opposes positive x_c) [N] (eqs. 1–2).

    Parameters: relative displacement x [m] and velocity v [m/s] of the node, the remembered impact
    velocity v_imp [m/s] (0 when not in contact), the bumper row ``b``.
    Returns (force [N], indentation x_r ≥ 0 [m], updated impact velocity [m/s]; 0 when out of contact).
    """
    return _bumper_core(x, v, v_imp, b.reshape(1, b.shape[0]), 0)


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
# One step of all devices, vectorised over the nodes (used by the stepping loop in
# vfcc.simulate._kernels.nonlinear_kernel). The node parameters come as per-quantity arrays
# (:func:`node_arrays`), the passes are branch-free so that LLVM vectorises them over the nodes, and the
# exponentials use :func:`exp_neg` (vectorisable; within 2 ulp of libm).

#: LLVM fast-math flags of the hot loops (reassociation, FMA contraction, no signed zeros, reciprocals);
#: NaN and infinity keep their IEEE meaning so that a diverging run is still detected. The hot loops also
#: use numba's ``error_model="numpy"`` (a division by zero gives inf/NaN instead of raising), without
#: which the zero-division checks keep LLVM from vectorising them.
FASTMATH = {"reassoc", "contract", "nsz", "arcp"}

# Controller kinds of the compiled loop (vfcc.control.semiactive.KIND_CODES). To add a kind: a code
# here and in KIND_CODES, its branch in controller_commands, and its arrays in
# vfcc.simulate._nonlinear.controller_arrays.
KIND_PASSIVE_ON = 0
KIND_PASSIVE_OFF = 1
KIND_CLIPPED_LQR = 2
KIND_CLIPPED_LQG = 3
KIND_BANG_BANG = 4
KIND_MHF = 5
KIND_LOCAL = 6

#: exp(−x) is taken as 0 for x ≥ 45 (≈ 2.9e-20: below round-off wherever it multiplies)
EXP_NEG_MAX = 45.0
_EXP_TABLE_STEP = 16.0
#: exp(−i/16), i = 0 … 721 (numpy's correctly rounded exp)
_EXP_TABLE = np.exp(-np.arange(int(EXP_NEG_MAX * _EXP_TABLE_STEP) + 2) / _EXP_TABLE_STEP)
_EXP_CUT_SQ = _EXP_CUT * _EXP_CUT

# columns of the node arrays (node_arrays)
(_N_CAP, _N_INV_CAP, _N_S0, _N_S1, _N_S2, _N_RATIO1, _N_INV_VS, _N_INV_VD, _N_MIN, _N_LAG, _N_LAGGED,
 _N_SCALED, _N_HAS, _N_STEP) = range(14)  # fmt: skip
N_NODE_ARRAYS = 14


def node_arrays(lugre: np.ndarray, has_lugre: np.ndarray, dt: float) -> np.ndarray:
    """Per-quantity rows (14, nc) of the friction parameters for :func:`friction_pass`.

    Nodes without friction get harmless values (unit capacity and velocities) and ``has = 0``.
    """
    nc = lugre.shape[0]
    t = np.where(has_lugre[:, None], lugre, 1.0) if nc else lugre
    out = np.zeros((N_NODE_ARRAYS, nc))
    out[_N_CAP] = t[:, _CAP]
    out[_N_INV_CAP] = 1.0 / t[:, _CAP]
    out[_N_S0] = t[:, _S0]
    out[_N_S1] = t[:, _S1]
    out[_N_S2] = t[:, _S2]
    out[_N_RATIO1] = t[:, _RATIO] - 1.0
    out[_N_INV_VS] = 1.0 / t[:, _VS]
    vd = t[:, _VD]
    out[_N_INV_VD] = np.where(vd > 0.0, 1.0 / np.where(vd > 0.0, vd, 1.0), 0.0)  # 0: constant σ1
    out[_N_MIN] = t[:, _MIN]
    tau = t[:, _TAU]
    rate = t[:, _RATE]
    out[_N_LAGGED] = (tau > 0.0) | (rate > 0.0)  # the level has actuator dynamics (lag and/or rate limit)
    out[_N_LAG] = np.exp(-dt / np.where(tau > 0.0, tau, 1.0)) * (tau > 0.0)
    out[_N_STEP] = np.where(rate > 0.0, rate * dt, np.inf)  # largest level change per step [N]
    out[_N_SCALED] = t[:, _SCALE] > 0.0
    out[_N_HAS] = has_lugre
    return out


def separate_decay(lugre: np.ndarray, has_lugre: np.ndarray) -> bool:
    """True when some friction node has a damping decay velocity v_d other than v_s (one more exp)."""
    return bool(np.any(has_lugre & (lugre[:, _VD] != lugre[:, _VS])))


@njit(cache=True, nogil=True, fastmath=FASTMATH, error_model="numpy", inline="always")
def exp_neg(x: float) -> float:
    """exp(−x) for 0 ≤ x ≤ 45: table exp(−i/16) × degree-9 Taylor polynomial of exp(−f), f < 1/16.

    The truncation error is < 5e-17 relative, so the result is within 2 ulp of libm's; unlike a libm call
    it vectorises.
    """
    t = x * _EXP_TABLE_STEP
    i = int(t)
    f = (t - i) * (1.0 / _EXP_TABLE_STEP)
    p = 1.0 + f * (-1.0 + f * (1.0 / 2 + f * (-1.0 / 6 + f * (1.0 / 24 + f * (-1.0 / 120 + f * (
        1.0 / 720 + f * (-1.0 / 5040 + f * (1.0 / 40320 + f * (-1.0 / 362880)))))))))  # fmt: skip
    return _EXP_TABLE[i] * p


@njit(cache=True, nogil=True, fastmath=FASTMATH, error_model="numpy", **UNCOUNTED)
def controller_commands(
    kind: int,
    q: np.ndarray,
    vc: np.ndarray,
    nodes: np.ndarray,
    params: np.ndarray,
    cstate: np.ndarray,
    dt: float,
    command: np.ndarray,
) -> None:
    """Commands F_act of one step [N] (signed; the friction level is |F_act|, kept ≥ the minimum).

    The one dispatch of the control laws (codes: vfcc.control.semiactive.KIND_CODES; numpy twin
    :func:`vfcc.control.semiactive.law_command`). ``q`` is the controller's linear read-out this step
    (``ctrl_map`` s): F_req = −G s for the gain laws (clipped LQR eq. 34, LQG on the estimate, local,
    bang-bang), x_c for MHF. ``vc`` the velocities ẋ_c the law sees (estimated for LQG), ``nodes`` the
    friction node arrays (:func:`node_arrays`), ``params`` / ``cstate`` the kind's constant parameters
    and persistent state (MHF: params[0] = g [N/m]; cstate = [x_c at the last reversal, previous ẋ_c]).
    Nodes without friction get 0.

    - clipped (LQR, LQG, local), eq. 36: F_req where F_req ẋ_c > 0, saturated at F_cp sgn(F_req), else 0;
    - bang-bang: F_cp sgn(F_req) where F_req ẋ_c > 0, else 0;
    - MHF: min(g |x_c(t_r)|, F_cp) with the sign of ẋ_c (t_r: the last step with ẋ_c,k ẋ_c,k−1 ≤ 0).
    """
    nc = vc.shape[0]
    has = nodes[_N_HAS]
    cap = nodes[_N_CAP]
    if kind == KIND_PASSIVE_ON:
        for j in range(nc):
            command[j] = cap[j] * has[j]
    elif kind == KIND_CLIPPED_LQR or kind == KIND_CLIPPED_LQG or kind == KIND_LOCAL:
        for j in range(nc):  # eq. 36: dissipative requests only, saturated at F_cp
            fr = q[j]
            sat = cap[j] if fr > 0.0 else -cap[j]
            c = fr if abs(fr) < cap[j] else sat
            command[j] = c * has[j] if fr * vc[j] > 0.0 else 0.0
    elif kind == KIND_BANG_BANG:
        for j in range(nc):
            fr = q[j]
            sat = cap[j] if fr > 0.0 else -cap[j]
            command[j] = sat * has[j] if fr * vc[j] > 0.0 else 0.0
    elif kind == KIND_MHF:
        for j in range(nc):
            if vc[j] * cstate[nc + j] <= 0.0:  # ẋ_c reversed: remember the stroke
                cstate[j] = q[j]
            cstate[nc + j] = vc[j]
            lev = min(params[0, j] * abs(cstate[j]), cap[j])
            command[j] = (lev if vc[j] >= 0.0 else -lev) * has[j]
    else:  # KIND_PASSIVE_OFF
        for j in range(nc):
            command[j] = 0.0


@njit(cache=True, nogil=True, fastmath=FASTMATH, error_model="numpy", **UNCOUNTED)
def friction_pass(
    vc: np.ndarray,
    command: np.ndarray,
    nodes: np.ndarray,
    decay: bool,
    dt: float,
    z: np.ndarray,
    level: np.ndarray,
    force: np.ndarray,
) -> None:
    """LuGre forces of one step and the exact bristle and actuator updates, all nodes (REFERENCE §8).

    The same law as :func:`_lugre_core`, written without branches: ``force`` receives the friction force
    (0 where there is none); ``z`` and ``level`` are updated in place. ``decay``: some node has v_d ≠ v_s
    (σ1's decay then takes its own exponential).
    """
    inv_cap = nodes[_N_INV_CAP]
    s0c = nodes[_N_S0]
    s1c = nodes[_N_S1]
    s2 = nodes[_N_S2]
    ratio1 = nodes[_N_RATIO1]
    inv_vs = nodes[_N_INV_VS]
    inv_vd = nodes[_N_INV_VD]
    fmin = nodes[_N_MIN]
    lag = nodes[_N_LAG]
    lagged = nodes[_N_LAGGED]
    max_step = nodes[_N_STEP]
    scaled = nodes[_N_SCALED]
    has = nodes[_N_HAS]
    for j in range(vc.shape[0]):
        v = vc[j]
        target = max(abs(command[j]), fmin[j])
        lev = level[j] if lagged[j] > 0.0 else target
        r = v * inv_vs[j]
        r2 = r * r
        # exp(−(v/v_s)²), < 1e-18 beyond |r| = 6.5: set to 0. Evaluated unconditionally, then selected,
        # so that the loop has no branches and vectorises.
        e_s = exp_neg(min(r2, EXP_NEG_MAX))
        e_s = e_s if r2 < _EXP_CUT_SQ else 0.0
        if decay:
            rd = v * inv_vd[j]
            rd2 = rd * rd
            e_d = exp_neg(min(rd2, EXP_NEG_MAX))
            e_d = e_d if rd2 < _EXP_CUT_SQ else 0.0
        else:
            e_d = e_s
        g = lev * (1.0 + ratio1[j] * e_s)
        sc = lev * inv_cap[j] if scaled[j] > 0.0 else 1.0
        s0 = s0c[j] * sc
        s1 = s1c[j] * sc * e_d
        av = abs(v)
        zj = z[j]
        inv_g = 1.0 / g
        zdot = v - s0 * av * zj * inv_g
        f = s0 * zj + s1 * zdot + s2[j] * v
        rate = s0 * av * dt * inv_g
        z_ss = g / s0 if v > 0.0 else -g / s0
        e_z = exp_neg(min(rate, EXP_NEG_MAX))
        decayed = z_ss + (zj - z_ss) * e_z if rate < EXP_NEG_MAX else z_ss
        z[j] = decayed if av > 0.0 else zj
        lagged_level = target + (lev - target) * lag[j]  # first-order lag, then the rate limit
        limited = min(max(lagged_level, lev - max_step[j]), lev + max_step[j])
        level[j] = limited if lagged[j] > 0.0 else target
        force[j] = f if has[j] > 0.0 else 0.0


def contact_limits(bump: np.ndarray, has_bump: np.ndarray) -> np.ndarray:
    """Rows (2, nc) of the displacements beyond which each node's bumper is in contact [m].

    Row 0: +gap where the positive side has a bumper, else +inf; row 1: −gap where the negative side
    has one, else −inf (the contact test of :func:`_bumper_core`, as contiguous rows for
    :func:`bumper_pass`).
    """
    nc = has_bump.shape[0]
    out = np.empty((2, nc))
    on = np.asarray(has_bump, dtype=bool)
    gap = bump[:, _GAP] if nc else np.zeros(0)
    out[0] = np.where(on & (bump[:, _POS] > 0.0), gap, np.inf) if nc else out[0]
    out[1] = np.where(on & (bump[:, _NEG] > 0.0), -gap, -np.inf) if nc else out[1]
    return out


@njit(cache=True, nogil=True, fastmath=FASTMATH, error_model="numpy", **UNCOUNTED)
def bumper_pass(
    xc: np.ndarray, vc: np.ndarray, bump: np.ndarray, has_bump: np.ndarray, limits: np.ndarray,
    v_imp: np.ndarray, force: np.ndarray, indent: np.ndarray,
) -> None:  # fmt: skip
    """Adds the rubber bumper forces of one step to ``force``; records the indentations (eqs. 1–2).

    Most steps have no node in contact: one branch-free (vectorised) test over all nodes against
    ``limits`` (:func:`contact_limits`) finds that. A node out of contact only gets its indentation and
    impact velocity reset (what :func:`_bumper_core` returns out of contact); the contact law runs for
    the nodes in contact alone: the same results as the per-node pass.
    """
    upper = limits[0]
    lower = limits[1]
    contact = 0.0
    for j in range(xc.shape[0]):
        contact += 1.0 if (xc[j] > upper[j]) | (xc[j] < lower[j]) else 0.0
    if contact == 0.0:
        for j in range(xc.shape[0]):
            indent[j] = 0.0
            v_imp[j] = 0.0 if has_bump[j] else v_imp[j]
        return
    for j in range(xc.shape[0]):
        if (xc[j] > upper[j]) | (xc[j] < lower[j]):  # in contact (limits are ±inf without a bumper)
            fb, xr, v_imp[j] = _bumper_core(xc[j], vc[j], v_imp[j], bump, j)
            force[j] += fb
            indent[j] = xr
        else:
            indent[j] = 0.0
            v_imp[j] = 0.0 if has_bump[j] else v_imp[j]


#: Steps per block of :func:`energy_kernel` (its transposed block of states stays in L1).
ENERGY_BLOCK = 32


@njit(cache=True, nogil=True, fastmath=FASTMATH, error_model="numpy")
def energy_kernel(
    states: np.ndarray,
    mass: tuple[np.ndarray, np.ndarray, np.ndarray],
    stiffness: tuple[np.ndarray, np.ndarray, np.ndarray],
    damping: tuple[np.ndarray, np.ndarray, np.ndarray],
    loads: tuple[np.ndarray, np.ndarray, np.ndarray],
    u: np.ndarray,
    forces: np.ndarray,
    n_floors: int,
    dt: float,
    kinetic: np.ndarray,
    strain: np.ndarray,
    viscous: np.ndarray,
    work_in: np.ndarray,
    device_work: np.ndarray,
) -> None:  # pragma: no cover - compiled
    """Energy histories of a batch (see :func:`vfcc.simulate._nonlinear.energy_histories_numpy`).

    kinetic ½ vᵀMv, strain ½ xᵀKx, cumulative trapezoidal ∫vᵀCv dt and ∫vᵀ f_ext dt with
    f_ext = e u (u: (B, nt, m) active exogenous inputs), and per-node cumulative device work
    Σ F_k (x_c,k+1 − x_c,k) (exact for forces held over each step).

    ``mass``, ``stiffness``, ``damping`` are the nonzero entries (row, column, value) of M, K, C (3n × 3n)
    and ``loads`` those of e (3n × m). The quadratic forms are summed entry by entry over blocks of
    :data:`ENERGY_BLOCK` steps held transposed (every entry is one vector operation over the block's
    steps), instead of row by row for each step.
    """
    n3 = 3 * n_floors
    n_s = states.shape[2]
    nc = forces.shape[2]
    m = u.shape[2]
    blk = ENERGY_BLOCK
    xt = np.empty((n_s, blk))
    ut = np.empty((max(m, 1), blk))
    e_k, e_s, p_v, p_in = np.empty(blk), np.empty(blk), np.empty(blk), np.empty(blk)
    work = np.empty(nc)
    x_prev = np.empty(nc)
    for b in range(states.shape[0]):
        p_prev_v = 0.0
        p_prev_in = 0.0
        work[:] = 0.0
        for t0 in range(0, states.shape[1], blk):
            nb = min(blk, states.shape[1] - t0)
            for ll in range(nb):
                for j in range(n_s):
                    xt[j, ll] = states[b, t0 + ll, j]
                for c in range(m):
                    ut[c, ll] = u[b, t0 + ll, c]
            e_k[:] = 0.0
            e_s[:] = 0.0
            p_v[:] = 0.0
            p_in[:] = 0.0
            rows, cols, vals = mass
            for e in range(vals.shape[0]):
                w, r, c = vals[e], n3 + rows[e], n3 + cols[e]
                for ll in range(nb):
                    e_k[ll] += w * xt[r, ll] * xt[c, ll]
            rows, cols, vals = stiffness
            for e in range(vals.shape[0]):
                w, r, c = vals[e], rows[e], cols[e]
                for ll in range(nb):
                    e_s[ll] += w * xt[r, ll] * xt[c, ll]
            rows, cols, vals = damping
            for e in range(vals.shape[0]):
                w, r, c = vals[e], n3 + rows[e], n3 + cols[e]
                for ll in range(nb):
                    p_v[ll] += w * xt[r, ll] * xt[c, ll]
            rows, cols, vals = loads
            for e in range(vals.shape[0]):
                w, r, c = vals[e], n3 + rows[e], cols[e]
                for ll in range(nb):
                    p_in[ll] += w * xt[r, ll] * ut[c, ll]
            for ll in range(nb):
                t = t0 + ll
                kinetic[b, t] = 0.5 * e_k[ll]
                strain[b, t] = 0.5 * e_s[ll]
                if t == 0:
                    viscous[b, 0] = 0.0
                    work_in[b, 0] = 0.0
                else:
                    viscous[b, t] = viscous[b, t - 1] + 0.5 * (p_v[ll] + p_prev_v) * dt
                    work_in[b, t] = work_in[b, t - 1] + 0.5 * (p_in[ll] + p_prev_in) * dt
                    f = forces[b, t - 1]
                    for j in range(nc):  # the running sums stay in a small vector: one pass over F
                        work[j] += f[j] * (xt[n_floors + j, ll] - x_prev[j])
                device_work[b, t, :] = work
                for j in range(nc):
                    x_prev[j] = xt[n_floors + j, ll]
                p_prev_v = p_v[ll]
                p_prev_in = p_in[ll]
