"""Linear simulation against independent integrators and closed forms."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.signal
from hypothesis import given, settings
from hypothesis import strategies as st

from vfcc.errors import InvalidInputError, NonFiniteInputError, ShapeMismatchError
from vfcc.simulate import Excitation, _kernels, discretize, simulate
from vfcc.simulate.modal import advance_modal_numpy, modal_form
from vfcc.simulate.run import exogenous_inputs
from vfcc.structure import Cladding, Connection, ShearBuilding, StructureModel, preset_model


def _random_record(nt: int, seed: int, scale: float = 1.0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    envelope = np.sin(np.linspace(0, np.pi, nt)) ** 2
    return scale * envelope * rng.standard_normal(nt)


def _state_history(ds, model: StructureModel) -> np.ndarray:  # type: ignore[no-untyped-def]
    """Rebuild [x_s, x_c] histories from the Dataset (record 0)."""
    return np.hstack([ds.floor_displacement.values[0], ds.cladding_displacement.values[0]])


@pytest.mark.parametrize("load", ["ground", "wind", "blast"])
def test_matches_scipy_lsim_linear_interpolation(load: str) -> None:
    model = preset_model("sac9")
    dt, nt = 0.01, 1001
    n = model.n
    rng = np.random.default_rng(3)
    if load == "ground":
        exc = Excitation(dt=dt, ground_acceleration=_random_record(nt, 1, 2.0))
    elif load == "wind":
        exc = Excitation(dt=dt, floor_loads=1e5 * (1 + 0.3 * rng.standard_normal((nt, n))))
    else:
        pulse = np.clip(1 - np.arange(nt) * dt / 0.05, 0, None)
        exc = Excitation(dt=dt, node_loads=np.outer(pulse, 5e5 * np.ones(2 * n)))
    ds = simulate(model, exc)
    ss = model.state_space()
    b = np.hstack([ss.B_g, ss.B_w, ss.B_b])
    u = exogenous_inputs(model, exc)
    t = exc.time
    n_states = ss.A.shape[0]
    sys = scipy.signal.StateSpace(ss.A, b, np.eye(n_states), np.zeros((n_states, b.shape[1])))
    _, y, _ = scipy.signal.lsim(sys, u, t, interp=True)
    x_ref = y[:, : model.n_dof]
    x_vfcc = _state_history(ds, model)
    peak = np.abs(x_ref).max()
    assert np.abs(x_vfcc - x_ref).max() < 1e-8 * peak
    v_ref = y[:, model.n_dof + n :]
    assert np.abs(ds.cladding_velocity.values[0] - v_ref).max() < 1e-8 * np.abs(v_ref).max()


def _newmark(m: np.ndarray, c: np.ndarray, k: np.ndarray, p: np.ndarray, dt: float) -> np.ndarray:
    """Independent Newmark average-acceleration integrator (γ = 1/2, β = 1/4), from rest."""
    nt, ndof = p.shape
    x = np.zeros((nt, ndof))
    v = np.zeros(ndof)
    a = np.linalg.solve(m, p[0])
    k_eff = k + 2.0 / dt * c + 4.0 / dt**2 * m
    lu = np.linalg.inv(k_eff)
    for i in range(nt - 1):
        rhs = p[i + 1] + m @ (4.0 / dt**2 * x[i] + 4.0 / dt * v + a) + c @ (2.0 / dt * x[i] + v)
        x_new = lu @ rhs
        v_new = 2.0 / dt * (x_new - x[i]) - v
        a = 4.0 / dt**2 * (x_new - x[i]) - 4.0 / dt * v - a
        x[i + 1], v = x_new, v_new
    return x


def test_newmark_error_falls_as_dt_squared() -> None:
    model = preset_model("sac9")
    knots_dt = 0.04
    knots = _random_record(101, 7, 2.0)  # 4 s of piecewise-linear ground motion
    errors = []
    for dt in (0.01, 0.005, 0.0025):
        t = np.arange(0, 4.0 + 1e-9, dt)
        ag = np.interp(t, np.arange(knots.size) * knots_dt, knots)
        ds = simulate(model, Excitation(dt=dt, ground_acceleration=ag))
        exact = _state_history(ds, model)  # FOH is exact for a piecewise-linear load
        p = -np.outer(ag, model.M @ model.E_g)
        x_nm = _newmark(model.M, model.C, model.K, p, dt)
        errors.append(np.abs(x_nm[:, : model.n] - exact[:, : model.n]).max())
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    np.testing.assert_allclose(ratios, 4.0, rtol=0.1)


def test_static_limit_constant_load() -> None:
    b = ShearBuilding(
        floor_masses=[2e5, 2e5, 1.5e5], story_heights=[4, 3.5, 3.5], story_stiffnesses=[3e8, 2e8, 1e8]
    )
    clad = Cladding.from_facade(b, facade_length=20.0)
    k_c = 2e6
    c_c = 2 * 0.1 * np.sqrt(k_c * clad.panel_masses.mean() / 2)  # 10 % damping in the connection
    model = StructureModel(
        building=b, cladding=clad, connection=Connection.uniform(6, stiffness=k_c, damping=c_c)
    )
    p = np.array([1e5, 2e5, 3e5])
    dt, duration = 0.01, 120.0
    nt = int(duration / dt) + 1
    ramp = np.minimum(np.arange(nt) * dt / 1.0, 1.0)
    ds = simulate(model, Excitation(dt=dt, floor_loads=np.outer(ramp, p)))
    static = np.linalg.solve(model.K, model.E_w @ p)
    final = np.concatenate([ds.floor_displacement.values[0, -1], ds.cladding_displacement.values[0, -1]])
    np.testing.assert_allclose(final, static, rtol=1e-6, atol=1e-9 * np.abs(static).max())
    # the discrete fixed point is exactly the static solution
    d = discretize(model.state_space(), dt)
    u = np.zeros(1 + 3 * model.n)
    u[1:4] = p
    x_star = np.linalg.solve(np.eye(d.Ad.shape[0]) - d.Ad, (d.G0 + d.G1) @ u)
    np.testing.assert_allclose(x_star[: model.n_dof], static, rtol=1e-8)
    np.testing.assert_allclose(x_star[model.n_dof :], 0.0, atol=1e-8 * np.abs(static).max())


@settings(max_examples=25, deadline=None)
@given(
    n=st.integers(1, 6),
    seed=st.integers(0, 10_000),
    xi=st.floats(0.0, 0.1),
    c_scale=st.floats(0.0, 0.2),
)
def test_free_vibration_energy_never_increases(n: int, seed: int, xi: float, c_scale: float) -> None:
    rng = np.random.default_rng(seed)
    b = ShearBuilding(
        floor_masses=rng.uniform(1e4, 1e6, n),
        story_heights=rng.uniform(2.5, 6.0, n),
        story_stiffnesses=rng.uniform(1e6, 1e9, n),
        damping_ratio=xi,
    )
    clad = Cladding(panel_masses=rng.uniform(1e3, 1e5, n), panel_areas=rng.uniform(10, 200, n))
    k_c = rng.uniform(1e4, 1e8, 2 * n)
    c_c = c_scale * np.sqrt(k_c * 1e4)
    model = StructureModel(building=b, cladding=clad, connection=Connection(stiffness=k_c, damping=c_c))
    x0 = rng.standard_normal(6 * n) * np.concatenate([np.full(3 * n, 0.01), np.full(3 * n, 0.1)])
    dt = 0.2 * 2 * np.pi / np.abs(np.linalg.eigvals(model.state_space().A)).max()
    ds = simulate(
        model, Excitation(dt=dt, ground_acceleration=np.zeros(400)), initial_state=x0, method="compiled"
    )
    x = np.hstack([ds.floor_displacement.values[0], ds.cladding_displacement.values[0]])
    d = discretize(model.state_space(), dt)
    states = np.empty((400, 6 * n))
    _kernels.advance_linear(d.Ad, np.zeros((399, 6 * n)), x0, states)
    np.testing.assert_allclose(states[:, : 3 * n], x, rtol=1e-9, atol=1e-14)
    kinetic, strain = model.energy(states)
    energy = kinetic + strain
    assert np.all(np.diff(energy) <= 1e-9 * energy[0])


def test_compiled_numpy_and_modal_agree_and_batch_equals_single_runs() -> None:
    model = preset_model("sac20")
    dt, nt = 0.01, 801
    excs = [Excitation(dt=dt, ground_acceleration=_random_record(nt, s), name=f"r{s}") for s in range(3)]
    batch = {m: simulate(model, excs, method=m) for m in ("compiled", "numpy", "modal")}
    ref = batch["numpy"].floor_displacement.values
    for m in ("compiled", "modal"):
        np.testing.assert_allclose(
            batch[m].floor_displacement.values, ref, rtol=0, atol=1e-10 * np.abs(ref).max()
        )
    single = simulate(model, excs[1], method="compiled")
    np.testing.assert_allclose(single.floor_displacement.values[0], ref[1], atol=1e-12 * np.abs(ref).max())
    assert list(batch["modal"].record.values) == ["r0", "r1", "r2"]


def test_modal_kernel_twin() -> None:
    model = preset_model("sac9")
    d = discretize(model.state_space(), 0.01)
    form = modal_form(model.state_space().A, d)
    assert form is not None
    rng = np.random.default_rng(0)
    n_states = d.Ad.shape[0]
    p0, p1 = rng.standard_normal((n_states, 2)), rng.standard_normal((n_states, 2))
    inputs = rng.standard_normal((51, 2))
    z0 = rng.standard_normal(n_states)
    za, zb = np.empty((51, n_states)), np.empty((51, n_states))
    from vfcc.simulate.modal import advance_modal

    blocks = (form.pair_index, form.pair_coef, form.single_index, form.single_coef)
    advance_modal(*blocks, p0, p1, inputs, z0, za)
    advance_modal_numpy(form, p0, p1, inputs, z0, zb)
    np.testing.assert_allclose(za, zb, rtol=1e-12, atol=1e-12)


def test_outputs_drift_and_absolute_acceleration() -> None:
    model = preset_model("sac9")
    dt = 0.002
    t = np.arange(0, 6.0, dt)
    ag = np.sin(np.pi * t / 6.0) ** 2 * (np.sin(2.3 * t) + 0.5 * np.sin(7.1 * t + 1.0))  # smooth motion
    ds = simulate(model, Excitation(dt=dt, ground_acceleration=ag))
    xs = ds.floor_displacement.values[0]
    h = model.building.story_heights
    np.testing.assert_allclose(ds.drift_ratio.values[0, :, 0], xs[:, 0] / h[0])
    np.testing.assert_allclose(ds.drift_ratio.values[0, :, 3], (xs[:, 3] - xs[:, 2]) / h[3])
    # absolute acceleration = relative acceleration (by central differences of x_s) + a_g
    rel = np.gradient(np.gradient(xs[:, 4], dt), dt)
    interior = slice(5, -5)
    err = np.abs(ds.floor_acceleration.values[0, interior, 4] - (rel[interior] + ag[interior])).max()
    assert err < 1e-3 * np.abs(ds.floor_acceleration.values[0, :, 4]).max()
    assert ds.floor_acceleration.attrs["units"] == "m/s2"
    assert ds.drift_ratio.attrs["units"] == "1"


# ---------------------------------------------------------------- typed errors
def test_dt_must_be_positive() -> None:
    with pytest.raises(InvalidInputError, match=r"dt = 0\.0 is invalid; valid: > 0 s"):
        Excitation(dt=0.0, ground_acceleration=np.zeros(10))
    with pytest.raises(InvalidInputError, match=r"dt = -0\.01"):
        Excitation(dt=-0.01, ground_acceleration=np.zeros(10))
    with pytest.raises(InvalidInputError, match=r"dt = 0\.0"):
        discretize(preset_model("sac9").state_space(), 0.0)


def test_nan_and_inf_loads_are_typed_errors() -> None:
    ag = np.zeros(10)
    ag[4] = np.nan
    with pytest.raises(NonFiniteInputError, match=r"ground_acceleration\[4\] = nan"):
        Excitation(dt=0.01, ground_acceleration=ag)
    loads = np.zeros((10, 9))
    loads[2, 3] = np.inf
    with pytest.raises(NonFiniteInputError, match=r"floor_loads\[2, 3\] = inf"):
        Excitation(dt=0.01, floor_loads=loads)


def test_mismatched_load_shapes_are_typed_errors() -> None:
    model = preset_model("sac9")
    with pytest.raises(ShapeMismatchError, match="one column per story"):
        simulate(model, Excitation(dt=0.01, floor_loads=np.zeros((10, 5))))
    with pytest.raises(ShapeMismatchError, match="same time grid"):
        Excitation(dt=0.01, ground_acceleration=np.zeros(10), node_loads=np.zeros((11, 18)))
    with pytest.raises(InvalidInputError, match="one common time step"):
        simulate(
            model,
            [
                Excitation(dt=0.01, ground_acceleration=np.zeros(10)),
                Excitation(dt=0.02, ground_acceleration=np.zeros(10)),
            ],
        )
    with pytest.raises(InvalidInputError, match="at least one of"):
        Excitation(dt=0.01)
