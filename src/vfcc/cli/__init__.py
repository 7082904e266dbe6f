"""The ``vfcc`` command line: a thin layer over the library.

Each command group lives in its own module of this package and exposes ``app`` (a ``typer.Typer``)
or a ``register(app)`` function. The list below is the only place that wires them together.

Conventions shared by every command (see :mod:`vfcc.cli._common`): units in square brackets in every
help text (the help is rendered in Markdown mode so that Rich does not take ``[kg]`` for markup),
``--version``, shell completion (``--install-completion``), ``--json`` on every command that produces a
result, errors as JSON under ``--json`` and the exit codes 0/1/2/3/130.
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Sequence
from typing import Annotated, Any

import typer
from typer.core import TyperGroup

from vfcc._version import __version__

from ._common import EXIT_BAD_INPUT, EXIT_CODES_HELP, EXIT_INTERRUPTED, click, error_payload, print_json, without_dask


class _VfccGroup(TyperGroup):
    """The root group: usage errors (unknown option, missing argument) become JSON under ``--json``."""

    def main(  # type: ignore[override]
        self,
        args: Sequence[str] | None = None,
        prog_name: str | None = None,
        complete_var: str | None = None,
        standalone_mode: bool = True,
        **extra: Any,
    ) -> Any:
        argv = list(sys.argv[1:] if args is None else args)
        if "--json" not in argv or not standalone_mode:
            return super().main(argv, prog_name, complete_var, standalone_mode, **extra)
        try:
            rv = super().main(argv, prog_name, complete_var, False, **extra)
        except click.exceptions.ClickException as exc:
            code = EXIT_BAD_INPUT if isinstance(exc, click.exceptions.UsageError) else exc.exit_code
            print_json(error_payload(exc, code))
            sys.exit(code)
        except typer.Abort:
            sys.exit(EXIT_INTERRUPTED)
        sys.exit(rv if isinstance(rv, int) else 0)


app = typer.Typer(
    name="vfcc",
    cls=_VfccGroup,
    help="Multi-hazard motion-based design of buildings with variable friction cladding connections.",
    epilog=EXIT_CODES_HELP,
    no_args_is_help=True,
    add_completion=True,
    rich_markup_mode="markdown",
    pretty_exceptions_enable=False,
)


def _print_version(value: bool) -> None:
    if value:
        typer.echo(f"vfcc {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: Annotated[
        bool,
        typer.Option("--version", callback=_print_version, is_eager=True, help="Print the vfcc version and exit."),
    ] = False,
    memory_budget: Annotated[
        str | None,
        typer.Option("--memory-budget", help="Largest memory a run may allocate, e.g. 32G (default: half the RAM)."),
    ] = None,
) -> None:
    """Multi-hazard motion-based design of buildings with variable friction cladding connections.

    SI units (m, kg, s, N) unless a help text says otherwise; accelerations in g where marked [g].
    """
    if memory_budget is not None:
        from vfcc.budget import set_memory_budget
        from vfcc.errors import VfccError

        try:
            set_memory_budget(memory_budget)
        except VfccError as exc:
            typer.echo(f"error: --memory-budget: {exc}", err=True)
            raise typer.Exit(code=2) from None


# Command modules, each with a ``register(app: typer.Typer) -> None`` function.
# --- command modules (one line each) ---
_COMMAND_MODULES: tuple[str, ...] = (
    "vfcc.cli.model",
    "vfcc.cli.sweep",
    "vfcc.cli.hazard",
    "vfcc.cli.simulate",
    "vfcc.cli.design",
    "vfcc.cli.reproduce",
    "vfcc.cli.run",
    "vfcc.cli.plot",
    "vfcc.cli.optimize",
)
# --- end of command modules ---

for _name in _COMMAND_MODULES:
    importlib.import_module(_name).register(app)


#: Commands whose process never hands xarray a dask array: :func:`main` marks dask absent for them
#: (:func:`vfcc.cli._common.without_dask`). Not ``sweep`` or ``optimize`` (they may run on a dask cluster).
NO_DASK_COMMANDS = frozenset({"reproduce"})


def command_of(argv: Sequence[str]) -> str | None:
    """The command named in ``argv`` (the first word after the root options), or None."""
    words = iter(argv)
    for word in words:
        if word == "--memory-budget":  # the one root option with a separate value
            next(words, None)
        elif not word.startswith("-"):
            return word
    return None


def main() -> None:
    """Entry point of the ``vfcc`` console script (glibc malloc tuned first: :mod:`vfcc._allocator`)."""
    from vfcc._allocator import tune_allocator

    tune_allocator()
    if command_of(sys.argv[1:]) in NO_DASK_COMMANDS:
        without_dask()
    app()
