"""The commands check their outputs before any work, never overwrite, and mark interrupted folders."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

from vfcc.cli import app

runner = CliRunner()


def _no_work(*args: Any, **kwargs: Any) -> Any:
    raise AssertionError("the computation started before the output path was checked")


@pytest.mark.parametrize("name", ["x.xyz", "nodir/f.png"])
def test_design_figure_is_checked_before_the_design_runs(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, name: str
) -> None:
    import vfcc.design.events

    monkeypatch.setattr(vfcc.design.events, "building_design", _no_work)
    res = runner.invoke(app, ["design", "sac9", "--figure", str(tmp_path / name)])
    assert res.exit_code == 2 and "--figure" in res.output and "Traceback" not in res.output, res.output


def test_design_figure_never_overwrites_without_force(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import vfcc.design.events

    fig = tmp_path / "f.png"
    fig.write_bytes(b"my figure")
    monkeypatch.setattr(vfcc.design.events, "building_design", _no_work)
    res = runner.invoke(app, ["design", "sac9", "--figure", str(fig)])
    assert res.exit_code == 2 and "--force" in res.output and fig.read_bytes() == b"my figure"


def test_simulate_out_never_replaces_its_input_record(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import vfcc.control.cases

    record = tmp_path / "rec.AT2"
    record.write_text("not even read")
    monkeypatch.setattr(vfcc.control.cases, "paper_case", _no_work)
    for out, force in ((record, False), (record, True), (tmp_path / "notes.txt", False)):
        res = runner.invoke(
            app, ["simulate", "sac9", "--hazard", f"record:{record}", "--out", str(out), *(["--force"] * force)]
        )
        assert res.exit_code == 2 and "--out" in res.output, res.output
    assert record.read_text() == "not even read"


@pytest.mark.parametrize("where", ["missing/x.nc", "file/x.nc"])
def test_simulate_out_into_a_missing_folder_fails_first(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, where: str
) -> None:
    import vfcc.control.cases

    (tmp_path / "file").write_text("x")
    monkeypatch.setattr(vfcc.control.cases, "paper_case", _no_work)
    res = runner.invoke(app, ["simulate", "sac9", "--hazard", "blast:paper", "--out", str(tmp_path / where)])
    assert res.exit_code == 2 and "--out" in res.output, res.output


def test_simulate_out_writes_a_valid_run(tmp_path: Path) -> None:
    import xarray as xr

    out = tmp_path / "blast.nc"
    res = runner.invoke(app, ["simulate", "sac9", "--hazard", "blast:paper", "--duration", "0.3", "--out", str(out)])
    assert res.exit_code == 0, res.output
    with xr.open_dataset(out) as ds:
        assert ds.attrs["status"] == "ok"
    again = runner.invoke(app, ["simulate", "sac9", "--hazard", "blast:paper", "--duration", "0.3", "--out", str(out)])
    assert again.exit_code == 2 and "--force" in again.output


class _Interrupt:
    def __call__(self, config: Any, *, progress: Any = None, workers: Any = None, **options: Any) -> Any:
        raise KeyboardInterrupt


def _manifest(folder: Path) -> dict[str, Any]:
    return json.loads((folder / "MANIFEST.json").read_text())


def test_interrupted_reproduce_marks_the_folder_and_a_rerun_drops_the_stale_report(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import vfcc.study.runner

    out = tmp_path / "results"
    monkeypatch.setattr(vfcc.study.runner, "run_study", _Interrupt())
    res = runner.invoke(app, ["reproduce", "--out", str(out), "--building", "sac9"])
    assert res.exit_code == 130 and "interrupted" in res.output and "partial" in res.output, res.output
    assert _manifest(out)["status"] == "partial"
    (out / "report.html").write_text("old report")  # as if an earlier run got that far
    (out / "tables").mkdir()
    (out / "tables" / "table3.csv").write_text("old")
    res = runner.invoke(app, ["reproduce", "--out", str(out), "--building", "sac9"])
    assert res.exit_code == 130
    assert not (out / "report.html").exists() and not (out / "tables" / "table3.csv").exists()


def test_reproduce_refuses_a_complete_or_foreign_folder_before_work(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import vfcc.study.runner

    monkeypatch.setattr(vfcc.study.runner, "run_study", _no_work)
    foreign = tmp_path / "mine"
    foreign.mkdir()
    (foreign / "thesis.tex").write_text("x")
    res = runner.invoke(app, ["reproduce", "--out", str(foreign), "--building", "sac9"])
    assert res.exit_code == 2 and "--force" in res.output and (foreign / "thesis.tex").exists()
    a_file = tmp_path / "f"
    a_file.write_text("x")
    res = runner.invoke(app, ["reproduce", "--out", str(a_file), "--building", "sac9"])
    assert res.exit_code == 2 and "--out" in res.output and a_file.read_text() == "x"
    done = tmp_path / "done"
    done.mkdir()
    (done / "MANIFEST.json").write_text(
        json.dumps({"command": "vfcc reproduce", "config_hash": "x", "status": "complete", "outputs": []})
    )
    res = runner.invoke(app, ["reproduce", "--out", str(done), "--building", "sac9"])
    assert res.exit_code == 2 and "another configuration" in res.output


def test_a_finished_reproduce_lists_its_outputs_and_refuses_a_blind_rerun(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import vfcc.study.report
    import vfcc.study.runner

    class _Result:
        runtime = 0.0

    def fake_report(result: Any, out: Path, **kwargs) -> Path:
        (out / "tables").mkdir(exist_ok=True)
        (out / "tables" / "table3.csv").write_text("t")
        (out / "report.html").write_text("r")
        return out / "report.html"

    monkeypatch.setattr(vfcc.study.runner, "run_study", lambda config, progress=None, workers=None, **_: _Result())
    monkeypatch.setattr(vfcc.study.report, "write_report", fake_report)

    class _Verdict:  # the study's verdict is not under test here (tests/report covers it)
        headline, status, failed_runs = "verdict", "pass", 0

        def as_dict(self) -> dict[str, str]:
            return {}

    monkeypatch.setattr(vfcc.study.report, "study_records", lambda result: ())
    monkeypatch.setattr(vfcc.study.report, "study_verdict", lambda result, records: _Verdict())
    out = tmp_path / "results"
    res = runner.invoke(app, ["reproduce", "--out", str(out), "--building", "sac9"])
    assert res.exit_code == 0, res.output
    data = _manifest(out)
    assert data["status"] == "complete" and data["completed"] == ["study"]
    assert sorted(data["outputs"]) == ["report.html", "tables/table3.csv"]
    again = runner.invoke(app, ["reproduce", "--out", str(out), "--building", "sac9"])
    assert again.exit_code == 2 and "complete run" in again.output
    forced = runner.invoke(app, ["reproduce", "--out", str(out), "--building", "sac9", "--force"])
    assert forced.exit_code == 0 and _manifest(out)["status"] == "complete"
