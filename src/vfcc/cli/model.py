"""``vfcc model``: modal properties of a building and its cladding."""

from __future__ import annotations

from typing import Annotated, Any

import typer

from ._common import print_json, user_errors


def _print_human(summary: dict[str, Any]) -> None:
    from rich.console import Console
    from rich.markup import escape
    from rich.table import Table

    from vfcc.design.summary import model_rows

    console = Console()
    table = Table(title=f"{summary['name']}: {summary['n_stories']} stories")
    table.add_column("quantity")
    table.add_column("vfcc", justify="right")
    table.add_column("paper", justify="right")
    for label, value, ref in model_rows(summary):
        table.add_row(escape(label), value, ref)
    console.print(table)
    console.print(f"connection: {summary['connection']}; panel mass model: {summary['panel_mass_model']}")
    console.print("phi_1 (roof = 1): " + " ".join(f"{v:.4f}" for v in summary["phi"]))


def model_command(
    building: Annotated[str, typer.Argument(help="Preset (sac9, sac20) or a building TOML file.")],
    json_output: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
) -> None:
    """Modal properties of a building with its cladding (periods, m_se, k_se, mu, Gammas, panel masses)."""
    from vfcc.config import load_model
    from vfcc.design.summary import model_summary

    with user_errors():
        summary = model_summary(load_model(building))
    if json_output:
        print_json(summary)
    else:
        _print_human(summary)


def register(app: typer.Typer) -> None:
    """Add the ``model`` command to ``app``."""
    app.command("model")(model_command)
