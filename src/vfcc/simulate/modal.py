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
from vfcc.errors import InvalidInputError

from ._kernels import abs_max_into, drift_rows, run_parallel
from .discretize import DiscreteModel
from .loads import nonzero_columns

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


#: Steps per block of :meth:`ModalRun.outputs` (the block's modal coordinates and drives stay in L2 for the
#: output product).
OUTPUT_BLOCK = 128


def work_order(pair_index: np.ndarray, single_index: np.ndarray) -> np.ndarray:
    """The order of the modal coordinates in the compiled recursion (N,): the first coordinate of every
    2×2 block, then the second ones, then the 1×1 blocks (so that each step is a few vector operations)."""
    return np.concatenate([pair_index, pair_index + 1, single_index]).astype(np.int64)


@njit(cache=True, nogil=True)
def _modal_core(
    pair_coef: FloatArray,
    single_coef: FloatArray,
    p0t: FloatArray,
    p1t: FloatArray,
    inputs: FloatArray,
    w0: FloatArray,
    wbuf: FloatArray,
    c_t: FloatArray,
    out: FloatArray,
    heights: FloatArray,
    drift: FloatArray,
) -> float:  # pragma: no cover
    """w_0 = w0, w_{k+1} = D w_k + (P0 u_k + P1 u_{k+1}) in the :func:`work_order` coordinates w, in blocks
    of L = ``wbuf.shape[0]`` − 1 steps: row 0 of ``wbuf`` (L + 1, N) holds the state before the block,
    rows 1… its steps. Returns the sum of the last w, which is non-finite if and only if any w is (a
    non-finite coordinate stays non-finite in the recursion: NaN and ±inf persist through products, also
    with 0, and through sums with finite values).

    ``pair_coef`` (P, 4) are the 2×2 blocks (d11, d12, d21, d22), ``single_coef`` (S,) the 1×1 ones;
    ``p0t``, ``p1t`` (m, N) the transposed modal FOH input matrices (T⁻¹ G0)ᵀ, (T⁻¹ G1)ᵀ of the m inputs
    in work order and ``inputs`` (nt, m) their samples. One input (a ground motion): the drive
    p0 u_k + p1 u_{k+1} is formed in the step, with the arithmetic of :func:`advance_modal_numpy`.
    Several (wind, blast): the drives of a block are two BLAS products (L × m)(m × N) before its steps
    (the m terms are summed in BLAS's order: round-off only). When ``out`` (nt, r) has rows, each block
    is multiplied into ``out[k0:k1] = w @ c_t`` (``c_t`` (N, r)); when ``drift`` (nt, r) has rows too,
    the outputs are floor displacements and ``drift[k, i] = (out[k, i] − out[k, i−1]) / heights[i]``
    (out[k, −1] = 0) is formed in the same pass.
    """
    none = np.empty((0, 0))
    return _modal_pass(
        pair_coef, single_coef, p0t, p1t, inputs, w0, wbuf, c_t, out, heights, drift, np.empty((w0.shape[0], 0)), none
    )  # fmt: skip


@njit(cache=True, nogil=True)
def _modal_pass(
    pair_coef: FloatArray,
    single_coef: FloatArray,
    p0t: FloatArray,
    p1t: FloatArray,
    inputs: FloatArray,
    w0: FloatArray,
    wbuf: FloatArray,
    c_t: FloatArray,
    out: FloatArray,
    heights: FloatArray,
    drift: FloatArray,
    c2_t: FloatArray,
    out2: FloatArray,
) -> float:  # pragma: no cover - compiled
    """:func:`_modal_core` with a second group of outputs: when ``out2`` (nt, r2) has rows, each block is
    also multiplied into ``out2[k0:k1] = w @ c2_t`` (``c2_t`` (N, r2)), a product of its own (so that its
    values are those of the same product in :func:`_modal_kept_core`, bit for bit)."""
    nt = inputs.shape[0]
    block = wbuf.shape[0] - 1
    coef = np.ascontiguousarray(pair_coef.T)
    q0 = np.zeros((block + 1 if inputs.shape[1] != 1 else 1, w0.shape[0]))  # the drives of a block (m != 1)
    q1 = np.zeros_like(q0)
    wbuf[block] = w0
    for k0 in range(0, nt, block):
        k1 = min(k0 + block, nt)
        _step_block(coef, single_coef, p0t, p1t, inputs, w0, wbuf, q0, q1, k0, k1)
        if out.shape[0] > 0:
            np.dot(wbuf[1 : k1 - k0 + 1], c_t, out[k0:k1])
            if drift.shape[0] > 0:
                drift_rows(out, heights, k0, k1, drift)
        if out2.shape[0] > 0:
            np.dot(wbuf[1 : k1 - k0 + 1], c2_t, out2[k0:k1])
        wbuf[block] = wbuf[k1 - k0]
    return np.sum(wbuf[block])


@njit(cache=True, nogil=True, inline="always")
def _step_block(
    coef: FloatArray,
    single_coef: FloatArray,
    p0t: FloatArray,
    p1t: FloatArray,
    inputs: FloatArray,
    w0: FloatArray,
    wbuf: FloatArray,
    q0: FloatArray,
    q1: FloatArray,
    k0: int,
    k1: int,
) -> None:  # pragma: no cover - compiled
    """The steps k0 <= k < k1 of :func:`_modal_core` into rows 1… of ``wbuf``, from the state before the
    block in its last row (w0 for the first block); ``q0``, ``q1`` (L + 1, N) hold the BLAS drives of
    the block when there are several inputs (``coef`` (4, P): the 2×2 blocks transposed)."""
    m = inputs.shape[1]
    blas = m != 1
    wbuf[0] = wbuf[wbuf.shape[0] - 1]  # the state before the block (w0 for the first)
    s = max(k0, 1)  # the first step with a drive: w_k (k >= 1) takes u_{k-1} and u_k
    if blas and m > 0 and s < k1:
        np.dot(inputs[s - 1 : k1 - 1], p0t, q0[s - k0 + 1 : k1 - k0 + 1])
        np.dot(inputs[s:k1], p1t, q1[s - k0 + 1 : k1 - k0 + 1])
    for ll in range(1, k1 - k0 + 1):
        k = k0 + ll - 1
        if k == 0:
            wbuf[1] = w0
        elif blas:  # q0 + q1 = q0 * 1 + q1 * 1 exactly
            _modal_step(coef, single_coef, q0[ll], q1[ll], 1.0, 1.0, wbuf[ll - 1], wbuf[ll])
        else:
            _modal_step(coef, single_coef, p0t[0], p1t[0], inputs[k - 1, 0], inputs[k, 0], wbuf[ll - 1], wbuf[ll])


@njit(cache=True, nogil=True)
def _modal_kept_core(
    pair_coef: FloatArray,
    single_coef: FloatArray,
    p0t: FloatArray,
    p1t: FloatArray,
    inputs: FloatArray,
    w0: FloatArray,
    wbuf: FloatArray,
    c_x: FloatArray,
    heights: FloatArray,
    c_y: FloatArray,
    loads: FloatArray,
    d_y: FloatArray,
    c_z: FloatArray,
    z_every: bool,
    keep: int,
    kept_x: FloatArray,
    kept_drift: FloatArray,
    kept_y: FloatArray,
    peak_drift: FloatArray,
    peak_y: FloatArray,
) -> float:  # pragma: no cover - compiled
    """The steps of :func:`_modal_core` (same blocks, same arithmetic) keeping only every ``keep``-th step
    of the outputs, and their peaks over EVERY step. Returns the sum of the last w (non-finite if any w is).

    Per block of L = ``wbuf.shape[0]`` − 1 steps: the floor displacements x = w @ ``c_x`` (N, n) and their
    drift ratios (story ``heights`` (n,) [m], :func:`drift_rows`), the outputs y = w @ ``c_y`` (N, r),
    plus ``loads`` (nt, a) @ ``d_y`` (a, r_d) added to their first r_d <= r columns (a = 0: none), and
    z = w @ ``c_z`` (N, r_z), a product of its own (:func:`_modal_pass`'s ``out2``), which is skipped in
    the blocks without a kept step unless ``z_every`` (z then has peaks). ``peak_drift`` (n,) and
    ``peak_y`` (r, or r + r_z with ``z_every``) get max |·| over every step (a NaN propagates); the rows
    of steps k = 0, keep, 2 keep… go to row k / keep of ``kept_x`` (n_kept, n), ``kept_drift`` and
    ``kept_y`` (n_kept, r + r_z: y, then z).
    """
    nt = inputs.shape[0]
    block = wbuf.shape[0] - 1
    coef = np.ascontiguousarray(pair_coef.T)
    q0 = np.zeros((block + 1 if inputs.shape[1] != 1 else 1, w0.shape[0]))
    q1 = np.zeros_like(q0)
    x = np.empty((block, c_x.shape[1]))
    drift = np.empty_like(x)
    r = c_y.shape[1]
    y = np.empty((block, r))
    du = np.empty((block, d_y.shape[1]))
    r_z = c_z.shape[1]
    z = np.empty((block, r_z))
    peak_drift[:] = 0.0
    peak_y[:] = 0.0
    wbuf[block] = w0
    for k0 in range(0, nt, block):
        k1 = min(k0 + block, nt)
        nb = k1 - k0
        _step_block(coef, single_coef, p0t, p1t, inputs, w0, wbuf, q0, q1, k0, k1)
        np.dot(wbuf[1 : nb + 1], c_x, x[:nb])
        drift_rows(x, heights, 0, nb, drift)
        if r > 0:
            np.dot(wbuf[1 : nb + 1], c_y, y[:nb])
        if loads.shape[1] > 0:
            np.dot(loads[k0:k1], d_y, du[:nb])
            for ll in range(nb):
                for i in range(du.shape[1]):
                    y[ll, i] += du[ll, i]
        first = k0 + (-k0) % keep  # the first kept step of the block (>= k1: none)
        if r_z > 0 and (z_every or first < k1):
            np.dot(wbuf[1 : nb + 1], c_z, z[:nb])
            if z_every:
                _running_peaks(z, nb, peak_y[r:])
        _running_peaks(drift, nb, peak_drift)
        _running_peaks(y, nb, peak_y[:r])
        for k in range(first, k1, keep):
            kept_x[k // keep] = x[k - k0]
            kept_drift[k // keep] = drift[k - k0]
            kept_y[k // keep, :r] = y[k - k0]
            kept_y[k // keep, r:] = z[k - k0]
        wbuf[block] = wbuf[nb]
    return np.sum(wbuf[block])


@njit(cache=True, nogil=True, inline="always")
def _running_peaks(values: FloatArray, rows: int, peak: FloatArray) -> None:  # pragma: no cover - compiled
    """peak[j] = max(peak[j], max_{l < rows} |values[l, j]|) (:func:`abs_max_into`)."""
    for ll in range(rows):
        for j in range(peak.shape[0]):
            abs_max_into(values[ll, j], peak, j)


@njit(cache=True, nogil=True, inline="always")
def _modal_step(
    coef: FloatArray,
    single_coef: FloatArray,
    g0: FloatArray,
    g1: FloatArray,
    u0: float,
    u1: float,
    prev: FloatArray,
    row: FloatArray,
) -> None:  # pragma: no cover - compiled
    """row = D prev + (g0 u0 + g1 u1) for the 2×2 blocks ``coef`` (4, P) and the 1×1 blocks."""
    n_p = coef.shape[1]
    for p in range(n_p):
        a, b = prev[p], prev[n_p + p]
        row[p] = coef[0, p] * a + coef[1, p] * b + (g0[p] * u0 + g1[p] * u1)
        row[n_p + p] = coef[2, p] * a + coef[3, p] * b + (g0[n_p + p] * u0 + g1[n_p + p] * u1)
    for q in range(2 * n_p, row.shape[0]):
        row[q] = single_coef[q - 2 * n_p] * prev[q] + (g0[q] * u0 + g1[q] * u1)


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
    ``inputs`` (nt, m) their samples (:func:`_modal_core` with the whole history as its buffer, in
    :func:`work_order`, then put back in the order of z).
    """
    order = np.concatenate((pair_index, pair_index + 1, single_index))
    w = np.empty((z.shape[0] + 1, z.shape[1]))
    none = np.empty((0, 0))
    _modal_core(
        pair_coef, single_coef, np.ascontiguousarray(p0[order].T), np.ascontiguousarray(p1[order].T),
        np.ascontiguousarray(inputs), z0[order], w, np.empty((z.shape[1], 0)), none, np.empty(0), none,
    )  # fmt: skip
    for k in range(z.shape[0]):
        for j in range(order.shape[0]):
            z[k, order[j]] = w[k + 1, j]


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
    order:
        The :func:`work_order` of the modal coordinates (N,): w = z[order].
    p0t, p1t:
        Per record, the transposed modal FOH input matrices (T⁻¹ G0)ᵀ, (T⁻¹ G1)ᵀ of its nonzero inputs,
        in work order (m_b × N).
    loads:
        Per record, the samples of those inputs (nt × m_b).
    w0:
        Initial modal coordinates (T⁻¹ X(0))[order] per record (B × N).
    """

    form: ModalForm
    order: np.ndarray
    p0t: tuple[FloatArray, ...]
    p1t: tuple[FloatArray, ...]
    loads: tuple[FloatArray, ...]
    w0: FloatArray

    @property
    def shape(self) -> tuple[int, int]:
        """(records, steps)."""
        return self.w0.shape[0], self.loads[0].shape[0]

    def outputs(
        self, c_map: FloatArray, records: Sequence[int], heights: FloatArray | None = None
    ) -> tuple[FloatArray, FloatArray, FloatArray | None]:
        """Histories y = C X = (C T) z (len(records), nt, r) of ``c_map`` (r × N, on the physical state)
        for the given records (in threads), the sum of each record's z (non-finite if any z is) and,
        with story ``heights`` (r,) [m] (``c_map`` then gives the floor displacements), the drift ratios
        (y_i − y_{i−1}) / h_i of the same pass (else None).

        The steps are recomputed block by block (:data:`OUTPUT_BLOCK`); only the outputs are stored.
        """
        out, _, totals, drift = self.two_outputs(c_map, np.zeros((0, c_map.shape[1])), records, heights)
        return out, totals, drift

    def two_outputs(
        self, c_map: FloatArray, second: FloatArray, records: Sequence[int], heights: FloatArray | None = None
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray | None]:
        """:meth:`outputs` of ``c_map`` and of ``second`` (r2 × N), a product of its own in the same pass:
        (y, y2 (len(records), nt, r2), totals, drift)."""
        t = self.form.T[:, self.order]
        c_t, c2_t = np.ascontiguousarray((c_map @ t).T), np.ascontiguousarray((second @ t).T)
        nt = self.shape[1]
        out = np.empty((len(records), nt, c_t.shape[1]))
        out2 = np.empty((len(records), nt if second.shape[0] else 0, second.shape[0]))
        drift = None if heights is None else np.empty_like(out)
        h = np.empty(0) if heights is None else np.ascontiguousarray(heights, dtype=float)
        totals = np.empty(len(records))
        f = self.form

        def run(i0: int, i1: int) -> None:
            wbuf = np.empty((min(OUTPUT_BLOCK, nt) + 1, c_t.shape[0]))
            for i in range(i0, i1):
                b = records[i]
                totals[i] = _modal_pass(
                    f.pair_coef, f.single_coef, self.p0t[b], self.p1t[b], self.loads[b], self.w0[b], wbuf,
                    c_t, out[i], h, np.empty((0, 0)) if drift is None else drift[i], c2_t, out2[i],
                )  # fmt: skip

        run_parallel(run, len(records))
        return out, out2, totals, drift

    def kept_outputs(
        self,
        c_x: FloatArray,
        heights: FloatArray,
        c_y: FloatArray,
        loads: FloatArray | None,
        d_y: FloatArray | None,
        keep: int,
        split: int | None = None,
        rest_peaks: bool = True,
    ) -> KeptOutputs:
        """The outputs of every record at the steps 0, ``keep``, 2 ``keep``… and their peaks over every step,
        from one pass (in threads over the records; nothing of full length is stored).

        ``c_x`` (n × N, on the physical state) gives the floor displacements, whose drift ratios with story
        ``heights`` (n,) [m] come from the same pass; ``c_y`` (r × N) the other outputs, plus ``loads``
        (B, nt, a) @ ``d_y``ᵀ (``d_y`` (r_d × a)) on their first r_d rows (None: no load term). The first
        ``split`` rows of ``c_y`` (default all; at least r_d) are one product, the others a second one
        (as :meth:`outputs` with ``second``, bit for bit), evaluated at every step only with
        ``rest_peaks`` (else in the blocks with a kept step): ``other_peak`` is (B, r) with, else
        (B, split).
        """
        t = self.form.T[:, self.order]
        r_split = c_y.shape[0] if split is None else split
        r_d = 0 if loads is None or d_y is None else d_y.shape[0]
        if not r_d <= r_split <= c_y.shape[0]:
            raise InvalidInputError("split", split, f"{r_d} … {c_y.shape[0]} (the load term's rows … all outputs)")
        cx_t = np.ascontiguousarray((c_x @ t).T)
        cy_t = np.ascontiguousarray((c_y[:r_split] @ t).T)
        cz_t = np.ascontiguousarray((c_y[r_split:] @ t).T)
        n_peaks = c_y.shape[0] if rest_peaks else r_split
        n_rec, nt = self.shape
        n_kept = (nt - 1) // keep + 1
        h = np.ascontiguousarray(heights, dtype=float)
        u = np.zeros((n_rec, nt, 0)) if loads is None or d_y is None else loads
        du_t = np.zeros((0, 0)) if loads is None or d_y is None else np.ascontiguousarray(d_y.T)
        r = KeptOutputs(
            floor=np.empty((n_rec, n_kept, cx_t.shape[1])),
            drift=np.empty((n_rec, n_kept, cx_t.shape[1])),
            other=np.empty((n_rec, n_kept, c_y.shape[0])),
            drift_peak=np.empty((n_rec, cx_t.shape[1])),
            other_peak=np.empty((n_rec, n_peaks)),
            totals=np.empty(n_rec),
        )
        f = self.form

        def run(b0: int, b1: int) -> None:
            wbuf = np.empty((min(OUTPUT_BLOCK, nt) + 1, cx_t.shape[0]))
            for b in range(b0, b1):
                r.totals[b] = _modal_kept_core(
                    f.pair_coef, f.single_coef, self.p0t[b], self.p1t[b], self.loads[b], self.w0[b], wbuf,
                    cx_t, h, cy_t, u[b], du_t, cz_t, rest_peaks, keep, r.floor[b], r.drift[b], r.other[b],
                    r.drift_peak[b], r.other_peak[b],
                )  # fmt: skip

        run_parallel(run, n_rec)
        return r


@dataclass(frozen=True, eq=False)
class KeptOutputs:
    """Outputs of :meth:`ModalRun.kept_outputs`: histories at the kept steps (B, n_kept, ·), peaks over
    every step (B, ·) and the sum of each record's last modal state (B,) (non-finite if any state is)."""

    floor: FloatArray
    drift: FloatArray
    other: FloatArray
    drift_peak: FloatArray
    other_peak: FloatArray
    totals: FloatArray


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
    order = work_order(form.pair_index, form.single_index)
    t_inv = form.T_inv[order]
    p0t, p1t, loads = [], [], []
    for b in range(inputs.shape[0]):
        nonzero = nonzero_columns(inputs[b])  # a record's own zero columns cost nothing
        active = slice(None) if nonzero.all() else np.flatnonzero(nonzero)
        p0t.append(np.ascontiguousarray((t_inv @ discrete.G0[:, cols[active]]).T))
        p1t.append(np.ascontiguousarray((t_inv @ discrete.G1[:, cols[active]]).T))
        loads.append(np.ascontiguousarray(inputs[b][:, active]))  # no copy when every column is kept
    w0 = np.stack([t_inv @ x0[b] for b in range(x0.shape[0])])
    return ModalRun(form, order, tuple(p0t), tuple(p1t), tuple(loads), w0)


def modal_histories(form: ModalForm, discrete: DiscreteModel, inputs: FloatArray, x0: FloatArray) -> FloatArray:
    """Modal histories z (B, nt, N) with X = T z; inputs (B, nt, m), x0 (B, N)."""
    n_rec, nt = inputs.shape[:2]
    z = np.empty((n_rec, nt, form.T.shape[0]))

    def run(b0: int, b1: int) -> None:  # the compiled loop releases the GIL: records on threads
        for b in range(b0, b1):
            active = np.flatnonzero(np.any(inputs[b] != 0.0, axis=0))
            advance_modal(
                form.pair_index, form.pair_coef, form.single_index, form.single_coef,
                form.T_inv @ discrete.G0[:, active], form.T_inv @ discrete.G1[:, active],
                np.ascontiguousarray(inputs[b][:, active]), form.T_inv @ x0[b], z[b],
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
