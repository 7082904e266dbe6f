"""The report of one project run (``vfcc run``), built from the same blocks as the paper study's report.

``report.html`` opens with the verdict box (how many objective checks pass, the failing ones with their
margins, hazards loaded with substituted or synthetic motions and why, the records with their SHA-256),
then the provenance (command, time, vfcc version, the paper whose procedure is implemented), the
objectives table, the connection, the peak responses, the assumptions table (value, unit, source:
PROJECT / PAPER / RECONSTRUCTED / ASSUMED, where documented), figures and the files written.
Ratios are in %, accelerations in g, lengths in m everywhere; no absolute path appears in any output.

``out_dir`` receives ``report.html`` (self-contained), ``tables/`` (CSV + Markdown: verification,
design, peaks, assumptions), ``figures/`` (300-dpi PNG, plus PDF/SVG on request: peak profiles per
hazard, the design's f sweep) and ``histories/`` (CF-1.8 netCDF per hazard and case through
:func:`vfcc.report.netcdf.write_history`).
"""

from __future__ import annotations

import html
import math
import os
import platform
import re
from collections.abc import Mapping, Sequence
from dataclasses import replace
from pathlib import Path

import pandas as pd
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from vfcc import G
from vfcc.metrics import reduction_index
from vfcc.report.figures import check_formats, integer_ticks, save_figure
from vfcc.report.html import HtmlReport
from vfcc.report.netcdf import write_history
from vfcc.report.provenance import Provenance, RecordFile, shorten_paths
from vfcc.report.sections import (
    SubstitutedRow,
    Verdict,
    add_assumptions,
    add_provenance,
    add_verdict,
    assumptions_frame,
)
from vfcc.report.tables import write_table

from .pipeline import HazardOutcome, ProjectResult
from .project_assumptions import project_assumptions

_PERCENT = 100.0


def design_table(result: ProjectResult) -> pd.DataFrame:
    """The designed (or given) connection: f, ξ_c, k_ce, F_cp, l_c, l_cr, l_r, k_r."""
    d, c = result.design, result.connection
    rows = [
        ("tuning ratio f", d.f, "-", "eq. 28"),
        ("damping ratio xi_c", _PERCENT * d.xi_c, "%", "eq. 29"),
        ("k_ce (simulated)", c.k_ce, "N/m", "eq. 28: mu f^2 k_se"),
        ("F_cp per connection (simulated)", c.capacity, "N", "eq. 30 / 2 (erratum I-4)"),
        ("l_c structure-cladding spacing", c.spacing, "m", "objective / design option 1"),
        ("l_cr cladding-rubber gap", c.gap, "m", ""),
        ("l_r rubber thickness", c.thickness, "m", "bumper sizing"),
        ("k_r bumper stiffness", c.bumper_stiffness, "N/m^2.65", "eq. 3 (erratum I-6)"),
        ("mass ratio mu", _PERCENT * d.mass_ratio, "%", "m_ce / m_se"),
    ]
    return pd.DataFrame(rows, columns=["parameter", "value", "unit", "source"])


def peaks_table(result: ProjectResult) -> pd.DataFrame:
    """Peak responses of every hazard and case (drift [%], acceleration [g], l_c,max and x_r [m]), J1/J2 [%]."""
    rows = []
    for out in result.outcomes:
        un = out.results.get("un")
        for case, r in out.results.items():
            j1 = j2 = math.nan
            if un is not None and un.ok and r.ok and case != "un":
                j1 = _PERCENT * float(reduction_index(r.peaks["drift_max"], un.peaks["drift_max"]))
                j2 = _PERCENT * float(reduction_index(r.peaks["accel_max"], un.peaks["accel_max"]))
            rows.append({
                "hazard": out.name, "case": case.upper(), "drift_max [%]": _PERCENT * r.peaks["drift_max"],
                "accel_max [g]": r.peaks["accel_max"] / G, "l_c,max [m]": r.peaks["cladding_max"],
                "x_r,max [m]": r.peaks["indentation_max"], "J1 [%]": j1, "J2 [%]": j2,
                "error": shorten_paths(r.error),
            })  # fmt: skip
    df = pd.DataFrame(rows)
    return df.drop(columns="error") if not df.empty and not df["error"].astype(bool).any() else df


def profile_figure(out: HazardOutcome) -> Figure:
    """Peak drift per story [%] and peak absolute acceleration per floor [g] of every case."""
    fig = Figure(figsize=(8.0, 3.8), layout="constrained")
    FigureCanvasAgg(fig)
    ax_d, ax_a = fig.subplots(1, 2, sharey=True)
    for case, r in out.results.items():
        if not r.ok:
            continue
        levels = range(1, len(r.profiles["drift"]) + 1)
        ax_d.plot(_PERCENT * r.profiles["drift"], levels, marker="o", ms=3, label=case.upper())
        ax_a.plot(r.profiles["accel"] / G, levels, marker="o", ms=3, label=case.upper())
    ax_d.set_xlabel("peak interstory drift ratio [%]")
    ax_a.set_xlabel("peak absolute floor acceleration [g]")
    ax_d.set_ylabel("story (drift) / floor (acceleration)")
    for ax in (ax_d, ax_a):
        integer_ticks(ax)
        ax.xaxis.set_major_locator(MaxNLocator(nbins=4))
        ax.grid(True, alpha=0.3)
    fig.legend(*ax_d.get_legend_handles_labels(), loc="outside lower center", ncol=4, frameon=False)
    fig.suptitle(f"{out.name}: peak response profiles")
    return fig


# ------------------------------------------------------------------------------------ the verdict
def _row_text(row: pd.Series) -> str:
    """``seismic drift under EQ1: margin 12.3 %`` (a design check: ``design check f_range (f rule): …``)."""
    margin = f"margin {_PERCENT * float(row['margin']):.1f} %"
    if row["hazard"] == "design":
        note = row.get("note")
        why = f" ({note})" if isinstance(note, str) and note else ""
        return f"design check {str(row['objective']).removeprefix('design: ')}{why}: {margin}"
    failing = [c.removeprefix("pass ") for c in row.index if c.startswith("pass ") and row[c] is False]
    cases = f" ({', '.join(failing)} fail)" if failing else ""
    return f"{row['objective']} under {row['hazard']}{cases}: {margin}"


def hazard_text(out: HazardOutcome) -> str:
    """How a hazard was loaded, without repeating its name (``seeded synthetic motion … × 1 (factor scaling)``)."""
    note = shorten_paths(out.note)
    note = note[len(out.name):].strip() if note.startswith(out.name) else note
    syn = getattr(out.hazard, "synthetic", None)
    if syn is not None:
        motion = f"spectrum-compatible synthetic motion of the design spectrum (seed {syn.seed}, {syn.duration:g} s)"
        return f"{motion}, {note}" if note else motion
    return note


def verdict(result: ProjectResult) -> tuple[str, list[str]]:
    """One sentence and the failing rows of the verification table (the CLI's summary)."""
    v = result.verification
    failing = v[~v["passed"].astype(bool)]
    word = "MEETS" if failing.empty else "DOES NOT MEET"
    sentence = f"The design {word} its objectives: {len(v) - len(failing)} of {len(v)} checks pass."
    return sentence, [_row_text(r) for _, r in failing.iterrows()]


def project_records(result: ProjectResult) -> list[RecordFile]:
    """Record files the run read, with their SHA-256 (names relative to the project file's folder)."""
    base = Path(result.project.source).parent if result.project.source else None
    seen: dict[str, RecordFile] = {}
    for out in result.outcomes:
        path = _record_path(out)
        if path is not None and path not in seen:
            seen[path] = RecordFile.of(path, root=base)
    return sorted(seen.values(), key=lambda r: r.name)


def _record_path(out: HazardOutcome) -> str | None:
    h = out.hazard
    path = getattr(h, "record", None) or getattr(getattr(h, "motion", None), "path", None)
    return str(path) if path is not None and Path(path).is_file() else None


def project_verdict(result: ProjectResult, records: Sequence[RecordFile]) -> Verdict:
    """The verdict of a project: objective checks that pass, the failing ones with their margins."""
    v = result.verification
    passed = v["passed"].astype(bool) if len(v) else pd.Series(dtype=bool)
    notes = [f"Fails: {_row_text(r)}." for _, r in v[~passed].iterrows()]
    held = v[passed & v["margin"].notna()]
    if len(held):
        tight = held.loc[held["margin"].idxmin()]
        notes.append(f"Smallest margin of a passing check: {_row_text(tight)}.")
    notes.append(_connection_note(result))
    substituted = tuple(SubstitutedRow(o.name, o.source, hazard_text(o))
                        for o in result.outcomes if o.source in ("substitute", "synthetic"))  # fmt: skip
    failed = sum(1 for o in result.outcomes for r in o.results.values() if not r.ok)
    return Verdict(within=int(passed.sum()), comparable=len(v), substituted=substituted, records=tuple(records),
                   failed_runs=failed, what="objective checks", comparison="objectives", notes=tuple(notes),
                   substituted_title="Hazards loaded with a substituted or synthetic motion:")  # fmt: skip


def _connection_note(result: ProjectResult) -> str:
    src = result.project.connection_source
    how = {"design": "designed by the motion-based procedure (paper §4)", "given": "as given in the project file",
           "paper": "the paper's Table 2"}[src]  # fmt: skip
    c = result.connection
    return (f"Connection {how}: f = {result.design.f:.2f}, F_cp = {c.capacity / 1e3:.1f} kN per connection, "
            f"l_c = {c.spacing:.3f} m.")  # fmt: skip


# -------------------------------------------------------------------------------------- the tables
def verification_view(v: pd.DataFrame) -> pd.DataFrame:
    """The verification table as shown: drift ratios in %, accelerations in g, the margin in %."""
    view = v.copy()
    pct = (view["unit"] == "-") & view["objective"].astype(str).str.contains("drift")
    accel = view["unit"] == "m/s2"
    for col in [c for c in view.columns if c.startswith("sim ") or c in ("predicted", "allowable")]:
        view[col] = view[col].astype(float)
        view.loc[pct, col] = view.loc[pct, col] * _PERCENT
        view.loc[accel, col] = view.loc[accel, col] / G
    view.loc[pct, "unit"] = "%"
    view.loc[accel, "unit"] = "g"
    view["margin [%]"] = view.pop("margin") * _PERCENT
    if "note" in view:
        view["note"] = view["note"].fillna("").astype(str).map(shorten_paths)
    return view


def _write_histories(result: ProjectResult, hist_dir: Path, prov: Provenance) -> list[Path]:
    written = []
    for out in result.outcomes:
        path = _record_path(out)
        run_prov = replace(
            prov, records=tuple(r for r in prov.records if path is not None and Path(path).name in r.name),
            extra={**prov.extra, "hazard": out.name, "case source": out.source or out.kind,
                   "hazard scale factor [-]": "" if out.scale_factor is None else f"{out.scale_factor:g}"},
        )  # fmt: skip
        safe = slug(out.name)
        for case, r in out.results.items():
            if r.history is None:
                continue
            target = hist_dir / f"{safe}_{case}.nc"
            written.append(write_history(r.history, target, provenance=run_prov,
                                         attrs={"case": case, "note": shorten_paths(out.note)}))  # fmt: skip
    return written


def _sections(rep: HtmlReport, result: ProjectResult, tables_dir: Path) -> list[Path]:
    written: list[Path] = []
    rep.heading("Objectives: prediction vs simulation")
    rep.paragraph(
        "Each objective under each hazard: the analytical prediction of the design route (paper §3–4), the "
        "simulated peak of every control case, the allowable, pass/fail and the margin (allowable − value)/"
        "allowable of the designed cases (UN, conventional connectors, is the reference). Drift ratios in %, "
        "accelerations in g, lengths in m."
    )
    rep.table(verification_view(result.verification), highlight="passed")
    written += write_table(verification_view(result.verification), tables_dir, "verification",
                           title="Objectives: prediction vs simulation")  # fmt: skip
    rep.heading("Connection")
    design = design_table(result)
    rep.table(design)
    written += write_table(design, tables_dir, "design", title="Connection parameters")
    if result.design.notes:
        rep.bullets([shorten_paths(n) for n in result.design.notes])
    rep.heading("Peak responses")
    peaks = peaks_table(result)
    rep.table(peaks)
    written += write_table(peaks, tables_dir, "peaks", title="Peak responses and J1/J2")
    rep.bullets([f"{o.name} ({o.source or o.kind}): {hazard_text(o)}" for o in result.outcomes])
    items = project_assumptions(result)
    add_assumptions(rep, items)
    written += write_table(assumptions_frame(items), tables_dir, "assumptions", title="Assumptions used")
    return written


def _figures(rep: HtmlReport, result: ProjectResult, figures_dir: Path, formats: Sequence[str]) -> list[Path]:
    rep.heading("Figures")
    rep.paragraph("Units: drift ratio in %, acceleration in g, tuning ratio f and ξ_c dimensionless.")
    written: list[Path] = []
    for o in result.outcomes:
        paths = save_figure(profile_figure(o), figures_dir / f"profile_{slug(o.name)}", formats)
        rep.figure(paths[0].read_bytes(), f"Peak profiles under {o.name}")
        written += paths
    if len(result.design.sweep.f) > 1:
        from vfcc.design.figures import design_figure

        fig = design_figure(result.design, title=f"{result.project.name}: predicted peaks against f")
        paths = save_figure(fig, figures_dir / "design_sweep", formats)
        rep.figure(paths[0].read_bytes(), "Design route: predicted peaks against the tuning ratio f")
        written += paths
    return written


def write_project_report(
    result: ProjectResult,
    out_dir: Path,
    *,
    figure_formats: Sequence[str] = ("png",),
    provenance: Provenance | None = None,
) -> Path:
    """Write the report, tables, figures and histories of ``result`` into ``out_dir``; returns report.html.

    Parameters
    ----------
    result:
        From :func:`vfcc.study.pipeline.run_project`.
    out_dir:
        Folder for ``report.html``, ``tables/``, ``figures/`` and ``histories/`` (created).
    figure_formats:
        ``"png"`` (always, 300 dpi) plus ``"pdf"`` and/or ``"svg"``.
    provenance:
        Command line and timestamp of the run (default: the running process, now); the record files
        and the project are added.
    """
    formats = check_formats(figure_formats)
    out = Path(out_dir)
    tables_dir, figures_dir, hist_dir = out / "tables", out / "figures", out / "histories"
    for d in (tables_dir, figures_dir, hist_dir):
        d.mkdir(parents=True, exist_ok=True)
    p = result.project
    records = project_records(result)
    prov = provenance or Provenance.current()
    prov = replace(prov, records=tuple(records), extra={"project": p.name, "project file": Path(p.source).name,
                                                         **prov.extra})  # fmt: skip
    rep = HtmlReport(title=f"vfcc — {p.name}: multi-hazard design and verification")
    add_verdict(rep, project_verdict(result, records))
    add_provenance(rep, prov)
    if p.description:
        rep.paragraph(shorten_paths(p.description))
    written = _sections(rep, result, tables_dir)
    written += _figures(rep, result, figures_dir, formats)
    histories = _write_histories(result, hist_dir, prov) if p.numerics.save_histories else []
    _files(rep, out, written, histories, p.numerics.history_dts)
    rep.paragraph(
        f"Simulations and design took {result.runtime:.1f} s on {platform.machine()} with {os.cpu_count()} CPUs "
        f"(Python {platform.python_version()})."
    )
    return rep.write(out / "report.html")


def slug(name: str) -> str:
    """A hazard name as a file-name part: ``"Wind (10-yr)"`` → ``"Wind-10-yr"``."""
    return re.sub(r"[^A-Za-z0-9]+", "-", name).strip("-") or "hazard"


def _files(
    rep: HtmlReport, out: Path, written: list[Path], histories: list[Path], history_dts: Mapping[str, float]
) -> None:
    rep.heading("Files")
    links = [(os.path.relpath(p, out), os.path.relpath(p, out)) for p in written]
    if histories:
        every = ", ".join(f"{kind} {dt:g} s" for kind, dt in history_dts.items())
        links.append(("histories/", f"histories/: {len(histories)} time histories (CF-1.8 netCDF, sampled every "
                                    f"{every}; peaks from every integration step)"))  # fmt: skip
    items = "".join(f'<li><a href="{html.escape(h)}">{html.escape(t)}</a></li>' for h, t in links)
    rep.raw(f"<ul>{items}</ul>")
