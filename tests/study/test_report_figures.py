"""Figures drawn beside the study: ``run_study(on_partial=...)``, :class:`ReportFigures`, ``vfcc reproduce``."""

from __future__ import annotations

import json
import re
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from vfcc.cli import app
from vfcc.errors import InvalidInputError
from vfcc.report.render import FigureRenderer
from vfcc.study.report import ReportFigures, study_figures, write_report
from vfcc.study.runner import StudyConfig, StudyResult, run_study

#: A short study with every kind of figure: Figure 2 (connection), 5 (suite), 6 (design), 8 (profiles).
SHORT = dict(buildings=("sac9",), hazards=("Blast", "EQ1"), record_duration=3.0, synthetic_duration=3.0,
             blast_duration=0.5, sensitivity=False)  # fmt: skip
#: ``vfcc reproduce`` of about the same study.
REPRODUCE = ["reproduce", "--building", "sac9", "--wind-duration", "2", "--record-duration", "2", "--no-histories"]


@pytest.fixture(scope="module")
def early(tmp_path_factory: pytest.TempPathFactory) -> tuple[StudyResult, list[StudyResult], list[str], Path]:
    """The short study run with its figures drawn beside it, and its report; the partial results seen and the
    figures submitted when ``run_study`` returned."""
    partials: list[StudyResult] = []
    out = tmp_path_factory.mktemp("early")
    with study_figures() as figures:

        def seen(partial: StudyResult) -> None:
            partials.append(partial)
            figures.update(partial)

        result = run_study(StudyConfig(**SHORT), workers=2, on_partial=seen)
        submitted = list(figures.data)
        write_report(result, out, renderer=figures)
    return result, partials, submitted, out


def _difference(a: object, b: object, name: str) -> str:
    """Where images ``a`` and ``b`` (PIL) differ: sizes, or the count and bounding box of differing pixels, and
    both files (for an intermittent mismatch: pytest keeps the folders of its last runs)."""
    pa, pb = np.asarray(a), np.asarray(b)
    files = f"{getattr(a, 'filename', '?')} vs {getattr(b, 'filename', '?')}"
    if pa.shape != pb.shape:
        return f"{name}: sizes {pa.shape} vs {pb.shape}; {files}"
    rows, cols = np.nonzero((pa != pb).reshape(pa.shape[0], pa.shape[1], -1).any(axis=-1))
    return (f"{name}: {rows.size} pixels differ, rows {rows.min()}–{rows.max()}, columns {cols.min()}–{cols.max()} "
            f"of {pa.shape[:2]}; {files}")


def test_partial_results_hold_the_final_objects_and_a_buildings_runs_once_all_done(
    early: tuple[StudyResult, list[StudyResult], list[str], Path],
) -> None:
    result, partials, _, _ = early
    assert len(partials) == 3  # after the set-up, then after the design task and the building's last case
    assert not partials[0].designs and partials[0].runs == () and partials[-1].designs["sac9"] is result.designs["sac9"]
    assert [len(p.runs) for p in partials] in ([0, 0, 2], [0, 2, 2])  # (the design and the runs in either order)
    for p in partials:
        assert p.sensitivity == [] and np.isnan(p.runtime) and p.config is result.config
        assert p.connections["sac9"] is result.connections["sac9"] and p.suites["sac9"] is result.suites["sac9"]
        assert all(a is b for a, b in zip(p.runs, result.runs, strict=False))  # the final result's runs


def test_figures_drawn_beside_the_study_are_the_pixels_of_a_report_drawn_after_it(
    early: tuple[StudyResult, list[StudyResult], list[str], Path], tmp_path: Path
) -> None:
    from PIL import Image

    result, _, submitted, out = early
    assert submitted[:2] == ["figure2_lugre_loops", "figure5_spectra_sac9"]  # after the set-up
    assert sorted(submitted[2:]) == ["figure6_design_sac9", "figure8_profiles_sac9"]  # (each once its data are done)
    write_report(result, tmp_path)  # all figures drawn after the study
    names = sorted(p.name for p in (tmp_path / "figures").iterdir())
    assert names == sorted(p.name for p in (out / "figures").iterdir()) and len(names) == 4
    for name in names:
        with Image.open(out / "figures" / name) as a, Image.open(tmp_path / "figures" / name) as b:
            assert a.size == b.size and np.array_equal(np.asarray(a), np.asarray(b)), _difference(a, b, name)
    captions = [re.findall("<figcaption>(.*?)</figcaption>", (folder / "report.html").read_text())
                for folder in (out, tmp_path)]  # fmt: skip
    assert captions[0] == captions[1] and len(captions[0]) == 4  # the report's order, whenever each was drawn


def test_figures_are_the_same_pixels_and_no_warning_however_long_their_legends_take(
    early: tuple[StudyResult, list[StudyResult], list[str], Path], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """matplotlib warns when a legend placed "best" by default took over 1 s to place (a loaded machine): an
    error in this suite, drawn in this process. Each report figure gives its legends' location instead."""
    import types

    import matplotlib.legend
    from PIL import Image

    result, _, _, out = early
    readings = iter(range(0, 10**7, 5))  # every clock reading 5 s after the one before
    monkeypatch.setattr(matplotlib.legend, "time", types.SimpleNamespace(perf_counter=lambda: float(next(readings))))
    write_report(result, tmp_path, figure_processes=0)  # every figure drawn in this process, warnings are errors
    for name in sorted(p.name for p in (out / "figures").iterdir()):
        with Image.open(out / "figures" / name) as a, Image.open(tmp_path / "figures" / name) as b:
            assert np.array_equal(np.asarray(a), np.asarray(b)), name


def test_figures_of_other_data_or_a_used_renderer_are_refused_before_any_work(
    early: tuple[StudyResult, list[StudyResult], list[str], Path], tmp_path: Path
) -> None:
    result, partials, _, _ = early
    other = replace(result.connections["sac9"])  # equal values, another object: not the figure's data
    with FigureRenderer(0, ("png",), 300) as renderer:
        figures = ReportFigures(renderer)
        figures.update(replace(partials[0], connections={"sac9": other}, suites={}))  # Figure 2 only
        with pytest.raises(InvalidInputError, match="renderer"):
            write_report(result, tmp_path / "stale", renderer=figures)
    with FigureRenderer(0, ("png",), 300) as renderer:
        figures = ReportFigures(renderer)
        figures.used = True
        with pytest.raises(InvalidInputError, match="renderer"):
            write_report(result, tmp_path / "used", renderer=figures)
    assert not (tmp_path / "stale").exists() and not (tmp_path / "used").exists()


def test_a_figure_that_fails_to_build_early_is_left_to_the_report(
    early: tuple[StudyResult, list[StudyResult], list[str], Path], monkeypatch: pytest.MonkeyPatch
) -> None:
    import vfcc.design.figures

    _, partials, _, _ = early

    def broken(*args: object, **kwargs: object) -> None:
        raise ValueError("no figure")

    monkeypatch.setattr(vfcc.design.figures, "design_figure", broken)
    with FigureRenderer(1, ("png",), 300) as renderer:
        figures = ReportFigures(renderer)
        figures.update(replace(partials[-1], connections={}, suites={}, runs=()))  # the study goes on
        assert figures.data == {}
        with pytest.raises(ValueError, match="no figure"):
            figures.update(replace(partials[-1], connections={}, suites={}, runs=()), final=True)


def _helpers_seen(monkeypatch: pytest.MonkeyPatch) -> list[object]:
    """Every helper process of every FigureRenderer left from now on (for checking that each stopped)."""
    seen: list[object] = []
    leave = FigureRenderer.__exit__

    def record(self: FigureRenderer, *exc: object) -> None:
        seen.extend(self._helpers)
        leave(self, *exc)

    monkeypatch.setattr(FigureRenderer, "__exit__", record)
    return seen


def test_ctrl_c_during_the_study_stops_the_helpers_and_writes_no_report(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import vfcc.study.runner

    helpers = _helpers_seen(monkeypatch)
    study = vfcc.study.runner.run_study

    def interrupted(*args: object, on_partial: object, **kwargs: object) -> object:
        def then_ctrl_c(partial: StudyResult) -> None:
            on_partial(partial)  # type: ignore[operator]  # Figure 2 and 5 queued for the helper
            raise KeyboardInterrupt

        return study(*args, on_partial=then_ctrl_c, **kwargs)

    monkeypatch.setattr(vfcc.study.runner, "run_study", interrupted)
    run = CliRunner().invoke(app, [*REPRODUCE, "--out", str(tmp_path)])
    assert run.exit_code == 130, run.output
    assert helpers and all(h.poll() is not None for h in helpers)  # type: ignore[attr-defined]
    assert not (tmp_path / "report.html").exists() and not list((tmp_path / "figures").glob("*"))
    assert json.loads((tmp_path / "MANIFEST.json").read_text())["status"] == "partial"


def test_a_helper_killed_during_the_study_is_a_clear_error_and_writes_no_report(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import vfcc.study.report

    helpers = _helpers_seen(monkeypatch)
    update = vfcc.study.report.ReportFigures.update
    killed: list[int] = []

    def kill_first(self: ReportFigures, partial: StudyResult, *, final: bool = False) -> None:
        for helper in self.renderer._helpers:
            helper.kill()  # e.g. by the system, short of memory, while the study runs
            helper.wait()  # (ended: the study stops at this partial result, not at the report)
            killed.append(helper.pid)
        update(self, partial, final=final)

    monkeypatch.setattr(vfcc.study.report.ReportFigures, "update", kill_first)
    out = tmp_path / "out"
    out.mkdir()
    (out / "notes.txt").write_text("the user's own file")  # (a folder with other files needs --force)
    run = CliRunner().invoke(app, [*REPRODUCE, "--out", str(out), "--force"])
    assert run.exit_code == 3, run.output  # a run that could not finish (vfcc.cli._common.exit_code_of)
    assert run.stdout == "" and "Traceback" not in run.stderr, run.output  # (the progress bar, then one line)
    message = run.stderr.strip().splitlines()[-1].removeprefix("error: ")
    assert re.fullmatch(rf"the helper process drawing figures stopped \(process {killed[0]}, signal 9, "
                        r"SIGKILL: killed, e\.g\. by the system when it ran short of memory\); no report was written "
                        r"and the folder is marked partial \(MANIFEST\.json\): rerun the same command .*--workers.*",
                        message), message  # fmt: skip
    assert helpers and all(h.poll() is not None for h in helpers)  # type: ignore[attr-defined]
    assert not (out / "report.html").exists() and not list((out / "figures").glob("*"))
    assert json.loads((out / "MANIFEST.json").read_text())["status"] == "partial"
    assert (out / "notes.txt").read_text() == "the user's own file"

