"""``vfcc reproduce``: the paper's whole study (Tables 1–5, Figures 2 and 5–9) with an HTML report."""

from __future__ import annotations

import contextlib
import os
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Annotated, Any, Literal

import typer

from ._common import EXIT_INVALID_RUN, finish, print_json, progress_bar, user_errors

BuildingChoice = Literal["sac9", "sac20", "both"]

#: Files ``vfcc reproduce`` writes into its folder (removed before a clean rerun: no stale report).
REPORT_FILES = ("report.html", "tables/*", "figures/*", "histories/*")
INTERRUPTED = "interrupted: the folder is marked partial (MANIFEST.json); rerun the same command to start it again"
#: What to do when a figure helper stopped (the error names the helper, its figure and how it ended).
HELPER_STOPPED = ("no report was written and the folder is marked partial (MANIFEST.json): rerun the same command "
                  "(if the system was short of memory, with fewer --workers or other programs closed)")  # fmt: skip


@contextlib.contextmanager
def _helper_stopped_hint() -> Iterator[None]:
    """A :class:`~vfcc.errors.HelperProcessError` raised inside, with :data:`HELPER_STOPPED` as its hint."""
    from vfcc.errors import HelperProcessError

    try:
        yield
    except HelperProcessError as exc:
        raise HelperProcessError(exc.task, exc.pid, exc.returncode, hint=HELPER_STOPPED) from exc


def reproduce_command(
    out: Annotated[Path, typer.Option("--out", help="Output folder (created).")] = Path("vfcc-results"),
    records: Annotated[
        Path | None,
        typer.Option(
            "--records",
            help="Folder of PEER .AT2 files (searched recursively), e.g. ../shared/ground-motions or your "
            "PEER NGA-West2 downloads. Without it every earthquake is a seeded synthetic motion.",
        ),
    ] = None,
    building: Annotated[str, typer.Option("--building", help="sac9, sac20 or both.")] = "both",
    parameters: Annotated[
        str, typer.Option("--parameters", help="Connection parameters: 'paper' (Table 2) or 'design'.")
    ] = "paper",
    scaling: Annotated[
        str, typer.Option("--scaling", help="Record scale factors: 'paper' (Table 1) or 'design' (to the spectrum).")
    ] = "paper",
    wind_duration: Annotated[float, typer.Option("--wind-duration", help="Simulated wind [s].")] = 600.0,
    record_duration: Annotated[
        float | None, typer.Option("--record-duration", help="Truncate records to this length [s].")
    ] = None,
    no_histories: Annotated[bool, typer.Option("--no-histories", help="Do not write netCDF histories.")] = False,
    workers: Annotated[
        int | None, typer.Option("--workers", help="Threads or processes (default: the number of CPUs).")
    ] = None,
    executor: Annotated[
        str,
        typer.Option(
            "--executor",
            help="Where the workers run: 'threads' (one process, the least memory) or 'processes' (one "
            "process per worker).",
        ),
    ] = "threads",
    force: Annotated[
        bool, typer.Option("--force", help="Write into a folder holding another or a complete run (its files go).")
    ] = False,
    figure_format: Annotated[
        list[str] | None,
        typer.Option("--figure-format", metavar="pdf|svg", help="Also write figures as PDF or SVG (repeatable)."),
    ] = None,
    json_output: Annotated[bool, typer.Option("--json", help="Print a JSON summary (verdict, files).")] = False,
    strict: Annotated[
        bool, typer.Option("--strict", help="Exit 1 when a finding fails or a comparable cell is off by > 25 %.")
    ] = False,
    fidelity: Annotated[
        bool,
        typer.Option(
            "--fidelity",
            help="Also run the sensitivity study (wind models, ON friction, bumper contact laws, design-route "
            "choices) and add its tables and findings to the report (slow: see --fidelity-wind-duration).",
        ),
    ] = False,
    fidelity_wind_duration: Annotated[
        float | None,
        typer.Option(
            "--fidelity-wind-duration",
            help="Simulated wind of the sensitivity study's rows [s] (default: --wind-duration). Shorter is "
            "cheaper but its peaks are lower (few slow-gust cycles): such rows do not compare with the paper "
            "(smoke runs only).",
        ),
    ] = None,
    control: Annotated[
        bool,
        typer.Option(
            "--control",
            help="Also compare every control law (LQG, bang-bang, MHF, local...) and its robustness to a "
            "±20 % model error (several more minutes).",
        ),
    ] = False,
) -> None:
    """Run the paper's study for the chosen buildings and write tables, figures and report.html."""
    from vfcc.report.render import FIGURE_DPI, STUDY_FIGURE_PROCESSES, FigureRenderer, check_formats

    with user_errors(interrupted=INTERRUPTED):
        if building not in ("sac9", "sac20", "both"):
            from vfcc.errors import InvalidInputError

            raise InvalidInputError("--building", building, "sac9, sac20 or both")
        formats = check_formats(figure_format or ())
        # the figure helper starts first: it imports matplotlib while this process imports the study
        with _helper_stopped_hint(), FigureRenderer(STUDY_FIGURE_PROCESSES, formats, FIGURE_DPI) as renderer:
            from vfcc.outputs import RunManifest, check_output_dir, config_hash, files_under
            from vfcc.study.executor import STUDY_EXECUTOR, check_executor
            from vfcc.study.report import ReportFigures, study_records, study_verdict, write_report
            from vfcc.study.runner import StudyConfig, run_study, study_steps

            where = check_executor(executor, field="--executor")
            buildings = ("sac9", "sac20") if building == "both" else (building,)
            check_output_dir(out, field="--out", inputs=[records])
            settings = {
                "buildings": buildings, "records": None if records is None else str(records.resolve()),
                "parameters": parameters, "scaling": scaling, "wind_duration": wind_duration,
                "record_duration": record_duration, "histories": not no_histories,
            }  # fmt: skip
            if fidelity:  # additive: the hash of a run without --fidelity is unchanged
                settings.update({"fidelity": True, "fidelity_wind_duration": fidelity_wind_duration})
            if control:  # additive, like --fidelity
                settings["control"] = True
            config = StudyConfig(
                buildings=buildings,
                record_dir=records,
                parameters=parameters,  # type: ignore[arg-type]
                scaling=scaling,  # type: ignore[arg-type]
                wind_duration=wind_duration,
                record_duration=record_duration,
                save_histories=not no_histories,
                history_dir=out / "histories",  # each worker writes its hazards' histories (nothing large comes back)
                fidelity=fidelity,
                fidelity_wind_duration=fidelity_wind_duration,
            )
            n_steps = study_steps(config)  # one per simulation, sensitivity re-runs included
            if fidelity:
                from vfcc.study.runner import fidelity_config
                from vfcc.study.sensitivity import fidelity_tasks

                n_steps += len(fidelity_tasks(fidelity_config(config)))
            manifest = RunManifest.begin(
                out, command="vfcc reproduce", config_hash=config_hash(settings), force=force, field="--out",
                force_name="--force", resume=False, managed=REPORT_FILES,
            )  # fmt: skip
            t0 = time.perf_counter()
            figures = ReportFigures(renderer)  # figures drawn beside the study as their data come
            with progress_bar(total=n_steps, disable=json_output) as tick:
                n_workers = workers if workers is not None else (os.cpu_count() or 1)
                chosen: dict[str, Any] = {} if where == STUDY_EXECUTOR else {"executor": where}  # default: run_study's
                result = run_study(config, progress=tick, workers=n_workers, on_partial=figures.update, **chosen)
                comparison = None
                if control:
                    from vfcc.study.control_comparison import ComparisonConfig, run_control_comparison

                    tick("comparing control laws")
                    comparison = run_control_comparison(ComparisonConfig(study=config), workers=n_workers)
            manifest.task_done("study")
            report = write_report(result, out, figure_formats=formats, control=comparison, renderer=figures)
        manifest.complete(files_under(out, newer_than=manifest.started))
        elapsed = time.perf_counter() - t0
    verdict = study_verdict(result, study_records(result))
    if json_output:
        print_json(
            {
                "report": str(report),
                "out": str(out),
                "verdict": verdict.as_dict(),
                "runtime": result.runtime,
                "elapsed": elapsed,
                "files": sorted(str(p.relative_to(out)) for p in out.rglob("*") if p.is_file()),
                "units": {"runtime": "s", "elapsed": "s"},
            }
        )
    else:
        if records is None:
            typer.echo(
                "note: no --records folder given; EQ1–EQ6 used seeded synthetic spectrum-compatible motions. "
                "Use --records ../shared/ground-motions (or a folder of PEER NGA-West2 AT2 files)."
            )
        typer.echo(verdict.headline)
        typer.echo(f"simulations: {result.runtime:.1f} s; total with report: {elapsed:.1f} s")
        typer.echo(f"report: {report}")
    if verdict.failed_runs:
        raise typer.Exit(code=EXIT_INVALID_RUN)
    finish(verdict.status == "pass", strict=strict, what=verdict.headline)


def register(app: typer.Typer) -> None:
    """Add the ``reproduce`` command to ``app``."""
    app.command("reproduce")(reproduce_command)
