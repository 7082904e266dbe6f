"""The assumptions table of a project run: every parameter that shapes the result, with its source.

A value set in the project file is ``PROJECT``; a default is ``PAPER`` (the paper gives it),
``RECONSTRUCTED`` (derived from what the paper gives) or ``ASSUMED`` (the paper does not say; a
documented default). Which keys the file sets comes from :attr:`vfcc.project.Project.explicit`; every
key and default is listed in the project-file reference of the documentation.
"""

from __future__ import annotations

from vfcc import G
from vfcc.report.sections import Assumption, Source

from .pipeline import ProjectResult

_REF = "project-file reference"


def _row(result: ProjectResult, key: str, name: str, value: str, unit: str, default: Source, where: str
         ) -> Assumption:  # fmt: skip
    """One row; ``PROJECT`` when ``key`` (dotted, as in the file) is set in the project file."""
    if key in result.project.explicit:
        return Assumption(name, value, unit, "PROJECT", f"{_REF}: {key}")
    return Assumption(name, value, unit, default, where)


def _objectives(result: ProjectResult) -> list[Assumption]:
    p, d = result.project, result.design
    o = p.objectives
    preset = p.preset is not None
    accel = "eq. 27" if o.wind_accel is None else "given"
    spacing_src: Source = "PAPER" if preset else "ASSUMED"
    spacing_where = "Table 2" if preset else "vfcc.project (user building: 0.45 / 0.30 m)"
    r = _row
    return [
        r(result, "objectives.wind_drift", "wind drift allowable", f"{100 * o.wind_drift:g}", "%", "PAPER",
          "§5.2.2"),
        r(result, "objectives.seismic_drift", "seismic drift allowable", f"{100 * o.seismic_drift:g}", "%",
          "PAPER", "§5.2.2"),
        r(result, "objectives.wind_acceleration", f"wind acceleration allowable ({accel})",
          f"{d.wind_accel_limit / G:.4f}", "g", "PAPER", f"eq. 27, Q = {o.return_period:g} yr (§5.2.2)"),
        r(result, "objectives.bumper_ratio", "blast bumper limit x_r,max / l_r", f"{o.bumper_ratio:g}", "-",
          "PAPER", "§5.2.2"),
        r(result, "objectives.spacing", "structure–cladding spacing l_c", f"{o.l_c:g}", "m", spacing_src,
          spacing_where),
        r(result, "objectives.gap", "cladding–rubber gap l_cr", f"{o.l_cr:g}", "m", spacing_src, spacing_where),
    ]  # fmt: skip


def _building(result: ProjectResult) -> list[Assumption]:
    p = result.project
    s = p.spectrum
    rows = [
        _row(result, "spectrum.sds", "design spectrum S_DS", f"{s.sds:g}", "g", "PAPER", "§5.1.4.3 (ASCE 7-16)"),
        _row(result, "spectrum.sd1", "design spectrum S_D1", f"{s.sd1:g}", "g", "PAPER", "§5.1.4.3 (ASCE 7-16)"),
        _row(result, "spectrum.tl", "long-period transition T_L", f"{s.tl:g}", "s", "ASSUMED", "vfcc.project"),
        _row(result, "connection.conventional_connectors_per_floor", "UN connectors per floor",
             f"{p.connectors_per_floor}", "-", "PAPER" if p.preset is not None else "ASSUMED",
             "REFERENCE I-7" if p.preset is not None else "vfcc.project (user building: 10)"),
        _row(result, "connection.damping", "inherent connection damping c_c0",
             f"{result.connection.connection_damping:g}", "N s/m", "ASSUMED", "vfcc.project"),
    ]  # fmt: skip
    if p.preset is not None:
        rows.insert(0, Assumption("building", p.preset.name, "", "RECONSTRUCTED",
                                  "story stiffness profiles match T1..T3 and m_se (REFERENCE §1)"))  # fmt: skip
    return rows


def _hazards(result: ProjectResult) -> list[Assumption]:
    p = result.project
    rows = []
    for i, w in enumerate(p.winds):
        k, site = f"wind[{i}]", w.site
        rows += [
            _row(result, f"{k}.gust_speed", f"{w.name}: gust speed V_0", f"{site.gust_speed:g}", "m/s", "PAPER",
                 "§5.2.1"),
            _row(result, f"{k}.gust_to_mean", f"{w.name}: gust-to-mean V_3s/V", f"{site.gust_to_mean:g}", "-",
                 "ASSUMED", "vfcc.hazards.wind.WindSite (REFERENCE §5)"),
            _row(result, f"{k}.drag_coefficient", f"{w.name}: drag coefficient C_d", f"{w.drag_coefficient:g}", "-",
                 "PAPER" if p.preset is not None else "ASSUMED", "§5.2.1" if p.preset is not None else "vfcc.project"),
            _row(result, f"{k}.duration", f"{w.name}: simulated duration", f"{w.duration:g}", "s", "ASSUMED",
                 "vfcc.hazards.excitations (the criterion refers to 1 h)"),
        ]  # fmt: skip
    for i, b in enumerate(p.blasts):
        if b.scenario.name.lower().startswith("paper"):
            rows.append(Assumption(f"{b.name}: blast pulse", "p̂ ≈ 98.6 kPa, t_p ≈ 15 ms", "", "RECONSTRUCTED",
                                   f"{_REF}: blast[{i}].preset (REFERENCE §7)"))  # fmt: skip
    return rows


def _numerics(result: ProjectResult) -> list[Assumption]:
    n = result.project.numerics
    where = "vfcc.hazards.excitations.DEFAULT_TIME_STEPS (dt-halving tests)"
    rows = [_row(result, f"numerics.{kind}_dt", f"{kind} integration step", f"{dt:g}", "s", "ASSUMED", where)
            for kind, dt in n.time_steps.items()]  # fmt: skip
    for kind, dt in n.history_dts.items():  # set by its own key, by history_dt (every hazard) or the default
        key = f"numerics.{kind}_history_dt"
        if key not in result.project.explicit and "numerics.history_dt" in result.project.explicit:
            key = "numerics.history_dt"
        rows.append(_row(result, key, f"{kind} history sampling", f"{dt:g}", "s", "ASSUMED",
                         "vfcc.project.DEFAULT_HISTORY_DTS (peaks from every step)"))  # fmt: skip
    return rows


def _options(result: ProjectResult) -> list[Assumption]:
    opts, d = result.project.case_options, result.project.design_options
    r = _row
    rows = [
        r(result, "options.bearing_stiffness", "UN bearing connector stiffness", f"{opts.bearing_stiffness / 1e6:g}",
          "kN/mm", "RECONSTRUCTED", "REFERENCE I-7"),
        r(result, "options.tieback_stiffness", "UN tie-back connector stiffness",
          f"{opts.tieback_stiffness / 1e6:g}", "kN/mm", "RECONSTRUCTED", "REFERENCE I-7"),
        r(result, "options.conventional_split", "UN connector split", opts.conventional_split, "", "ASSUMED",
          "vfcc.structure.cladding.Connection"),
        r(result, "options.bumper_unloading", "bumper unloading", opts.bumper_unloading if opts.bumper
          else "no bumpers", "", "ASSUMED", "vfcc.devices.bumper (eq. 2)"),
        r(result, "options.bumper_restitution", "bumper restitution c_r0", f"{opts.bumper_restitution:g}", "-",
          "ASSUMED", "vfcc.devices.bumper"),
        r(result, "options.panel_mass", "panel mass model", opts.panel_mass, "", "ASSUMED", "vfcc.structure.model"),
        r(result, "design.f_rule", "choice of f among the passing", d.f_rule, "", "RECONSTRUCTED",
          "vfcc.design.procedure.DesignOptions"),
        r(result, "design.k_r_factor", "initial bumper stiffness k_r / k_c", f"{d.k_r_factor:g}", "-", "PAPER",
          "§5.2.2 (k_r = 10^4 k_c)"),
        r(result, "design.xi_c0", "inherent damping ratio in eq. 30", f"{100 * d.xi_c0:g}", "%", "ASSUMED",
          "vfcc.design.procedure.DesignOptions"),
    ]  # fmt: skip
    if "lqr" in result.project.cases:
        rows.append(r(result, "options.lqr_state_weight_scale", "LQR weight scales R_x, R_f",
                      f"{opts.lqr_state_weight_scale:g}, {opts.lqr_input_weight_scale:g}", "-",
                      "PAPER" if result.project.weights is None else "ASSUMED", "§5.3 (1 = as printed)"))  # fmt: skip
    return rows


#: The friction device's parameters the paper does not give (the same in every report).
LUGRE_ASSUMPTIONS: tuple[Assumption, ...] = (
    Assumption("LuGre σ0", "F_cp / 1 mm", "N/m", "ASSUMED", "vfcc.devices.lugre"),
    Assumption("LuGre σ1", "2 · 0.1 · sqrt(σ0 m_b)", "N s/m", "ASSUMED", "vfcc.devices.lugre"),
    Assumption("LuGre F_s/F_c", "1.3", "-", "ASSUMED", "vfcc.devices.lugre"),
    Assumption("LuGre Stribeck velocity v_s", "5", "mm/s", "ASSUMED", "vfcc.devices.lugre"),
)


def project_assumptions(result: ProjectResult) -> list[Assumption]:
    """Every parameter of the run that shapes its result, with its source (see the module docstring)."""
    rows = [*_building(result), *_objectives(result), *_hazards(result), *_numerics(result), *_options(result)]
    rows += list(LUGRE_ASSUMPTIONS)
    if result.project.case_options.lugre_options:
        rows.append(_row(result, "options.lugre_options", "LuGre options",
                         str(result.project.case_options.lugre_options), "", "ASSUMED", "CaseOptions.lugre_options"))
    return rows
