"""The modal output pass (blocks, drives, drifts, finiteness), the one-scan peaks and the Dataset assembly."""

from __future__ import annotations

import numpy as np
import pytest

from vfcc import metrics
from vfcc.simulate import Excitation, discretize, simulate
from vfcc.simulate.modal import _modal_core, advance_modal_numpy, modal_form, work_order
from vfcc.structure import preset_model


@pytest.mark.parametrize("m", [0, 1, 3])
@pytest.mark.parametrize(("nt", "block"), [(1, 4), (7, 16), (64, 16), (50, 16)])
def test_blocked_pass_equals_the_dense_numpy_recursion(m: int, nt: int, block: int) -> None:
    """Every block size, partial last block and drive path (none, in-step, BLAS) against the dense
    plain-numpy recursion z_{k+1} = D z_k + P0 u_k + P1 u_{k+1} and the output product C (T z)."""
    model = preset_model("sac9")
    d = discretize(model.state_space(), 0.01)
    form = modal_form(model.state_space().A, d)
    assert form is not None
    rng = np.random.default_rng(m * 100 + nt)
    n = d.Ad.shape[0]
    p0, p1 = rng.standard_normal((n, m)), rng.standard_normal((n, m))
    inputs, z0 = rng.standard_normal((nt, m)), rng.standard_normal(n)
    z = np.empty((nt, n))
    advance_modal_numpy(form, p0, p1, inputs, z0, z)
    c_map = rng.standard_normal((5, n))
    ref = (c_map @ (z @ form.T.T).T).T
    order = work_order(form.pair_index, form.single_index)
    c_t = np.ascontiguousarray((c_map @ form.T[:, order]).T)
    out, drift = np.empty((nt, 5)), np.empty((nt, 5))
    heights = rng.uniform(3.0, 5.0, 5)
    total = _modal_core(
        form.pair_coef, form.single_coef, np.ascontiguousarray(p0[order].T), np.ascontiguousarray(p1[order].T),
        inputs, z0[order], np.empty((block + 1, n)), c_t, out, heights, drift,
    )  # fmt: skip
    np.testing.assert_allclose(out, ref, rtol=0, atol=1e-12 * np.abs(ref).max())
    below = np.hstack([np.zeros((nt, 1)), out[:, :-1]])
    np.testing.assert_array_equal(drift, (out - below) / heights)
    assert np.isclose(total, z[-1].sum(), rtol=1e-10, atol=1e-12 * np.abs(z[-1]).sum())


@pytest.mark.parametrize("m", [1, 3])
@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_a_non_finite_step_anywhere_makes_the_total_non_finite(m: int, bad: float) -> None:
    """The pass returns the sum of the last state only: a non-finite value at any earlier step must
    persist to it (the finiteness check of every modal run relies on this)."""
    model = preset_model("sac9")
    d = discretize(model.state_space(), 0.01)
    form = modal_form(model.state_space().A, d)
    assert form is not None
    rng = np.random.default_rng(m)
    n = d.Ad.shape[0]
    order = work_order(form.pair_index, form.single_index)
    p0t, p1t = rng.standard_normal((m, n)), rng.standard_normal((m, n))
    for step in (1, 40, 198):
        inputs = rng.standard_normal((200, m))
        inputs[step, m - 1] = bad
        none = np.empty((0, 0))
        total = _modal_core(
            form.pair_coef, form.single_coef, p0t, p1t, inputs, np.zeros(n)[order], np.empty((17, n)),
            np.empty((n, 0)), none, np.empty(0), none,
        )  # fmt: skip
        assert not np.isfinite(total)


def test_one_scan_peaks_equal_numpy_abs_max() -> None:
    model = preset_model("sac9")
    rng = np.random.default_rng(4)
    t = np.arange(0, 6.0, 0.01)
    excs = [Excitation(dt=0.01, ground_acceleration=np.sin(3 * t) * rng.uniform(1, 3), name=f"r{i}") for i in range(2)]
    ds = simulate(model, excs)
    peaks, profiles = metrics.peak_and_profile_values(ds)
    assert peaks.keys() == metrics.peak_values(ds).keys()
    for name, var in metrics.PEAK_VARIABLES.items():
        if var in ds:
            expected = np.abs(ds[var].values).max(axis=(1, 2))
            np.testing.assert_array_equal(peaks[name], expected)
            np.testing.assert_array_equal(metrics.peak_values(ds)[name], expected)
        else:
            assert np.isnan(peaks[name]).all()
    for name, (var, _) in metrics.PROFILE_VARIABLES.items():
        expected = np.abs(ds[var].values).max(axis=1)
        np.testing.assert_array_equal(profiles[name], expected)
        np.testing.assert_array_equal(metrics.peak_profile_values(ds)[name], expected)


def test_datasets_share_no_mutable_coordinates() -> None:
    model = preset_model("sac9")
    exc = Excitation(dt=0.01, ground_acceleration=np.sin(np.arange(300) * 0.1), name="a")
    first, second = simulate(model, exc), simulate(model, exc)
    first["status"].values[0] = "changed"
    first["time"].attrs["units"] = "ms"
    first["node_elevation"].attrs["units"] = "ft"
    assert second["status"].values[0] == "ok"
    assert second["time"].attrs["units"] == "s"
    assert second["node_elevation"].attrs["units"] == "m"
    np.testing.assert_array_equal(second["time"].values, np.arange(300) * 0.01)
