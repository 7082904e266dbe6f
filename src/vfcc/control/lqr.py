"""Linear quadratic regulator of the semi-active VFCC (paper §5.1.3, eqs. 34–35).

The gain minimises J = ½ ∫ (Xᵀ R_x X + Fᵀ R_f F) dt for Ẋ = A X + B_f F:
``G_f = R_f⁻¹ B_fᵀ P`` with P the stabilising solution of the continuous algebraic Riccati equation
``Aᵀ P + P A − P B_f R_f⁻¹ B_fᵀ P + R_x = 0``; the required force is ``F_req = −G_f X`` (eq. 34).

The paper's weights (PAPER §5.1.3, state order X = [x_s, x_c, ẋ_s, ẋ_c]):

- 9-story:  R_x = diag[I20, 5 I7, 100 I3, 10 I6, I18],  R_f = 1e−13 diag[I6, 10 I12]
- 20-story: R_x = diag[I20, 10 I13, 20 I17, 40 I10, 250 I5, 400 I10, 100 I5, I40],
  R_f = 5e−12 diag[I10, 10 I10, 50 I20]
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike

from vfcc._validation import FloatArray, as_float_array, finite_float
from vfcc.errors import InvalidInputError, ShapeMismatchError, SimulationError, UnknownPresetError

#: PAPER §5.1.3: (block size, weight) pairs of R_x and R_f, and the R_f scale.
PAPER_WEIGHTS: dict[str, tuple[tuple[tuple[int, float], ...], float, tuple[tuple[int, float], ...]]] = {
    "sac9": (((20, 1.0), (7, 5.0), (3, 100.0), (6, 10.0), (18, 1.0)), 1e-13, ((6, 1.0), (12, 10.0))),
    "sac20": (
        ((20, 1.0), (13, 10.0), (17, 20.0), (10, 40.0), (5, 250.0), (10, 400.0), (5, 100.0), (40, 1.0)),
        5e-12,
        ((10, 1.0), (10, 10.0), (20, 50.0)),
    ),
}


def block_diagonal_weights(blocks: Sequence[tuple[int, float]], *, scale: float = 1.0) -> FloatArray:
    """Diagonal weight matrix scale · diag[w_1 I_{n_1}, w_2 I_{n_2}, ...] from (size, weight) pairs.

    Parameters
    ----------
    blocks:
        ``[(n_1, w_1), (n_2, w_2), ...]`` with sizes ≥ 1 and weights ≥ 0 [-].
    scale:
        Factor in front of the whole matrix (e.g. 1e-13 for the paper's 9-story R_f) [-].
    """
    if len(blocks) == 0:
        raise InvalidInputError("blocks", list(blocks), "a non-empty list of (size, weight) pairs")
    diag: list[float] = []
    s = finite_float("scale", scale)
    for i, pair in enumerate(blocks):
        try:
            size, weight = pair
        except (TypeError, ValueError) as exc:
            raise InvalidInputError(f"blocks[{i}]", pair, "a (size, weight) pair") from exc
        if int(size) != size or int(size) < 1:
            raise InvalidInputError(f"blocks[{i}].size", size, "an integer >= 1")
        w = finite_float(f"blocks[{i}].weight", weight)
        if w < 0:
            raise InvalidInputError(f"blocks[{i}].weight", w, ">= 0")
        diag.extend([s * w] * int(size))
    return np.diag(np.asarray(diag))


@dataclass(frozen=True, eq=False)
class LQRWeights:
    """Regulatory R_x (6n × 6n) and actuation R_f (2n × 2n) weights of eq. 35."""

    state: FloatArray
    input: FloatArray

    def __post_init__(self) -> None:
        rx = as_float_array("state_weight", self.state, ndim=2)
        rf = as_float_array("input_weight", self.input, ndim=2)
        object.__setattr__(self, "state", rx)
        object.__setattr__(self, "input", rf)

    def check_sizes(self, *, n_states: int, n_inputs: int) -> None:
        """Raise ShapeMismatchError unless R_x is n_states² and R_f is n_inputs²."""
        check_weight_sizes(self.state, self.input, n_states=n_states, n_inputs=n_inputs)


def check_weight_sizes(state_weight: ArrayLike, input_weight: ArrayLike, *, n_states: int, n_inputs: int) -> None:
    """Check the shapes of R_x (n_states × n_states) and R_f (n_inputs × n_inputs)."""
    rx = np.asarray(state_weight)
    rf = np.asarray(input_weight)
    if rx.shape != (n_states, n_states):
        raise ShapeMismatchError(
            "state_weight (R_x)",
            f"shape {rx.shape}",
            f"({n_states}, {n_states}): one weight per state, 6n for n stories",
        )
    if rf.shape != (n_inputs, n_inputs):
        raise ShapeMismatchError(
            "input_weight (R_f)",
            f"shape {rf.shape}",
            f"({n_inputs}, {n_inputs}): one weight per connection, 2n for n stories",
        )


def paper_weights(building: str, *, n_stories: int | None = None) -> LQRWeights:
    """The paper's pre-tuned weights for ``"sac9"`` or ``"sac20"`` (PAPER §5.1.3).

    ``n_stories``, when given, is checked against the weights (6n states, 2n inputs).
    """
    if building not in PAPER_WEIGHTS:
        raise UnknownPresetError("LQR weight preset", building, sorted(PAPER_WEIGHTS))
    state_blocks, f_scale, input_blocks = PAPER_WEIGHTS[building]
    weights = LQRWeights(
        state=block_diagonal_weights(state_blocks), input=block_diagonal_weights(input_blocks, scale=f_scale)
    )
    if n_stories is not None:
        weights.check_sizes(n_states=6 * int(n_stories), n_inputs=2 * int(n_stories))
    return weights


def lqr_gain(*, A: ArrayLike, B: ArrayLike, state_weight: ArrayLike, input_weight: ArrayLike) -> FloatArray:
    """LQR gain G_f = R_f⁻¹ B_fᵀ P (eqs. 34–35) from the continuous algebraic Riccati equation.

    Parameters
    ----------
    A:
        State matrix (6n × 6n) [1/s, 1/s²].
    B:
        Input matrix of the device forces B_f (6n × 2n) [1/kg].
    state_weight:
        R_x (6n × 6n), symmetric positive semi-definite.
    input_weight:
        R_f (2n × 2n), symmetric positive definite.

    Returns
    -------
    G_f (2n × 6n) [N/m, N s/m]; the required force is F_req = −G_f X.
    """
    a = as_float_array("A", A, ndim=2)
    b = as_float_array("B", B, ndim=2)
    if a.shape[0] != a.shape[1]:
        raise ShapeMismatchError("A", f"shape {a.shape}", "a square matrix")
    if b.shape[0] != a.shape[0]:
        raise ShapeMismatchError("B", f"shape {b.shape}", f"{a.shape[0]} rows (the number of states)")
    q = as_float_array("state_weight", state_weight, ndim=2)
    r = as_float_array("input_weight", input_weight, ndim=2)
    check_weight_sizes(q, r, n_states=a.shape[0], n_inputs=b.shape[1])
    if not np.allclose(q, q.T, rtol=1e-12, atol=0.0):
        raise InvalidInputError("state_weight (R_x)", "non-symmetric matrix", "a symmetric matrix")
    if not np.allclose(r, r.T, rtol=1e-12, atol=0.0):
        raise InvalidInputError("input_weight (R_f)", "non-symmetric matrix", "a symmetric matrix")
    eig_r = np.linalg.eigvalsh(r)
    if eig_r.min() <= 0:
        raise InvalidInputError("input_weight (R_f)", f"smallest eigenvalue {eig_r.min():g}", "positive definite")
    try:
        p = scipy.linalg.solve_continuous_are(a, b, q, r)
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise SimulationError(f"the Riccati equation has no stabilising solution: {exc}") from exc
    return np.linalg.solve(r, b.T @ p)
