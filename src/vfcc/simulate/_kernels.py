"""Compiled inner loops of the time stepping (numba), each with a plain-numpy twin.

Only arrays and scalars cross this boundary. The building blocks are shaped so that a nonlinear driver
(devices, controllers) can reuse them: one exact linear step is

    X_{k+1} = Φ X_k + r_k + Γ_f F_k,

where ``r_k = G0 u_k + G1 u_{k+1}`` is the exogenous drive of step k (precomputed for all steps with one
matrix product, :func:`exogenous_drive`) and ``F_k`` are device forces held over the step.
"""

from __future__ import annotations

import concurrent.futures
import itertools
import os
from collections.abc import Callable

import numpy as np
import scipy.linalg
from numba import njit

from vfcc._validation import FloatArray
from vfcc.devices import _kernels as dkn
from vfcc.errors import InvalidInputError

#: LLVM fast-math flags of the hot loops (NaN and infinity keep their IEEE meaning)
_FASTMATH = dkn.FASTMATH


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


# ---------------------------------------------------------------------------------------------------
# Row-segmented matrices: the structure-exploiting form of the per-step products.
#
# Over one short step the exact transition Φ = e^{A dt} couples a state only with states a few floors away
# (its entries decay like (ω dt)^k / k! with the floor distance k), and a held node force reaches only
# nearby states. Each row keeps its entries that matter as a few contiguous runs ("segments") of columns.

SegArrays = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]

#: Entries below this fraction of their row's largest (after balancing the units, see
#: :func:`segmented`) are dropped: their contribution is far below the round-off of the dense product
#: (≈ N·2⁻⁵³ ≈ 1e-14 of the row), so results change only at round-off level.
DROP_TOLERANCE = 1e-19
#: Gaps of fewer zero columns than this between two runs are filled (one longer run is cheaper).
_MERGE_GAP = 8


class Segmented:
    """A matrix stored as contiguous column runs per row (``out = M x`` costs Σ run lengths).

    Attributes: ``row_ptr`` (rows + 1) into the run arrays ``col`` (first column), ``off`` (offset of
    the run's values in ``values``) and ``length``; ``shape`` of the dense matrix.
    """

    def __init__(self, dense: FloatArray, keep: np.ndarray, *, merge_gap: int = _MERGE_GAP) -> None:
        rows: list[list[tuple[int, int]]] = []
        for i in range(dense.shape[0]):
            cols = np.flatnonzero(keep[i])
            runs: list[tuple[int, int]] = []
            for c in cols:
                if runs and c - (runs[-1][0] + runs[-1][1]) < merge_gap:
                    runs[-1] = (runs[-1][0], int(c) - runs[-1][0] + 1)
                else:
                    runs.append((int(c), 1))
            rows.append(runs)
        counts = [len(r) for r in rows]
        self.row_ptr = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
        flat = [run for r in rows for run in r]
        self.col = np.array([c for c, _ in flat], dtype=np.int64)
        self.length = np.array([n for _, n in flat], dtype=np.int64)
        self.off = np.concatenate([[0], np.cumsum(self.length)[:-1]]).astype(np.int64)
        row_of = np.repeat(np.arange(dense.shape[0]), counts)
        self.values = np.concatenate(
            [dense[i, c : c + n] for i, (c, n) in zip(row_of, flat, strict=True)] or [np.zeros(0)]
        ).astype(np.float64)
        self.shape = dense.shape

    @property
    def stored(self) -> int:
        """Number of stored entries (the multiply-adds of one product)."""
        return int(self.values.size)

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, FloatArray]:
        """(row_ptr, col, off, length, values) for the compiled product :func:`seg_matvec`."""
        return self.row_ptr, self.col, self.off, self.length, self.values

    def dense(self) -> FloatArray:
        """The stored matrix as a dense array (dropped entries are zero)."""
        out = np.zeros(self.shape)
        for i in range(self.shape[0]):
            for s in range(self.row_ptr[i], self.row_ptr[i + 1]):
                c, n, o = self.col[s], self.length[s], self.off[s]
                out[i, c : c + n] = self.values[o : o + n]
        return out


def kept_entries(
    matrix: FloatArray, column_scale: FloatArray | None = None, tolerance: float = DROP_TOLERANCE
) -> tuple[FloatArray, np.ndarray]:
    """(matrix as floats, mask of the entries kept: |M_ij| s_j > tolerance · max_l |M_il| s_l and M_ij ≠ 0):
    the one dropping rule of :func:`segmented` and :func:`banded`."""
    m = np.asarray(matrix, dtype=float)
    scaled = np.abs(m) if column_scale is None else np.abs(m) * np.asarray(column_scale)[None, :]
    row_max = scaled.max(axis=1, initial=0.0)[:, None]
    return m, (scaled > tolerance * row_max) & (m != 0.0)


def segmented(
    matrix: FloatArray,
    column_scale: FloatArray | None = None,
    *,
    tolerance: float = DROP_TOLERANCE,
    merge_gap: int = _MERGE_GAP,
) -> Segmented:
    """Row-segmented form of ``matrix`` keeping |M_ij| s_j > tolerance · max_l |M_il| s_l.

    ``column_scale`` s (typical magnitude of each multiplied quantity, e.g. from
    :func:`balanced_scale`) makes the rule independent of the units; ``tolerance = 0`` keeps every
    non-zero entry (exact). Runs closer than ``merge_gap`` columns are merged (a large value: one run
    per row, from its first to its last kept column).
    """
    m, keep = kept_entries(matrix, column_scale, tolerance)
    return Segmented(m, keep, merge_gap=merge_gap)


# ---------------------------------------------------------------------------------------------------
# Column-banded matrices: the step product as column updates (axpy) instead of row dot products.
#
# A row dot product ends in a dependent chain of additions and a horizontal sum per row; updating the
# output by BAND_GROUP columns at a time keeps every multiply-add independent and reads each stored
# coefficient once, so the product runs at the rate the machine streams the matrix from L2. Rows
# ordered like the columns (the states in their w order) keep each group's rows one short band.

BandArrays = tuple[np.ndarray, np.ndarray, np.ndarray]

#: Columns per group of :func:`band_matvec_plus` (one pass over the group's band of the output).
BAND_GROUP = 4
#: A group's band starts and ends at a multiple of this many rows (or at the last row): whole vectors of
#: the output, so that the compiled product has no scalar remainder loop per group.
BAND_ALIGN = 8


class ColumnBands:
    """A matrix stored by groups of :data:`BAND_GROUP` columns, each with the band of rows it touches.

    Attributes: ``values`` (groups · BAND_GROUP, rows), the transposed matrix padded with zero columns,
    ``start`` / ``end`` (groups) the band [start, end) of rows that holds every kept entry of the group's
    columns, widened to multiples of :data:`BAND_ALIGN` rows (or to the last row); ``shape`` of the
    matrix. ``out = M x`` costs Σ (end − start) · BAND_GROUP multiply-adds and reads x at
    groups · BAND_GROUP positions (x is padded to that length). The zeros of a band add exactly 0 to a
    finite sum, so the widening changes no result.
    """

    def __init__(self, matrix: FloatArray, keep: np.ndarray) -> None:
        rows, cols = matrix.shape
        groups = -(-cols // BAND_GROUP)
        self.values = np.zeros((groups * BAND_GROUP, rows))
        self.values[:cols] = np.where(keep, matrix, 0.0).T
        self.start = np.zeros(groups, dtype=np.int64)
        self.end = np.zeros(groups, dtype=np.int64)
        for g in range(groups):
            hit = np.flatnonzero(keep[:, g * BAND_GROUP : (g + 1) * BAND_GROUP].any(axis=1))
            if hit.size:
                self.start[g] = hit[0] - hit[0] % BAND_ALIGN
                self.end[g] = min(-(-(hit[-1] + 1) // BAND_ALIGN) * BAND_ALIGN, rows)
        self.shape = (rows, cols)

    @property
    def stored(self) -> int:
        """Multiply-adds of one product (the bands' entries)."""
        return int(((self.end - self.start) * BAND_GROUP).sum())

    @property
    def width(self) -> int:
        """Length of the (padded) vector the product reads."""
        return int(self.values.shape[0])

    def arrays(self) -> BandArrays:
        """(values, start, end) for the compiled product :func:`band_matvec_plus`."""
        return self.values, self.start, self.end

    def dense(self) -> FloatArray:
        """The stored matrix as a dense array (dropped entries are zero)."""
        return np.ascontiguousarray(self.values[: self.shape[1]].T)


def banded(
    matrix: FloatArray, column_scale: FloatArray | None = None, *, tolerance: float = DROP_TOLERANCE
) -> ColumnBands:
    """Column-banded form of ``matrix`` keeping the entries :func:`segmented` keeps (same rule)."""
    m, keep = kept_entries(matrix, column_scale, tolerance)
    return ColumnBands(m, keep)


def balanced_scale(square: FloatArray) -> FloatArray:
    """Column scale d of the diagonal similarity that balances ``square`` (LAPACK gebal, no permutation).

    D⁻¹ M D has comparable row and column norms: d_j is the magnitude of the j-th quantity in the units
    that make the step map well scaled (e.g. velocities ≈ ω × displacements).
    """
    _, (scale, _) = scipy.linalg.matrix_balance(square, permute=False, separate=True)
    return np.asarray(scale, dtype=float)


@njit(cache=True, nogil=True, fastmath=_FASTMATH, error_model="numpy", **dkn.UNCOUNTED)
def seg_matvec(matrix: SegArrays, x: FloatArray, out: FloatArray) -> None:  # pragma: no cover
    """out = M x for a row-segmented M (``matrix`` = :meth:`Segmented.arrays`)."""
    row_ptr, col, off, length, values = matrix
    for i in range(row_ptr.shape[0] - 1):
        s = 0.0
        for r in range(row_ptr[i], row_ptr[i + 1]):
            o = np.uint64(off[r])  # unsigned indices: no negative-index wrap-around, so LLVM vectorises
            c = np.uint64(col[r])
            for t in range(np.uint64(length[r])):
                s += values[o + t] * x[c + t]
        out[i] = s


@njit(cache=True, nogil=True, fastmath=_FASTMATH, error_model="numpy", **dkn.UNCOUNTED)
def band_matvec_plus(matrix: BandArrays, x: FloatArray, add: FloatArray, out: FloatArray) -> None:  # pragma: no cover
    """out = M x + ``add`` for a column-banded M (``matrix`` = :meth:`ColumnBands.arrays`; x of its width)."""
    values, start, end = matrix
    for i in range(out.shape[0]):
        out[i] = add[i]
    for g in range(start.shape[0]):
        j = 4 * g  # BAND_GROUP columns per pass
        x0, x1, x2, x3 = x[j], x[j + 1], x[j + 2], x[j + 3]
        for i in range(np.uint64(start[g]), np.uint64(end[g])):  # unsigned: no wrap-around test, vectorises
            out[i] += values[j, i] * x0 + values[j + 1, i] * x1 + values[j + 2, i] * x2 + values[j + 3, i] * x3


#: Steps per block of the loads' drive G0 u_k + G1 u_{k+1}, computed ahead by two BLAS products
#: (:func:`load_drive_block`): two (block × N) buffers, a few hundred kB, stay in L2.
DRIVE_BLOCK = 256


@njit(cache=True, nogil=True, fastmath=_FASTMATH, error_model="numpy", **dkn.COUNTED)
def load_drive_block(
    u: FloatArray, g0t: FloatArray, g1t: FloatArray, k: int, buf0: FloatArray, buf1: FloatArray
) -> int:  # pragma: no cover
    """buf0[l] = G0 u_{k+l} + G1 u_{k+l+1} for l < L (the returned block length, L ≤ ``buf0`` rows).

    ``u`` (nt, m) are one record's loads, ``g0t``/``g1t`` (m, N) the transposed load maps of the loop
    state (the drive does not depend on the state: it is taken out of the step product, whose memory
    traffic bounds the loop)."""
    k1 = min(k + buf0.shape[0], u.shape[0] - 1)
    n = k1 - k
    np.dot(u[k:k1], g0t, buf0[:n])
    np.dot(u[k + 1 : k1 + 1], g1t, buf1[:n])
    for l in range(n):
        for i in range(buf0.shape[1]):
            buf0[l, i] += buf1[l, i]
    return n


# ---------------------------------------------------------------------------------------------------
# The nonlinear stepping loop: exact linear step + devices + controller (vfcc.simulate._nonlinear).



@njit(cache=True, nogil=True, inline="always")
def _store_device_state(
    z: FloatArray, level: FloatArray, v_imp: FloatArray, cstate: FloatArray, out: FloatArray
) -> None:  # pragma: no cover
    """out = [z | level | v_imp | cstate] (the layout of the loops' ``device_state``; loops, which
    allocate nothing)."""
    nc = z.shape[0]
    for j in range(nc):
        out[j] = z[j]
        out[nc + j] = level[j]
        out[2 * nc + j] = v_imp[j]
    for j in range(cstate.shape[0]):
        out[3 * nc + j] = cstate[j]


def device_state0(n_rec: int, level0: FloatArray, ctrl_state0: FloatArray) -> FloatArray:
    """The ``device_state`` (B, 3 nc + c) of records at rest: z = 0, the initial friction levels,
    no impact, the controller's initial state."""
    nc = level0.shape[0]
    row = np.concatenate([np.zeros(nc), level0, np.zeros(nc), ctrl_state0])
    return np.tile(row.astype(float), (n_rec, 1))


@njit(cache=True, nogil=True, fastmath=_FASTMATH, error_model="numpy")
def nonlinear_kernel(
    step: BandArrays,
    row_state: np.ndarray,
    layout: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    read_index: np.ndarray,
    read: SegArrays,
    ctrl: BandArrays,
    u: FloatArray,
    load_t: tuple[FloatArray, FloatArray],
    s0: FloatArray,
    kind: int,
    ctrl_params: FloatArray,
    device_state: FloatArray,
    obs_phi: FloatArray,
    obs_gamma: FloatArray,
    meas: SegArrays,
    noise: FloatArray,
    vel0: int,
    nodes: FloatArray,
    decay: bool,
    bump: FloatArray,
    has_bump: np.ndarray,
    limits: FloatArray,
    dt: float,
    states: FloatArray,
    forces: FloatArray,
    commands: FloatArray,
    indents: FloatArray,
) -> None:  # pragma: no cover
    """Nonlinear time stepping of a batch of records (REFERENCE §10): the step and the controller read-out
    are column-banded products, the sensor read-outs row-segmented.

    The working vector w_k holds the loop state s_k (physical X or real modal z), the device forces F_k
    held over the step and the m active exogenous inputs u_k, u_{k+1}, at the positions ``layout`` =
    (state, force, u_k, u_{k+1} positions): w = [s_k in row order | zero pad | F_k | u_k | u_{k+1}]
    (``_nonlinear._w_positions``). The step writes s_{k+1} straight into the first slots of the other of
    two working vectors, and ``ctrl`` reads s_k from the first slots of w_k. Per step k::

        y_k = [x_c; ẋ_c] = w_k[state positions of read_index] (or ``read`` w_k),  q_k = ``ctrl`` w_k
        F_act = controller(kind, q_k, ẋ_c)                   (devices._kernels.controller_commands)
                (LQG: q_k = −G_f X̂_k with ``ctrl_params`` = −G_f, and the estimated ẋ_c = X̂_k[vel0:])
        F_k = friction(F_act, ẋ_c) + bumpers(x_c, ẋ_c)       (held over the step)
        s_{k+1} = ``step`` w_k + d_k = Φ s_k + Γ_f F_k + G0 u_k + G1 u_{k+1}   (exact: FOH loads, ZOH forces)

    ``step`` is column-banded (:class:`ColumnBands`); its row r is the state ``row_state[r]``, held at
    w position r (states and forces each in reverse Cuthill–McKee order, so that each group of columns
    touches one short band of rows).

    The drive d_k = G0 u_k + G1 u_{k+1} of the loads does not depend on the state: with ``load_t`` =
    (G0ᵀ, G1ᵀ) ((m, N) in loop coordinates) it is computed ahead for blocks of :data:`DRIVE_BLOCK` steps with
    two BLAS products and ``step`` holds only the state and force columns of w (the u_k positions of w are
    still filled for the LQG sensors); with ``load_t`` of 0 rows, ``step`` holds the load columns too.

    LQG (``kind`` = KIND_CLIPPED_LQG): the persistent controller state is the estimate X̂ (physical
    coordinates); after the forces, y_k = ``meas`` w_k (= C X_k + D F_k + E u_k) and the measured force
    get the noise ``noise[b, k]`` = [w_k (nc), v_k (ny)] and drive X̂_{k+1} = ``obs_phi`` X̂_k +
    ``obs_gamma`` [F_k + w_k; y_k + v_k] (the estimator discretised exactly, ZOH).

    ``device_state`` (B, 3 nc + c) holds each record's device and controller state at the first step,
    [z | friction level | impact velocity | controller state], and receives it as it is at the start of
    the last step (before that step's device pass): a run continued from the last step with it and
    s0 = the last state is the same run (:func:`device_state0`; time chunks).

    Shapes: u (B, nt, m), s0 (B, N); outputs states (B, nt, N), forces / commands / indents (B, nt, nc).
    """
    n_s = s0.shape[1]
    nc = forces.shape[2]
    state_pos = layout[0]
    n_w = max(step[0].shape[0], ctrl[0].shape[0])  # ≥ the products' (padded) widths and every position
    for positions in layout:
        for p in positions:
            n_w = max(n_w, p + 1)
    read_w = np.empty(read_index.shape[0], dtype=np.int64)  # positions in w of [x_c; ẋ_c]
    for j in range(read_index.shape[0]):
        read_w[j] = state_pos[read_index[j]]
    n_q = max(ctrl[0].shape[1], nc)
    n_drive = DRIVE_BLOCK if load_t[0].shape[0] else 0  # 0: the loads are in the step product
    work = (  # the scratch vectors of _record_steps, in its order
        np.zeros(n_w), np.zeros(n_w),  # w_k (the step writes s_{k+1} into the first slots of w_{k+1})
        np.empty(2 * nc), np.zeros(n_q), np.zeros(n_q),  # y = [x_c; ẋ_c], q, a zero q
        np.empty(nc), np.empty(nc), np.empty(nc),  # z, friction level, impact velocity
        np.empty(device_state.shape[1] - 3 * nc),  # controller state
        np.zeros(max(meas[0].shape[0] - 1, 0)), np.zeros(obs_gamma.shape[1]),  # LQG: sensors, estimator input,
        np.zeros(obs_phi.shape[0]), np.zeros(nc),  # next estimate, estimated ẋ_c
        np.zeros((n_drive, n_s)), np.zeros((n_drive, n_s)), np.zeros(n_s),  # the loads' drive blocks, no drive
    )  # fmt: skip
    maps = (step, row_state, layout, read_w, read, ctrl, load_t)
    law = (kind, ctrl_params, nodes, decay, bump, has_bump, limits, dt)
    estimator = (obs_phi, obs_gamma, meas, vel0)
    for b in range(u.shape[0]):
        record = (u[b], s0[b], noise[b], device_state[b], states[b], forces[b], commands[b], indents[b])
        _record_steps(maps, law, estimator, record, work)


@njit(cache=True, nogil=True, fastmath=_FASTMATH, error_model="numpy", **dkn.UNCOUNTED)
def _record_steps(
    maps: tuple, law: tuple, estimator: tuple, record: tuple, work: tuple
) -> None:  # pragma: no cover
    """The time steps of one record for :func:`nonlinear_kernel` (its arguments grouped; ``work``: its
    scratch vectors). Compiled without numba's reference counting (:data:`vfcc.devices._kernels.UNCOUNTED`:
    it allocates nothing), so that the views and calls of each step cost no atomic increments and
    decrements."""
    step, row_state, layout, read_w, read, ctrl, load_t = maps
    kind, ctrl_params, nodes, decay, bump, has_bump, limits, dt = law
    obs_phi, obs_gamma, meas, vel0 = estimator
    u, s0, noise, dev, states, forces, commands, indents = record
    w_cur, w_next, y, q, no_q, z, level, v_imp, cstate, y_meas, obs_in, x_next, v_hat, drive, drive1, no_drive = work
    nt, m = u.shape
    n_s = s0.shape[0]
    nc = forces.shape[1]
    state_pos, force_pos, u0_pos, u1_pos = layout
    g0t, g1t = load_t
    m_drive = g0t.shape[0]
    xc = y[:nc]
    vc = y[nc:]
    gather = read_w.shape[0] > 0
    control = ctrl[0].shape[1] > 0
    lqg = kind == dkn.KIND_CLIPPED_LQG
    n_hat = obs_phi.shape[0]
    ny = y_meas.shape[0]
    for j in range(nc):  # loops, not slice assignments (those allocate a temporary)
        z[j] = dev[j]
        level[j] = dev[nc + j]
        v_imp[j] = dev[2 * nc + j]
    for j in range(cstate.shape[0]):
        cstate[j] = dev[3 * nc + j]
    w_cur[:] = 0.0
    w_next[:] = 0.0
    for i in range(n_s):
        w_cur[state_pos[i]] = s0[i]
        states[0, i] = s0[i]
    block_start = block_end = 0
    for k in range(nt):
        if m_drive > 0 and k == block_end and k < nt - 1:
            block_start = k
            block_end = k + load_drive_block(u, g0t, g1t, k, drive, drive1)
        if k == nt - 1:  # the state a continued run starts from
            _store_device_state(z, level, v_imp, cstate, dev)
        if gather:
            for j in range(2 * nc):
                y[j] = w_cur[read_w[j]]
        else:  # modal: the states are the first slots of w, in their own order
            seg_matvec(read, w_cur, y)
        if control:
            band_matvec_plus(ctrl, w_cur, no_q, q)
        fk = forces[k]
        if lqg:  # F_req = −G_f X̂ and the estimated ẋ_c
            for j in range(nc):
                acc = 0.0
                for i in range(n_hat):
                    acc += ctrl_params[j, i] * cstate[i]
                q[j] = acc
                v_hat[j] = cstate[vel0 + j]
            dkn.controller_commands(kind, q, v_hat, nodes, ctrl_params, cstate, dt, commands[k])
        else:
            dkn.controller_commands(kind, q, vc, nodes, ctrl_params, cstate, dt, commands[k])
        dkn.friction_pass(vc, commands[k], nodes, decay, dt, z, level, fk)
        dkn.bumper_pass(xc, vc, bump, has_bump, limits, v_imp, fk, indents[k])
        if k == nt - 1:
            break
        for j in range(nc):
            w_cur[force_pos[j]] = fk[j]
        if lqg or m_drive == 0:  # the loads in the step product; the sensors read u_k
            for c in range(m):
                w_cur[u0_pos[c]] = u[k, c]
                w_cur[u1_pos[c]] = u[k + 1, c]
        if lqg:  # sensors, then the estimator step
            seg_matvec(meas, w_cur, y_meas)
            for j in range(nc):
                obs_in[j] = fk[j] + noise[k, j]
            for r in range(ny):
                obs_in[nc + r] = y_meas[r] + noise[k, nc + r]
            for i in range(n_hat):
                acc = 0.0
                for j in range(n_hat):
                    acc += obs_phi[i, j] * cstate[j]
                for j in range(obs_in.shape[0]):
                    acc += obs_gamma[i, j] * obs_in[j]
                x_next[i] = acc
            for i in range(n_hat):
                cstate[i] = x_next[i]
        band_matvec_plus(step, w_cur, drive[k - block_start] if m_drive > 0 else no_drive, w_next[:n_s])
        sn = states[k + 1]
        for r in range(n_s):
            sn[row_state[r]] = w_next[r]
        w_cur, w_next = w_next, w_cur


# The one running-peak update and the one drift-ratio formula of the compiled passes (the output passes of
# vfcc.simulate.modal and .response, and the lockstep loop's own peaks).


@njit(cache=True, nogil=True, inline="always")
def abs_max_into(value: float, peaks: FloatArray, j: int) -> None:  # pragma: no cover - compiled
    """peaks[j] = max(peaks[j], |value|), a NaN propagating (the rule of :func:`vfcc.metrics._abs_peaks`):
    the one update of the running peaks of the compiled passes."""
    a = abs(value)
    if a > peaks[j] or a != a:
        peaks[j] = a


@njit(cache=True, nogil=True)
def drift_rows(x: FloatArray, heights: FloatArray, k0: int, k1: int, drift: FloatArray) -> None:  # pragma: no cover
    """Interstory drift ratios drift[k, i] = (x[k, i] − x[k, i−1]) / h_i (x[k, −1] = 0: the ground) of the
    floor displacements x[k, :r] (rows k0 <= k < k1, [m]; r = drift.shape[1]) and story heights h [m]:
    the one implementation of the formula (:func:`vfcc.simulate.response.drift_ratios`, the modal output
    pass, the acceleration pass). Not inlined, not fast-math: the same rounding from every caller."""
    for k in range(k0, k1):
        drift[k, 0] = x[k, 0] / heights[0]
        for i in range(1, drift.shape[1]):
            drift[k, i] = (x[k, i] - x[k, i - 1]) / heights[i]


#: Lanes (nodes × records) that the device passes of :func:`nonlinear_kernel_lockstep` take at a time: the
#: vector width of AVX-512 doubles. Fewer would leave the last lanes to the scalar remainder of the
#: vectorised loops, whose round-off (fast-math) differs, so that a record's result would depend on its
#: place in the group (MEASURED: sac9's 6 × 18 = 108 lanes moved a record by 3e-10 N).
LANE_ALIGN = 8
#: Rows of the lockstep products taken at a time (OpenBLAS's dgemm computes the rows of a partial block of 4
#: in another order: MEASURED, sac9's controller read-out (6 × 54)·(54 × 18) moves rows 5–6 by round-off).
ROW_ALIGN = 4


def lockstep_group(n_rec: int) -> int:
    """Records advanced together by :func:`nonlinear_kernel_lockstep` in a batch of ``n_rec``.

    Larger groups load each coefficient of the step once for more records and give the device passes
    longer lanes (``benchmarks/bench_batch.py`` times the loop with groups of 4, 8 and 16). A batch of
    up to 8 records is one group (MEASURED 17 Dec, load 3, one thread, the study's six sac20 earthquake
    records of 19 540 … 74 998 steps: one group of 6 took 0.90× (ON) and 0.85× (LQR) the CPU of the
    records one at a time, groups of 4 + 2 took 1.14–1.16×; the study runs each batch on one thread); a
    larger batch splits into groups of 8 or 16, so that it keeps two threads busy. The group depends on
    the batch size only, never on the thread count, so that a record's result does not depend on the
    threads.
    """
    if n_rec >= 32:
        return 16
    if n_rec > 8:
        return 8
    return max(n_rec, 1)


@njit(cache=True, nogil=True, fastmath=_FASTMATH, error_model="numpy")
def nonlinear_kernel_lockstep(
    step_t: FloatArray,
    layout: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    read_index: np.ndarray,
    ctrl_t: FloatArray,
    u: FloatArray,
    s0: FloatArray,
    n_steps: np.ndarray,
    order: np.ndarray,
    group: int,
    kind: int,
    lane_params: FloatArray,
    device_state: FloatArray,
    lane_nodes: FloatArray,
    decay: bool,
    lane_bump: FloatArray,
    lane_has_bump: np.ndarray,
    lane_limits: FloatArray,
    dt: float,
    states: FloatArray,
    forces: FloatArray,
    commands: FloatArray,
    indents: FloatArray,
    keep: int,
    peaks: FloatArray,
    heights: FloatArray,
) -> None:  # pragma: no cover
    """:func:`nonlinear_kernel` for groups of records advanced together (:func:`lockstep_group`), each
    record for its own number of steps, keeping every ``keep``-th step and (optionally) the peaks of every
    step.

    The same step, the same device laws and controllers (all kinds but LQG), in physical coordinates.
    Per step the working vectors of a group are the rows of W (G × size) and the step is one
    matrix-matrix product S_{k+1} = W ``step_t`` (BLAS dgemm: each coefficient is loaded once for the
    group), the controller read-out one more (Q = S_k ``ctrl_t``). ``step_t`` is the dense
    [Φ | Γ_f | G0 | G1]ᵀ with its rows at the working-vector positions of ``layout`` (nothing dropped),
    ``ctrl_t`` the dense read-out transposed (6n × nc, or 6n × 0 without one).

    The records run are ``order`` (indices into the batch), taken G = ``group`` at a time: row g of a group is
    record ``order[g0 + g]``. Record b runs ``n_steps[b]`` steps (1 ≤ n_steps[b] ≤ nt): its outputs are
    written for k < n_steps[b] only (the rest of its rows is not touched) and its ``device_state`` is
    taken at the start of its own last step. Within a group the records must be ordered by
    non-increasing ``n_steps`` (the caller sorts them): the records still running are then the first
    rows of W, and the products and the device passes take only those rows (a finished record is not
    paid for, except by the controller state lanes of MHF, which stay whole).

    The device passes run once per step over the L lanes of the group (lane g·nc + j is node j of the
    group's record g): ``lane_nodes``, ``lane_params``, ``lane_bump``, ``lane_has_bump`` and
    ``lane_limits`` are the node tables repeated G times along the nodes and padded with lanes without
    devices to L = a multiple of :data:`LANE_ALIGN` (``lane_nodes.shape[1]``), and a controller state of
    r·nc values per record is held as r blocks of L lanes. The passes take whole multiples of
    :data:`LANE_ALIGN` lanes, so that every lane is computed by the same (vector) code wherever its
    record sits, and a dgemm row does not depend on the other rows: a record's result does not depend on
    the batch, its order or the threads as long as the records of its group run (the products take
    whole blocks of :data:`ROW_ALIGN` rows too). A short last group's
    missing records are lanes at rest that are never stored. Each lane follows the per-node arithmetic
    of the one-record loop; it differs from the one-record loop only by the summation order of the
    products (dense dgemm rows instead of the column bands).

    Only the steps k = 0, ``keep``, 2 ``keep``, … < n_steps[b] are written, at row k / ``keep`` of the outputs
    (nothing of the steps between is stored). With ``peaks`` (B, 2n + 4 nc) (else (B, 0)) the loop also
    takes the max over every step of |·| into it (:func:`vfcc.simulate.modal.abs_max_into`, from the values
    it holds): [floor accelerations (n) | drift ratios (n, :func:`vfcc.simulate.modal.drift_rows` with the
    story ``heights``) | cladding displacements x_c (nc) | forces | commands | indentations (nc)], the peaks of
    :func:`vfcc.simulate.response.step_peaks`; the floor accelerations C X_k + E F_k + D u_k are the last n
    columns of ``step_t`` (its rows at the positions of w_k), so that the step's product gives them too.

    Shapes as :func:`nonlinear_kernel` (``device_state`` too): u (B, nt, m), s0 (B, N); states (B, kept, N),
    the rest (B, kept, nc), kept = (nt − 1) // ``keep`` + 1; n_steps (B,) int64, order (R,) int64.
    """
    m = u.shape[2]
    n_s = s0.shape[1]
    nc = forces.shape[2]
    nt = u.shape[1]
    track = peaks.shape[1] > 0
    n_fl = heights.shape[0] if track else 0
    lanes = lane_nodes.shape[1]
    state_pos, force_pos, u0_pos, u1_pos = layout
    n_q = ctrl_t.shape[1]
    n_cs = device_state.shape[1] - 3 * nc
    n_rows = -(-group // ROW_ALIGN) * ROW_ALIGN  # the rows of the products (those beyond the group stay 0)
    w = np.zeros((n_rows, step_t.shape[0]))
    s = np.zeros((n_rows, n_s))
    s_next = np.zeros((n_rows, step_t.shape[1]))  # s_{k+1} and (with peaks) the floor accelerations of step k
    drift = np.zeros((n_rows, n_fl))
    q = np.zeros((max(n_rows, -(-lanes // nc)), nc))  # its flat view covers the padded lanes
    q_lanes = q.reshape(q.size)
    xc = np.zeros(lanes)
    vc = np.zeros(lanes)
    command = np.zeros(lanes)
    force = np.zeros(lanes)
    indent = np.zeros(lanes)
    z = np.zeros(lanes)
    level = np.zeros(lanes)
    v_imp = np.zeros(lanes)
    cstate = np.zeros((n_cs // nc) * lanes)
    level[group * nc :] = 1.0  # the padded lanes (no device): the unit level of their node arrays
    rec = np.zeros(group, dtype=np.int64)
    length = np.zeros(group, dtype=np.int64)  # steps of each lane (0: a missing record)
    n_run = order.shape[0]
    for r0 in range(0, n_run, group):
        ng = min(group, n_run - r0)
        w[:] = 0.0
        s[:] = 0.0
        for g in range(group):  # every lane starts at rest (the missing records stay there)
            rec[g] = order[r0 + min(g, ng - 1)]
            length[g] = n_steps[rec[g]] if g < ng else 0
            dev = device_state[rec[g]]
            for j in range(nc):
                z[g * nc + j] = dev[j] if g < ng else 0.0
                level[g * nc + j] = dev[nc + j]
                v_imp[g * nc + j] = dev[2 * nc + j] if g < ng else 0.0
            for r in range(n_cs // nc):
                for j in range(nc):
                    cstate[r * lanes + g * nc + j] = dev[3 * nc + r * nc + j] if g < ng else 0.0
        for g in range(ng):
            b = rec[g]
            for i in range(n_s):
                s[g, i] = s0[b, i]
                w[g, state_pos[i]] = s0[b, i]
        active = ng  # lanes still running at step k: the first ones (non-increasing lengths)
        for k in range(length[0]):
            while active > 0 and length[active - 1] <= k:
                active -= 1
            # the rows the products and the lanes the device passes take: all of them while every record
            # of the group runs (so that a record's rows do not depend on the group), then the running ones
            rows = n_rows if active == ng else min(n_rows, -(-active // ROW_ALIGN) * ROW_ALIGN)
            n_l = min(lanes, -(-min(rows, group) * nc // LANE_ALIGN) * LANE_ALIGN) if n_cs == 0 else lanes
            if n_q > 0:
                np.dot(s[:rows], ctrl_t, q[:rows])
            for g in range(active):
                for j in range(nc):
                    xc[g * nc + j] = s[g, read_index[j]]
                    vc[g * nc + j] = s[g, read_index[nc + j]]
            for g in range(active):  # the state a continued run starts from
                if length[g] == k + 1:
                    _store_lane(z, level, v_imp, cstate, nc, g, device_state[rec[g]])
            dkn.controller_commands(kind, q_lanes[:n_l], vc[:n_l], lane_nodes, lane_params, cstate, dt,
                                    command[:n_l])  # fmt: skip
            dkn.friction_pass(vc[:n_l], command[:n_l], lane_nodes, decay, dt, z[:n_l], level[:n_l], force[:n_l])
            dkn.bumper_pass(xc[:n_l], vc[:n_l], lane_bump, lane_has_bump, lane_limits, v_imp[:n_l], force[:n_l],
                            indent[:n_l])  # fmt: skip
            if k % keep == 0:
                _store_kept(s, command, force, indent, rec, active, k // keep, (states, forces, commands, indents))
            if track:
                drift_rows(s, heights, 0, active, drift)
                _lane_peaks(s, drift, command, force, indent, rec, active, n_fl, peaks)
            going = active  # lanes that take the step to k + 1
            while going > 0 and length[going - 1] <= k + 1:
                going -= 1
            stepping = active if track else going  # (the last step's floor accelerations come from the product)
            if stepping == 0:
                break
            for g in range(stepping):
                b = rec[g]
                for j in range(nc):
                    w[g, force_pos[j]] = force[g * nc + j]
                for c in range(m):
                    w[g, u0_pos[c]] = u[b, k, c]
                    w[g, u1_pos[c]] = u[b, k + 1, c] if k + 1 < nt else 0.0
            rows = n_rows if stepping == ng else min(n_rows, -(-stepping // ROW_ALIGN) * ROW_ALIGN)
            np.dot(w[:rows], step_t, s_next[:rows])
            if track:
                for g in range(active):
                    for i in range(n_fl):
                        abs_max_into(s_next[g, n_s + i], peaks[rec[g]], i)
            for g in range(going):
                for i in range(n_s):
                    s[g, i] = s_next[g, i]
                    w[g, state_pos[i]] = s_next[g, i]


@njit(cache=True, nogil=True, inline="always")
def _store_kept(
    s: FloatArray, command: FloatArray, force: FloatArray, indent: FloatArray, rec: np.ndarray, active: int,
    row: int, outputs: tuple[FloatArray, FloatArray, FloatArray, FloatArray],
) -> None:  # pragma: no cover  # fmt: skip
    """The state and the device lanes of the ``active`` rows of a lockstep group into output ``row`` of their
    records ``rec``."""
    states, forces, commands, indents = outputs
    nc = forces.shape[2]
    for g in range(active):
        b = rec[g]
        states[b, row] = s[g, : states.shape[2]]
        for j in range(nc):
            commands[b, row, j] = command[g * nc + j]
            forces[b, row, j] = force[g * nc + j]
            indents[b, row, j] = indent[g * nc + j]


@njit(cache=True, nogil=True, inline="always")
def _lane_peaks(
    s: FloatArray, drift: FloatArray, command: FloatArray, force: FloatArray, indent: FloatArray, rec: np.ndarray,
    active: int, n_fl: int, peaks: FloatArray,
) -> None:  # pragma: no cover  # fmt: skip
    """The running peaks (layout of :func:`nonlinear_kernel_lockstep`) of one step's drift ratios, cladding
    displacements and device lanes of the ``active`` rows of a lockstep group."""
    nc = (peaks.shape[1] - 2 * n_fl) // 4
    for g in range(active):
        p = peaks[rec[g]]
        for i in range(n_fl):
            abs_max_into(drift[g, i], p, n_fl + i)
        for j in range(nc):
            abs_max_into(s[g, n_fl + j], p, 2 * n_fl + j)
            abs_max_into(force[g * nc + j], p, 2 * n_fl + nc + j)
            abs_max_into(command[g * nc + j], p, 2 * n_fl + 2 * nc + j)
            abs_max_into(indent[g * nc + j], p, 2 * n_fl + 3 * nc + j)


@njit(cache=True, nogil=True, inline="always")
def _store_lane(
    z: FloatArray, level: FloatArray, v_imp: FloatArray, cstate: FloatArray, nc: int, g: int, out: FloatArray
) -> None:  # pragma: no cover
    """Lane group g's device and controller state into its record's ``device_state`` row ``out`` (the
    inverse of the lane layout of :func:`nonlinear_kernel_lockstep`)."""
    lanes = z.shape[0]
    for j in range(nc):
        out[j] = z[g * nc + j]
        out[nc + j] = level[g * nc + j]
        out[2 * nc + j] = v_imp[g * nc + j]
    for r in range((out.shape[0] - 3 * nc) // nc):
        for j in range(nc):
            out[3 * nc + r * nc + j] = cstate[r * lanes + g * nc + j]


# ---------------------------------------------------------------------------------------------------
# Both cores in one call: the compiled loops release the GIL (nogil), so threads run records in parallel.

_THREADS_ENV = "VFCC_THREADS"


def thread_count() -> int:
    """Threads the compiled loops use by default: ``$VFCC_THREADS``, else the CPUs this process may use.

    Set ``VFCC_THREADS=1`` inside worker processes that already share the machine (sweeps on Dask).
    """
    value = os.environ.get(_THREADS_ENV, "").strip()
    if value:
        try:
            count = int(value)
        except ValueError:
            raise InvalidInputError(_THREADS_ENV, value, "a positive integer") from None
        if count < 1:
            raise InvalidInputError(_THREADS_ENV, value, "a positive integer")
        return count
    return max(1, len(os.sched_getaffinity(0)))


def run_parallel(run: Callable[[int, int], None], n_items: int, threads: int | None = None) -> None:
    """Call ``run(b0, b1)`` on contiguous chunks of ``range(n_items)``, one chunk per thread."""
    count = min(n_items, thread_count() if threads is None else int(threads))
    if count <= 1:
        run(0, n_items)
        return
    bounds = np.linspace(0, n_items, count + 1).round().astype(int)
    with concurrent.futures.ThreadPoolExecutor(max_workers=count) as pool:
        futures = [pool.submit(run, int(b0), int(b1)) for b0, b1 in itertools.pairwise(bounds)]
        for f in futures:
            f.result()
