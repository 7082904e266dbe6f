"""Excitation.resampled's interpolation of many columns at once against numpy's ``np.interp`` per column."""

from __future__ import annotations

import numpy as np
import pytest

from vfcc.errors import ShapeMismatchError
from vfcc.simulate import Excitation
from vfcc.simulate.loads import interp_columns

CASES = [(601, 0.05, 0.002, 20), (101, 0.1, 0.003, 3), (7, 1.0, 0.3, 1)]


@pytest.mark.parametrize(("n", "dt_old", "dt_new", "m"), CASES)
def test_interp_columns_equals_np_interp_bit_for_bit(n: int, dt_old: float, dt_new: float, m: int) -> None:
    rng = np.random.default_rng(n)
    xp = np.arange(n) * dt_old
    fp = rng.normal(size=(n, m)) * 10.0 ** rng.uniform(-3, 6, size=(1, m))
    fp[5] = fp[4]  # a flat interval
    x = np.arange(int(np.floor(xp[-1] / dt_new + 1e-9)) + 1) * dt_new
    x = np.concatenate([x, [-1.0, xp[-1], xp[-1] + 1.0, xp[3], np.nan]])  # outside, on the ends, a node, NaN
    want = np.stack([np.interp(x, xp, fp[:, j]) for j in range(m)], axis=1)
    np.testing.assert_array_equal(interp_columns(x, xp, fp), want)


def test_interp_columns_equals_np_interp_for_points_in_any_order() -> None:
    """The interval walk from one x to the next (no searchsorted) in both directions, jumps, ±inf, NaN."""
    rng = np.random.default_rng(11)
    xp = np.cumsum(rng.uniform(0.01, 1.0, 300))
    fp = rng.normal(size=(300, 3))
    x = np.concatenate([rng.uniform(-5.0, xp[-1] + 5.0, 2000), xp[::-7], [np.inf, -np.inf, np.nan, xp[0]]])
    want = np.stack([np.interp(x, xp, fp[:, j]) for j in range(3)], axis=1)
    np.testing.assert_array_equal(interp_columns(x, xp, fp), want)


def test_resampled_floor_and_node_loads_equal_np_interp() -> None:
    rng = np.random.default_rng(3)
    exc = Excitation(dt=0.05, floor_loads=rng.normal(size=(201, 4)), node_loads=rng.normal(size=(201, 8)))
    fine = exc.resampled(0.002)
    t = np.arange(fine.n_samples) * 0.002
    for name in ("floor_loads", "node_loads"):
        old = getattr(exc, name)
        want = np.stack([np.interp(t, exc.time, old[:, j]) for j in range(old.shape[1])], axis=1)
        got = getattr(fine, name)
        np.testing.assert_array_equal(got, want)
        assert got.flags.c_contiguous


def test_interp_columns_rejects_mismatched_shapes() -> None:
    with pytest.raises(ShapeMismatchError, match="fp"):
        interp_columns(np.zeros(3), np.arange(4.0), np.zeros((5, 2)))


def test_nonzero_columns_equals_the_elementwise_test() -> None:
    from vfcc.simulate.loads import nonzero_columns

    values = np.zeros((50, 6))
    values[0, 1] = 2.0
    values[49, 3] = -1e-300
    values[7, 4] = np.nan
    values[3:, 5] = 1.0
    np.testing.assert_array_equal(nonzero_columns(values), np.any(values != 0.0, axis=0))
    np.testing.assert_array_equal(nonzero_columns(np.zeros((0, 2))), [False, False])
    with pytest.raises(ShapeMismatchError, match="values"):
        nonzero_columns(np.zeros(3))
