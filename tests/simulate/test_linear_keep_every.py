"""Linear runs keeping every k-th step (``simulate(model, excitations, keep_every=k)``, issue 12).

The reference is the same run kept whole (``keep_every=1``): the samples must be its every k-th row,
``<variable>_peak`` its max |value| over EVERY step taken here with plain numpy, the metrics and the
validity statuses the same; the samples alone must miss the peaks (so that a consumer reading peaks
off the samples would be caught).
"""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from vfcc import metrics
from vfcc.errors import InvalidInputError, SimulationError
from vfcc.simulate import Excitation, discretize, simulate
from vfcc.simulate.modal import modal_form, modal_run
from vfcc.simulate.response import modal_kept_dataset
from vfcc.simulate.validity import record_statuses
from vfcc.structure import preset_model

DT = 0.01
HISTORIES = ("floor_displacement", "drift_ratio", "floor_acceleration", "cladding_displacement", "cladding_velocity")
PEAKS = {"drift_ratio": "story", "floor_acceleration": "floor", "cladding_displacement": "node"}


def _batch(n: int, n_nodes: int, steps: int = 2999) -> list[Excitation]:
    """A ground motion, floor loads with a ground motion (wind-like: the BLAS drive and the load term of
    the accelerations), and node loads (blast-like)."""
    rng = np.random.default_rng(7)
    t = DT * np.arange(steps)
    ag = 3.0 * np.sin(2.1 * t) * np.exp(-0.1 * t) + 0.3 * rng.standard_normal(steps)
    floors = 2e4 * (1.0 + 0.3 * rng.standard_normal((steps, n)))
    nodes = np.zeros((steps, n_nodes))
    nodes[:40] = 5e4 * rng.uniform(0.5, 1.0, n_nodes)
    return [
        Excitation(dt=DT, ground_acceleration=ag, name="quake"),
        Excitation(dt=DT, ground_acceleration=0.2 * ag, floor_loads=floors, name="wind"),
        Excitation(dt=DT, node_loads=nodes, name="blast"),
    ]


@pytest.fixture(scope="module", params=["auto", "compiled"])
def whole(request):  # type: ignore[no-untyped-def]
    model = preset_model("sac9")
    return model, request.param, simulate(model, _batch(model.n, model.n_nodes), method=request.param)


@pytest.mark.parametrize("keep", [2, 10, 128, 129, 1000, 5000])
def test_samples_are_the_whole_runs_kth_rows_and_peaks_cover_every_step(whole, keep: int) -> None:  # type: ignore[no-untyped-def]
    model, method, full = whole
    kept = simulate(model, _batch(model.n, model.n_nodes), method=method, keep_every=keep)
    rows = np.arange(0, full.sizes["time"], keep)
    np.testing.assert_array_equal(kept["time"].values, full["time"].values[rows])
    for name in (*HISTORIES, "ground_acceleration"):
        want = full[name].values[:, rows]
        scale = np.abs(full[name].values).max()
        np.testing.assert_allclose(kept[name].values, want, rtol=0.0, atol=1e-12 * scale)
    for name, dim in PEAKS.items():
        values = full[name].transpose("record", "time", dim).values
        want = np.max(np.abs(values), axis=1)  # plain numpy over every step
        got = kept[metrics.peak_name(name)].transpose("record", dim).values
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=0.0)
        assert kept[metrics.peak_name(name)].attrs["units"] == full[name].attrs["units"]
    assert kept.attrs["keep_every"] == keep and kept.attrs["history_dt"] == pytest.approx(keep * DT)
    assert kept.attrs["dt"] == DT


def test_metrics_and_statuses_equal_the_whole_run(whole) -> None:  # type: ignore[no-untyped-def]
    model, method, full = whole
    kept = simulate(model, _batch(model.n, model.n_nodes), method=method, keep_every=50)
    for key, value in metrics.peak_values(full).items():
        np.testing.assert_allclose(metrics.peak_values(kept)[key], value, rtol=1e-12, atol=0.0)
    peaks, profiles = metrics.peak_and_profile_values(kept)
    for key, value in metrics.peak_profile_values(full).items():
        np.testing.assert_allclose(profiles[key], value, rtol=1e-12, atol=0.0)
    np.testing.assert_allclose(metrics.peak_drift_ratio(kept), metrics.peak_drift_ratio(full), rtol=1e-12)
    assert record_statuses(kept) == record_statuses(full)
    samples = np.abs(kept["floor_acceleration"]).max(("time", "floor")).values
    assert np.all(samples < peaks["accel_max"])  # the samples alone miss the peaks


def test_validity_is_assessed_over_every_step() -> None:
    """Under-resolution (a load sampled finer than dt on a model it does not resolve) and the drift
    range read the peaks over every step, not the samples."""
    model = preset_model("sac9")
    t = 0.05 * np.arange(400)
    coarse = Excitation(dt=0.05, ground_acceleration=np.sin(3.0 * t), sampling_dt=0.005, name="coarse")
    pulse = np.zeros(400)
    pulse[1] = 4e3  # one huge sample between the kept steps: a drift beyond the model's range
    strong = Excitation(dt=0.05, ground_acceleration=pulse, name="strong")
    full, kept = simulate(model, [coarse, strong]), simulate(model, [coarse, strong], keep_every=100)
    assert [v.status for v in record_statuses(kept)] == ["under-resolved", "diverged"]
    assert record_statuses(kept) == record_statuses(full)
    assert kept.attrs["status"] == full.attrs["status"]


@pytest.mark.parametrize("m", [1, 3])
@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_non_finite_states_between_kept_steps_are_a_typed_error(m: int, bad: float) -> None:
    """A non-finite drive at a step that is not kept (inputs are checked before, so it is injected into
    the modal run itself) makes the run's total non-finite and the Dataset a SimulationError."""
    model = preset_model("sac9")
    ss = model.state_space()
    columns = np.arange(m)
    discrete = discretize(ss, DT)
    form = modal_form(ss.A, discrete)
    assert form is not None
    loads = np.random.default_rng(m).standard_normal((1, 500, m))
    loads[0, 123, m - 1] = bad
    run = modal_run(form, discrete, loads, np.zeros((1, 6 * model.n)), columns)
    kept = run.kept_outputs(np.eye(6 * model.n)[: model.n], model.building.story_heights, np.eye(6 * model.n),
                            None, None, 50)  # fmt: skip
    assert not np.isfinite(kept.totals[0]) and not np.isfinite(kept.other_peak[0]).all()
    with pytest.raises(SimulationError, match="non-finite"):
        modal_kept_dataset(model, ss, run, loads, columns, DT, 50, names=["x"], sources=[""], peaks=PEAKS)


@pytest.mark.parametrize("value", [0, -3, 2.5, True, "5"])
def test_keep_every_must_be_a_positive_integer(value: object) -> None:
    model = preset_model("sac9")
    with pytest.raises(InvalidInputError, match="keep_every"):
        simulate(model, Excitation(dt=DT, ground_acceleration=np.ones(10)), keep_every=value)  # type: ignore[arg-type]


def test_keep_every_one_is_the_whole_run() -> None:
    model = preset_model("sac9")
    exc = _batch(model.n, model.n_nodes, 300)
    a, b = simulate(model, exc), simulate(model, exc, keep_every=1)
    xr.testing.assert_identical(a, b)
    assert "keep_every" not in a.attrs and metrics.peak_name("drift_ratio") not in a
