"""Tables 1–5, Figures 2 and 5–9, netCDF histories and one self-contained HTML report of the study.

Every computed cell sits beside the paper's value with the relative difference; the report lists the
assumptions used, the errata that matter, which records were real, substitute or synthetic, the
sensitivity of the modelling choices the paper does not state, and the runtime.
"""

from __future__ import annotations

import contextlib
import os
import platform
import threading
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, replace
from functools import partial
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pandas as pd
from matplotlib.artist import Artist
from matplotlib.figure import Figure

from vfcc import G
from vfcc.errors import InvalidInputError
from vfcc.report.figures import integer_ticks, write_figure_files
from vfcc.report.html import HtmlReport
from vfcc.report.provenance import Provenance, RecordFile
from vfcc.report.render import (
    FIGURE_DPI,
    FIGURE_PROCESSES,
    STUDY_FIGURE_PROCESSES,
    FigureRenderer,
    check_formats,
    check_processes,
)
from vfcc.report.sections import (
    Assumption,
    SubstitutedRow,
    Verdict,
    add_assumptions,
    add_deviations,
    add_findings,
    add_provenance,
    add_verdict,
    count_within,
)
from vfcc.report.tables import relative_difference, write_table
from vfcc.structure import get_preset

from .control_comparison import ControlComparison, control_section
from .paper_tables import CASES, paper_index, paper_response
from .runner import StudyConfig, StudyResult, suite_records, write_run_histories
from .sensitivity import fidelity_section

#: Errata of the paper (REFERENCE §11) that bear on the study's numbers.
ERRATA = (
    "I-1: Table 2's m_b is in 10^3 kg, not kg.",
    "I-2: m_ce is the mean panel mass per story (the only reading that reproduces mu).",
    "I-3: the 9-story m_se with k_se gives T1 = 2.279 s, not 2.27 s (the model matches T1..T3; "
    "its k_se is 0.8 % above Table 2).",
    "I-4: Table 2's F_cp is about half of eq. 30: it is used as the capacity of one connection (two per panel).",
    "I-5: eq. 27 with Q = 50 does not give the text's 22.8/27.3 mg (Q ≈ 100 does); Table 2's "
    "motion-criteria rows are predictions.",
    "I-6: k_r is in N/m^2.65 (Table 2 prints 10^6 N/m).",
    "I-7: UN connectors read as bearing 2335 kN/mm and tie-back 39 kN/mm (a parameter; see assumptions).",
    "I-9: the blast closed forms' friction shift (eqs. 11–17) and eq. 36's missing sgn are corrected.",
    "I-11: absolute floor acceleration under earthquakes includes a_g (eq. 40 omits it).",
)  # fmt: skip

QUANTITIES = (("drift", "drift_max [%]", 100.0), ("accel", "accel_max [g]", 1.0 / G), ("cladding", "l_c,max [m]", 1.0))


def table1(result: StudyResult) -> pd.DataFrame:
    """Records used for EQ1–EQ6 (Table 1) with the paper's and the used scale factors."""
    rows = []
    for building, suite in result.suites.items():
        for e in suite.entries:
            rows.append(
                {
                    "building": building,
                    "hazard": e.earthquake.key,
                    "earthquake": f"{e.earthquake.earthquake} {e.earthquake.year}",
                    "station (paper)": e.earthquake.station,
                    "source": e.source,
                    "file": Path(e.motion.path).name if e.motion.path else "",
                    "scale factor used": e.scale_factor,
                    "paper": e.earthquake.scale_factors[building],
                    "rel_diff": relative_difference(e.scale_factor, e.earthquake.scale_factors[building]),
                    "design-spectrum SF": e.design_scale_factor,
                    "PGA scaled [g]": e.motion.pga_g,
                }
            )
    return pd.DataFrame(rows)


def table2(result: StudyResult) -> pd.DataFrame:
    """Connection parameters used, the design procedure's, and Table 2's."""
    rows = []
    for building, conn in result.connections.items():
        paper = get_preset(building).paper
        d = result.designs.get(building)
        items = [
            ("f [-]", None, getattr(d, "f", None), paper.f),
            ("xi_c [-]", None, getattr(d, "xi_c", None), paper.xi_c),
            ("k_ce [kN/m]", conn.k_ce / 1e3, _scaled(d, "k_ce", 1e-3), paper.k_ce / 1e3),
            ("F_cp per connection [kN]", conn.capacity / 1e3, _scaled(d, "F_cp", 1e-3), paper.F_cp / 1e3),
            ("F_cp eq. 30 per floor [kN]", None, _scaled(d, "F_cp_eq30", 1e-3), None),
            ("l_c [m]", conn.spacing, getattr(d, "l_c", None), paper.l_c),
            ("l_cr [m]", conn.gap, getattr(d, "l_cr", None), paper.l_cr),
            ("l_r [m]", conn.thickness, getattr(d, "l_r", None), paper.l_r),
            ("k_r [1e6 N/m^2.65]", _scaled(conn, "bumper_stiffness", 1e-6), _scaled(d, "k_r", 1e-6), paper.k_r / 1e6),
        ]
        for name, used, designed, ref in items:
            rows.append(
                {
                    "building": building,
                    "parameter": name,
                    "used in simulations": _nan(used),
                    "design procedure": _nan(designed),
                    "paper Table 2": _nan(ref),
                    "design rel_diff": relative_difference(designed, ref),
                }
            )
    return pd.DataFrame(rows)


def _scaled(obj: object, name: str, factor: float) -> float | None:
    value = getattr(obj, name, None)
    return None if value is None else float(value) * factor


def tables34(result: StudyResult) -> dict[str, pd.DataFrame]:
    """Tables 3 (sac9) and 4 (sac20): peak drift, acceleration and cladding displacement per case."""
    out: dict[str, list[dict[str, object]]] = {}
    for run in result.runs:
        for case in CASES:
            if case not in run.peaks:
                continue
            row: dict[str, object] = {"hazard": run.hazard, "case": case, "source": run.source}
            for key, label, scale in QUANTITIES:
                value = run.peaks[case][key] * scale
                if key == "cladding" and case == "UN":
                    value = float("nan")  # the paper gives l_c,max for ON and LQR only
                ref = paper_response(run.building, run.hazard, case, key)
                row[label] = value
                row[f"{label} paper"] = ref if ref is not None else float("nan")
                row[f"{label} rel_diff"] = relative_difference(value, ref)
            out.setdefault(run.building, []).append(row)
    return {b: pd.DataFrame(rows) for b, rows in out.items()}


def table5(result: StudyResult) -> pd.DataFrame:
    """Table 5: J1 (peak drift reduction) and J2 (peak acceleration reduction) vs UN [%]."""
    rows = []
    for run in result.runs:
        un = run.peaks["UN"]
        for case in ("ON", "LQR"):
            if case not in run.peaks:
                continue
            p = run.peaks[case]
            j1 = 100.0 * (un["drift"] - p["drift"]) / un["drift"]  # eq. 39
            j2 = 100.0 * (un["accel"] - p["accel"]) / un["accel"]  # eq. 40
            rows.append(
                {
                    "building": run.building,
                    "hazard": run.hazard,
                    "case": case,
                    "source": run.source,
                    "J1 [%]": j1,
                    "J1 paper": _nan(paper_index(run.building, run.hazard, case, "J1")),
                    "J1 diff [points]": j1 - _nan(paper_index(run.building, run.hazard, case, "J1")),
                    "J2 [%]": j2,
                    "J2 paper": _nan(paper_index(run.building, run.hazard, case, "J2")),
                    "J2 diff [points]": j2 - _nan(paper_index(run.building, run.hazard, case, "J2")),
                }
            )
    return pd.DataFrame(rows)


#: Why cells of a hazard or source class can differ from the paper (shown beside each large deviation).
_REASONS = {
    "substitute": "different ground motion: a substitute record of the same earthquake (other station), "
    "scaled to the design spectrum at T1; not comparable cell by cell",
    "synthetic": "different ground motion: a seeded spectrum-compatible synthetic motion; not comparable "
    "cell by cell",
    "wind": "wind model stand-ins (Kaimal spectrum + Davenport coherence for the unavailable Li et al. 2011 "
    "model), gust-to-mean conversion 1.52 and the simulated duration (ASSUMED); see the sensitivity rows",
    "blast": "unstated bumper unloading damping, UN connector split and slant-distance scaling of the "
    "paper-calibrated pulse (ASSUMED); see the sensitivity rows. The fidelity tables (StudyConfig(fidelity=True)) "
    "show the 9-story ON acceleration reproduces only with a contact law damped while loading (Jankowski: "
    "0.245 g vs 0.26 g) and that no contact law or load distribution gives the paper's positive 9-story J1",
    "record": "CHY093-N at the paper's Table 1 factor; for the 9-story building this component's "
    "design-spectrum factor is 2.21, not 1.67, so the paper's record or scaling likely differs "
    "(ground-motions/SOURCES.md)",
}


def deviations(result: StudyResult, *, threshold: float = 0.25) -> pd.DataFrame:
    """Cells of Tables 3–4 more than ``threshold`` away from the paper, with the likely reason."""
    rows = []
    for building, df in tables34(result).items():
        for _, row in df.iterrows():
            for _, label, _ in QUANTITIES:
                rel = row[f"{label} rel_diff"]
                if isinstance(rel, float) and np.isfinite(rel) and abs(rel) > threshold:
                    rows.append(
                        {
                            "building": building,
                            "hazard": row["hazard"],
                            "case": row["case"],
                            "quantity": label,
                            "vfcc": row[label],
                            "paper": row[f"{label} paper"],
                            "rel_diff": rel,
                            "likely reason": _REASONS.get(str(row["source"]), ""),
                        }
                    )
    return pd.DataFrame(rows)


def _nan(value: float | None) -> float:
    return float("nan") if value is None else float(value)


def findings(result: StudyResult) -> pd.DataFrame:
    """The paper's qualitative findings, checked on the computed results."""
    rows = []
    for run in result.runs:
        if run.hazard == "Blast" or run.errors:
            continue  # (failed simulations are listed in the summary instead)
        un, on, lqr = run.peaks["UN"], run.peaks["ON"], run.peaks["LQR"]
        l_c = result.connections[run.building].spacing or float("inf")
        checks = [
            ("ON does not increase peak drift (J1 >= 0)", on["drift"] <= un["drift"] * (1 + 1e-9)),
            ("LQR does not increase peak drift (J1 >= 0)", lqr["drift"] <= un["drift"] * (1 + 1e-9)),
            ("ON does not increase peak acceleration (J2 >= 0)", on["accel"] <= un["accel"] * (1 + 1e-9)),
            ("LQR does not increase peak acceleration (J2 >= 0)", lqr["accel"] <= un["accel"] * (1 + 1e-9)),
            ("LQR beats ON for drift", lqr["drift"] <= on["drift"]),
            (f"l_c,max below l_c = {l_c} m (ON, LQR)", max(on["cladding"], lqr["cladding"]) < l_c),
        ]
        for text, ok in checks:
            rows.append({"building": run.building, "hazard": run.hazard, "finding": text, "holds": bool(ok)})
    return pd.DataFrame(rows)


# ------------------------------------------------------------------ assumptions, verdict, provenance
def study_assumptions(cfg: StudyConfig) -> list[Assumption]:
    """Every parameter of the study the paper does not give (and the ones it does), with its source."""
    site, opts = cfg.wind_site, cfg.case_options
    steps = "vfcc.simulate._nonlinear.DEFAULT_TIME_STEPS (dt-halving tests)"
    a = Assumption
    items = [
        a("connection parameters", cfg.parameters, "", "PAPER" if cfg.parameters == "paper" else "RECONSTRUCTED",
          "Table 2" if cfg.parameters == "paper" else "vfcc.design (paper §4)"),
        a("record scaling", cfg.scaling, "", "PAPER" if cfg.scaling == "paper" else "ASSUMED",
          "Table 1 factors; substitutes and synthetic motions to the design spectrum at T1"),
        a("seismic_dt", f"{cfg.seismic_dt:g}", "s", "ASSUMED", steps),
        a("wind_dt", f"{cfg.wind_dt:g}", "s", "ASSUMED", steps),
        a("blast_dt", f"{cfg.blast_dt:g}", "s", "ASSUMED", steps),
        a("record_duration", "whole record" if cfg.record_duration is None else f"{cfg.record_duration:g}",
          "" if cfg.record_duration is None else "s", "ASSUMED", "StudyConfig"),
        a("synthetic_duration", f"{cfg.synthetic_duration:g}", "s", "ASSUMED", "StudyConfig"),
        a("synthetic_seed", str(cfg.synthetic_seed), "", "ASSUMED", "StudyConfig"),
        a("wind_duration", f"{cfg.wind_duration:g}", "s", "ASSUMED", "StudyConfig (criterion refers to 1 h)"),
        a("wind_seed", str(cfg.wind_seed), "", "ASSUMED", "StudyConfig"),
        a("wind_field_dt", f"{cfg.wind_field_dt:g}", "s", "ASSUMED", "vfcc.hazards.excitations"),
        a("gust_speed V_0", f"{site.gust_speed:g}", "m/s", "PAPER", "§5.2.1"),
        a("reference_height", f"{site.reference_height:g}", "m", "PAPER", "§5.2.1"),
        a("roughness_length z*", f"{site.roughness_length:g}", "m", "PAPER", "§5.2.1"),
        a("reference_roughness z*0", f"{site.reference_roughness:g}", "m", "ASSUMED", "vfcc.hazards.wind.WindSite"),
        a("shear_velocity_ratio v*/v*0", f"{site.shear_velocity_ratio:g}", "-", "PAPER", "§5.2.1"),
        a("gust_to_mean V_3s/V", f"{site.gust_to_mean:g}", "-", "ASSUMED", "vfcc.hazards.wind.WindSite (REFERENCE §5)"),
        a("air_density", f"{site.air_density:g}", "kg/m3", "PAPER", "§5.2.1"),
        a("coherence_decay C_z", f"{site.coherence_decay:g}", "-", "ASSUMED", "vfcc.hazards.wind.WindSite"),
        a("wind spectrum and coherence", "Kaimal + Davenport", "", "ASSUMED",
          "stand-ins for Li et al. (2011); vfcc.hazards.wind"),
        a("blast scenario", cfg.blast if isinstance(cfg.blast, str) else cfg.blast.name, "", "RECONSTRUCTED",
          "p̂ ≈ 98.6 kPa, t_p ≈ 15 ms at the ground nodes (REFERENCE §7)"),
        a("blast_duration", f"{cfg.blast_duration:g}", "s", "ASSUMED", "StudyConfig"),
        a("UN bearing connector stiffness", f"{opts.bearing_stiffness / 1e6:g}", "kN/mm", "RECONSTRUCTED",
          "REFERENCE I-7"),
        a("UN tie-back connector stiffness", f"{opts.tieback_stiffness / 1e6:g}", "kN/mm", "RECONSTRUCTED",
          "REFERENCE I-7"),
        a("UN connector split", opts.conventional_split, "", "ASSUMED", "vfcc.structure.cladding.Connection"),
        a("bumper unloading", opts.bumper_unloading if opts.bumper else "no bumpers", "", "ASSUMED",
          "vfcc.devices.bumper (eq. 2)"),
        a("bumper restitution c_r0", f"{opts.bumper_restitution:g}", "-", "ASSUMED", "vfcc.devices.bumper"),
        a("bumper sides", opts.bumper_sides, "", "ASSUMED", "vfcc.control.cases.CaseOptions"),
        a("bumper yield stiffness k_r,y", "10 × tangent at 0.8 l_r", "", "ASSUMED", "vfcc.devices.bumper"),
        a("LQR weight scales R_x, R_f", f"{opts.lqr_state_weight_scale:g}, {opts.lqr_input_weight_scale:g}", "-",
          "PAPER", "§5.3 (1 = as printed)"),
        a("panel mass model", opts.panel_mass, "", "ASSUMED", "vfcc.structure.model"),
        a("cladding areal mass", "344.4", "kg/m2", "RECONSTRUCTED", "vfcc.structure.cladding (paper panels)"),
        a("inherent connection damping c_c0", "0", "N s/m", "ASSUMED", "vfcc.structure.cladding"),
        a("story stiffness profiles", "match T1..T3 and m_se", "", "RECONSTRUCTED", "REFERENCE §1"),
        a("LuGre σ0", "F_cp / 1 mm", "N/m", "ASSUMED", "vfcc.devices.lugre"),
        a("LuGre σ1", "2 · 0.1 · sqrt(σ0 m_b)", "N s/m", "ASSUMED", "vfcc.devices.lugre"),
        a("LuGre F_s/F_c", "1.3", "-", "ASSUMED", "vfcc.devices.lugre"),
        a("LuGre Stribeck velocity v_s", "5", "mm/s", "ASSUMED", "vfcc.devices.lugre"),
        a("history_dt (saved histories: earthquakes, blast)", f"{cfg.history_dt:g}", "s", "ASSUMED",
          "vfcc.project.DEFAULT_HISTORY_DTS (peaks from every integration step)"),
        a("wind_history_dt (saved histories: wind)", f"{cfg.wind_history_dt:g}", "s", "ASSUMED",
          "vfcc.project.DEFAULT_HISTORY_DTS (no load content above 5 Hz; peaks from every integration step)"),
    ]  # fmt: skip
    if opts.lugre_options:
        items.append(a("LuGre options", str(opts.lugre_options), "", "ASSUMED", "CaseOptions.lugre_options"))
    return items


_COMPARABLE_SOURCES = ("record", "wind", "blast")


def study_verdict(result: StudyResult, records: Sequence[RecordFile], *, tolerance: float = 0.25) -> Verdict:
    """The verdict of the study: Tables 3–4 cells within ``tolerance`` of the paper, and the rest."""
    comparable: list[float] = []
    other = 0
    for df in tables34(result).values():
        for _, row in df.iterrows():
            for _, label, _ in QUANTITIES:
                rel = row[f"{label} rel_diff"]
                if not (isinstance(rel, float) and np.isfinite(rel)):
                    continue
                if row["source"] in _COMPARABLE_SOURCES:
                    comparable.append(rel)
                else:
                    other += 1
    within, total = count_within(comparable, tolerance)
    substituted = tuple(
        SubstitutedRow(f"{r.building} {r.hazard}", r.source, r.note)
        for r in result.runs if r.source in ("substitute", "synthetic")
    )  # fmt: skip
    fnd = findings(result)
    notes = []
    if result.config.record_dir is None:
        notes.append("No record folder was given: EQ1–EQ6 are seeded synthetic motions. Point --records at a "
                     "folder of PEER AT2 files to use the paper's records.")  # fmt: skip
    return Verdict(
        within=within,
        comparable=total,
        tolerance=tolerance,
        not_comparable=other,
        substituted=substituted,
        records=tuple(records),
        failed_runs=sum(len(r.errors) for r in result.runs),
        findings_holding=int(fnd["holds"].sum()) if not fnd.empty else 0,
        findings_total=len(fnd),
        what="comparable cells of Tables 3–4",
        notes=tuple(notes),
    )


def study_records(result: StudyResult) -> list[RecordFile]:
    """The record files the study read, with their SHA-256 (names relative to the record folder)."""
    return suite_records(result.suites, result.config.record_dir)


def sensitivity_table(result: StudyResult) -> pd.DataFrame:
    """The sensitivity rows with drift in %, acceleration in g and cladding displacement in m."""
    df = pd.DataFrame(result.sensitivity)
    if df.empty:
        return df
    for q, label, scale in (("drift", "drift_max [%]", 100.0), ("accel", "accel_max [g]", 1.0 / G),
                            ("cladding", "l_c,max [m]", 1.0)):  # fmt: skip
        for which in ("default", "alternative"):
            df[f"{label} {which}"] = df.pop(f"{q}_{which}").astype(float) * scale
        df[f"{label} change"] = df[f"{label} alternative"] / df[f"{label} default"] - 1.0
    return df


# ------------------------------------------------------------------ figures
_STYLES = {"UN": ("k", "-", "o"), "ON": ("tab:blue", "--", "s"), "LQR": ("tab:red", "-.", "^")}


def profile_figure(result: StudyResult, building: str, *, seismic: str = "EQ6") -> Figure:
    """Figures 8/9: peak profiles — (a) acceleration under wind, (b) drift under EQ6, (c) acceleration
    under blast — for UN, ON and LQR, with the paper's peaks (Tables 3–4) as dotted vertical lines."""
    fig = Figure(figsize=(11.0, 4.6), layout="constrained")
    axes = fig.subplots(1, 3, sharey=True)
    panels = (("Wind", "accel", "peak absolute acceleration [g]", 1.0 / G, "floor"),
              (seismic, "drift", "peak interstory drift ratio [%]", 100.0, "story"),
              ("Blast", "accel", "peak absolute acceleration [g]", 1.0 / G, "floor"))  # fmt: skip
    number = 3 if building == "sac9" else 4
    handles: dict[str, Artist] = {}
    for i, (ax, (hazard, key, xlabel, scale, level)) in enumerate(zip(axes, panels, strict=True)):
        try:
            run = result.run(building, hazard)
        except KeyError:
            ax.set_visible(False)
            continue
        for case, prof in run.profiles.items():
            values = prof[key] * scale
            color, ls, marker = _STYLES[case]
            (line,) = ax.plot(values, np.arange(1, values.size + 1), color=color, ls=ls, marker=marker, ms=3.5)
            handles[case] = line
            ref = paper_response(building, hazard, case, key)
            if ref is not None:
                ref_line = ax.axvline(ref, color=color, ls=":", lw=1.2)
                handles[f"{case}: paper peak (Table {number})"] = ref_line
        ax.set_title(f"({'abc'[i]}) {hazard} ({run.source})", fontsize=10)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(f"{level} number")
        ax.set_xlim(left=0.0)
        integer_ticks(ax)
        ax.grid(True, alpha=0.3)
    fig.legend(list(handles.values()), list(handles.keys()), loc="outside lower center", ncol=3, fontsize=8,
               frameon=False)  # fmt: skip
    fig.suptitle(f"{building}: peak response profiles (paper Figure {8 if building == 'sac9' else 9})")
    return fig


def write_report(
    result: StudyResult,
    out_dir: Path,
    *,
    figure_formats: Sequence[str] = ("png",),
    provenance: Provenance | None = None,
    control: ControlComparison | None = None,
    figure_processes: int = FIGURE_PROCESSES,
    renderer: FigureRenderer | ReportFigures | None = None,
) -> Path:
    """Write every output of the study into ``out_dir``; returns the HTML report's path.

    Parameters
    ----------
    result:
        The study (:func:`vfcc.study.runner.run_study`).
    out_dir:
        Folder for ``report.html``, ``tables/``, ``figures/`` and ``histories/`` (created).
    figure_formats:
        ``"png"`` (always, 300 dpi) plus ``"pdf"`` and/or ``"svg"``.
    provenance:
        Command line and timestamp of the run (default: the running process, now).
    control:
        A :func:`vfcc.study.control_comparison.run_control_comparison` result, reported in its own
        section (control laws beyond the paper); None: no such section.
    figure_processes:
        Helper processes that draw the figures while this one writes the tables (0: draw them here;
        :data:`vfcc.report.render.FIGURE_PROCESSES` by default). The files are the same either way.
    renderer:
        A :class:`~vfcc.report.render.FigureRenderer` entered before (e.g. before the study, so that its
        helpers start beside it), for ``figure_formats`` at :data:`vfcc.report.render.FIGURE_DPI` and
        with no figures yet, or a :class:`ReportFigures` of it that drew figures beside the study
        (``run_study(on_partial=figures.update)``); it draws the figures instead of ``figure_processes``
        new helpers. The caller leaves the renderer's context (after this returns or raises).
    """
    formats = check_formats(figure_formats)
    processes = check_processes(figure_processes)
    figures = _report_figures(renderer, formats, result)
    out = Path(out_dir)
    tables_dir, figures_dir, hist_dir = out / "tables", out / "figures", out / "histories"
    for d in (tables_dir, figures_dir, hist_dir):
        d.mkdir(parents=True, exist_ok=True)
    cfg = result.config
    records = study_records(result)
    prov = provenance or Provenance.current(records=records)
    prov = replace(prov, records=tuple(records)) if not prov.records else prov
    rep = HtmlReport(title="vfcc — multi-hazard VFCC study (reproduction of the paper's Tables 1–5)")
    add_verdict(rep, study_verdict(result, records))
    add_provenance(rep, prov)
    _summary(rep, result)
    add_assumptions(rep, study_assumptions(cfg))
    rep.heading("Errata of the paper that matter here")
    rep.bullets(list(ERRATA))
    with (ThreadPoolExecutor(max_workers=1) as background,  # netCDF compression beside the figures
          contextlib.nullcontext(figures.renderer) if figures is not None
          else FigureRenderer(processes, formats, FIGURE_DPI) as started):  # the figures in helper processes
        figures = figures or ReportFigures(started)
        figures.used = True
        histories = background.submit(_histories, result, hist_dir, prov) if cfg.save_histories else None
        figures.update(result, final=True)  # each one drawn by a helper as soon as it is built
        written = _tables(rep, result, tables_dir, control)
        rep.heading("Figures")
        rep.paragraph("Units: acceleration in g, drift ratio in %, displacement in m, force in kN, period and time "
                      "in s.")  # fmt: skip
        drawn = dict(figures.renderer.results(draw_here=True))  # (this process draws too once it waits)
        for spec in _figure_specs(result):  # in report order (the early figures were submitted first)
            write_figure_files(drawn[spec.stem], figures_dir / spec.stem)
            rep.figure(drawn[spec.stem]["png"], figures.captions[spec.stem])
        if histories is not None:
            written += histories.result()
    rep.heading("Files")
    for label, path in written:
        if label != "history":
            rep.link(os.path.relpath(path, out), f"{label}: {path.name}")
    if cfg.save_histories:
        rep.link("histories/", f"time histories (CF-1.8 netCDF, sampled every {cfg.history_dt:g} s, wind "
                               f"{cfg.wind_history_dt:g} s; peaks from every step): histories/")
    return rep.write(out / "report.html")


def _report_figures(
    renderer: FigureRenderer | ReportFigures | None, formats: tuple[str, ...], result: StudyResult
) -> ReportFigures | None:
    """``write_report``'s ``renderer`` as :class:`ReportFigures` (None: none given), else InvalidInputError."""
    if renderer is None:
        return None
    figures = renderer if isinstance(renderer, ReportFigures) else None
    r = renderer.renderer if isinstance(renderer, ReportFigures) else renderer
    if r.formats != formats or r.dpi != FIGURE_DPI or (figures is None and r.submitted):
        have = f"formats {r.formats}, dpi {r.dpi}, {r.submitted} figures submitted"
        raise InvalidInputError("renderer", have, f"a FigureRenderer for formats {formats} at {FIGURE_DPI} dpi, "
                                                  "no figures submitted, or its ReportFigures")  # fmt: skip
    if figures is None:
        return ReportFigures(r)
    figures.check(result)
    return figures


def _summary(rep: HtmlReport, result: StudyResult) -> None:
    cfg = result.config
    rep.heading("Summary")
    folder = Path(cfg.record_dir).name if cfg.record_dir is not None else "none (synthetic motions)"
    rep.paragraph(
        f"Buildings {', '.join(cfg.buildings)}; hazards {', '.join(cfg.hazards)}; connection parameters "
        f"'{cfg.parameters}'; record scaling '{cfg.scaling}'; record folder: {folder}."
    )
    rep.paragraph(
        f"Total runtime of the simulations: {result.runtime:.1f} s on {platform.machine()} with "
        f"{os.cpu_count()} CPUs (Python {platform.python_version()})."
    )
    rep.bullets(sorted({f"{r.building} {r.hazard}: {r.source}" for r in result.runs if r.hazard.startswith("EQ")}))
    failures = [(r.building, r.hazard, c, why) for r in result.runs for c, why in r.errors.items()]
    if failures:
        rep.paragraph(f"{len(failures)} simulation(s) failed; their cells are empty (NaN):", note=True)
        rep.bullets([f"{b} {h} {c}: {why}" for b, h, c, why in failures])


def _tables(
    rep: HtmlReport, result: StudyResult, tables_dir: Path, control: ControlComparison | None = None
) -> list[tuple[str, Path]]:
    written: list[tuple[str, Path]] = []
    if result.suites:
        t1 = table1(result)
        written += [("Table 1", p) for p in write_table(t1, tables_dir, "table1_records", title="Table 1: records")]
        rep.heading("Table 1: ground motions")
        rep.table(t1, caption="Scale factors used beside the paper's Table 1", percent_columns=("rel_diff",))
    t2 = table2(result)
    written += [("Table 2", p) for p in write_table(t2, tables_dir, "table2_connection", title="Table 2",
                                                    percent_columns=("design rel_diff",))]  # fmt: skip
    rep.heading("Table 2: connection parameters (used, designed, paper)")
    rep.table(t2, percent_columns=("design rel_diff",))
    for building, df in tables34(result).items():
        number = 3 if building == "sac9" else 4
        pct = [c for c in df.columns if c.endswith("rel_diff")]
        written += [(f"Table {number}", p) for p in write_table(df, tables_dir, f"table{number}_{building}",
                                                                percent_columns=pct,
                                                                title=f"Table {number}: {building}")]  # fmt: skip
        rep.heading(f"Table {number}: peak responses, {building}")
        rep.table(df, caption="vfcc | paper | relative difference (vfcc/paper − 1) in %", percent_columns=pct)
    dev = deviations(result)
    if not dev.empty:
        written += [("Deviations", p) for p in write_table(dev, tables_dir, "deviations",
                                                           title="Cells more than 25 % from the paper")]  # fmt: skip
    add_deviations(rep, dev)
    t5 = table5(result)
    written += [("Table 5", p) for p in write_table(t5, tables_dir, "table5_indices", percent_columns=(),
                                                    title="Table 5: J1, J2")]  # fmt: skip
    rep.heading("Table 5: performance indices J1, J2 [%]")
    rep.table(t5)
    fnd = findings(result)
    if not fnd.empty:
        written += [("Findings", p) for p in write_table(fnd, tables_dir, "findings", percent_columns=())]
        add_findings(rep, fnd)
    sens = sensitivity_table(result)
    if not sens.empty:
        pct = [c for c in sens.columns if c.endswith("change")]
        written += [("Sensitivity", p) for p in write_table(sens, tables_dir, "sensitivity", percent_columns=pct)]
        rep.heading("Sensitivity to modelling choices the paper does not state")
        rep.paragraph(
            "Blast drift and UN blast acceleration depend on the bumper's unloading damping and on how the "
            "conventional connector stiffness is split over the nodes; wind responses depend on the "
            "gust-to-mean conversion of the design speed and on the simulated duration (the comfort "
            "criterion refers to 1 h). Each row re-runs one case with the alternative choice."
        )
        rep.table(sens, percent_columns=pct)
    written += fidelity_section(rep, result.fidelity, tables_dir)
    if control is not None:
        written += [("Control laws", p) for p in control_section(rep, control, tables_dir)]
    return written


def _histories(result: StudyResult, hist_dir: Path, prov: Provenance) -> list[tuple[str, Path]]:
    """Write the histories the runs hold in memory; list those their workers wrote already."""
    written = []
    for run in result.runs:
        files = {**run.history_files, **write_run_histories(run, hist_dir, prov)}
        written += [("history", path) for path in files.values()]
    return written


@dataclass(frozen=True, eq=False)
class _FigureSpec:
    """One figure of the report: file stem, caption, the objects it is drawn from and how to build it."""

    stem: str
    caption: str
    data: tuple[object, ...]  # the result's objects the figure shows (compared by identity)
    build: Callable[[], Figure]


def _figure_specs(result: StudyResult, *, final: bool = True) -> Iterator[_FigureSpec]:
    """The report's figures, in report order, whose data ``result`` holds.

    ``final=False``: ``result`` is a partial result (:func:`vfcc.study.runner.run_study`'s ``on_partial``):
    the figures of designs not done yet and the profile figures of buildings whose runs are not all done
    (a partial result holds a building's runs once they are all done) are left out.
    """
    from vfcc.design.figures import design_figure
    from vfcc.devices.figures import figure_2
    from vfcc.devices.lugre import LuGreParameters
    from vfcc.hazards.figures import plot_scaled_spectra

    cfg = result.config
    if result.connections:
        first = next(iter(result.connections.values()))
        m_b = get_preset(cfg.buildings[0]).paper.m_b
        lugre = partial(LuGreParameters.from_capacity, capacity=first.capacity, mass=m_b)
        yield _FigureSpec("figure2_lugre_loops", "Figure 2: LuGre VFCC loops (13 mm, 0.05 Hz)", (cfg, first),
                          lambda: figure_2(parameters=lugre()))  # fmt: skip
    for building, suite in result.suites.items():
        title = f"{building}: scaled spectra (T1 = {suite.period:.2f} s)"
        yield _FigureSpec(f"figure5_spectra_{building}", f"Figure 5: scaled 5 % spectra of the motions used, "
                          f"{building}", (cfg, suite), partial(plot_scaled_spectra, suite, title=title))  # fmt: skip
    for building in cfg.buildings:
        design = result.designs.get(building)
        if design is None:
            continue  # not done yet, or not run (StudyConfig.run_design=False)
        number = 6 if building == "sac9" else 7
        yield _FigureSpec(f"figure{number}_design_{building}",
                          f"Figure {number}: predicted peak responses against f, {building}", (cfg, design),
                          partial(design_figure, design, paper=get_preset(building).paper))  # type: ignore[arg-type]  # fmt: skip
    for building in cfg.buildings:
        number = 8 if building == "sac9" else 9
        runs = tuple(r for r in result.runs if r.building == building)
        if not final and not runs:
            continue  # its simulations are not all done yet
        yield _FigureSpec(f"figure{number}_profiles_{building}", f"Figure {number}: peak response profiles, "
                          f"{building}", (cfg, *runs), partial(profile_figure, result, building))  # fmt: skip


def _same(a: tuple[object, ...], b: tuple[object, ...]) -> bool:
    """The same objects, in the same order."""
    return len(a) == len(b) and all(x is y for x, y in zip(a, b, strict=True))


@contextlib.contextmanager
def study_figures(
    figure_formats: Sequence[str] = ("png",), processes: int = STUDY_FIGURE_PROCESSES
) -> Iterator[ReportFigures]:
    """A :class:`ReportFigures` on ``processes`` helper processes started now, e.g. before the study::

        with study_figures(formats) as figures:
            result = run_study(config, on_partial=figures.update)
            write_report(result, out, figure_formats=formats, renderer=figures)

    Leaving the context stops the helpers (at once on an error or Ctrl-C, dropping what is not drawn).

    Parameters
    ----------
    figure_formats:
        As :func:`write_report`'s.
    processes:
        Helper processes, 0 … :data:`vfcc.report.render.MAX_FIGURE_PROCESSES` (0: the figures are drawn
        in this process as they are submitted, i.e. in the study's threads).
    """
    formats = check_formats(figure_formats)
    with FigureRenderer(check_processes(processes, field="processes"), formats, FIGURE_DPI) as renderer:
        yield ReportFigures(renderer)


class ReportFigures:
    """The report's figures, each submitted to a renderer as soon as the study holds its data.

    Give :meth:`update` to :func:`vfcc.study.runner.run_study` as ``on_partial`` (the figures of the
    connection, the suites and the designs are then drawn beside the study), then this object to
    :func:`write_report` as ``renderer``: it builds and submits the remaining figures and checks that the
    early ones show the final result's data. A figure that fails to build early is left to
    :func:`write_report` (which raises its error there); a figure that fails to draw is an error there.

    Parameters
    ----------
    renderer:
        An entered :class:`~vfcc.report.render.FigureRenderer` with no figures yet, for the report's
        formats at :data:`vfcc.report.render.FIGURE_DPI`.
    """

    def __init__(self, renderer: FigureRenderer) -> None:
        if renderer.submitted:
            raise InvalidInputError("renderer", f"{renderer.submitted} figures submitted", "no figures submitted")
        self.renderer = renderer
        self.data: dict[str, tuple[object, ...]] = {}  # stem -> the objects its submitted figure shows
        self.captions: dict[str, str] = {}
        self.used = False  # by write_report
        self._lock = threading.Lock()

    def update(self, result: StudyResult, *, final: bool = False) -> None:
        """Build and submit each figure whose data ``result`` holds and that is not submitted yet.

        ``final=False``: a partial result (errors building a figure are left to :func:`write_report`);
        True: the study's result (every figure; errors are raised). Raises
        :class:`~vfcc.errors.HelperProcessError` when a helper of the renderer has stopped (what it raises
        in ``on_partial`` stops the study, which would otherwise end without its figures).
        """
        with self._lock:
            self.renderer.check_helpers()
            for spec in _figure_specs(result, final=final):
                if spec.stem in self.data:
                    continue
                try:
                    fig = spec.build()
                except Exception:
                    if final:
                        raise
                    continue
                self.renderer.submit(spec.stem, fig)
                self.data[spec.stem], self.captions[spec.stem] = spec.data, spec.caption

    def check(self, result: StudyResult) -> None:
        """InvalidInputError unless each submitted figure shows ``result``'s data and this object is unused."""
        stale = [s.stem for s in _figure_specs(result) if s.stem in self.data and not _same(s.data, self.data[s.stem])]
        if self.used or stale or self.renderer.submitted != len(self.data):
            have = "used by a report already" if self.used else f"figures {stale or 'of unknown data'} of other data"
            raise InvalidInputError("renderer", have, "ReportFigures updated with this result's partial results "
                                                      "(run_study(on_partial=...)), unused")  # fmt: skip
