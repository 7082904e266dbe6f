"""The compiled nonlinear loop equals its plain-numpy twin on every paper case (issue 12).

The compiled loop reformulates the step (row-segmented products over a reordered working vector, entries
negligible after unit balancing dropped, vectorised device laws with a table exponential, threads over
records); the plain-numpy twin (:func:`vfcc.simulate._nonlinear.simulate_devices_numpy`) is the dense,
unreordered, libm formulation. Both must agree: peaks within 1e-6 relative, histories within 1e-6 of
their peak, for both buildings, the ON and LQR cases and the three hazards.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.signal

from vfcc.control.cases import paper_case
from vfcc.hazards.blast import BlastScenario
from vfcc.hazards.excitations import blast_excitation, static_wind_state, wind_excitation
from vfcc.hazards.wind import WindSite
from vfcc.simulate import Excitation, discretize
from vfcc.simulate import _kernels as sk
from vfcc.simulate._nonlinear import (
    DEFAULT_TIME_STEPS,
    simulate_devices_compiled,
    simulate_devices_numpy,
    simulate_with_devices,
)
from vfcc.simulate.run import _batch_inputs
from vfcc.structure.model import StructureModel
from vfcc.structure.presets import get_preset

VARIABLES = ("floor_displacement", "drift_ratio", "floor_acceleration", "cladding_displacement", "device_force")


def _earthquake(seed: int, duration: float = 5.0, dt: float = DEFAULT_TIME_STEPS["seismic"]) -> Excitation:
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, duration + 1e-9, dt)
    b, a = scipy.signal.butter(2, [0.2, 8.0], btype="band", fs=1 / dt)
    x = scipy.signal.lfilter(b, a, rng.standard_normal(t.size)) * np.clip(t / 2.0, 0, 1)
    return Excitation(dt=dt, ground_acceleration=4.0 * x / np.abs(x).max(), name=f"eq {seed}")


def _excitation(hazard: str, building: str, model: StructureModel) -> tuple[Excitation, np.ndarray | None]:
    if hazard == "seismic":
        return _earthquake(1), None
    if hazard == "blast":
        exc = blast_excitation(BlastScenario(name="standard"), model, dt=DEFAULT_TIME_STEPS["blast"], duration=0.5)
        return exc, None
    drag = get_preset(building).paper.drag_coefficient
    exc, mean = wind_excitation(WindSite(), model, drag, duration=6.0, dt=DEFAULT_TIME_STEPS["wind"], seed=3)
    return exc, static_wind_state(model, mean)


@pytest.mark.slow
@pytest.mark.parametrize("building", ["sac9", "sac20"])
@pytest.mark.parametrize("case", ["on", "lqr"])
@pytest.mark.parametrize("hazard", ["seismic", "wind", "blast"])
def test_compiled_loop_equals_numpy_twin_on_paper_cases(building: str, case: str, hazard: str) -> None:
    setup = paper_case(building, case)
    exc, x0 = _excitation(hazard, building, setup.model)
    kw = {"devices": setup.devices, "controller": setup.controller, "initial_state": x0, "energy": False}
    new = simulate_with_devices(setup.model, [exc], method="compiled", **kw)
    ref = simulate_with_devices(setup.model, [exc], method="numpy", **kw)
    for var in VARIABLES:
        a, b = new[var].values, ref[var].values
        peak = float(np.abs(b).max())
        assert peak > 0.0, var
        assert abs(float(np.abs(a).max()) - peak) <= 1e-6 * peak, (var, "peak")
        assert float(np.abs(a - b).max()) <= 1e-6 * peak, (var, "history")


def test_threads_split_the_batch_without_changing_results() -> None:
    setup = paper_case("sac9", "lqr")
    model = setup.model
    recs = [_earthquake(s, duration=3.0) for s in (4, 5, 6)]
    dt, inputs = _batch_inputs(model, recs, None)
    active = np.any(inputs != 0.0, axis=(0, 1))
    disc = discretize(model.state_space(), dt, active_inputs=active, include_devices=True)
    x0 = np.zeros((3, 6 * model.n))
    one = simulate_devices_compiled(model, disc, inputs, x0, setup.devices, setup.controller, threads=1)
    two = simulate_devices_compiled(model, disc, inputs, x0, setup.devices, setup.controller, threads=2)
    for a, b in zip(one, two, strict=True):
        np.testing.assert_array_equal(a, b)
    ref = simulate_devices_numpy(model, disc, inputs, x0, setup.devices, setup.controller)
    scale = np.abs(ref[0]).max()
    assert np.abs(one[0] - ref[0]).max() <= 1e-6 * scale


def test_segmented_product_equals_dense_and_drops_only_negligible_entries() -> None:
    rng = np.random.default_rng(7)
    dense = rng.standard_normal((6, 9)) * 10.0 ** rng.integers(-25, 2, size=(6, 9))
    dense[:, 3] = 0.0
    exact = sk.segmented(dense, tolerance=0.0)
    np.testing.assert_array_equal(exact.dense(), dense)
    x = rng.standard_normal(9)
    out = np.empty(6)
    sk.seg_matvec(exact.arrays(), x, out)
    np.testing.assert_allclose(out, dense @ x, rtol=1e-14, atol=0.0)
    dropped = sk.segmented(dense, tolerance=1e-12)
    kept = dropped.dense() != 0.0
    row_max = np.abs(dense).max(axis=1, keepdims=True)
    assert np.all(np.abs(dense[~kept]) <= 1e-12 * np.broadcast_to(row_max, dense.shape)[~kept])
    assert dropped.stored < exact.stored


def test_table_exponential_is_within_two_ulp_of_libm() -> None:
    from vfcc.devices._kernels import EXP_NEG_MAX, exp_neg

    x = np.concatenate([np.linspace(0.0, EXP_NEG_MAX, 20001), np.random.default_rng(2).uniform(0, EXP_NEG_MAX, 5000)])
    got = np.array([exp_neg(v) for v in x])
    want = np.exp(-x)
    assert np.all(np.abs(got - want) <= 2 * np.spacing(want))


def test_thread_count_reads_the_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    from vfcc.errors import InvalidInputError

    monkeypatch.setenv("VFCC_THREADS", "3")
    assert sk.thread_count() == 3
    monkeypatch.setenv("VFCC_THREADS", "zero")
    with pytest.raises(InvalidInputError, match="VFCC_THREADS"):
        sk.thread_count()


@pytest.mark.parametrize("case", ["on", "lqr", "bangbang", "mhf", "local", "un"])
def test_lockstep_groups_equal_the_numpy_twin(case: str) -> None:
    """Records advanced in lockstep groups (one matrix-matrix product per step) agree with the dense
    numpy twin; five records make a full group and a padded one."""
    setup = paper_case("sac9", case)
    model = setup.model
    recs = [_earthquake(s, duration=3.0) for s in (4, 5, 6, 7, 8)]
    for i, rec in enumerate(recs):  # different amplitudes: some sliding, some contact, some quiet
        recs[i] = Excitation(dt=rec.dt, ground_acceleration=(0.5 + 0.5 * i) * rec.ground_acceleration, name=rec.name)
    dt, inputs = _batch_inputs(model, recs, None)
    active = np.any(inputs != 0.0, axis=(0, 1))
    disc = discretize(model.state_space(), dt, active_inputs=active, include_devices=True)
    x0 = np.zeros((len(recs), 6 * model.n))
    args = (model, disc, inputs, x0, setup.devices, setup.controller)
    got = simulate_devices_compiled(*args, threads=1, lockstep=True)
    ref = simulate_devices_numpy(*args)
    for a, b in zip(got[:2], ref[:2], strict=True):  # states, device forces
        for r in range(len(recs)):
            peak = float(np.abs(b[r]).max())
            assert abs(float(np.abs(a[r]).max()) - peak) <= 1e-6 * peak
            assert float(np.abs(a[r] - b[r]).max()) <= 1e-6 * peak


@pytest.mark.parametrize(("case", "n_records"), [("mhf", 17), ("lqr", 34)])
def test_large_lockstep_groups_equal_the_one_record_loop(case: str, n_records: int) -> None:
    """Batches of 17 and 34 records run in groups of 8 and 16 lanes (with a padded last group): each
    record equals the one-record loop (itself checked against the numpy twin above) up to the
    summation order of the products; MHF carries a controller state per lane, the strongest records
    hit the bumpers."""
    setup = paper_case("sac9", case, gap=0.02)  # small gap: the bumpers engage
    model = setup.model
    base = _earthquake(41, duration=1.5)
    recs = [
        Excitation(dt=base.dt, ground_acceleration=(0.2 + 0.15 * i) * base.ground_acceleration, name=f"x{i}")
        for i in range(n_records)
    ]
    dt, inputs = _batch_inputs(model, recs, None)
    active = np.any(inputs != 0.0, axis=(0, 1))
    disc = discretize(model.state_space(), dt, active_inputs=active, include_devices=True)
    x0 = np.zeros((n_records, 6 * model.n))
    args = (model, disc, inputs, x0, setup.devices, setup.controller)
    assert sk.lockstep_group(n_records) == (8 if n_records < 32 else 16)
    got = simulate_devices_compiled(*args, threads=2, lockstep=True)
    ref = simulate_devices_compiled(*args, threads=1, lockstep=False)
    assert float(np.abs(ref[3]).max()) > 0.0  # some record is in contact
    # states, forces, indentations; not the commands: a clipped law switches where F_req ẋ_c changes
    # sign, and a round-off difference there moves one command sample (the forces follow continuously)
    for i in (0, 1, 3):
        for r in range(n_records):
            peak = float(np.abs(ref[i][r]).max())
            assert float(np.abs(got[i][r] - ref[i][r]).max()) <= 1e-6 * peak


def test_lockstep_result_of_a_record_does_not_depend_on_the_batch_or_the_threads() -> None:
    setup = paper_case("sac9", "lqr")
    model = setup.model
    recs = [_earthquake(s, duration=2.0) for s in (11, 12, 13, 14, 15, 16)]
    dt, inputs = _batch_inputs(model, recs, None)
    active = np.any(inputs != 0.0, axis=(0, 1))
    disc = discretize(model.state_space(), dt, active_inputs=active, include_devices=True)
    x0 = np.zeros((len(recs), 6 * model.n))
    run = lambda inp, threads: simulate_devices_compiled(  # noqa: E731
        model, disc, inp, x0[: inp.shape[0]], setup.devices, setup.controller, threads=threads, lockstep=True
    )
    one, two = run(inputs, 1), run(inputs, 2)
    for a, b in zip(one, two, strict=True):
        np.testing.assert_array_equal(a, b)
    order = [5, 2, 0, 4, 1, 3]  # the same records in other groups and other columns
    shuffled = run(inputs[order], 2)
    for a, b in zip(one, shuffled, strict=True):
        np.testing.assert_array_equal(a[order], b)


def test_lockstep_is_refused_where_it_does_not_apply() -> None:
    from vfcc.errors import InvalidInputError

    setup = paper_case("sac9", "lqg")
    model = setup.model
    dt, inputs = _batch_inputs(model, [_earthquake(1, duration=0.5)] * 2, None)
    active = np.any(inputs != 0.0, axis=(0, 1))
    disc = discretize(model.state_space(), dt, active_inputs=active, include_devices=True)
    x0 = np.zeros((2, 6 * model.n))
    with pytest.raises(InvalidInputError, match="lockstep"):
        simulate_devices_compiled(model, disc, inputs, x0, setup.devices, setup.controller, lockstep=True)


@pytest.mark.parametrize("case", ["on", "lqr", "mhf", "lqg"])
@pytest.mark.parametrize("n_records", [1, 3])
def test_a_run_continued_from_its_last_step_is_the_same_run(case: str, n_records: int) -> None:
    """Time chunks: a run split at step n1, the second part started from the state at n1 and the device
    state returned by the first part, equals the whole run bit for bit (per record and in lockstep)."""
    from vfcc.simulate._kernels import device_state0
    from vfcc.simulate._nonlinear import _Estimation, _initial_levels, controller_arrays

    setup = paper_case("sac9", case)
    model = setup.model
    recs = [_earthquake(s, duration=2.0) for s in (21, 22, 23)][:n_records]
    dt, inputs = _batch_inputs(model, recs, None)
    active = np.any(inputs != 0.0, axis=(0, 1))
    disc = discretize(model.state_space(), dt, active_inputs=active, include_devices=True)
    x0 = np.zeros((n_records, 6 * model.n))
    args = (model, disc, setup.devices, setup.controller)
    noise = _Estimation(model, setup.controller, dt, active, inputs.shape[:2]).noise
    whole = simulate_devices_compiled(model, disc, inputs, x0, *args[2:], threads=1)
    n1 = inputs.shape[1] // 3
    levels = _initial_levels(setup.devices, setup.controller)
    carry = device_state0(n_records, levels, controller_arrays(setup.controller, 6 * model.n)[2])
    parts = []
    for k0, k1 in ((0, n1), (n1, inputs.shape[1] - 1)):
        start = x0 if k0 == 0 else parts[-1][0][:, -1]
        out = simulate_devices_compiled(
            model, disc, np.ascontiguousarray(inputs[:, k0 : k1 + 1]), np.ascontiguousarray(start), *args[2:],
            threads=1, device_state=carry, noise=np.ascontiguousarray(noise[:, k0 : k1 + 1]),
        )  # fmt: skip
        parts.append(out)
    for i in range(4):
        joined = np.concatenate([parts[0][i][:, :-1], parts[1][i]], axis=1)
        np.testing.assert_array_equal(joined, whole[i])


def test_compact_load_columns_give_the_same_run() -> None:
    from vfcc.errors import ShapeMismatchError

    setup = paper_case("sac9", "lqr")
    model = setup.model
    recs = [_earthquake(s, duration=1.0) for s in (31, 32)]
    dt, inputs = _batch_inputs(model, recs, None)
    active = np.any(inputs != 0.0, axis=(0, 1))
    disc = discretize(model.state_space(), dt, active_inputs=active, include_devices=True)
    x0 = np.zeros((2, 6 * model.n))
    args = (setup.devices, setup.controller)
    full = simulate_devices_compiled(model, disc, inputs, x0, *args)
    cols = np.flatnonzero(active)
    compact = simulate_devices_compiled(model, disc, np.ascontiguousarray(inputs[:, :, cols]), x0, *args, columns=cols)
    for a, b in zip(full, compact, strict=True):
        np.testing.assert_array_equal(a, b)
    with pytest.raises(ShapeMismatchError, match="columns"):
        simulate_devices_compiled(model, disc, inputs[:, :, :1], x0, *args, columns=np.array([3, 1]))


def test_the_estimator_is_discretised_once_per_observer_and_step() -> None:
    """Time chunks reuse the LQG estimator's exact discretisation (memoised per observer object and dt);
    another dt gets its own, equal to a fresh one, and a given noise is used as is (none drawn)."""
    from vfcc.simulate._nonlinear import _Estimation
    from vfcc.simulate.discretize import foh_zoh_matrices

    setup = paper_case("sac9", "lqg")
    obs = setup.controller.observer
    assert obs is not None
    active = np.zeros(1 + 3 * setup.model.n, dtype=bool)
    active[0] = True
    first = _Estimation(setup.model, setup.controller, 0.005, active, (1, 10))
    again = _Estimation(setup.model, setup.controller, 0.005, active, (1, 10))
    assert again.phi is first.phi
    other = _Estimation(setup.model, setup.controller, 0.002, active, (1, 10))
    phi, gamma, _ = foh_zoh_matrices(obs.A_obs, obs.B_obs, 0.002)
    np.testing.assert_array_equal(other.phi, phi)
    np.testing.assert_array_equal(other.gamma, gamma)
    given = np.ones((1, 10, first.noise.shape[2]))
    assert _Estimation(setup.model, setup.controller, 0.005, active, (1, 10), given).noise is given
