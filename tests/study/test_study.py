"""The paper's study: a reduced end-to-end run, and the reproduction targets against Tables 3–5."""

from __future__ import annotations

import re
from pathlib import Path

import matplotlib.image
import numpy as np
import pandas as pd
import pytest
import xarray as xr
from typer.testing import CliRunner

from vfcc import G
from vfcc.cli import app
from vfcc.control.cases import CaseBuilder, ConnectionParameters
from vfcc.control.semiactive import resolve_case
from vfcc.errors import InvalidInputError, UnknownPresetError
from vfcc.study.paper_tables import paper_index, paper_response
from vfcc.study.report import write_report
from vfcc.study.runner import StudyConfig, run_study

QUICK = dict(
    buildings=("sac9",),
    record_duration=6.0,
    synthetic_duration=6.0,
    wind_duration=10.0,
    blast_duration=1.0,
    sensitivity=True,
)


@pytest.fixture(scope="module")
def quick_report(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, object]:
    out = tmp_path_factory.mktemp("study")
    result = run_study(StudyConfig(**QUICK))  # type: ignore[arg-type]
    return write_report(result, out), result


def test_reduced_study_writes_every_output_and_they_parse(quick_report: tuple[Path, object]) -> None:
    report, _ = quick_report
    out = report.parent
    tables = sorted((out / "tables").glob("*.csv"))
    names = {p.stem for p in tables}
    assert {"table1_records", "table2_connection", "table3_sac9", "table5_indices", "findings"} <= names
    for csv in tables:
        df = pd.read_csv(csv)
        assert len(df) > 0
        assert csv.with_suffix(".md").read_text().count("|") > 4
    t3 = pd.read_csv(out / "tables" / "table3_sac9.csv")
    assert len(t3) == 3 * 7 + 2  # wind and EQ1–EQ6 × 3 cases, blast × 2
    for png in (out / "figures").glob("*.png"):
        assert matplotlib.image.imread(png).ndim == 3
    stems = {p.stem.split("_")[0] for p in (out / "figures").glob("*.png")}
    assert {"figure2", "figure5", "figure6", "figure8"} <= stems
    histories = sorted((out / "histories").glob("*.nc"))
    assert len(histories) == 23
    with xr.open_dataset(out / "histories" / "sac9_EQ5_LQR.nc") as ds:
        assert ds["drift_ratio"].attrs["units"] == "1" and "device_force" in ds
    html = report.read_text()
    assert "<table" in html and "data:image/png;base64," in html
    for href in re.findall(r'href="([^"]+)"', html):
        assert (out / href).exists(), href
    for src in re.findall(r'src="([^"]+)"', html):
        assert src.startswith("data:image/png;base64,")


def test_report_states_assumptions_sources_and_runtime(quick_report: tuple[Path, object]) -> None:
    report, _ = quick_report
    html = report.read_text()
    assert "synthetic" in html  # no record folder: the report says the motions were synthetic
    assert "Assumptions used" in html and "wind_duration" in html and "bumper unloading" in html
    assert "I-4" in html and "Total runtime" in html


def test_report_opens_with_the_verdict_and_shows_no_absolute_path(quick_report: tuple[Path, object]) -> None:
    from PIL import Image

    report, _ = quick_report
    html = report.read_text()
    body = html[html.index("<body>"):]
    assert body.index('class="verdict') < body.index("<h2>Summary</h2>") < body.index("Assumptions used")
    assert "comparable cells of Tables 3–4 are within 25 % of the paper" in html
    assert "Numerical verification of variable friction cladding connection" in html  # the citation
    assert "vfcc version" in html and "run at (UTC)" in html
    assert str(report.parent) not in html and "PosixPath" not in html
    assert "<td>ASSUMED</td>" in html.replace(' class="text"', "") and "RECONSTRUCTED" in html
    t3 = pd.read_csv(report.parent / "tables" / "table3_sac9.csv")
    assert "drift_max [%] rel_diff [%]" in t3.columns  # % in the CSV as in the HTML and Markdown
    with Image.open(report.parent / "figures" / "figure8_profiles_sac9.png") as img:
        assert round(img.info["dpi"][0]) == 300


def test_indices_follow_eq_39_40(quick_report: tuple[Path, object]) -> None:
    report, result = quick_report
    t5 = pd.read_csv(report.parent / "tables" / "table5_indices.csv")
    run = result.run("sac9", "EQ2")  # type: ignore[attr-defined]
    un, lqr = run.peaks["UN"], run.peaks["LQR"]
    row = t5[(t5.hazard == "EQ2") & (t5.case == "LQR")].iloc[0]
    assert row["J1 [%]"] == pytest.approx(100 * (1 - lqr["drift"] / un["drift"]))
    assert row["J2 [%]"] == pytest.approx(100 * (1 - lqr["accel"] / un["accel"]))


def test_figures_drawn_here_equal_those_of_the_helper_processes(
    quick_report: tuple[Path, object], tmp_path: Path
) -> None:
    from PIL import Image

    report, result = quick_report  # written with the default helper processes
    write_report(result, tmp_path, figure_processes=0)  # type: ignore[arg-type]
    helpers = sorted(p.name for p in (report.parent / "figures").iterdir())
    here = sorted(p.name for p in (tmp_path / "figures").iterdir())
    assert helpers == here and len(here) >= 4
    for name in here:
        with Image.open(report.parent / "figures" / name) as a, Image.open(tmp_path / "figures" / name) as b:
            assert a.size == b.size and np.array_equal(np.asarray(a), np.asarray(b)), name
    assert report.read_text().count("data:image/png") == (tmp_path / "report.html").read_text().count("data:image/png")


def test_a_renderer_entered_before_gives_the_same_report(quick_report: tuple[Path, object], tmp_path: Path) -> None:
    """``write_report(renderer=...)``: a FigureRenderer entered before (e.g. before the study) draws the figures."""
    from PIL import Image

    from vfcc.report.html import FIGURE_DPI
    from vfcc.report.render import FigureRenderer

    report, result = quick_report
    with FigureRenderer(1, ("png",), FIGURE_DPI) as renderer:
        write_report(result, tmp_path, renderer=renderer)  # type: ignore[arg-type]
        with pytest.raises(InvalidInputError, match="renderer"):  # used already
            write_report(result, tmp_path / "again", renderer=renderer)  # type: ignore[arg-type]
    with FigureRenderer(0, ("png", "pdf"), FIGURE_DPI) as other, pytest.raises(InvalidInputError, match="renderer"):
        write_report(result, tmp_path / "other", renderer=other)  # type: ignore[arg-type]  # other formats
    assert not (tmp_path / "again").exists() and not (tmp_path / "other").exists()
    names = sorted(p.name for p in (report.parent / "figures").iterdir())
    assert names == sorted(p.name for p in (tmp_path / "figures").iterdir())
    for name in names:
        with Image.open(report.parent / "figures" / name) as a, Image.open(tmp_path / "figures" / name) as b:
            assert a.size == b.size and np.array_equal(np.asarray(a), np.asarray(b)), name


def test_an_interrupted_report_is_not_written_and_its_helpers_stop(
    quick_report: tuple[Path, object], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import vfcc.study.report

    def interrupt(*args: object, **kwargs: object) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(vfcc.study.report, "_tables", interrupt)  # Ctrl-C while the helpers draw
    with pytest.raises(KeyboardInterrupt):
        write_report(quick_report[1], tmp_path)  # type: ignore[arg-type]
    assert not (tmp_path / "report.html").exists() and not list((tmp_path / "figures").iterdir())
    with pytest.raises(InvalidInputError, match="figure_processes"):
        write_report(quick_report[1], tmp_path / "other", figure_processes=-1)  # type: ignore[arg-type]
    assert not (tmp_path / "other").exists()


def test_reproduce_command_quick(tmp_path: Path) -> None:
    result = CliRunner().invoke(
        app,
        ["reproduce", "--out", str(tmp_path), "--building", "sac9", "--wind-duration", "5",
         "--record-duration", "3", "--no-histories"],
    )  # fmt: skip
    assert result.exit_code == 0, result.output
    assert (tmp_path / "report.html").exists()
    assert "synthetic" in result.output  # says it ran without records


def test_bad_study_inputs_are_typed_errors(tmp_path: Path) -> None:
    with pytest.raises(UnknownPresetError, match="unknown building preset 'sac3'"):
        StudyConfig(buildings=("sac3",))
    with pytest.raises(UnknownPresetError, match="unknown hazard 'EQ7'"):
        StudyConfig(hazards=("EQ7",))
    with pytest.raises(InvalidInputError, match="record_dir"):
        StudyConfig(record_dir=tmp_path / "missing")
    with pytest.raises(InvalidInputError, match=r"wind_duration = -1\.0"):
        StudyConfig(wind_duration=-1.0)
    with pytest.raises(UnknownPresetError, match="unknown control case 'pid'"):
        resolve_case("pid")
    with pytest.raises(InvalidInputError, match=r"gap = 0\.4 .*l_cr < l_c"):
        ConnectionParameters(k_ce=8e5, capacity=2e4, spacing=0.3, gap=0.4, thickness=0.1, bumper_stiffness=1e9)
    with pytest.raises(InvalidInputError, match=r"capacity = -1\.0"):
        CaseBuilder("sac9", ConnectionParameters.from_paper("sac9", capacity=-1.0))
    result = CliRunner().invoke(app, ["reproduce", "--out", str(tmp_path), "--building", "sac3"])
    assert result.exit_code == 2 and "--building" in result.output


# ---------------------------------------------------------------- reproduction against the paper
@pytest.fixture(scope="module")
def eq5_and_blast(ground_motion_dir: Path) -> object:
    return run_study(
        StudyConfig(
            hazards=("Blast", "EQ5"),
            record_dir=ground_motion_dir,
            save_histories=False,
            sensitivity=False,
            run_design=False,
        )
    )


@pytest.mark.parametrize("building", ["sac9", "sac20"])
def test_eq5_with_its_own_record_reproduces_tables_3_4_drift(eq5_and_blast: object, building: str) -> None:
    run = eq5_and_blast.run(building, "EQ5")  # type: ignore[attr-defined]
    assert run.source == "record"
    for case in ("UN", "ON", "LQR"):
        drift = 100 * run.peaks[case]["drift"]
        assert drift == pytest.approx(paper_response(building, "EQ5", case, "drift"), rel=0.20), case


@pytest.mark.parametrize(
    "building",
    [
        pytest.param(
            "sac9",
            marks=pytest.mark.xfail(
                strict=True,
                reason="J1 = 36.3 % vs Table 5's 25.5 % (10.8 points): UN drift is 16 % above Table 3 while "
                "LQR matches within 3 %; CHY093-N at the paper's SF 1.67 (the design-spectrum SF of this "
                "component is 2.21, SOURCES.md), so the paper's 9-story record or scaling likely differs",
            ),
        ),
        "sac20",
    ],
)
def test_eq5_lqr_j1_within_10_points_of_table_5(eq5_and_blast: object, building: str) -> None:
    run = eq5_and_blast.run(building, "EQ5")  # type: ignore[attr-defined]
    un, lqr = run.peaks["UN"], run.peaks["LQR"]
    j1 = 100 * (1 - lqr["drift"] / un["drift"])  # eq. 39
    assert abs(j1 - paper_index(building, "EQ5", "LQR", "J1")) < 10.0  # type: ignore[operator]


@pytest.mark.parametrize("building", ["sac9", "sac20"])
def test_blast_cladding_displacement_reproduces_tables_3_4(eq5_and_blast: object, building: str) -> None:
    run = eq5_and_blast.run(building, "Blast")  # type: ignore[attr-defined]
    l_c_max = run.peaks["ON"]["cladding"]
    assert l_c_max == pytest.approx(paper_response(building, "Blast", "ON", "cladding"), rel=0.10)
    # it sits near l_cr + x_r,max (the bumper stops the panel)
    conn = eq5_and_blast.connections[building]  # type: ignore[attr-defined]
    assert l_c_max == pytest.approx(conn.gap + run.peaks["ON"]["bumper"], rel=1e-3)


def test_blast_20_story_acceleration_and_j2(eq5_and_blast: object) -> None:
    """Table 4: ON blast acceleration 0.20 g, J2 = 94.8 % (the 9-story values do not reproduce; see the
    report's sensitivity table and the issue note)."""
    run = eq5_and_blast.run("sac20", "Blast")  # type: ignore[attr-defined]
    accel_on = run.peaks["ON"]["accel"] / G
    assert accel_on == pytest.approx(0.20, rel=0.35)
    j2 = 1 - run.peaks["ON"]["accel"] / run.peaks["UN"]["accel"]
    assert j2 > 0.80


def test_lqr_beats_on_and_does_not_amplify_under_eq5(eq5_and_blast: object) -> None:
    for building in ("sac9", "sac20"):
        p = eq5_and_blast.run(building, "EQ5").peaks  # type: ignore[attr-defined]
        assert p["LQR"]["drift"] < p["ON"]["drift"] <= p["UN"]["drift"] * 1.001
        assert p["LQR"]["accel"] <= p["UN"]["accel"]
        assert max(p["ON"]["cladding"], p["LQR"]["cladding"]) < get_l_c(building)


def get_l_c(building: str) -> float:
    from vfcc.structure import get_preset

    return get_preset(building).paper.l_c


def test_paper_table_lookup_against_printed_cells() -> None:
    assert paper_response("sac9", "EQ3", "LQR", "drift") == 0.50
    assert paper_response("sac20", "Wind", "UN", "accel") == 0.039
    assert paper_response("sac9", "Blast", "LQR", "drift") is None
    assert paper_index("sac20", "EQ1", "LQR", "J2") == 37.6
    assert np.isnan(float("nan"))


def test_parallel_buildings_equal_serial_run() -> None:
    cfg = StudyConfig(
        buildings=("sac9", "sac20"),
        hazards=("Blast", "EQ5"),
        blast_duration=0.3,
        record_duration=1.0,
        synthetic_duration=2.0,
        save_histories=False,
        sensitivity=False,
        run_design=False,
    )
    labels: list[str] = []
    parallel = run_study(cfg, workers=2, progress=labels.append)
    serial = run_study(cfg)
    assert len(labels) == 2 * (2 + 3)  # every simulation reported back from the worker processes
    for a, b in zip(parallel.runs, serial.runs, strict=True):
        assert (a.building, a.hazard) == (b.building, b.hazard)
        for case in a.peaks:  # equal up to the summation order of multi-threaded BLAS in the parent
            assert a.peaks[case] == pytest.approx(b.peaks[case], rel=1e-12, abs=0)
    with pytest.raises(InvalidInputError, match="workers"):
        run_study(cfg, workers=0)


@pytest.mark.xfail(
    strict=True,
    reason="9-story blast with the paper's eq. 1 bumper: ON acceleration 0.385 g vs Table 3's 0.26 g (+48 %), J2 "
    "76 % vs 85.6 %. Measured (report's blast contact table): a contact law that also damps while the rubber is "
    "compressed (Jankowski 2005) gives 0.245 g and J2 85 % (tests/study/test_sensitivity.py), Hertz-damp and "
    "Flores 0.35 g; eq. 1 damps only unloading, so the paper's acceleration needs a loading-phase loss eq. 1 "
    "does not have (kept: the paper states eq. 1). J1 stays -13 to -36 % (paper +13.4 %) with every law and "
    "load distribution: ON drift 0.25 % > UN 0.22 % (paper 0.14 % < 0.16 %)",
)
def test_blast_9_story_acceleration_and_j2(eq5_and_blast: object) -> None:
    run = eq5_and_blast.run("sac9", "Blast")  # type: ignore[attr-defined]
    assert run.peaks["ON"]["accel"] / G == pytest.approx(0.26, rel=0.35)
    assert 1 - run.peaks["ON"]["accel"] / run.peaks["UN"]["accel"] > 0.80


@pytest.fixture(scope="module")
def wind_runs() -> object:
    return run_study(StudyConfig(hazards=("Wind",), save_histories=False, sensitivity=False, run_design=False))


def test_wind_drift_of_the_9_story_building_within_25_percent(wind_runs: object) -> None:
    run = wind_runs.run("sac9", "Wind")  # type: ignore[attr-defined]
    for case in ("UN", "ON", "LQR"):
        drift = 100 * run.peaks[case]["drift"]
        assert drift == pytest.approx(paper_response("sac9", "Wind", case, "drift"), rel=0.25), case


@pytest.mark.xfail(
    strict=True,
    reason="wind accelerations are 15-63 % below Tables 3-4 (sac9 UN 14.7 vs 26 mg) and the 20-story drift 16-25 % "
    "below. Measured over 15 wind models (report's fidelity wind table: Kaimal/Simiu/Davenport/Harris/von Karman/"
    "ASCE 7 spectra, Davenport C_z 0-20, IEC, Krenk and lateral coherence, hourly/10-min/no gust conversion): the "
    "sac9 UN acceleration spans 4.9-20 mg with the drift within 25 %; only the gust speed as the mean reaches it "
    "(42 mg, with 2.4x the drift). The paper's Li et al. (2011) model could not be found",
)
def test_all_wind_rows_within_25_percent(wind_runs: object) -> None:
    for building in ("sac9", "sac20"):
        run = wind_runs.run(building, "Wind")  # type: ignore[attr-defined]
        for case in ("UN", "ON", "LQR"):
            for key, scale in (("drift", 100.0), ("accel", 1.0 / G)):
                ref = paper_response(building, "Wind", case, key)
                assert run.peaks[case][key] * scale == pytest.approx(ref, rel=0.25), (building, case, key)


def test_failed_simulation_does_not_lose_the_study(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import vfcc.study.case_runner as case_runner
    from vfcc.errors import SimulationError

    real = case_runner.simulate

    def flaky(model, exc, **kwargs):  # type: ignore[no-untyped-def]
        if kwargs.get("controller") is not None and kwargs["controller"].kind == "clipped_lqr":
            raise SimulationError("diverged (test)")
        return real(model, exc, **kwargs)

    monkeypatch.setattr(case_runner, "simulate", flaky)
    cfg = StudyConfig(buildings=("sac9",), hazards=("EQ5",), record_duration=2.0, synthetic_duration=2.0,
                      run_design=False, sensitivity=False)  # fmt: skip
    result = run_study(cfg)
    run = result.run("sac9", "EQ5")
    assert run.errors == {"LQR": "diverged (test)"}
    assert np.isfinite(run.peaks["ON"]["drift"]) and np.isnan(run.peaks["LQR"]["drift"])
    html = write_report(result, tmp_path).read_text()
    assert "1 simulation(s) failed" in html and "diverged (test)" in html


def test_unwritable_output_folder_is_reported_before_running(tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    result = CliRunner().invoke(app, ["reproduce", "--out", str(blocker / "out"), "--building", "sac9"])
    assert result.exit_code == 2
    assert "--out" in result.output and "a folder path" in result.output and "is a file" in result.output
