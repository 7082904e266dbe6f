"""History sampling per hazard ([numerics] *_history_dt) and the study's progress count."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from vfcc.errors import ConfigError
from vfcc.project import DEFAULT_HISTORY_DTS, load_project
from vfcc.study.case_runner import decimate
from vfcc.study.runner import StudyConfig, run_study, study_steps

BASE = """schema = 1
name = "h"
[building]
preset = "sac9"
[[wind]]
duration = 10.0
"""


def _numerics(tmp_path: Path, text: str) -> dict[str, float]:
    path = tmp_path / "p.toml"
    path.write_text(BASE + "[numerics]\n" + text, encoding="utf-8")
    return dict(load_project(path).numerics.history_dts)


def test_each_hazard_has_its_own_sampling_key_and_history_dt_sets_the_rest(tmp_path: Path) -> None:
    assert _numerics(tmp_path, "") == {"seismic": 0.02, "wind": 0.1, "blast": 0.02} == DEFAULT_HISTORY_DTS
    assert _numerics(tmp_path, "history_dt = 0.05\n") == {"seismic": 0.05, "wind": 0.05, "blast": 0.05}
    assert _numerics(tmp_path, "history_dt = 0.05\nwind_history_dt = 0.5\n") == {
        "seismic": 0.05, "wind": 0.5, "blast": 0.05}  # fmt: skip
    assert _numerics(tmp_path, "blast_history_dt = 0.001\n")["blast"] == 0.001
    with pytest.raises(ConfigError, match="wind_history_dt"):
        _numerics(tmp_path, "wind_history_dt = 0\n")


def test_shipped_projects_sample_wind_at_0_1_s() -> None:
    for name in ("sac9", "sac20", "office12"):
        assert dict(load_project(name).numerics.history_dts) == DEFAULT_HISTORY_DTS


def test_decimated_history_states_its_sampling() -> None:
    import xarray as xr

    dt, n = 0.002, 1001
    t = np.arange(n) * dt
    ds = xr.Dataset({"drift_ratio": (("time", "story"), np.sin(t)[:, None] * np.ones(3))}, coords={"time": t},
                    attrs={"dt": dt})  # fmt: skip
    small = decimate(ds, 0.1)
    assert small.sizes["time"] == 21 and small["drift_ratio"].dtype == np.float32
    assert small.attrs["decimation_step"] == 50 and small.attrs["history_dt"] == pytest.approx(0.1)
    assert "every step" in small.attrs["decimation"] and small.attrs["significant_bits"] == 19
    np.testing.assert_allclose(small["time"].values, t[::50])


def test_study_reports_one_progress_label_per_simulation_and_samples_wind_coarser() -> None:
    cfg = StudyConfig(buildings=("sac9",), hazards=("Wind", "Blast"), wind_duration=4.0, blast_duration=0.5,
                      run_design=False)  # fmt: skip
    labels: list[str] = []
    result = run_study(cfg, progress=labels.append)
    # Wind: UN, ON, LQR + 2 gust rows + 5 new segments (segment +0 is the wind's own UN run);
    # Blast: UN, ON + 2 re-runs
    assert len(labels) == study_steps(cfg) == 3 + 2 + 5 + 2 + 2
    wind, blast = result.run("sac9", "Wind"), result.run("sac9", "Blast")
    assert wind.responses["UN"].attrs["history_dt"] == pytest.approx(0.1)
    assert blast.responses["ON"].attrs["history_dt"] == pytest.approx(0.02)
    rows = {r["choice"]: r for r in result.sensitivity}
    segments = next(r for c, r in rows.items() if c.startswith("wind: duration"))
    assert segments["drift_alternative"] >= segments["drift_default"] == wind.peaks["UN"]["drift"]


def test_saved_histories_keep_19_significant_bits_within_1e_6_of_each_sample() -> None:
    from vfcc.study.case_runner import HISTORY_SIGNIFICANT_BITS, round_significant_bits

    rng = np.random.default_rng(1)
    x = rng.standard_normal(20000) * 10.0 ** rng.uniform(-8, 6, 20000)
    r = round_significant_bits(x)
    assert HISTORY_SIGNIFICANT_BITS == 19
    assert np.max(np.abs(r - x) / np.abs(x)) <= 2.0**-20 < 1e-6
    mantissa, _ = np.frexp(r)  # in [0.5, 1): the leading bit and 19 more make it a multiple of 2^-20
    np.testing.assert_array_equal(mantissa * 2**20, np.round(mantissa * 2**20))
    np.testing.assert_array_equal(r.astype(np.float32).astype(np.float64), r)  # float32 stores it exactly
    assert round_significant_bits(np.array([1.0 + 2.0**-20]))[0] == 1.0 + 2.0**-19  # a tie goes away from zero
    assert round_significant_bits(np.array([0.0, -3.0]), 1).tolist() == [0.0, -3.0]


def test_histories_written_where_the_hazard_ran_are_the_report_files(tmp_path: Path) -> None:
    import xarray as xr

    from vfcc.study.report import write_report

    cfg = StudyConfig(buildings=("sac9",), hazards=("Blast",), blast_duration=0.5, run_design=False,
                      sensitivity=False, history_dir=tmp_path / "histories")  # fmt: skip
    result = run_study(cfg)
    (run,) = result.runs
    assert not run.responses and sorted(run.history_files) == ["ON", "UN"]
    write_report(result, tmp_path)
    for case, path in run.history_files.items():
        assert path == tmp_path / "histories" / f"sac9_Blast_{case}.nc"
        with xr.open_dataset(path, decode_times=False) as ds:
            assert ds.attrs["Conventions"] == "CF-1.8" and ds.attrs["hazard"] == "Blast"
            assert ds.attrs["history_dt"] == pytest.approx(0.02) and ds.attrs["significant_bits"] == 19
            assert ds.sizes["time"] == 26  # 0.5 s every 40 steps of 0.5 ms, both ends
    assert "histories/" in (tmp_path / "report.html").read_text()


@pytest.mark.parametrize("case", ["on", "un"])
def test_kept_runs_keep_the_samples_and_peaks_of_every_step(case: str) -> None:
    """A run kept every k-th step against the same run kept at every step — ON (nonlinear, time chunks)
    and UN (linear, one modal pass keeping every k-th step): the saved samples are the full history's
    every k-th step, the peaks and profiles the max over every step."""
    from vfcc.control.cases import CaseBuilder
    from vfcc.hazards.excitations import SeismicHazard, hazard_loading
    from vfcc.hazards.records import GroundMotion
    from vfcc.study.case_runner import PEAK_RUN_KEEP_EVERY, keep_every_of, run_case_batch

    builder = CaseBuilder("sac9")
    t = np.arange(301) * 0.01  # 3 s: a 1.2-Hz burst of 3 m/s² (friction slides, bumpers may touch)
    motion = GroundMotion(acceleration=3.0 * np.sin(2 * np.pi * 1.2 * t) * np.exp(-t), dt=0.01, name="burst")
    loading = hazard_loading(SeismicHazard(name="EQ", motion=motion, scaling="none"), builder.vfcc_model, dt=0.002)
    setup = builder.setup(case)
    assert keep_every_of(setup, loading, 0.02) == 10
    (full,) = run_case_batch(setup, [loading], history="full")
    (kept,) = run_case_batch(setup, [loading], history=0.02)
    (peaks_only,) = run_case_batch(setup, [loading], keep_every=PEAK_RUN_KEEP_EVERY)
    ref = full.history
    assert ref is not None and kept.history is not None
    assert kept.history.attrs["decimation_step"] == 10 and "keep_every" not in kept.history.attrs
    np.testing.assert_array_equal(kept.history["time"].values, ref["time"].values[::10])
    for name in kept.history.data_vars:
        np.testing.assert_array_equal(kept.history[name].values, decimate(ref, 0.02)[name].values)
    for r in (kept, peaks_only):
        assert r.peaks["drift_max"] == np.abs(ref["drift_ratio"].values).max()
        assert r.peaks["accel_max"] == np.abs(ref["floor_acceleration"].values).max()
        np.testing.assert_array_equal(r.profiles["cladding"], np.abs(ref["cladding_displacement"].values).max(axis=0))
        np.testing.assert_array_equal(r.profiles["drift"], np.abs(ref["drift_ratio"].values).max(axis=0))
