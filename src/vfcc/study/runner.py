"""The paper's numerical verification (§5.3): both buildings × {wind, blast, EQ1–EQ6} × {UN, ON, LQR}.

:func:`run_study` simulates every combination (no LQR under blast, as in the paper), collects the peak
responses of Tables 3–4 and the indices J1, J2 of Table 5, the peak profiles of Figures 8–9, and
(optionally) decimated time histories. Reporting lives in :mod:`vfcc.study.report`.
"""

from __future__ import annotations

import contextlib
import threading
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
import xarray as xr

from vfcc._validation import positive_float
from vfcc.control.cases import CaseOptions, ConnectionParameters
from vfcc.errors import InvalidInputError, UnknownPresetError
from vfcc.hazards.blast import BlastScenario, blast_preset
from vfcc.hazards.excitations import (
    DEFAULT_TIME_STEPS,
    WIND_FIELD_DT,
    HazardSpec,
    Loading,
    WindHazard,
    hazard_loading,
)  # fmt: skip
from vfcc.hazards.suite import MotionSuite
from vfcc.hazards.wind import WindSite
from vfcc.project import DEFAULT_HISTORY_DTS, Project, load_project
from vfcc.report.provenance import Provenance, RecordFile
from vfcc.simulate.chunks import CHUNK_VALUES
from vfcc.structure import PRESET_NAMES, get_preset

from .case_runner import PEAK_RUN_KEEP_EVERY, CaseResult, run_case_batch
from .executor import STUDY_EXECUTOR, Executor, ProgressCallback, check_executor, run_tasks
from .paper_tables import HAZARDS
from .pipeline import (
    HazardOutcome,
    HazardTask,
    hazard_tasks,
    project_connection,
    run_hazard,
    task_cost,
    task_loading,
    task_steps,
)  # fmt: skip

if TYPE_CHECKING:
    from vfcc.report.netcdf import HistoryWriter

#: The paper's cases (no LQR under blast).
STUDY_CASES: tuple[str, ...] = ("UN", "ON", "LQR")

Parameters = Literal["paper", "design"]
Scaling = Literal["paper", "design"]


@dataclass(frozen=True)
class StudyConfig:
    """What to run, and every modelling choice the paper does not state (reported).

    Attributes
    ----------
    buildings:
        Presets to run (``"sac9"``, ``"sac20"``).
    hazards:
        Subset of ``Wind``, ``Blast``, ``EQ1`` … ``EQ6``.
    record_dir:
        Folder of PEER AT2 files (the paper's records or substitutes); None → synthetic motions only.
    scaling:
        ``"paper"``: Table 1 factors for the paper's own records (substitutes and synthetic motions are
        scaled to the design spectrum at T1); ``"design"``: every motion scaled to the design spectrum.
    parameters:
        ``"paper"``: connection parameters of Table 2 (reproduction); ``"design"``: from the design
        procedure (:func:`vfcc.design.events.paper_design`).
    seismic_dt, blast_dt, wind_dt:
        Integration steps [s] (defaults justified by dt-halving tests of the devices module).
    record_duration:
        Truncate records (and synthetic motions) to this length [s]; None = whole record.
    synthetic_duration:
        Length of synthetic motions [s] (ASSUMED 40 s).
    wind_duration:
        Simulated wind [s] (ASSUMED 600 s; the comfort criterion is for 1 h, REFERENCE §4).
    wind_seed, synthetic_seed:
        Seeds of the wind field and of the synthetic motions.
    wind_field_dt:
        Sampling step of the simulated wind field [s] (ASSUMED 0.05 s: the field has no content above its
        5 Hz cut-off); the loads are interpolated linearly to ``wind_dt`` for the integration.
    wind_site:
        Wind parameters (REFERENCE §5).
    blast:
        Blast scenario name (``"paper"``, ``"standard"``) or a :class:`BlastScenario`.
    blast_duration:
        Simulated time after the blast [s] (ASSUMED 8 s: several T1 of sac9, the drift peak is inside).
    case_options:
        UN connector split, bumper model, LQR weight scale (:class:`CaseOptions`).
    save_histories:
        Keep decimated time histories (netCDF) in the result.
    history_dir:
        When given (and ``save_histories``), each hazard's histories are written into this folder as
        soon as it is simulated (:func:`write_run_histories`): by one helper process of
        :func:`run_study` when the tasks run in its process (threads, or one worker), so that encoding
        and compressing them holds neither its GIL nor its netCDF lock, else by the worker process that
        ran it; the runs
        keep only the file names (``HazardRun.history_files``): nothing large comes back or waits for the
        report. None (default): the runs keep their histories in memory (``HazardRun.responses``).
    history_dt, wind_history_dt:
        Sampling of the saved histories [s] under earthquakes and blast (ASSUMED 20 ms) and under wind
        (ASSUMED 0.1 s; :data:`vfcc.project.DEFAULT_HISTORY_DTS`). Peaks are taken over every step.
    sensitivity:
        Also run the blast with the other bumper-unloading and UN-split choices (REFERENCE §12).
    run_design:
        Run the design procedure too (Table 2's design column, Figures 6–7); always done when
        ``parameters="design"``.
    fidelity:
        Also run the fidelity tables of :mod:`vfcc.study.sensitivity` (wind models, bumper contact laws,
        design-route choices; tens of minutes), shown in the report's sensitivity section.
    fidelity_wind_duration:
        Simulated wind of the fidelity tables [s]; None (default) = ``wind_duration``. A shorter duration
        makes ``fidelity`` cheaper (for smoke runs) but is not faithful: the row is the start of the same
        field and its peaks are lower, the slow gusts having few cycles in it (sac9 UN drift 0.090 % over
        120 s against 0.150 % over 600 s), so those rows do not compare with the paper.
    """

    buildings: tuple[str, ...] = PRESET_NAMES
    hazards: tuple[str, ...] = HAZARDS
    record_dir: Path | None = None
    scaling: Scaling = "paper"
    parameters: Parameters = "paper"
    seismic_dt: float = DEFAULT_TIME_STEPS["seismic"]
    blast_dt: float = DEFAULT_TIME_STEPS["blast"]
    wind_dt: float = DEFAULT_TIME_STEPS["wind"]
    record_duration: float | None = None
    synthetic_duration: float = 40.0
    wind_duration: float = 600.0
    wind_seed: int = 1
    wind_field_dt: float = WIND_FIELD_DT
    synthetic_seed: int = 2020
    wind_site: WindSite = field(default_factory=WindSite)
    blast: str | BlastScenario = "paper"
    blast_duration: float = 8.0
    case_options: CaseOptions = field(default_factory=CaseOptions)
    save_histories: bool = True
    history_dir: Path | None = None
    history_dt: float = DEFAULT_HISTORY_DTS["seismic"]
    wind_history_dt: float = DEFAULT_HISTORY_DTS["wind"]
    sensitivity: bool = True
    run_design: bool = True
    fidelity: bool = False
    fidelity_wind_duration: float | None = None

    def __post_init__(self) -> None:
        for b in self.buildings:
            if b not in PRESET_NAMES:
                raise UnknownPresetError("building preset", b, PRESET_NAMES)
        if not self.buildings:
            raise InvalidInputError("buildings", [], f"one or more of {', '.join(PRESET_NAMES)}")
        for h in self.hazards:
            if h not in HAZARDS:
                raise UnknownPresetError("hazard", h, HAZARDS)
        if self.scaling not in ("paper", "design"):
            raise InvalidInputError("scaling", self.scaling, "'paper' or 'design'")
        if self.parameters not in ("paper", "design"):
            raise InvalidInputError("parameters", self.parameters, "'paper' or 'design'")
        for name in ("seismic_dt", "blast_dt", "wind_dt", "synthetic_duration", "wind_duration",
                     "blast_duration", "history_dt", "wind_history_dt", "wind_field_dt"):  # fmt: skip
            positive_float(name, getattr(self, name), unit="s")
        if self.record_duration is not None:
            positive_float("record_duration", self.record_duration, unit="s")
        if self.fidelity_wind_duration is not None:
            positive_float("fidelity_wind_duration", self.fidelity_wind_duration, unit="s")
        if self.record_dir is not None and not Path(self.record_dir).is_dir():
            raise InvalidInputError("record_dir", str(self.record_dir), "an existing folder of PEER .AT2 files")

    def blast_scenario(self) -> BlastScenario:
        """The blast scenario object."""
        return blast_preset(self.blast) if isinstance(self.blast, str) else self.blast


@dataclass(frozen=True, eq=False)
class HazardRun:
    """One hazard on one building: the excitation and the responses of each case."""

    building: str
    hazard: str
    excitation_name: str
    source: str  # "wind", "blast", "record", "substitute", "synthetic"
    note: str
    scale_factor: float | None
    responses: dict[str, xr.Dataset]  # case -> Dataset (record dim of length 1), possibly decimated
    peaks: dict[str, dict[str, float]]  # case -> {drift, accel, cladding, bumper}
    profiles: dict[str, dict[str, np.ndarray]]  # case -> {drift (story), accel (floor)}
    runtime: float  # [s]
    errors: dict[str, str] = field(default_factory=dict)  # case -> why its simulation failed
    history_files: dict[str, Path] = field(default_factory=dict)  # case -> netCDF written by the worker


@dataclass(frozen=True, eq=False)
class StudyResult:
    """Everything the study computed (see :mod:`vfcc.study.report` for tables, figures and HTML)."""

    config: StudyConfig
    runs: tuple[HazardRun, ...]
    suites: dict[str, MotionSuite]
    connections: dict[str, ConnectionParameters]
    designs: dict[str, object]
    sensitivity: list[dict[str, object]]
    runtime: float  # [s]
    fidelity: object = None  # vfcc.study.sensitivity.FidelityResult when StudyConfig.fidelity

    def run(self, building: str, hazard: str) -> HazardRun:
        """The run of ``hazard`` on ``building``."""
        for r in self.runs:
            if r.building == building and r.hazard == hazard:
                return r
        raise KeyError((building, hazard))


def _peaks(result: CaseResult) -> dict[str, float]:
    """The study's peak keys (Tables 3–4) from the case runner's :mod:`vfcc.metrics` peaks."""
    p = result.peaks
    out = {"drift": p["drift_max"], "accel": p["accel_max"], "cladding": p["cladding_max"]}
    if np.isfinite(p["indentation_max"]):
        out["bumper"] = p["indentation_max"]
    return out


def study_project(building: str, cfg: StudyConfig) -> Project:
    """The shipped project of ``building`` with the study's choices applied (durations, seeds, models)."""
    base = load_project(building)
    suite = base.paper_suite.model_copy(update={
        "paper_suite": any(h.startswith("EQ") for h in cfg.hazards), "scaling": cfg.scaling,
        "synthetic_seed": cfg.synthetic_seed, "synthetic_duration": cfg.synthetic_duration,
        "record_duration": cfg.record_duration,
    })  # fmt: skip
    winds = tuple(replace(w, site=cfg.wind_site, duration=cfg.wind_duration, seed=cfg.wind_seed,
                          field_dt=cfg.wind_field_dt) for w in base.winds if "Wind" in cfg.hazards)  # fmt: skip
    blasts = tuple(replace(b, scenario=cfg.blast_scenario(), duration=cfg.blast_duration)
                   for b in base.blasts if "Blast" in cfg.hazards)  # fmt: skip
    numerics = replace(base.numerics, time_steps={"seismic": cfg.seismic_dt, "wind": cfg.wind_dt,
                                                  "blast": cfg.blast_dt},
                       history_dts={"seismic": cfg.history_dt, "blast": cfg.history_dt,
                                    "wind": cfg.wind_history_dt},
                       save_histories=cfg.save_histories)  # fmt: skip
    return replace(
        base, winds=winds, blasts=blasts, paper_suite=suite, numerics=numerics, case_options=cfg.case_options,
        connection_source="design" if cfg.parameters == "design" else "paper",
    )  # fmt: skip


def _design(building: str) -> object:
    from vfcc.design.events import paper_design

    design, _ = paper_design(building)
    return design


@dataclass(frozen=True)
class _Variant:
    """One sensitivity re-run: ``case`` under ``hazard`` with the :class:`CaseOptions` ``changes``."""

    case: str
    hazard: HazardSpec
    changes: tuple[tuple[str, object], ...] = ()
    energy: bool = False


@dataclass(frozen=True)
class _SensitivityRow:
    """One sensitivity row: the choice, its default and alternative, and the runs whose peaks it takes
    (the largest over ``runs``)."""

    case: str
    label: str
    default: object
    alternative: object
    runs: tuple[_Variant, ...]


#: Gust-to-mean conversions V_3s/V of the wind sensitivity rows [-] and its independent segments.
WIND_GUSTS: tuple[float, ...] = (1.43, 1.0)
WIND_SEGMENTS = 6


def _sensitivity_plan(hazard: HazardSpec, o: CaseOptions) -> list[_SensitivityRow]:
    """The sensitivity rows of a hazard: blast bumper unloading and UN split (REFERENCE §12); UN wind
    under the other gust-to-mean conversions and over ``WIND_SEGMENTS`` independent segments."""
    if isinstance(hazard, WindHazard):
        rows = [_SensitivityRow("UN", "wind: gust-to-mean conversion V_3s/V", hazard.site.gust_to_mean, g,
                                (_Variant("UN", replace(hazard, site=replace(hazard.site, gust_to_mean=g))),))
                for g in WIND_GUSTS]  # fmt: skip
        seed = hazard.seed if isinstance(hazard.seed, int) else 1
        segments = tuple(_Variant("UN", replace(hazard, seed=seed + k)) for k in range(WIND_SEGMENTS))
        k = WIND_SEGMENTS
        label = f"wind: duration × {k} ({k} independent segments, seeds +0..{k - 1}; 1 h for 600 s)"
        return [*rows, _SensitivityRow("UN", label, f"{hazard.duration:g} s, seed {hazard.seed}",
                                       f"{WIND_SEGMENTS} × {hazard.duration:g} s", segments)]  # fmt: skip
    if hazard.kind == "blast":
        unloading = "elastic" if o.bumper_unloading == "damped" else "damped"
        split = "uniform" if o.conventional_split == "by_type" else "by_type"
        return [
            _SensitivityRow("ON", "bumper unloading", o.bumper_unloading, unloading,
                            (_Variant("ON", hazard, (("bumper_unloading", unloading),), energy=True),)),
            _SensitivityRow("UN", "UN connector split", o.conventional_split, split,
                            (_Variant("UN", hazard, (("conventional_split", split),), energy=True),)),
        ]  # fmt: skip
    return []


def _is_base(variant: _Variant, hazard: HazardSpec) -> bool:
    """True when ``variant`` is the hazard's own run (same hazard, no changes): its peaks are reused."""
    return not variant.changes and not variant.energy and variant.hazard == hazard


@dataclass(frozen=True, eq=False)
class _StudyTask:
    """A design run (``hazard`` None), one case (``case``) or every case (``case`` None) of a hazard task
    of the pipeline, or one sensitivity re-run (``variant``) of that hazard, with the study's config;
    ``histories``: (folder, provenance) where the hazard's histories go, ``writer`` the helper process
    that writes them (None: the worker writes them itself);
    ``loadings``: where the case tasks of one hazard on threads of this process share its loading, with
    ``loading_users`` the number of them (None: the task builds its own);
    ``suite``: the earthquake hazard tasks of one building whose ``case`` this task runs as one batch
    (:func:`_run_suite_case`; ``hazard`` is the first of them), else empty."""

    building: str
    config: StudyConfig
    hazard: HazardTask | None = None
    variant: _Variant | None = None
    histories: tuple[Path, Provenance] | None = None
    writer: HistoryWriter | None = None
    case: str | None = None
    loadings: _SharedLoadings | None = None
    loading_users: int = 1
    suite: tuple[HazardTask, ...] = ()


#: Cases whose earthquake records of one building run as one task, the records in one batched call (each
#: for its own length, in lockstep groups: MEASURED 17 Dec, load 3, one thread: the six records of sac20 took
#: 0.90× (ON) and 0.85× (LQR) the loop CPU of one record at a time, sac9's 0.90× and 0.80×); the linear UN
#: runs gain nothing from a batch and stay one task per record.
SUITE_BATCH_CASES: tuple[str, ...] = ("on", "lqr")
#: Cost of a record in a suite batch relative to its own run [-] (MEASURED alike, loop CPU: 0.80–0.90).
SUITE_BATCH_COST = 0.9


def _case_tasks(hazards: Sequence[_StudyTask], shared: _SharedLoadings | None) -> list[_StudyTask]:
    """The simulation tasks of the hazard tasks: one per (hazard, case), except that the earthquake records
    of a building under each case of :data:`SUITE_BATCH_CASES` are one task (``suite``)."""
    tasks: list[_StudyTask] = []
    suites: dict[tuple[str, str], list[_StudyTask]] = {}
    for t in hazards:
        assert t.hazard is not None
        for c in t.hazard.cases:
            if t.hazard.hazard.kind == "seismic" and c in SUITE_BATCH_CASES:
                suites.setdefault((t.building, c), []).append(t)
            else:
                tasks.append(replace(t, case=c, loadings=shared, loading_users=len(t.hazard.cases) if shared else 1))
    for (_, c), members in suites.items():
        first = members[0]
        assert first.hazard is not None
        suite = tuple(m.hazard for m in members if m.hazard is not None) if len(members) > 1 else ()
        tasks.append(replace(first, case=c, suite=suite, loadings=shared,
                             loading_users=len(first.hazard.cases) if shared else 1))  # fmt: skip
    return tasks


class _SharedLoadings:
    """The loadings of hazard tasks whose cases run as tasks of their own on threads of this process: built
    once, by the first case task that needs it, and dropped when the last of its ``users`` has taken it (a
    wind loading of sac20 is ≈ 0.1 GB and ≈ 1 s to build). Meanwhile the other case tasks of that hazard
    are not :meth:`ready`: the pool starts other tasks instead of a thread waiting for it (one that takes
    it while it is built waits)."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._entries: dict[int, list[Any]] = {}  # id(task) -> [lock, loading or None, users left]

    def ready(self, task: HazardTask) -> bool:
        """False while another thread builds the loading of ``task`` (a case task started now would wait)."""
        with self._lock:
            entry = self._entries.get(id(task))
        return entry is None or entry[1] is not None or not entry[0].locked()

    def take(self, task: HazardTask, users: int) -> Loading:
        """The loading of ``task`` (:func:`vfcc.study.pipeline.task_loading`), shared by ``users`` takers."""
        if users <= 1:
            return task_loading(task)
        with self._lock:
            entry = self._entries.setdefault(id(task), [threading.Lock(), None, users])
        try:
            with entry[0]:
                if entry[1] is None:
                    entry[1] = task_loading(task)
                return entry[1]
        finally:
            with self._lock:
                entry[2] -= 1
                if entry[2] <= 0:
                    self._entries.pop(id(task), None)

    def __reduce__(self) -> tuple[type, tuple[()]]:
        """Pickled as an empty one (a task sent to a worker process builds its own loading)."""
        return (_SharedLoadings, ())


#: Relative cost of a case per time step and story [-], to start the longest tasks first (MEASURED: thread
#: CPU of the study's tasks on 2 threads, 22:53 UTC, load 5: 600-s wind runs of sac20 UN 0.6, ON 1.25, LQR
#: 1.4 s per 10^6 steps × stories, of sac9 0.45, 1.1, 1.15); other cases 1.
CASE_COSTS: dict[str, float] = {"un": 0.45, "on": 1.0, "lqr": 1.1}
#: Cost of a design run in the units of :func:`_cost` (MEASURED alike: ≈ 1.7 s CPU for either building).
DESIGN_COST = 1.5e6


def _cost(task: _StudyTask) -> float:
    """Relative cost (steps × stories × :data:`CASE_COSTS`) to schedule the longest tasks first."""
    if task.hazard is None:
        return DESIGN_COST
    if task.suite:
        return SUITE_BATCH_COST * sum(task_cost(h) / len(h.cases) for h in task.suite) * CASE_COSTS.get(
            str(task.case), 1.0)
    cases = [task.variant.case] if task.variant is not None else [task.case] if task.case else task.hazard.cases
    per_case = task_cost(task.hazard) / len(task.hazard.cases)
    return per_case * sum(CASE_COSTS.get(c.lower(), 1.0) for c in cases)


#: Memory a linear (UN) run kept every k-th step holds while it runs [bytes] per step and story, and per
#: step (MEASURED in fresh processes, 23:04 UTC, 600-s wind runs of 300 001 steps through
#: :func:`run_case_batch` with ``history`` 0.1 s, the loading included: sac9 +48 MB, sac20 +116 MB over the
#: process: the loads, their interpolation, one block of modal states and outputs, the kept samples).
LINEAR_RUN_BYTES = (20.0, 0.0)
#: Memory a nonlinear run kept every k-th step holds [bytes] per step and story of one chunk
#: (:data:`vfcc.simulate.chunks.CHUNK_VALUES` values of states) and per step and story of the whole run
#: (its compact loads, the kept samples) (MEASURED alike, 23:44 UTC on main 8ec8c04, the loading included:
#: sac9 ON +263 MB, sac20 ON +309 MB, sac20 LQR +294 MB; sac20 ON at 963f2e6^ with chunks of 25 000,
#: 12 500 and 6 250 steps: +367, +271 and +245 MB).
NONLINEAR_RUN_BYTES = (450.0, 14.0)
#: What the study's tasks on threads may hold at once [bytes] (ASSUMED: with the process itself, ≈ 0.4–0.5
#: GB of imports, caches, results and allocator slack, measured in a 2-thread run, ``vfcc reproduce`` stays
#: within 1 GB): the long nonlinear wind runs (0.27–0.37 GB each) run beside linear and short ones only.
STUDY_MEMORY_BUDGET = 0.5e9


def run_memory(case: str, steps: float, n: int) -> float:
    """Estimated memory [bytes] one simulation of ``case`` holds while it runs (``steps`` time steps, ``n``
    stories): :data:`LINEAR_RUN_BYTES` for UN, :data:`NONLINEAR_RUN_BYTES` for the others."""
    if case == "un":
        per_story, per_step = LINEAR_RUN_BYTES
        return steps * (per_story * n + per_step)
    per_chunk, per_step_story = NONLINEAR_RUN_BYTES
    chunk = CHUNK_VALUES / (6 * n)
    return per_chunk * n * min(steps, chunk) + per_step_story * n * steps


def _memory(task: _StudyTask) -> float:
    """Estimated memory [bytes] of a task while it runs: its largest simulation (they run one by one)."""
    if task.hazard is None:
        return 0.0
    if task.suite:  # the records run together: one chunk's states for all (CHUNK_VALUES), each one's loads
        lengths = [task_steps(h) for h in task.suite]
        n_s = task.hazard.project.model.n
        longest = max(lengths)
        return run_memory(str(task.case), longest, n_s) + NONLINEAR_RUN_BYTES[1] * n_s * (sum(lengths) - longest)
    h, n = task.hazard, task.hazard.project.model.n
    steps = task_steps(h)
    cases = (task.variant.case,) if task.variant is not None else (task.case,) if task.case else h.cases
    return max(run_memory(c.lower(), steps, n) for c in cases)


def _as_hazard_run(building: str, outcome: HazardOutcome) -> HazardRun:
    results = {case.upper(): r for case, r in outcome.results.items()}
    n = get_preset(building).building.n_stories
    nan_profiles = {"drift": np.full(n, np.nan), "accel": np.full(n, np.nan), "cladding": np.full(2 * n, np.nan)}
    return HazardRun(
        building=building,
        hazard=outcome.name,
        excitation_name=outcome.excitation_name,
        source=outcome.source,
        note=outcome.note,
        scale_factor=outcome.scale_factor if outcome.kind == "seismic" else None,
        responses={c: r.history for c, r in results.items() if r.history is not None},
        peaks={c: _peaks(r) for c, r in results.items()},
        profiles={c: (r.profiles if r.ok else nan_profiles) for c, r in results.items()},
        runtime=outcome.runtime,
        errors={c: r.error for c, r in results.items() if not r.ok},
    )


def _run_variant(task: HazardTask, variant: _Variant) -> dict[str, float]:
    """Peaks of one sensitivity re-run (loads on the VFCC model, as the hazard's own run)."""
    builder = task.case_builder()
    dt = task.project.numerics.time_steps[variant.hazard.kind]
    loading = hazard_loading(variant.hazard, builder.vfcc_model, dt=dt)
    if variant.changes:
        builder = builder.with_options(**dict(variant.changes))
    (result,) = run_case_batch(builder.setup(variant.case), [loading], energy=variant.energy,
                               keep_every=PEAK_RUN_KEEP_EVERY)  # only its peaks are used
    return _peaks(result)


def _run_study_task(task: _StudyTask, tick: ProgressCallback) -> Any:
    if task.hazard is None:
        return _design(task.building)
    if task.variant is not None:
        peaks = _run_variant(task.hazard, task.variant)
        tick(f"{task.building} {task.hazard.hazard.name} sensitivity")
        return peaks
    if task.suite:
        return _run_suite_case(task, tick)
    cases = None if task.case is None else (task.case,)
    loadings = task.loadings or _SharedLoadings()
    loading = loadings.take(task.hazard, task.loading_users)
    run = _as_hazard_run(task.building, run_hazard(task.hazard, tick, cases=cases, loading=loading))
    del loading
    if task.histories is None or not run.responses:
        return run
    files = write_run_histories(run, *task.histories, writer=task.writer)
    return replace(run, responses={}, history_files=files)


def _run_suite_case(task: _StudyTask, tick: ProgressCallback) -> list[HazardRun]:
    """The runs (one case each) of the earthquake hazards ``task.suite`` under ``task.case``: their records
    in one batched call (:func:`vfcc.study.case_runner.run_case_batch`, each record for its own length),
    with their histories written as :func:`_run_study_task` writes a hazard's."""
    assert task.case is not None
    source = task.loadings or _SharedLoadings()
    loadings = [source.take(h, task.loading_users) for h in task.suite]
    project = task.suite[0].project
    history = project.numerics.history_dt("seismic") if project.numerics.save_histories else None
    t0 = time.perf_counter()
    results = run_case_batch(task.suite[0].case_builder().setup(task.case), loadings, history=history)
    runtime = (time.perf_counter() - t0) / len(loadings)
    runs = []
    for h, ld, result in zip(task.suite, loadings, results, strict=True):
        tick(f"{project.name} {h.hazard.name} {task.case.upper()}")
        factor = h.scale_factor if h.scale_factor is not None else ld.scale_factor
        outcome = HazardOutcome(hazard=h.hazard, excitation_name=ld.excitation.name, source=ld.source, note=ld.note,
                                scale_factor=factor, results={task.case: result}, runtime=runtime)  # fmt: skip
        run = _as_hazard_run(task.building, outcome)
        if task.histories is not None and run.responses:
            files = write_run_histories(run, *task.histories, writer=task.writer)
            run = replace(run, responses={}, history_files=files)
        runs.append(run)
    return runs


def _case_runs(done: Sequence[tuple[_StudyTask, Any]]) -> list[tuple[HazardTask, str, HazardRun]]:
    """(hazard task, case, run) of every simulation task's result (a suite task gives one per hazard)."""
    out: list[tuple[HazardTask, str, HazardRun]] = []
    for u, r in done:
        if u.suite and u.case is not None:
            out += [(h, u.case, run) for h, run in zip(u.suite, r, strict=True)]
        elif u.hazard is not None and u.case is not None:
            out.append((u.hazard, u.case, r))
    return out


def _hazard_parts(case_runs: Sequence[tuple[HazardTask, str, HazardRun]], hazard: HazardTask) -> list[HazardRun]:
    """The runs of ``hazard``'s cases among ``case_runs`` (:func:`_case_runs`), in the order of its cases."""
    mine = [(hazard.cases.index(c), r) for h, c, r in case_runs if h is hazard]
    return [r for _, r in sorted(mine, key=lambda item: item[0])]


def _merged_run(parts: Sequence[HazardRun]) -> HazardRun:
    """One hazard's run from the runs of its cases (in the order of its cases): every case's responses,
    peaks, profiles, errors and history files; ``runtime`` the sum of the cases' [s]."""
    def joined(name: str) -> dict[str, Any]:
        return {case: value for part in parts for case, value in getattr(part, name).items()}

    return replace(parts[0], responses=joined("responses"), peaks=joined("peaks"), profiles=joined("profiles"),
                   errors=joined("errors"), history_files=joined("history_files"),
                   runtime=sum(p.runtime for p in parts))  # fmt: skip


def suite_records(suites: Mapping[str, MotionSuite], root: Path | None) -> list[RecordFile]:
    """The record files of the suites, with their SHA-256 (names relative to ``root``), sorted by name."""
    seen: dict[str, RecordFile] = {}
    for suite in suites.values():
        for e in suite.entries:
            path = e.motion.path
            if path and Path(path).is_file() and path not in seen:
                seen[path] = RecordFile.of(path, root=root)
    return sorted(seen.values(), key=lambda r: r.name)


def write_run_histories(
    run: HazardRun, folder: Path, provenance: Provenance, *, writer: HistoryWriter | None = None
) -> dict[str, Path]:
    """Write each case's in-memory history of ``run`` as ``folder/<building>_<hazard>_<CASE>.nc`` (CF-1.8,
    :func:`vfcc.report.netcdf.write_history`) with the run's records and hazard in the provenance; by
    ``writer``'s helper process when given (the files are complete when it is closed), else here."""
    from vfcc.report.netcdf import write_history

    def used(record: RecordFile) -> bool:
        return Path(record.name).name in run.excitation_name or Path(record.name).stem in run.note

    prov = replace(
        provenance,
        records=tuple(r for r in provenance.records if used(r)),
        extra={**provenance.extra, "hazard": run.hazard, "case source": run.source,
               "hazard scale factor [-]": "" if run.scale_factor is None else f"{run.scale_factor:g}"},
    )  # fmt: skip
    files = {}
    for case, ds in run.responses.items():
        path = Path(folder) / f"{run.building}_{run.hazard}_{case}.nc"
        options: dict[str, Any] = {"provenance": prov, "attrs": {"case": case, "note": run.note}}
        files[case] = writer.submit(ds, path, **options) if writer is not None else write_history(ds, path, **options)
    return files


def _sensitivity_rows(
    building: str, rows: Sequence[_SensitivityRow], hazard: HazardSpec, run: HazardRun,
    variant_peaks: Mapping[_Variant, dict[str, float]],
) -> list[dict[str, object]]:  # fmt: skip
    """The table rows of one hazard's sensitivity plan (none when the hazard's own run failed)."""
    if run.errors:
        return []
    out = []
    for row in rows:
        peaks = [run.peaks[v.case] if _is_base(v, hazard) else variant_peaks[v] for v in row.runs]
        p = {q: max(s[q] for s in peaks) for q in ("drift", "accel", "cladding")}
        out.append(_sensitivity_row(building, row.case, row.label, row.default, row.alternative,
                                    run.peaks[row.case], p))  # fmt: skip
    return out


def _prepare_building(
    item: tuple[str, StudyConfig], tick: ProgressCallback
) -> tuple[object | None, ConnectionParameters, list[HazardTask], MotionSuite | None]:
    """The design (when the connection is designed: the simulations need it first), the connection,
    the hazard tasks in the order of ``cfg.hazards`` (with the shared builder and its LQR gain) and the
    motion suite of one building of the study."""
    building, cfg = item
    project = study_project(building, cfg)
    design = _design(building) if project.connection_source == "design" else None
    connection = project_connection(project, design)  # type: ignore[arg-type]
    hazard_list, suite = hazard_tasks(project, connection, record_dir=cfg.record_dir)
    order = {h: i for i, h in enumerate(cfg.hazards)}
    hazard_list = sorted((t for t in hazard_list if t.hazard.name in order), key=lambda t: order[t.hazard.name])
    return design, connection, hazard_list, suite


@contextlib.contextmanager
def _history_writer(cfg: StudyConfig, workers: int, executor: Executor) -> Iterator[HistoryWriter | None]:
    """The helper process that writes the histories of ``cfg.history_dir`` when the study's tasks run in
    this process (threads, or one worker); None when there are none to write or workers write their own."""
    if cfg.history_dir is None or not cfg.save_histories or (executor != "threads" and workers > 1):
        yield None
        return
    from vfcc.report.netcdf import HistoryWriter

    with HistoryWriter() as writer:
        yield writer


def study_steps(config: StudyConfig) -> int:
    """How many progress labels :func:`run_study` reports (one per simulation; a progress bar's total)."""
    n = 0
    for building in config.buildings:
        project = study_project(building, config)
        n += sum(len(project.cases) for h in config.hazards if h.startswith("EQ"))
        specs: list[HazardSpec] = [*project.winds, *project.blasts]
        for spec in specs:
            n += len(project.blast_cases if spec.kind == "blast" else project.cases)
            if config.sensitivity:
                n += sum(not _is_base(v, spec) for row in _sensitivity_plan(spec, project.case_options)
                         for v in row.runs)  # fmt: skip
    return n


class _PartialResults:
    """Calls ``on_partial`` (see :func:`run_study`) with the study's result so far, one call at a time."""

    def __init__(self, on_partial: Callable[[StudyResult], None], cfg: StudyConfig,
                 connections: dict[str, ConnectionParameters], suites: dict[str, MotionSuite],
                 designs: dict[str, object]) -> None:  # fmt: skip
        self.on_partial, self.cfg, self.connections, self.suites = on_partial, cfg, connections, suites
        self.designs = dict(designs)
        self.runs: dict[int, HazardRun] = {}  # id(HazardTask) -> its run, once its building's cases are all done
        self._hazards: list[_StudyTask] = []
        self._cases: dict[str, list[_StudyTask]] = {}  # building -> its case tasks, in task order
        self._done: dict[int, tuple[_StudyTask, Any]] = {}  # id(case task) -> (it, its result)
        self._lock = threading.Lock()

    def expect(self, hazards: Sequence[_StudyTask], tasks: Sequence[_StudyTask]) -> None:
        """The study's hazard tasks (in order) and its tasks: :meth:`run_task` merges a building's runs and
        calls :meth:`notify` once its case tasks are done."""
        self._hazards = list(hazards)
        for t in tasks:
            if t.hazard is not None and t.case is not None:
                self._cases.setdefault(t.building, []).append(t)

    def notify(self) -> None:
        """``on_partial`` of the config, connections, suites and designs so far and the runs of the buildings
        whose cases are all done (no sensitivity rows, NaN runtime)."""
        with self._lock:
            runs = tuple(self.runs[id(t.hazard)] for t in self._hazards if id(t.hazard) in self.runs)
            self.on_partial(StudyResult(config=self.cfg, runs=runs, suites=dict(self.suites),
                                        connections=dict(self.connections), designs=dict(self.designs),
                                        sensitivity=[], runtime=float("nan")))  # fmt: skip

    def run_task(self, task: _StudyTask, tick: ProgressCallback) -> Any:
        """:func:`_run_study_task`, then :meth:`notify` when it was a design or its building's last case."""
        out = _run_study_task(task, tick)
        if task.hazard is None:
            with self._lock:
                self.designs[task.building] = out
            self.notify()
        elif task.case is not None and self._building_done(task, out):
            self.notify()
        return out

    def _building_done(self, task: _StudyTask, result: Any) -> bool:
        """Keep a case task's result; when it was its building's last, merge the building's runs (as
        :func:`run_study` does) into :attr:`runs` and return True."""
        with self._lock:
            self._done[id(task)] = (task, result)
            cases = self._cases.get(task.building, [])
            if not all(id(t) in self._done for t in cases):
                return False
            case_runs = _case_runs([self._done[id(t)] for t in cases])
            for h in self._hazards:
                if h.building == task.building and h.hazard is not None:
                    self.runs[id(h.hazard)] = _merged_run(_hazard_parts(case_runs, h.hazard))
            return True


def run_study(
    config: StudyConfig | None = None,
    *,
    progress: ProgressCallback | None = None,
    workers: int = 1,
    provenance: Provenance | None = None,
    executor: Executor = STUDY_EXECUTOR,
    on_partial: Callable[[StudyResult], None] | None = None,
) -> StudyResult:
    """Run the paper's study: the pipeline's hazard tasks on the shipped ``sac9``/``sac20`` projects.

    Parameters
    ----------
    config:
        What to run (default: both buildings, every hazard, the paper's parameters, no records).
    progress:
        Called with a short label after each simulation.
    workers:
        Threads or processes; with more than one, the (building, hazard) runs, their sensitivity re-runs
        and the designs are spread over a pool, longest first (results equal a serial run).
    provenance:
        Command and timestamp written into the histories of ``config.history_dir`` (default: this
        process, now); the records of the suites are added.
    executor:
        ``"threads"`` (default: one process, :data:`vfcc.study.executor.STUDY_EXECUTOR`) or
        ``"processes"`` (:func:`vfcc.study.executor.run_tasks`).
    on_partial:
        Called with what the study holds before its simulations end, e.g. to draw figures beside them: a
        :class:`StudyResult` with no sensitivity rows and a NaN runtime, holding the config, the connections,
        the suites, the designs so far and the runs of each building whose simulations are all done (the
        final result holds the same objects). Called after the set-up, and when the tasks run in this
        process (threads or one worker) after each design task and after each building's last simulation
        (from the thread that ran the task, one call at a time); what it raises stops the study. None: not
        called.
    """
    cfg = config or StudyConfig()
    t_start = time.perf_counter()
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise InvalidInputError("workers", workers, "an integer >= 1 (threads or processes)")
    check_executor(executor)
    designs: dict[str, object] = {}
    connections: dict[str, ConnectionParameters] = {}
    suites: dict[str, MotionSuite] = {}
    hazards: list[_StudyTask] = []  # the hazard tasks, in the order of the buildings and cfg.hazards
    with _history_writer(cfg, workers, executor) as writer:  # started first: it imports beside the set-up
        # the buildings' suites (records, spectra, scale factors) and LQR gains, side by side on threads
        prepared = run_tasks(_prepare_building, [(b, cfg) for b in cfg.buildings], workers=workers,
                             executor="threads")  # fmt: skip
        for building, (design, connection, hazard_list, suite) in zip(cfg.buildings, prepared, strict=True):
            if design is not None:
                designs[building] = design
            connections[building] = connection
            if suite is not None:
                suites[building] = suite
            hazards += [_StudyTask(building, cfg, t) for t in hazard_list]
        partial = None if on_partial is None else _PartialResults(on_partial, cfg, connections, suites, designs)
        if partial is not None:
            partial.notify()
        history_dir = cfg.history_dir
        if history_dir is not None and cfg.save_histories:
            Path(history_dir).mkdir(parents=True, exist_ok=True)
            prov = provenance or Provenance.current()
            records = prov.records or tuple(suite_records(suites, cfg.record_dir))
            hazards = [replace(t, histories=(Path(history_dir), replace(prov, records=records)), writer=writer)
                       for t in hazards]  # fmt: skip
        # every case of every hazard is a task of its own (the longest no longer holds up its hazard's others);
        # on threads its cases share the hazard's loading (a case starts once it is built, others meanwhile)
        shared = _SharedLoadings() if workers > 1 and executor == "threads" else None
        tasks = _case_tasks(hazards, shared)
        plans: dict[int, list[_SensitivityRow]] = {}
        for i, t in enumerate(hazards):  # each re-run is a task of its own (both cores share them)
            assert t.hazard is not None
            plans[i] = _sensitivity_plan(t.hazard.hazard, t.hazard.project.case_options) if cfg.sensitivity else []
            variants = dict.fromkeys(v for row in plans[i] for v in row.runs if not _is_base(v, t.hazard.hazard))
            tasks += [_StudyTask(t.building, cfg, t.hazard, v) for v in variants]
        tasks += [_StudyTask(b, cfg) for b in cfg.buildings if cfg.run_design and b not in designs]
        ready = None if shared is None else lambda t: (
            t.hazard is None or t.case is None or all(shared.ready(h) for h in t.suite or (t.hazard,)))
        in_process = executor == "threads" or workers == 1  # (on processes, designs arrive with the results)
        task_fn = partial.run_task if partial is not None and in_process else _run_study_task
        if partial is not None:
            partial.expect(hazards, tasks)
        results = run_tasks(task_fn, tasks, workers=workers, cost=_cost, progress=progress, executor=executor,
                            memory=_memory, memory_budget=STUDY_MEMORY_BUDGET, ready=ready)  # fmt: skip
    done = list(zip(tasks, results, strict=True))
    case_runs = _case_runs(done)
    merged: dict[int, HazardRun] = {} if partial is None else partial.runs  # (the objects on_partial was given)
    runs = {i: merged[id(t.hazard)] if id(t.hazard) in merged else _merged_run(_hazard_parts(case_runs, t.hazard))
            for i, t in enumerate(hazards) if t.hazard is not None}  # fmt: skip
    designs.update({t.building: r for t, r in done if t.hazard is None})
    sensitivity: list[dict[str, object]] = []
    for i, rows in plans.items():
        t = hazards[i]
        assert t.hazard is not None
        variant_peaks = {u.variant: r for u, r in done if u.hazard is t.hazard and u.variant is not None}
        sensitivity += _sensitivity_rows(t.building, rows, t.hazard.hazard, runs[i], variant_peaks)
    return StudyResult(
        config=cfg,
        runs=tuple(runs.values()),
        suites=suites,
        connections=connections,
        designs={b: designs[b] for b in cfg.buildings if b in designs},
        sensitivity=sensitivity,
        runtime=time.perf_counter() - t_start,
        fidelity=_fidelity(cfg, workers, progress) if cfg.fidelity else None,
    )


def fidelity_config(cfg: StudyConfig) -> Any:
    """The :class:`~vfcc.study.sensitivity.FidelityConfig` of a study: its buildings, wind and blast settings
    (the fidelity wind duration is ``cfg.fidelity_wind_duration``, or the study's when None)."""
    from .sensitivity import FidelityConfig

    duration = cfg.wind_duration if cfg.fidelity_wind_duration is None else cfg.fidelity_wind_duration
    return FidelityConfig(buildings=cfg.buildings, wind_duration=duration, wind_seed=cfg.wind_seed,
                          wind_dt=cfg.wind_dt, blast_duration=cfg.blast_duration, blast_dt=cfg.blast_dt)  # fmt: skip


def _fidelity(cfg: StudyConfig, workers: int, progress: ProgressCallback | None) -> object:
    """The fidelity tables (issue 14) with the study's settings, on ``workers`` processes."""
    from .sensitivity import run_fidelity

    return run_fidelity(fidelity_config(cfg), workers=workers, progress=progress)


def _sensitivity_row(
    building: str, case: str, label: str, default: object, alternative: object,
    base: dict[str, float], p: dict[str, float],
) -> dict[str, object]:  # fmt: skip
    return {
        "building": building,
        "case": case,
        "choice": label,
        "default": str(default),
        "alternative": str(alternative),
        **{f"{q}_{which}": v[q] for q in ("drift", "accel", "cladding") for which, v in (("default", base),
                                                                                       ("alternative", p))},
    }  # fmt: skip
