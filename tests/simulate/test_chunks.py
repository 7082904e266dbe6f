"""Long runs in time chunks with every k-th step kept (``simulate(..., keep_every=k)``, issue 12).

The reference is the same run kept whole (one loop over all steps, every step in the Dataset): the
chunked run must give the same peaks over every step, the same histories and energies at the kept steps,
the same metrics and validity statuses; and the peaks of the kept samples alone must be lower (so the
test would catch a consumer that read peaks off the samples).
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.signal

from vfcc import metrics
from vfcc.control.cases import paper_case
from vfcc.errors import InvalidInputError, SimulationError
from vfcc.simulate import Excitation, simulate
from vfcc.simulate.chunks import PEAK_HISTORIES, simulate_decimated
from vfcc.simulate.validity import record_statuses

DT = 0.002


def _records(duration: float = 6.0) -> list[Excitation]:
    rng = np.random.default_rng(3)
    t = np.arange(0.0, duration, DT)
    b, a = scipy.signal.butter(2, [0.2, 8.0], btype="band", fs=1 / DT)
    x = scipy.signal.lfilter(b, a, rng.standard_normal(t.size))
    x = 4.0 * x / np.abs(x).max()
    return [Excitation(dt=DT, ground_acceleration=s * x, name=f"x{s}") for s in (0.5, 1.0, 1.6)]


@pytest.fixture(scope="module", params=["on", "lqr"])
def runs(request):  # type: ignore[no-untyped-def]
    setup = paper_case("sac9", request.param)
    kw = {"devices": setup.devices, "controller": setup.controller}
    whole = simulate(setup.model, _records(), **kw)
    kept = simulate(setup.model, _records(), keep_every=10, **kw)
    return whole, kept, setup


def test_peaks_over_every_step_equal_the_whole_run(runs) -> None:  # type: ignore[no-untyped-def]
    whole, kept, _ = runs
    for name, dim in PEAK_HISTORIES.items():
        want = np.abs(whole[name]).max("time").transpose("record", dim).values
        np.testing.assert_allclose(kept[metrics.peak_name(name)].values, want, rtol=1e-12, atol=0.0)
    full, short = metrics.peak_values(whole), metrics.peak_values(kept)
    for key in full:
        np.testing.assert_allclose(short[key], full[key], rtol=1e-12, atol=0.0)
    for key, value in metrics.peak_profile_values(whole).items():
        np.testing.assert_allclose(metrics.peak_profile_values(kept)[key], value, rtol=1e-12, atol=0.0)
    np.testing.assert_allclose(metrics.peak_drift_ratio(kept), metrics.peak_drift_ratio(whole), rtol=1e-12)
    samples = np.abs(kept["floor_acceleration"]).max(("time", "floor")).values
    assert np.all(samples < metrics.peak_floor_acceleration(whole).values)  # the samples miss the peaks


def test_kept_steps_equal_the_whole_run_and_energies_continue(runs) -> None:  # type: ignore[no-untyped-def]
    whole, kept, _ = runs
    sampled = whole.isel(time=slice(0, None, 10))
    np.testing.assert_allclose(kept["time"].values, sampled["time"].values, rtol=0, atol=1e-12)
    for name in whole.data_vars:
        scale = float(np.abs(whole[name]).max())
        diff = float(np.abs(kept[name].values - sampled[name].values).max())
        assert diff <= 1e-9 * max(scale, 1e-300), name
    assert kept.attrs["keep_every"] == 10 and kept.attrs["history_dt"] == pytest.approx(10 * DT)
    assert [v.status for v in record_statuses(kept)] == [v.status for v in record_statuses(whole)]
    balance_whole, balance_kept = metrics.energy_balance(sampled), metrics.energy_balance(kept)
    for term in ("input", "kinetic", "strain", "viscous", "devices", "relative_error"):
        np.testing.assert_allclose(getattr(balance_kept, term), getattr(balance_whole, term), rtol=1e-9), term


def test_the_chunk_size_changes_nothing(runs) -> None:  # type: ignore[no-untyped-def]
    _, kept, setup = runs
    other = simulate_decimated(
        setup.model, _records(), devices=setup.devices, controller=setup.controller, keep_every=10, chunk_steps=370
    )
    for name in kept.data_vars:  # the loop is continued bit for bit; derived products differ in round-off
        scale = float(np.abs(kept[name]).max())
        assert float(np.abs(other[name].values - kept[name].values).max()) <= 1e-12 * max(scale, 1e-300), name
    np.testing.assert_array_equal(other["cladding_displacement"].values, kept["cladding_displacement"].values)


@pytest.mark.parametrize("value", [0, -3, 2.5, True, "10"])
def test_keep_every_must_be_a_positive_integer(value: object) -> None:
    setup = paper_case("sac9", "on")
    with pytest.raises(InvalidInputError, match="keep_every"):
        simulate(setup.model, _records(1.0), devices=setup.devices, keep_every=value)  # type: ignore[arg-type]


def test_keep_every_with_devices_needs_the_compiled_loop() -> None:
    setup = paper_case("sac9", "on")  # linear runs accept keep_every too: tests/simulate/test_linear_keep_every.py
    with pytest.raises(InvalidInputError, match="method"):
        simulate(setup.model, _records(1.0), devices=setup.devices, keep_every=5, method="numpy")


def test_a_diverging_chunked_run_is_a_typed_error() -> None:
    setup = paper_case("sac9", "on")
    dt = 0.02  # ω_r dt ≈ 2 at the bumper (see test_nonlinear.test_divergence_is_a_typed_error_with_a_hint)
    t = np.arange(0.0, 20.0, dt)
    exc = Excitation(dt=dt, ground_acceleration=3.0 * np.sin(2 * np.pi * 0.5 * t))
    with pytest.raises(SimulationError, match=r"diverged at dt = 0\.02 s"):
        simulate(setup.model, exc, devices=setup.devices, keep_every=5)
