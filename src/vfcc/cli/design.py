"""``vfcc design``: the multi-hazard motion-based design of a building (paper §4, §5.2)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from ._common import print_json, user_errors

_MG = 9.80665e-3


def _paper_values(preset: Any) -> dict[str, float]:
    """Table 2 (and §5.2.3 text) values in the units of the design's JSON."""
    if preset is None:
        return {}
    p = preset.paper
    return {
        "f": p.f,
        "xi_c": p.xi_c,
        "k_ce": p.k_ce,
        "F_cp": p.F_cp,
        "mass_ratio": p.mu,
        "m_se": p.m_se,
        "k_se": p.k_se,
        "m_b": p.m_b,
        "k_r": p.k_r,
        "l_c": p.l_c,
        "l_cr": p.l_cr,
        "l_r": p.l_r,
        "wind_drift": p.wind_drift,
        "wind_accel": p.wind_accel,
        "seismic_drift": p.seismic_drift,
        "blast_xc_max": p.blast_xc_max,
        "blast_xr_max": p.blast_xr_max,
        "H_r2": p.blast_H_r2,
        "wind_accel_limit": p.wind_accel_limit_text,
        # §5.2.3 text; erratum I-8: the 20-story H_cb and H_r1 are ~10x too small as printed
        "H_cb": _TEXT_H.get(preset.name, (float("nan"), float("nan")))[0],
        "H_r1": _TEXT_H.get(preset.name, (float("nan"), float("nan")))[1],
    }


_TEXT_H = {"sac9": (1.75, 0.1833), "sac20": (0.095, 0.0084)}


_NOTES = (
    "F_cp is per connection (eq. 30 / 2, Table 2's convention, erratum I-4); eq. 30 as printed gives "
    "F_cp_eq30_per_floor.",
    "H_cb, H_r1 'paper' values are the §5.2.3 text's; the 20-story ones are ~10x too small (I-8).",
    "Table 2's 'motion criteria' rows are the paper's predicted responses, not the allowables (I-5).",
    "k_r in N/m^2.65 (Table 2 prints 10^6 N/m, I-6); m_b in kg (Table 2 prints kg for 10^3 kg, I-1).",
    "Wind: 3-s gust converted to an hourly mean (1.52), Kaimal spectrum and Davenport coherence stand in "
    "for the paper's unavailable Li et al. (2011) model (ASSUMED).",
)


def _print_table(payload: dict[str, Any]) -> None:
    from rich.console import Console
    from rich.markup import escape
    from rich.table import Table

    paper = payload.get("paper_table2", {})
    pred = payload["predicted"]
    console = Console()
    table = Table(title=f"{payload['building']}: motion-based design (f rule: {payload['f_rule']})")
    table.add_column("quantity")
    table.add_column("vfcc", justify="right")
    table.add_column("paper (Table 2)", justify="right")

    def row(label: str, value: float | None, ref: float | None, scale: float, fmt: str) -> None:
        shown = "" if value is None else fmt.format(value / scale)
        ref_shown = "" if ref is None else fmt.format(ref / scale)
        table.add_row(escape(label), shown, ref_shown)

    rows: list[tuple[str, str, bool, float, str]] = [
        ("f [-]", "f", False, 1.0, "{:.2f}"),
        ("xi_c [-]", "xi_c", False, 1.0, "{:.3f}"),
        ("k_ce [kN/m]", "k_ce", False, 1e3, "{:.1f}"),
        ("F_cp per connection [kN]", "F_cp", False, 1e3, "{:.1f}"),
        ("mu [%]", "mass_ratio", False, 0.01, "{:.3f}"),
        ("m_se [t]", "m_se", False, 1e3, "{:.0f}"),
        ("k_se [kN/m]", "k_se", False, 1e3, "{:,.0f}"),
        ("m_b [t]", "m_b", False, 1e3, "{:.2f}"),
        ("k_r [10^6 N/m^2.65]", "k_r", False, 1e6, "{:.0f}"),
        ("l_c [m]", "l_c", False, 1.0, "{:.3f}"),
        ("l_cr [m]", "l_cr", False, 1.0, "{:.3f}"),
        ("l_r [m]", "l_r", False, 1.0, "{:.3f}"),
        ("wind drift [%]", "wind_drift", True, 0.01, "{:.3f}"),
        ("wind accel [milli-g]", "wind_accel", True, _MG, "{:.1f}"),
        ("wind accel limit eq. 27 [milli-g]", "wind_accel_limit", False, _MG, "{:.1f}"),
        ("seismic drift [%]", "seismic_drift", True, 0.01, "{:.3f}"),
        ("wind cladding l_cr,max [m]", "wind_cladding", True, 1.0, "{:.3f}"),
        ("seismic cladding l_cr,max [m]", "seismic_cladding", True, 1.0, "{:.3f}"),
        ("blast x_c,max [m]", "blast_xc_max", True, 1.0, "{:.3f}"),
        ("blast x_r,max [m]", "blast_xr_max", True, 1.0, "{:.4f}"),
        ("H_cb [-]", "H_cb", True, 1.0, "{:.3f}"),
        ("H_r1 [-]", "H_r1", True, 1.0, "{:.4f}"),
        ("H_r2 [-]", "H_r2", True, 1.0, "{:.3f}"),
    ]
    for label, key, predicted, scale, fmt in rows:
        value = pred.get(key) if predicted else payload.get(key)
        row(label, value, paper.get(key), scale, fmt)
    row("F_cp eq. 30 per floor [kN]", payload["F_cp_eq30_per_floor"], None, 1e3, "{:.1f}")
    console.print(table)
    checks = Table(title="checks")
    for col in ("check", "value", "limit", "margin", "pass", "governing"):
        checks.add_column(col)
    for c in payload["checks"]:
        checks.add_row(
            c["name"],
            f"{c['value']:.4g} {c['unit']}",
            f"{c['limit']:.4g}",
            f"{100 * c['margin']:+.1f} %",
            "yes" if c["pass"] else "[red]NO[/red]",
            escape(c["governing"]),
        )
    console.print(checks)
    for step in payload["trail"]:
        f_txt = "—" if step["f"] is None else f"{step['f']:.2f}"
        console.print(escape(f"  step {step['step']}: {step['option']}: f = {f_txt}, passed = {step['passed']}"))
    for note in payload["notes"]:
        console.print(escape(f"note: {note}"))


def design_command(
    building: Annotated[str, typer.Argument(help="Preset name (sac9, sac20) or a building TOML file.")],
    json_out: Annotated[bool, typer.Option("--json", help="Print the design as JSON.")] = False,
    return_period: Annotated[float, typer.Option(help="Return period Q of eq. 27 [years].")] = 50.0,
    l_c: Annotated[float | None, typer.Option("--l-c", help="Structure–cladding spacing l_c [m].")] = None,
    l_cr: Annotated[float | None, typer.Option("--l-cr", help="Cladding–rubber spacing l_cr [m].")] = None,
    drag_coefficient: Annotated[float | None, typer.Option(help="Drag coefficient C_d [-].")] = None,
    blast: Annotated[str, typer.Option(help="Blast preset: paper or standard.")] = "paper",
    f_rule: Annotated[
        str,
        typer.Option(help="f selection: smallest_passing, largest_passing, min_seismic_drift, min_wind_accel."),
    ] = "smallest_passing",
    f_fixed: Annotated[float | None, typer.Option("--f", help="Evaluate this tuning ratio only (no sweep).")] = None,
    figure: Annotated[Path | None, typer.Option(help="Write Figures 6/7 (f sweep) to this file.")] = None,
) -> None:
    """Size the VFCC (f, xi_c, F_cp) and the rubber bumper (k_r) against wind, earthquake and blast."""
    with user_errors():
        from vfcc.design.events import building_design
        from vfcc.design.procedure import DesignOptions

        options = DesignOptions(f_rule=f_rule, f_fixed=f_fixed)  # type: ignore[arg-type]
        design, preset = building_design(
            building,
            l_c=l_c,
            l_cr=l_cr,
            drag_coefficient=drag_coefficient,
            return_period=return_period,
            options=options,
            blast_scenario=blast,
        )
        payload: dict[str, Any] = design.as_dict()
        payload["f_rule"] = f_rule if f_fixed is None else "fixed"
        payload["units"] = {
            "k_ce": "N/m", "F_cp": "N", "m_b": "kg", "m_se": "kg", "k_se": "N/m", "k_r": "N/m^2.65",
            "l_c": "m", "l_cr": "m", "l_r": "m", "wind_accel": "m/s2", "wind_cladding": "m",
            "seismic_cladding": "m", "blast_xc_max": "m", "blast_xr_max": "m", "drifts": "-",
        }  # fmt: skip
        if preset is not None:
            payload["paper_table2"] = _paper_values(preset)
        payload["conventions"] = list(_NOTES)
        if figure is not None:
            if f_fixed is not None:
                from vfcc.errors import InvalidInputError

                raise InvalidInputError("--figure", str(figure), "a full f sweep (omit --f)")
            from vfcc.design.figures import save_design_figure

            save_design_figure(design, figure, paper_f=preset.paper.f if preset is not None else None)
            payload["figure"] = str(figure)
        if json_out:
            print_json(payload)
        else:
            _print_table(payload)


def register(app: typer.Typer) -> None:
    """Add the ``design`` command to the vfcc application."""
    app.command("design")(design_command)
