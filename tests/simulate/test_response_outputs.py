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


@pytest.mark.parametrize(("building", "case"), [("sac9", "on"), ("sac20", "lqr")])
def test_step_peaks_equal_the_peaks_of_the_histories(building: str, case: str) -> None:
    """The one-pass peaks of a nonlinear run equal max |·| over every step of its histories computed
    densely with numpy from the states (x' = A X + B u + B_f F for the floor accelerations), and are bit for
    bit those of the separate floor pass; sac9 with a small gap hits the bumpers."""
    from vfcc.control.cases import paper_case
    from vfcc.errors import SimulationError
    from vfcc.metrics import _abs_peaks
    from vfcc.simulate import discretize
    from vfcc.simulate._nonlinear import simulate_devices_compiled
    from vfcc.simulate.response import batch_loads, floor_histories, step_peaks

    setup = paper_case(building, case, gap=0.02) if building == "sac9" else paper_case(building, case)
    model, ss = setup.model, setup.model.state_space()
    n, n3 = model.n, model.n_dof
    excs = [_loads(model, seed) for seed in (4, 5)]
    scale = 4.0 if building == "sac9" else 1.0
    excs = [Excitation(dt=e.dt, ground_acceleration=scale * e.ground_acceleration, floor_loads=scale * e.floor_loads,
                       name=e.name) for e in excs]  # fmt: skip
    dt, columns, loads = batch_loads(model, excs, None)
    active = np.zeros(1 + 3 * n, dtype=bool)
    active[columns] = True
    disc = discretize(ss, dt, active_inputs=active, include_devices=True)
    out = simulate_devices_compiled(model, disc, loads, np.zeros((2, 6 * n)), setup.devices, setup.controller,
                                    columns=columns)  # fmt: skip
    states, forces, commands, indents = out
    got = step_peaks(model, ss, states, loads, columns, (forces, commands, indents))
    u = np.zeros((*loads.shape[:2], 1 + 3 * n))
    u[:, :, columns] = loads
    rate = states @ ss.A.T + u @ np.hstack([ss.B_g, ss.B_w, ss.B_b]).T + forces @ ss.B_f.T
    x_s = states[:, :, :n]
    below = np.concatenate([np.zeros_like(x_s[:, :, :1]), x_s[:, :, :-1]], axis=2)
    want = {
        "floor_acceleration": rate[:, :, n3 : n3 + n] + u[:, :, :1],  # absolute: relative + a_g
        "drift_ratio": (x_s - below) / np.asarray(model.building.story_heights),
        "cladding_displacement": states[:, :, n:n3],
        "device_force": forces,
        "command": commands,
        "bumper_indentation": indents,
    }
    if building == "sac9":
        assert float(np.abs(indents).max()) > 0.0  # in contact
    for name, values in want.items():
        ref = np.abs(values).max(axis=1)
        np.testing.assert_allclose(got[name], ref, rtol=1e-12, atol=1e-12 * float(ref.max()))
    accel, drift = floor_histories(model, ss, states, loads, columns, forces)
    np.testing.assert_array_equal(got["floor_acceleration"], _abs_peaks(accel))
    np.testing.assert_array_equal(got["drift_ratio"], _abs_peaks(drift))
    bad = states.copy()
    bad[1, 7, 3] = np.nan
    with pytest.raises(SimulationError, match="non-finite"):
        step_peaks(model, ss, bad, loads, columns, (forces, commands, indents))
