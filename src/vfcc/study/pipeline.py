"""The design-and-verify pipeline of one project (``vfcc run``):

design → cases → run → verify, each a plain function of immutable values::

    design = design_project(project)                      # MBD procedure (verification mode if given)
    connection = project_connection(project, design)      # the connection simulated
    tasks = hazard_tasks(project, connection, record_dir) # one task per hazard (excitation + cases)
    outcomes = run_tasks(run_hazard, tasks, workers=…)    # the one case runner, in-process or a pool
    table = verification_table(project, design, connection, outcomes)

:func:`run_project` chains them. The paper's study (:mod:`vfcc.study.runner`) runs its hazard tasks
through :func:`run_hazard` too, on the shipped ``sac9``/``sac20`` projects.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from vfcc.control.cases import CaseBuilder, ConnectionParameters
from vfcc.control.semiactive import resolve_case
from vfcc.design.procedure import Design
from vfcc.errors import InvalidInputError
from vfcc.hazards.excitations import HazardSpec, Loading, SeismicHazard, hazard_loading
from vfcc.hazards.suite import MotionSuite
from vfcc.project import Project

from .case_runner import CaseResult, run_case_batch
from .executor import ProgressCallback, run_tasks

__all__ = [
    "HazardOutcome",
    "HazardTask",
    "ProjectResult",
    "case_builder",
    "design_events",
    "design_project",
    "hazard_tasks",
    "project_connection",
    "run_hazard",
    "run_project",
    "shared_builder",
    "simulated_duration",
    "task_cost",
    "task_loading",
    "task_steps",
    "verification_table",
]


# ------------------------------------------------------------------------------------------- design
def _reduced_model(project: Project) -> Any:
    from vfcc.design.response import ReducedModel

    m = project.model
    if project.preset is not None and project.uses_preset_model():
        return ReducedModel.from_preset(project.preset.name)
    return ReducedModel.from_structure(m.building, m.cladding, name=project.name)


def connection_tuning_ratio(project: Project, connection: ConnectionParameters) -> float:
    """f of a connection on the project's building (eq. 28 inverted)."""
    from vfcc.design.equations import tuning_ratio

    q = project.model.modal_quantities()
    return tuning_ratio(k_ce=connection.k_ce, mu=q.mu, k_se=q.k_se)


def design_events(project: Project) -> tuple[Any, list[Any], list[Any], list[Any]]:
    """The reduced model and the design events of a project's hazards (the analytical route's input).

    Returns ``(model, winds, earthquakes, blasts)``: one :class:`~vfcc.design.procedure.WindEvent`
    per ``[[wind]]``, one spectrum-compatible :class:`~vfcc.design.procedure.SeismicEvent` of
    ``[spectrum]`` when the project has earthquakes, one :class:`~vfcc.design.procedure.BlastEvent`
    per ``[[blast]]``.
    """
    from vfcc.design.events import blast_event, seismic_event, wind_event

    rm = _reduced_model(project)
    winds = [wind_event(rm, drag_coefficient=w.drag_coefficient, site=w.site, name=w.name) for w in project.winds]
    quakes = []
    if project.earthquakes or project.paper_suite.paper_suite:
        quakes = [seismic_event(spectrum=project.spectrum)]
    blasts = [blast_event(rm, scenario=b.scenario, name=b.name) for b in project.blasts]
    return rm, winds, quakes, blasts


def design_project(project: Project) -> Design:
    """The motion-based design (paper §4) of ``project``.

    With ``[connection] source = "design"`` the whole procedure runs (f sweep, design options 1–3,
    bumper sizing). With a given or the paper's connection it runs in verification mode at that
    connection's f (``DesignOptions.f_fixed``): the predictions of the analytical route for it.
    """
    from vfcc.design.procedure import motion_based_design

    rm, winds, quakes, blasts = design_events(project)
    options = project.design_options
    if project.connection is not None and project.connection_source != "design":
        options = replace(options, f_fixed=connection_tuning_ratio(project, project.connection))
    return motion_based_design(
        rm, objectives=project.objectives, winds=winds, earthquakes=quakes, blasts=blasts, options=options
    )


def project_connection(project: Project, design: Design | None) -> ConnectionParameters:
    """The connection that is simulated: the design's, or the given / paper values."""
    if project.connection_source == "design":
        if design is None:
            raise InvalidInputError("design", None, "a Design for a project whose connection is designed")
        return ConnectionParameters.from_design(design)
    assert project.connection is not None
    return project.connection


def case_builder(project: Project, connection: ConnectionParameters) -> CaseBuilder:
    """The UN / ON / LQR builder of the project's building with ``connection``."""
    source: Any = project.preset if project.preset is not None and project.uses_preset_model() else project.model
    return CaseBuilder(
        source,
        connection,
        project.case_options,
        weights=project.weights,
        connectors_per_floor=project.connectors_per_floor,
    )


# ------------------------------------------------------------------------------------------- hazards
@dataclass(frozen=True, eq=False)
class HazardTask:
    """One hazard of a project with the connection and the cases to simulate (picklable).

    ``builder`` is the case builder the tasks of one project share (:func:`shared_builder`: its LQR gain
    is solved once, not once per hazard); None builds it from ``project`` and ``connection``.
    """

    project: Project
    connection: ConnectionParameters
    hazard: HazardSpec
    cases: tuple[str, ...]
    scale_factor: float | None = None  # the factor already applied to a suite motion (reports)
    builder: CaseBuilder | None = None

    def case_builder(self) -> CaseBuilder:
        """The shared builder, or one built from the project and the connection."""
        return self.builder if self.builder is not None else case_builder(self.project, self.connection)


@dataclass(frozen=True, eq=False)
class HazardOutcome:
    """One hazard on the project's building: how it was loaded and every case's result."""

    hazard: HazardSpec
    excitation_name: str
    source: str
    note: str
    scale_factor: float | None
    results: dict[str, CaseResult]
    runtime: float

    @property
    def kind(self) -> str:
        """``seismic``, ``wind`` or ``blast``."""
        return self.hazard.kind

    @property
    def name(self) -> str:
        """The hazard's name."""
        return self.hazard.name


#: Cases whose controller needs the LQR gain (every semi-active law but passive-on/off and MHF).
_GAIN_CASES = ("lqr", "lqg", "bangbang", "local")


def shared_builder(project: Project, connection: ConnectionParameters) -> CaseBuilder:
    """The case builder of a project's hazard tasks, with its LQR gain solved here when a case needs it
    (the Riccati solution costs ≈ 1 s for sac20: once per project instead of once per hazard)."""
    builder = case_builder(project, connection)
    if any(resolve_case(c) in _GAIN_CASES for c in (*project.cases, *project.blast_cases)):
        builder.lqr_gain()
    return builder


def suite_hazards(project: Project, record_dir: str | Path | None) -> tuple[list[SeismicHazard], MotionSuite]:
    """The paper's EQ1–EQ6 of a preset project (Table 1), resolved in ``record_dir`` (else synthetic)."""
    from vfcc.hazards.suite import paper_suite

    if project.preset is None:
        raise InvalidInputError("earthquakes.paper_suite", True, "only for a preset building (sac9, sac20)")
    ps = project.paper_suite
    suite = paper_suite(project.preset.name, record_dir=record_dir, scaling=ps.scaling, seed=ps.synthetic_seed,
                        synthetic_duration=ps.synthetic_duration)  # fmt: skip
    hazards = [
        SeismicHazard(name=e.earthquake.key, motion=e.motion, scaling="none", duration=ps.record_duration,
                      note=e.note, source=e.source)
        for e in suite.entries
    ]
    return hazards, suite


def hazard_tasks(
    project: Project, connection: ConnectionParameters, *, record_dir: str | Path | None = None
) -> tuple[list[HazardTask], MotionSuite | None]:
    """One task per hazard of the project (winds, the paper suite, earthquakes, blasts)."""
    suite = None
    quakes: list[tuple[HazardSpec, float | None]] = []
    if project.paper_suite.paper_suite:
        hazards, suite = suite_hazards(project, record_dir)
        quakes = [(h, suite[h.name].scale_factor) for h in hazards]
    specs: list[tuple[HazardSpec, float | None]] = [(w, None) for w in project.winds]
    specs += quakes + [(e, None) for e in project.earthquakes] + [(b, None) for b in project.blasts]
    builder = shared_builder(project, connection) if specs else None
    tasks = [
        HazardTask(project, connection, h, project.blast_cases if h.kind == "blast" else project.cases, factor,
                   builder=builder)
        for h, factor in specs
    ]  # fmt: skip
    return tasks, suite


#: Length assumed for a ground motion not read yet (a record file, to be read by the loading) [s] (ASSUMED:
#: a typical strong-motion record; used only to order tasks and estimate their memory).
UNREAD_RECORD_DURATION = 60.0


def simulated_duration(hazard: HazardSpec) -> float:
    """The time a hazard is simulated for [s]: a wind's or a blast's ``duration``; a ground motion's length
    (the motion's or synthetic motion's, truncated to ``duration`` when given), or
    :data:`UNREAD_RECORD_DURATION` for a record file that is not read yet."""
    if not isinstance(hazard, SeismicHazard):
        return float(hazard.duration)
    if hazard.motion is not None:
        length = hazard.motion.duration
    elif hazard.synthetic is not None:
        length = hazard.synthetic.duration
    else:
        length = UNREAD_RECORD_DURATION
    return length if hazard.duration is None else min(length, hazard.duration)


def task_steps(task: HazardTask) -> float:
    """Time steps of one simulation of ``task`` (:func:`simulated_duration` / the project's step)."""
    return simulated_duration(task.hazard) / task.project.numerics.time_steps[task.hazard.kind]


def task_cost(task: HazardTask) -> float:
    """Relative cost (steps × stories × cases) to start the longest tasks first."""
    return task_steps(task) * task.project.model.n * len(task.cases)


def task_loading(task: HazardTask) -> Loading:
    """The loading every case of ``task`` simulates: its hazard on the VFCC model at the project's time step
    (:func:`vfcc.hazards.excitations.hazard_loading`)."""
    dt = task.project.numerics.time_steps[task.hazard.kind]
    return hazard_loading(task.hazard, task.case_builder().vfcc_model, dt=dt)


def run_hazard(
    task: HazardTask, tick: ProgressCallback, *, cases: Sequence[str] | None = None, loading: Loading | None = None
) -> HazardOutcome:
    """Cases of one hazard through the case runner (:func:`vfcc.study.case_runner.run_case_batch`).

    Parameters
    ----------
    task:
        The hazard, its project, connection and cases.
    tick:
        Called with a label after each case.
    cases:
        The cases to run (default: every case of ``task``, in order); a subset gives a partial outcome
        that :func:`merge_outcomes` joins with the others.
    loading:
        The hazard's loading when already built (:func:`task_loading`; default: built here).
    """
    t0 = time.perf_counter()
    project = task.project
    builder = task.case_builder()
    loading = task_loading(task) if loading is None else loading
    n = project.numerics
    history = n.history_dt(task.hazard.kind) if n.save_histories else None
    results: dict[str, CaseResult] = {}
    for case in task.cases if cases is None else cases:
        (results[case],) = run_case_batch(builder.setup(case), [loading], history=history)
        tick(f"{project.name} {task.hazard.name} {case.upper()}")
    factor = task.scale_factor if task.scale_factor is not None else loading.scale_factor
    return HazardOutcome(
        hazard=task.hazard, excitation_name=loading.excitation.name, source=loading.source, note=loading.note,
        scale_factor=factor, results=results, runtime=time.perf_counter() - t0,
    )  # fmt: skip


# ------------------------------------------------------------------------------------------- verify
#: (objective, peak key, applies to hazard kind, design prediction key, allowable source).
_OBJECTIVES: tuple[tuple[str, str, str, str, str], ...] = (
    ("wind drift", "drift_max", "wind", "wind_drift", "wind_drift"),
    ("wind acceleration", "accel_max", "wind", "wind_accel", "wind_accel"),
    ("no bumper contact (l_c,max < l_cr)", "cladding_max", "wind", "wind_cladding", "gap"),
    ("seismic drift", "drift_max", "seismic", "seismic_drift", "seismic_drift"),
    ("no bumper contact (l_c,max < l_cr)", "cladding_max", "seismic", "seismic_cladding", "gap"),
    ("bumper x_r,max <= ratio l_r", "indentation_max", "blast", "blast_xr_max", "bumper"),
    ("cladding within spacing (l_c,max <= l_c)", "cladding_max", "blast", "blast_spacing", "spacing"),
)

_UNITS = {"drift_max": "-", "accel_max": "m/s2", "cladding_max": "m", "indentation_max": "m"}


def _allowable(kind: str, project: Project, design: Design, connection: ConnectionParameters) -> float:
    o = project.objectives
    values = {
        "wind_drift": o.wind_drift,
        "wind_accel": design.wind_accel_limit,
        "seismic_drift": o.seismic_drift,
        "gap": float(connection.gap) if connection.gap is not None else math.nan,
        "bumper": o.bumper_ratio * float(connection.thickness) if connection.thickness is not None else math.nan,
        "spacing": float(connection.spacing) if connection.spacing is not None else math.nan,
    }
    return float(values[kind])


def _predicted(key: str, design: Design) -> float:
    p = design.predicted
    if key == "blast_spacing" and "blast_xc_max" in p:
        return float(min(p["blast_xc_max"], design.l_cr + p.get("blast_xr_max", 0.0)))
    return float(p.get(key, math.nan))


def verification_table(
    project: Project, design: Design, connection: ConnectionParameters, outcomes: Sequence[HazardOutcome]
) -> pd.DataFrame:
    """The designer's question, one row per (objective, hazard): prediction, simulated peak of each
    case, allowable, pass/fail and margin = (allowable − value)/allowable.

    Columns ``sim <CASE>``, ``pass <CASE>`` (None when the case has no value, e.g. UN's bumper),
    ``margin`` (worst of the non-UN cases: the connection is designed for them; UN is the
    reference), ``passed``. Checks of the design that no simulation verifies (e.g. the f range) follow
    with hazard ``"design"``.
    """
    rows: list[dict[str, Any]] = []
    cases = list(dict.fromkeys(c for o in outcomes for c in o.results))
    for objective, peak, kind, pred_key, allow_key in _OBJECTIVES:
        for out in (o for o in outcomes if o.kind == kind):
            limit = _allowable(allow_key, project, design, connection)
            row: dict[str, Any] = {"objective": objective, "hazard": out.name, "unit": _UNITS[peak],
                                   "predicted": _predicted(pred_key, design), "allowable": limit}  # fmt: skip
            margins = []
            for case in cases:
                r = out.results.get(case)
                value = r.peaks[peak] if r is not None and r.ok else math.nan
                row[f"sim {case.upper()}"] = value
                ok = None if not np.isfinite(value) or not np.isfinite(limit) else bool(value <= limit)
                row[f"pass {case.upper()}"] = ok
                if case != "un" and ok is not None:
                    margins.append((limit - value) / limit)
                if case != "un" and r is not None and not r.ok:
                    margins.append(-math.inf)
            row["margin"] = min(margins) if margins else math.nan
            row["passed"] = bool(margins) and row["margin"] >= 0
            rows.append(row)
    verified = {"wind_drift", "wind_accel", "wind_clearance", "seismic_drift", "seismic_clearance", "blast_bumper",
                "blast_spacing"}  # fmt: skip
    for c in design.checks:
        if c.name in verified:
            continue
        rows.append({"objective": f"design: {c.name}", "hazard": "design", "unit": c.unit, "predicted": c.value,
                     "allowable": c.limit, "margin": c.margin, "passed": c.passed, "note": c.governing})  # fmt: skip
    return pd.DataFrame(rows)


# ------------------------------------------------------------------------------------------ the run
@dataclass(frozen=True, eq=False)
class ProjectResult:
    """Everything :func:`run_project` computed (see :mod:`vfcc.study.project_report` for the report)."""

    project: Project
    design: Design
    connection: ConnectionParameters
    outcomes: tuple[HazardOutcome, ...]
    verification: pd.DataFrame
    suite: MotionSuite | None
    runtime: float  # [s]

    @property
    def passed(self) -> bool:
        """True when every objective row passes (simulation and design checks)."""
        return bool(self.verification["passed"].all()) if len(self.verification) else False

    def outcome(self, hazard: str) -> HazardOutcome:
        """The outcome of the hazard named ``hazard``."""
        for o in self.outcomes:
            if o.name == hazard:
                return o
        raise KeyError(hazard)


def run_project(
    project: Project,
    *,
    record_dir: str | Path | None = None,
    workers: int = 1,
    progress: ProgressCallback | None = None,
) -> ProjectResult:
    """Design, verify by nonlinear simulation and check every objective of ``project``.

    Parameters
    ----------
    project:
        From :func:`vfcc.project.load_project`.
    record_dir:
        Folder of PEER AT2 files for the paper suite (``earthquakes.paper_suite``).
    workers:
        Processes for the hazard tasks (1: in this process).
    progress:
        Called with a label after each simulation.
    """
    t0 = time.perf_counter()
    tick = progress or (lambda label: None)
    design = design_project(project)
    tick(f"{project.name} design")
    connection = project_connection(project, design)
    tasks, suite = hazard_tasks(project, connection, record_dir=record_dir)
    outcomes = run_tasks(run_hazard, tasks, workers=workers, cost=task_cost, progress=tick)
    table = verification_table(project, design, connection, outcomes)
    return ProjectResult(project=project, design=design, connection=connection, outcomes=tuple(outcomes),
                         verification=table, suite=suite, runtime=time.perf_counter() - t0)  # fmt: skip
