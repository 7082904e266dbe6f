"""Conventions shared by every command: JSON output, errors (plain or JSON) and exit codes.

Exit codes (documented in ``vfcc --help`` and the docs):

===== =====================================================================
code  meaning
===== =====================================================================
0     success
1     a design or paper objective failed, only when ``--strict`` was given
2     bad input (a typed :class:`vfcc.errors.VfccError` or a usage error)
3     a run that is not valid (the simulation diverged or was flagged invalid) or could not finish
      (a helper process stopped)
130   interrupted (Ctrl-C)
===== =====================================================================

Under ``--json`` an error is one JSON object on standard output,
``{"error": {"type", "message", "field", "value", "valid", "hint"}, "exit_code": N}``, so that a script
reading standard output always gets JSON.
"""

from __future__ import annotations

import json
import math
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import typer

from vfcc.errors import HelperProcessError, SimulationError, VfccError

try:  # typer >= 0.20 ships its own copy of click; its context and exceptions live there
    from typer import _click as click
except ImportError:  # pragma: no cover - older typer uses click itself
    import click  # type: ignore[no-redef]

EXIT_OK = 0
EXIT_OBJECTIVE_FAILED = 1
EXIT_BAD_INPUT = 2
EXIT_INVALID_RUN = 3
EXIT_INTERRUPTED = 130

#: One-line description of the exit codes (shown in ``vfcc --help``).
EXIT_CODES_HELP = (
    "Exit codes: 0 ok, 1 an objective failed (only with --strict), 2 bad input, "
    "3 a run that is not valid or could not finish (a helper stopped), 130 interrupted."
)


def without_dask() -> None:
    """Mark dask as not installed in this process, unless it is imported already.

    xarray imports ``dask`` and ``dask.array`` (≈ 0.3 + 1.1 s of CPU measured at load 12, the GIL held;
    in ``vfcc reproduce`` inside a study task) on the first ``Variable`` of a process whenever dask is
    installed, only to recognise dask arrays. A command whose process never has one calls this before
    anything imports xarray; the processes it starts (helpers, spawned workers) start afresh.
    """
    # None in sys.modules: "import dask" raises ImportError, and xarray takes dask as not installed
    sys.modules.setdefault("dask", None)  # type: ignore[arg-type]


def to_jsonable(value: Any) -> Any:
    """Convert numpy scalars/arrays, tuples, paths and dataclass-like dicts into plain JSON values."""
    import numpy as np  # here, not at import: ``vfcc --help`` does not need numpy

    if isinstance(value, dict):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [to_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return to_jsonable(value.tolist())
    if isinstance(value, np.generic):
        return to_jsonable(value.item())
    if isinstance(value, Path):
        return str(value)
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def print_json(payload: dict[str, Any]) -> None:
    """Print one JSON object on standard output."""
    typer.echo(json.dumps(to_jsonable(payload), indent=2))


def error_payload(exc: BaseException, exit_code: int) -> dict[str, Any]:
    """The JSON object printed for ``exc`` under ``--json``."""
    error: dict[str, Any] = {"type": type(exc).__name__, "message": str(exc)}
    for name in ("field", "value", "valid", "hint", "path", "line", "source", "kind", "name", "known"):
        if hasattr(exc, name):
            error[name] = _plain(getattr(exc, name))
    return {"error": error, "exit_code": exit_code}


def _plain(value: Any) -> Any:
    """A JSON-safe form of an error attribute (repr for anything that is not a plain value)."""
    value = to_jsonable(value)
    try:
        json.dumps(value)
    except (TypeError, ValueError):
        return repr(value)
    return value


def json_requested(ctx: click.Context | None = None) -> bool:
    """True when the running command was given ``--json`` (any parameter named ``json*`` set)."""
    ctx = ctx or click.globals.get_current_context(silent=True)
    while ctx is not None:
        if any(name.startswith("json") and bool(v) for name, v in ctx.params.items()):
            return True
        ctx = ctx.parent
    return False


def exit_code_of(exc: BaseException) -> int:
    """The exit code of a vfcc error: 3 for a run that is not valid or could not finish (a helper process
    stopped), 2 for bad input."""
    return EXIT_INVALID_RUN if isinstance(exc, SimulationError | HelperProcessError) else EXIT_BAD_INPUT


def fail(exc: BaseException, code: int) -> None:
    """Report ``exc`` (JSON on stdout under ``--json``, one line on stderr otherwise) and exit with ``code``."""
    if json_requested():
        print_json(error_payload(exc, code))
    else:
        typer.echo(f"error: {exc}", err=True)
    raise typer.Exit(code=code) from exc


@contextmanager
def user_errors(interrupted: str = "interrupted") -> Iterator[None]:
    """Turn a :class:`VfccError` into a clean exit (2 bad input, 3 invalid run) and Ctrl-C into 130.

    ``interrupted`` is the one line printed on Ctrl-C (e.g. that the output folder is marked partial).
    """
    try:
        yield
    except VfccError as exc:  # a SimulationError or HelperProcessError exits with 3 (exit_code_of)
        fail(exc, exit_code_of(exc))
    except KeyboardInterrupt as exc:
        fail(exc if str(exc) else KeyboardInterrupt(interrupted), EXIT_INTERRUPTED)



@contextmanager
def progress_bar(total: int | None, *, disable: bool = False) -> Iterator[Callable[[str], None]]:
    """A Rich progress bar on standard error (none when ``disable``); yields ``tick(label)`` that advances it."""
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    with Progress(
        TextColumn("[bold]{task.description}"), BarColumn(), TextColumn("{task.completed}"),
        TimeElapsedColumn(), transient=False, console=Console(stderr=True), disable=disable,
    ) as bar:  # fmt: skip
        task = bar.add_task("working", total=total)

        def tick(label: str) -> None:
            bar.update(task, advance=1, description=label)

        yield tick


def finish(ok: bool, *, strict: bool, what: str) -> None:
    """Exit with 1 when ``ok`` is False and ``--strict`` was given (``what`` names the failed objective)."""
    if not ok and strict:
        if not json_requested():
            typer.echo(f"strict: {what}", err=True)
        raise typer.Exit(code=EXIT_OBJECTIVE_FAILED)
