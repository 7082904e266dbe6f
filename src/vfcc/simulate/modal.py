"""Real modal (block-diagonal) form of the discrete linear model, for fast linear simulation.

With A = T Λ_r T⁻¹ (Λ_r real block-diagonal: a 2×2 block per complex-conjugate eigenvalue pair, a 1×1
block per real eigenvalue; ``scipy.linalg.cdf2rdf``), the exact step Φ = e^{A dt} becomes block diagonal
in z = T⁻¹ X, so each step costs O(N) instead of O(N²); the states are recovered with one matrix
product X = T z over the whole history. This is only used for purely linear runs, and only when T is
well conditioned (otherwise the dense kernel is used).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.linalg
from numba import njit

from vfcc._validation import FloatArray

from ._kernels import run_parallel
from .discretize import DiscreteModel

#: Largest accepted condition number of the modal transformation.
MAX_CONDITION = 1e8


@dataclass(frozen=True, eq=False)
class ModalForm:
    """Block-diagonal discrete dynamics z_{k+1} = D z_k + T⁻¹ r_k with X = T z."""

    T: FloatArray
    T_inv: FloatArray
    pair_index: np.ndarray  # (P,) first index of each 2×2 block
    pair_coef: FloatArray  # (P, 4): d11, d12, d21, d22
    single_index: np.ndarray  # (S,)
    single_coef: FloatArray  # (S,)
    condition: float


def modal_form(a: FloatArray, discrete: DiscreteModel) -> ModalForm | None:
    """Block-diagonal form of ``discrete`` (from continuous ``a``), or None when ill-conditioned.

    Memoised on ``discrete`` (which is itself memoised per model and step).
    """
    cached = discrete._cache.get("modal")
    if cached is None or cached[0] is not a:  # type: ignore[index]
        cached = (a, _modal_form(a, discrete))
        discrete._cache["modal"] = cached
    return cached[1]  # type: ignore[index]


def _modal_form(a: FloatArray, discrete: DiscreteModel) -> ModalForm | None:
    try:
        w, v = scipy.linalg.eig(a)
        wr, vr = scipy.linalg.cdf2rdf(w, v)
    except (ValueError, np.linalg.LinAlgError):
        return None
    vr = vr / np.linalg.norm(vr, axis=0)
    try:
        t_inv = np.linalg.inv(vr)
    except np.linalg.LinAlgError:
        return None
    cond = float(np.linalg.norm(vr, 1) * np.linalg.norm(t_inv, 1))  # 1-norm condition number
    if not np.isfinite(cond) or cond > MAX_CONDITION:
        return None
    d = t_inv @ discrete.Ad @ vr
    n = a.shape[0]
    is_pair_start = np.zeros(n, dtype=bool)
    i = 0
    pairs: list[int] = []
    singles: list[int] = []
    while i < n:
        if i + 1 < n and wr[i, i + 1] != 0.0:
            pairs.append(i)
            is_pair_start[i] = True
            i += 2
        else:
            singles.append(i)
            i += 1
    mask = np.zeros((n, n), dtype=bool)
    for p in pairs:
        mask[p : p + 2, p : p + 2] = True
    for s in singles:
        mask[s, s] = True
    off = np.abs(np.where(mask, 0.0, d)).max(initial=0.0)
    if off > 1e-9 * max(1.0, float(np.abs(d).max())):
        return None
    pair_index = np.array(pairs, dtype=np.int64)
    pair_coef = np.array([[d[p, p], d[p, p + 1], d[p + 1, p], d[p + 1, p + 1]] for p in pairs]).reshape(-1, 4)
    single_index = np.array(singles, dtype=np.int64)
    single_coef = np.array([d[s, s] for s in singles], dtype=float)
    return ModalForm(
        T=np.ascontiguousarray(vr),
        T_inv=np.ascontiguousarray(t_inv),
        pair_index=pair_index,
        pair_coef=np.ascontiguousarray(pair_coef),
        single_index=single_index,
        single_coef=single_coef,
        condition=cond,
    )


#: Steps per block of :func:`modal_outputs` (its block of z stays in L2 for the output product).
OUTPUT_BLOCK = 256


@njit(cache=True, nogil=True)
def _modal_core(
    pair_index: np.ndarray,
    pair_coef: FloatArray,
    single_index: np.ndarray,
    single_coef: FloatArray,
    p0: FloatArray,
    p1: FloatArray,
    inputs: FloatArray,
    z0: FloatArray,
    zbuf: FloatArray,
    c_t: FloatArray,
    out: FloatArray,
) -> float:  # pragma: no cover
    """z_0 = z0, z_{k+1} = D z_k + P0 u_k + P1 u_{k+1} (D block diagonal), written to row k mod L of
    ``zbuf`` (L, N); when ``out`` has rows, each full block (and the last) is multiplied into
    ``out[k0:k0+L] = zbuf @ c_t``. Returns the sum of every z (non-finite when any z is).

    ``p0``, ``p1`` (N, m) are the modal FOH input matrices T⁻¹ G0, T⁻¹ G1 of the m active inputs and
    ``inputs`` (nt, m) their samples. The recurrence runs on contiguous work vectors (first and second
    coordinate of each 2×2 block, then the 1×1 blocks) so that every step is a few vector operations;
    each z_{k+1} is then scattered into ``zbuf``. The arithmetic of every entry is the same as
    :func:`advance_modal_numpy` with the sums in input order (no reassociation).
    """
    n_p = pair_index.shape[0]
    n_s = single_index.shape[0]
    m = inputs.shape[1]
    nt = inputs.shape[0]
    block = zbuf.shape[0]
    emit = out.shape[0] > 0
    c11 = pair_coef[:, 0].copy()
    c12 = pair_coef[:, 1].copy()
    c21 = pair_coef[:, 2].copy()
    c22 = pair_coef[:, 3].copy()
    # input maps per work vector, input-major: (m, P) and (m, S)
    p0a, p1a = np.empty((m, n_p)), np.empty((m, n_p))
    p0b, p1b = np.empty((m, n_p)), np.empty((m, n_p))
    p0s, p1s = np.empty((m, n_s)), np.empty((m, n_s))
    for c in range(m):
        for p in range(n_p):
            i = pair_index[p]
            p0a[c, p], p1a[c, p] = p0[i, c], p1[i, c]
            p0b[c, p], p1b[c, p] = p0[i + 1, c], p1[i + 1, c]
        for q in range(n_s):
            i = single_index[q]
            p0s[c, q], p1s[c, q] = p0[i, c], p1[i, c]
    za, zb, zs = np.empty(n_p), np.empty(n_p), np.empty(n_s)
    qa, qb, qs = np.empty(n_p), np.empty(n_p), np.empty(n_s)
    for p in range(n_p):
        za[p], zb[p] = z0[pair_index[p]], z0[pair_index[p] + 1]
    for q in range(n_s):
        zs[q] = z0[single_index[q]]
    zbuf[0, :] = z0
    total = 0.0
    for i in range(z0.shape[0]):
        total += z0[i]
    for k in range(nt - 1):
        qa[:] = 0.0
        qb[:] = 0.0
        qs[:] = 0.0
        for c in range(m):
            u0 = inputs[k, c]
            u1 = inputs[k + 1, c]
            for p in range(n_p):
                qa[p] += p0a[c, p] * u0 + p1a[c, p] * u1
                qb[p] += p0b[c, p] * u0 + p1b[c, p] * u1
            for q in range(n_s):
                qs[q] += p0s[c, q] * u0 + p1s[c, q] * u1
        for p in range(n_p):
            a = za[p]
            b = zb[p]
            na = c11[p] * a + c12[p] * b + qa[p]
            nb = c21[p] * a + c22[p] * b + qb[p]
            za[p] = na
            zb[p] = nb
            total += na + nb
        for q in range(n_s):
            zs[q] = single_coef[q] * zs[q] + qs[q]
            total += zs[q]
        row = (k + 1) % block
        if row == 0 and emit:  # the block [k + 1 − L, k + 1) is complete
            out[k + 1 - block : k + 1] = np.dot(zbuf, c_t)
        zn = zbuf[row]
        for p in range(n_p):
            zn[pair_index[p]] = za[p]
            zn[pair_index[p] + 1] = zb[p]
        for q in range(n_s):
            zn[single_index[q]] = zs[q]
    if emit:
        start = ((nt - 1) // block) * block
        out[start:nt] = np.dot(zbuf[: nt - start], c_t)
    return total


@njit(cache=True, nogil=True)
def advance_modal(
    pair_index: np.ndarray,
    pair_coef: FloatArray,
    single_index: np.ndarray,
    single_coef: FloatArray,
    p0: FloatArray,
    p1: FloatArray,
    inputs: FloatArray,
    z0: FloatArray,
    z: FloatArray,
) -> None:  # pragma: no cover
    """Fill z (nt, N) with z_0 = z0 and z_{k+1} = D z_k + P0 u_k + P1 u_{k+1} (D block diagonal).

    ``p0``, ``p1`` (N, m) are the modal FOH input matrices T⁻¹ G0, T⁻¹ G1 of the m active inputs and
    ``inputs`` (nt, m) their samples (:func:`_modal_core` with the whole history as its buffer).
    """
    _modal_core(
        pair_index, pair_coef, single_index, single_coef, p0, p1, inputs, z0, z,
        np.empty((z.shape[1], 0)), np.empty((0, 0)),
    )  # fmt: skip


def advance_modal_numpy(
    form: ModalForm, p0: FloatArray, p1: FloatArray, inputs: FloatArray, z0: FloatArray, z: FloatArray
) -> None:
    """Plain-numpy twin of :func:`advance_modal` (dense D, for tests)."""
    n = z0.shape[0]
    d = np.zeros((n, n))
    for p, i in enumerate(form.pair_index):
        d[i : i + 2, i : i + 2] = form.pair_coef[p].reshape(2, 2)
    for s, i in enumerate(form.single_index):
        d[i, i] = form.single_coef[s]
    z[0] = z0
    for k in range(inputs.shape[0] - 1):
        z[k + 1] = d @ z[k] + p0 @ inputs[k] + p1 @ inputs[k + 1]


@dataclass(frozen=True, eq=False)
class ModalRun:
    """Everything needed to (re)compute the modal histories of a batch, without storing them.

    Attributes
    ----------
    form:
        The modal form.
    p0, p1:
        Per record, the modal FOH input matrices T⁻¹ G0, T⁻¹ G1 of its nonzero inputs (N × m_b).
    loads:
        Per record, the samples of those inputs (nt × m_b).
    z0:
        Initial modal coordinates T⁻¹ X(0) per record (B × N).
    """

    form: ModalForm
    p0: tuple[FloatArray, ...]
    p1: tuple[FloatArray, ...]
    loads: tuple[FloatArray, ...]
    z0: FloatArray

    @property
    def shape(self) -> tuple[int, int]:
        """(records, steps)."""
        return self.z0.shape[0], self.loads[0].shape[0]

    def outputs(self, c_map: FloatArray, records: Sequence[int]) -> tuple[FloatArray, FloatArray]:
        """Histories y = C X = (C T) z (len(records), nt, r) of ``c_map`` (r × N, on the physical state)
        for the given records (in threads), and the sum of each record's z (non-finite if any z is).

        The steps are recomputed block by block (:data:`OUTPUT_BLOCK`); only y is stored.
        """
        c_t = np.ascontiguousarray((c_map @ self.form.T).T)
        nt = self.shape[1]
        out = np.empty((len(records), nt, c_t.shape[1]))
        totals = np.empty(len(records))
        f = self.form

        def run(i0: int, i1: int) -> None:
            zbuf = np.empty((min(OUTPUT_BLOCK, nt), f.T.shape[0]))
            for i in range(i0, i1):
                b = records[i]
                totals[i] = _modal_core(
                    f.pair_index, f.pair_coef, f.single_index, f.single_coef,
                    self.p0[b], self.p1[b], self.loads[b], self.z0[b], zbuf, c_t, out[i],
                )  # fmt: skip

        run_parallel(run, len(records))
        return out, totals


def modal_run(
    form: ModalForm,
    discrete: DiscreteModel,
    inputs: FloatArray,
    x0: FloatArray,
    columns: np.ndarray | None = None,
) -> ModalRun:
    """The :class:`ModalRun` of inputs (B, nt, m) and x0 (B, N).

    ``columns`` (m,): the columns of ``discrete``'s G0, G1 that the inputs are (default all, in order).
    """
    cols = np.arange(inputs.shape[2]) if columns is None else np.asarray(columns)
    p0, p1, loads = [], [], []
    for b in range(inputs.shape[0]):
        active = np.flatnonzero(np.any(inputs[b] != 0.0, axis=0))
        p0.append(np.ascontiguousarray(form.T_inv @ discrete.G0[:, cols[active]]))
        p1.append(np.ascontiguousarray(form.T_inv @ discrete.G1[:, cols[active]]))
        loads.append(np.ascontiguousarray(inputs[b][:, active]))
    z0 = np.stack([form.T_inv @ x0[b] for b in range(x0.shape[0])])
    return ModalRun(form, tuple(p0), tuple(p1), tuple(loads), z0)


def modal_histories(form: ModalForm, discrete: DiscreteModel, inputs: FloatArray, x0: FloatArray) -> FloatArray:
    """Modal histories z (B, nt, N) with X = T z; inputs (B, nt, m), x0 (B, N)."""
    run_ = modal_run(form, discrete, inputs, x0)
    n_rec, nt = run_.shape
    z = np.empty((n_rec, nt, form.T.shape[0]))

    def run(b0: int, b1: int) -> None:  # the compiled loop releases the GIL: records on threads
        for b in range(b0, b1):
            advance_modal(
                form.pair_index, form.pair_coef, form.single_index, form.single_coef,
                run_.p0[b], run_.p1[b], run_.loads[b], run_.z0[b], z[b],
            )  # fmt: skip

    run_parallel(run, n_rec)
    return z


def simulate_states_modal(
    form: ModalForm, discrete: DiscreteModel, inputs: FloatArray, x0: FloatArray
) -> FloatArray:
    """State histories (B, nt, N) through the modal form; inputs (B, nt, m), x0 (B, N)."""
    z = modal_histories(form, discrete, inputs, x0)
    states = np.empty_like(z)

    def run(b0: int, b1: int) -> None:  # BLAS releases the GIL
        for b in range(b0, b1):
            np.matmul(z[b], form.T.T, out=states[b])

    run_parallel(run, z.shape[0])
    return states
