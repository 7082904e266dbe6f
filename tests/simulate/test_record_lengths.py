"""Batches of records of different lengths: each record runs for its own steps (issue 12).

A batch used to be zero-padded to its longest record, so a shorter record got free vibration after its end
in its peaks and histories. With per-record step counts (``n_steps`` of the compiled loop, ``separate`` of
``simulate``) every record of a batch must equal its own run: checked against the plain-numpy twin (dense,
unreordered, one record at a time) and against the one-record compiled loop.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.signal

from vfcc.control.cases import paper_case
from vfcc.errors import InvalidInputError, ShapeMismatchError
from vfcc.simulate import Excitation, discretize, simulate
from vfcc.simulate._nonlinear import simulate_devices_compiled, simulate_devices_numpy
from vfcc.simulate.run import _batch_inputs

DT = 0.002
DURATIONS = (1.5, 0.5, 1.1, 1.5, 0.25, 0.85)  # two equal, a short one alone at the end of the sorted batch


def _records(durations: tuple[float, ...] = DURATIONS) -> list[Excitation]:
    out = []
    for i, duration in enumerate(durations):
        rng = np.random.default_rng(50 + i)
        t = np.arange(0.0, duration + 1e-9, DT)
        b, a = scipy.signal.butter(2, [0.2, 8.0], btype="band", fs=1 / DT)
        x = scipy.signal.lfilter(b, a, rng.standard_normal(t.size)) * np.clip(t / 0.5, 0, 1)
        out.append(Excitation(dt=DT, ground_acceleration=(2.0 + 1.5 * i) * x / np.abs(x).max(), name=f"r{i}"))
    return out


def _batch(case: str) -> tuple:  # type: ignore[type-arg]
    setup = paper_case("sac9", case, gap=0.02)  # small gap: the strongest records hit the bumpers
    recs = _records()
    dt, inputs = _batch_inputs(setup.model, recs, None)
    active = np.any(inputs != 0.0, axis=(0, 1))
    disc = discretize(setup.model.state_space(), dt, active_inputs=active, include_devices=True)
    lengths = np.array([r.n_samples for r in recs])
    return setup, disc, inputs, lengths


@pytest.mark.parametrize("case", ["on", "lqr", "mhf"])
def test_a_lockstep_batch_of_different_lengths_equals_each_record_alone(case: str) -> None:
    """Each record of the batch (lockstep, its own step count) equals the numpy twin of that record alone
    over its own steps, and has nothing after them (NaN: no free vibration)."""
    setup, disc, inputs, lengths = _batch(case)
    model = setup.model
    x0 = np.zeros((len(lengths), 6 * model.n))
    args = (setup.devices, setup.controller)
    got = simulate_devices_compiled(model, disc, inputs, x0, *args, threads=2, lockstep=True, n_steps=lengths)
    in_contact = 0.0
    for b, n_b in enumerate(lengths):
        own = np.ascontiguousarray(inputs[b : b + 1, :n_b])
        ref = simulate_devices_numpy(model, disc, own, x0[b : b + 1], *args)
        for i in (0, 1, 3):  # states, forces, indentations (commands switch on round-off, see the twin test)
            peak = float(np.abs(ref[i][0]).max())
            assert float(np.abs(got[i][b, :n_b] - ref[i][0]).max()) <= 1e-6 * peak
            assert np.all(np.isnan(got[i][b, n_b:]))
        in_contact = max(in_contact, float(np.abs(ref[3]).max()))
    assert in_contact > 0.0  # some record is in contact


def test_a_shorter_record_gets_no_free_vibration() -> None:
    """The padded batch (one length for all) lets the short record vibrate after its end, with a larger peak
    over the padded steps than over its own; with per-record lengths its result is that of its own run,
    whose device state is the one at the start of its own last step."""
    setup, disc, inputs, lengths = _batch("on")
    model = setup.model
    b = int(np.argmin(lengths))
    n_b = int(lengths[b])
    x0 = np.zeros((len(lengths), 6 * model.n))
    args = (setup.devices, setup.controller)
    padded = simulate_devices_compiled(model, disc, inputs, x0, *args, threads=1)
    assert float(np.abs(padded[0][b, n_b:]).max()) > 0.1 * float(np.abs(padded[0][b, :n_b]).max())
    carry = np.zeros((len(lengths), 3 * model.n_nodes))
    from vfcc.simulate._kernels import device_state0
    from vfcc.simulate._nonlinear import _initial_levels

    carry[:] = device_state0(len(lengths), _initial_levels(setup.devices, setup.controller), np.zeros(0))
    alone_state = carry[b : b + 1].copy()
    got = simulate_devices_compiled(model, disc, inputs, x0, *args, threads=1, n_steps=lengths, device_state=carry)
    alone = simulate_devices_compiled(model, disc, np.ascontiguousarray(inputs[b : b + 1, :n_b]), x0[b : b + 1],
                                      *args, threads=1, device_state=alone_state)  # fmt: skip
    for i in range(4):
        scale = max(float(np.abs(alone[i]).max()), 1e-300)
        assert float(np.abs(got[i][b, :n_b] - alone[i][0]).max()) <= 1e-9 * scale
    scale = np.maximum(np.abs(alone_state[0]), 1e-300)
    assert np.all(np.abs(carry[b] - alone_state[0]) <= 1e-9 * scale.max())


@pytest.mark.parametrize(("case", "keep_every", "energy"),
                         [("lqr", 1, True), ("lqr", 10, True), ("on", 10, True), ("lqg", 10, True), ("lqr", 10, False),
                          ("mhf", 7, False)])  # fmt: skip
def test_simulate_separate_returns_what_each_single_run_returns(case: str, keep_every: int, energy: bool) -> None:
    """``simulate(model, records, separate=True)`` gives one Dataset per record equal to ``simulate`` of that
    record alone: same variables, coordinates, attributes and status; values within round-off (the
    lockstep products sum in another order than the one-record loop); LQG records draw their own noise.
    Without energies the lockstep loop keeps the k-th steps and takes the peaks itself where the records
    run together."""
    setup = paper_case("sac9", case, gap=0.02)
    recs = _records()
    kw = {"devices": setup.devices, "controller": setup.controller, "keep_every": keep_every, "energy": energy}
    got = simulate(setup.model, recs, separate=True, **kw)
    assert len(got) == len(recs)
    for rec, ds in zip(recs, got, strict=True):
        one = simulate(setup.model, rec, **kw)
        assert dict(ds.sizes) == dict(one.sizes)
        assert list(ds.data_vars) == list(one.data_vars)
        assert ds.attrs.keys() == one.attrs.keys()
        assert str(ds.attrs["status"]) == str(one.attrs["status"])
        np.testing.assert_array_equal(ds["time"].values, one["time"].values)
        assert list(ds["record"].values) == list(one["record"].values)
        # not the commands: a clipped law switches where F_req ẋ_c changes sign, and the other summation order
        # of the lockstep products moves one command sample there (the forces follow continuously)
        for name in (v for v in one.data_vars if not str(v).startswith("command")):
            scale = max(float(np.abs(one[name]).max()), 1e-300)
            assert float(np.abs(ds[name].values - one[name].values).max()) <= 1e-6 * scale, name


def test_separate_linear_records_run_one_by_one() -> None:
    setup = paper_case("sac9", "un")
    recs = _records()[:3]
    got = simulate(setup.model, recs, separate=True, keep_every=5)
    for rec, ds in zip(recs, got, strict=True):
        one = simulate(setup.model, rec, keep_every=5)
        assert dict(ds.sizes) == dict(one.sizes)
        for name in one.data_vars:
            np.testing.assert_array_equal(ds[name].values, one[name].values)


def test_bad_step_counts_are_typed_errors() -> None:
    setup, disc, inputs, lengths = _batch("on")
    x0 = np.zeros((len(lengths), 6 * setup.model.n))
    args = (setup.model, disc, inputs, x0, setup.devices, setup.controller)
    with pytest.raises(ShapeMismatchError, match="n_steps"):
        simulate_devices_compiled(*args, n_steps=lengths[:2])
    for bad in (np.where(lengths == lengths.min(), 0, lengths), lengths + inputs.shape[1], lengths * 1.0):
        with pytest.raises(InvalidInputError, match="n_steps"):
            simulate_devices_compiled(*args, n_steps=bad)


@pytest.mark.parametrize("case", ["lqr", "mhf"])
def test_the_lockstep_loop_keeps_every_kth_step_and_the_peaks_of_every_step(case: str) -> None:
    """With ``keep`` and ``peaks`` the lockstep loop writes only every k-th step, equal to those steps of the
    dense history, and takes the peaks of every step, equal to :func:`vfcc.simulate.response.step_peaks` of
    the dense history (its floor accelerations come from the step's own product: round-off)."""
    from vfcc.simulate.response import step_peaks

    setup, disc, inputs, lengths = _batch(case)
    model = setup.model
    nt = int(lengths.max())
    inputs = np.ascontiguousarray(inputs[:, :nt])
    x0 = np.zeros((len(lengths), 6 * model.n))
    args = (model, disc, inputs, x0, setup.devices, setup.controller)
    dense = simulate_devices_compiled(*args, threads=2, lockstep=True)
    peaks = np.zeros((len(lengths), 2 * model.n + 4 * model.n_nodes))
    kept = simulate_devices_compiled(*args, threads=2, lockstep=True, keep=7, peaks=peaks)
    for a, b in zip(kept, dense, strict=True):
        assert a.shape == b[:, ::7].shape
        scale = max(float(np.abs(b).max()), 1e-300)
        assert float(np.abs(a - b[:, ::7]).max()) <= 1e-12 * scale
    cols = np.flatnonzero(np.any(inputs != 0.0, axis=(0, 1)))
    want = step_peaks(model, model.state_space(), dense[0], np.ascontiguousarray(inputs[:, :, cols]), cols, dense[1:])
    n, nc = model.n, model.n_nodes
    i0 = 0
    for name, width in (("floor_acceleration", n), ("drift_ratio", n), ("cladding_displacement", nc),
                        ("device_force", nc), ("command", nc), ("bumper_indentation", nc)):  # fmt: skip
        np.testing.assert_allclose(peaks[:, i0 : i0 + width], want[name], rtol=1e-12, atol=1e-300)
        i0 += width
    assert float(want["bumper_indentation"].max()) > 0.0  # some record is in contact
    with pytest.raises(InvalidInputError, match="keep"):
        simulate_devices_compiled(*args, lockstep=False, keep=7)
    with pytest.raises(ShapeMismatchError, match="peaks"):
        simulate_devices_compiled(*args, lockstep=True, peaks=peaks[:, :3])


@pytest.mark.parametrize("case", ["on", "lqr"])
def test_a_run_keeping_every_kth_step_without_energies_equals_the_whole_run(case: str) -> None:
    """``simulate(keep_every=k, energy=False)`` of several records (the lockstep loop keeps the k-th steps and
    takes the peaks, in time chunks) equals the whole run: its peaks over every step and its kept steps."""
    from vfcc import metrics
    from vfcc.simulate.chunks import PEAK_HISTORIES, simulate_decimated

    setup = paper_case("sac9", case, gap=0.02)
    recs = [Excitation(dt=DT, ground_acceleration=r.ground_acceleration[:600], name=r.name) for r in _records()]
    kw = {"devices": setup.devices, "controller": setup.controller, "energy": False}
    whole = simulate(setup.model, recs, **kw)
    for chunk in (None, 70):
        kept = simulate_decimated(setup.model, recs, keep_every=10, chunk_steps=chunk, **kw)
        for name, dim in PEAK_HISTORIES.items():
            want = np.abs(whole[name]).max("time").transpose("record", dim).values
            np.testing.assert_allclose(kept[metrics.peak_name(name)].values, want, rtol=1e-12, atol=1e-300)
        sampled = whole.isel(time=slice(0, None, 10))
        np.testing.assert_allclose(kept["time"].values, sampled["time"].values, rtol=0, atol=1e-12)
        for name in whole.data_vars:
            scale = max(float(np.abs(whole[name]).max()), 1e-300)
            assert float(np.abs(kept[name].values - sampled[name].values).max()) <= 1e-12 * scale, name
