"""The response Dataset's histories: read lazily from modal coordinates, equal to the dense integrator."""

from __future__ import annotations

import pickle
from dataclasses import replace

import numpy as np
import pytest

from vfcc.simulate import Excitation, simulate
from vfcc.structure import preset_model

HISTORIES = ("floor_displacement", "drift_ratio", "floor_acceleration", "cladding_displacement", "cladding_velocity")


def _loads(model, seed: int) -> Excitation:  # type: ignore[no-untyped-def]
    rng = np.random.default_rng(seed)
    nt, dt = 1500, 0.004
    envelope = np.sin(np.linspace(0, np.pi, nt)) ** 2
    return Excitation(
        dt=dt,
        ground_acceleration=2.0 * envelope * rng.standard_normal(nt),
        floor_loads=1e4 * envelope[:, None] * rng.standard_normal((nt, model.n)),
        name=f"r{seed}",
    )


@pytest.mark.parametrize("building", ["sac9", "sac20"])
def test_modal_histories_read_whole_or_in_part_equal_the_dense_kernel(building: str) -> None:
    model = preset_model(building)
    excs = [_loads(model, 1), _loads(model, 2)]
    modal = simulate(model, excs, method="modal")
    dense = simulate(model, excs, method="compiled")  # physical states, dense exact step: independent
    for name in HISTORIES:
        ref = dense[name].values
        tol = 1e-9 * np.abs(ref).max()
        part = modal[name].isel(record=1, time=slice(3, None, 7)).values  # only these rows are computed
        np.testing.assert_allclose(part, ref[1, 3::7], rtol=0, atol=tol)
        np.testing.assert_allclose(modal[name].values, ref, rtol=0, atol=tol)
        assert modal[name].attrs == dense[name].attrs
    restored = pickle.loads(pickle.dumps(simulate(model, excs, method="modal")))
    for name in HISTORIES:
        np.testing.assert_array_equal(restored[name].values, modal[name].values)
    assert list(modal.data_vars) == list(dense.data_vars)
    assert modal.attrs == dense.attrs


def test_a_changed_model_gets_its_own_maps() -> None:
    model = preset_model("sac9")
    exc = _loads(model, 3)
    first = simulate(model, exc).floor_acceleration.values
    other = replace(model, panel_mass="rigid_bar")  # another mass matrix: new A, maps, modal form
    again = simulate(other, exc, method="compiled").floor_acceleration.values
    changed = simulate(other, exc).floor_acceleration.values
    np.testing.assert_allclose(changed, again, rtol=0, atol=1e-9 * np.abs(again).max())
    assert np.abs(changed - first).max() > 1e-6 * np.abs(first).max()
