"""``vfcc model``: modal properties of a building and its cladding."""

from __future__ import annotations

from typing import Annotated, Any

import numpy as np
import typer

from vfcc.config import load_model
from vfcc.structure import StructureModel, get_preset
from vfcc.structure.presets import PRESET_NAMES

from ._common import print_json, user_errors


def model_summary(model: StructureModel) -> dict[str, Any]:
    """The modal quantities of ``model`` as plain values (SI units)."""
    modes = model.building.modal()
    q = model.modal_quantities()
    return {
        "name": model.building.name,
        "n_stories": model.n,
        "periods": modes.periods[:5],
        "modal_mass": q.m_se,
        "modal_stiffness": q.k_se,
        "mass_ratio": q.mu,
        "gamma1": q.gamma1,
        "gamma2": q.gamma2,
        "gamma_m": q.gamma_m,
        "alpha": q.alpha,
        "phi": q.phi,
        "damping_ratio": q.xi_s,
        "panel_masses": model.cladding.panel_masses,
        "m_ce": q.m_ce,
        "m_b": q.m_b,
        "connection_stiffness": model.connection.stiffness,
        "connection": model.connection.label,
        "panel_mass_model": model.panel_mass,
        "units": {
            "periods": "s",
            "modal_mass": "kg",
            "modal_stiffness": "N/m",
            "panel_masses": "kg",
            "m_ce": "kg",
            "m_b": "kg",
            "connection_stiffness": "N/m",
        },
    }


def _print_human(summary: dict[str, Any]) -> None:
    from rich.console import Console
    from rich.markup import escape
    from rich.table import Table

    console = Console()
    name = summary["name"]
    paper = get_preset(name).paper if name in PRESET_NAMES else None
    table = Table(title=f"{name}: {summary['n_stories']} stories")
    table.add_column("quantity")
    table.add_column("vfcc", justify="right")
    table.add_column("paper", justify="right")
    periods = summary["periods"]
    for i in range(min(3, len(periods))):
        ref = f"{paper.periods[i]:.2f}" if paper else ""
        table.add_row(escape(f"T{i + 1} [s]"), f"{periods[i]:.3f}", ref)
    rows: list[tuple[str, float, float | None, str]] = [
        ("m_se [t]", summary["modal_mass"] / 1e3, paper.m_se / 1e3 if paper else None, "{:.1f}"),
        ("k_se [kN/m]", summary["modal_stiffness"] / 1e3, paper.k_se / 1e3 if paper else None, "{:,.0f}"),
        ("mu [%]", 100 * summary["mass_ratio"], 100 * paper.mu if paper else None, "{:.3f}"),
        ("m_ce [t]", summary["m_ce"] / 1e3, None, "{:.2f}"),
        ("m_b [t]", summary["m_b"] / 1e3, paper.m_b / 1e3 if paper else None, "{:.2f}"),
        ("Gamma1", summary["gamma1"], None, "{:.4f}"),
        ("Gamma2", summary["gamma2"], None, "{:.4f}"),
        ("Gamma_m", summary["gamma_m"], None, "{:.4f}"),
    ]
    for label, value, ref_value, fmt in rows:
        shown = fmt.format(ref_value) if ref_value is not None else ""
        table.add_row(escape(label), fmt.format(value), shown)
    console.print(table)
    console.print(f"connection: {summary['connection']}; panel mass model: {summary['panel_mass_model']}")
    console.print("phi_1 (roof = 1): " + " ".join(f"{v:.4f}" for v in np.asarray(summary["phi"])))


def model_command(
    building: Annotated[str, typer.Argument(help="Preset (sac9, sac20) or a building TOML file.")],
    json_output: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
) -> None:
    """Modal properties of a building with its cladding (periods, m_se, k_se, mu, Gammas, panel masses)."""
    with user_errors():
        summary = model_summary(load_model(building))
    if json_output:
        print_json(summary)
    else:
        _print_human(summary)


def register(app: typer.Typer) -> None:
    """Add the ``model`` command to ``app``."""
    app.command("model")(model_command)
