"""Project files: one TOML file describes one whole design-and-verify problem (``vfcc run``).

A project names the building (a preset, a building file, or inline sections), the cladding, the
connection (designed by the MBD procedure, given, or the paper's Table 2), the hazards (winds,
earthquakes, blasts), the objectives, the control cases and the numerics. It is read strictly:
``schema = 1`` is required, an unknown key is an error, and every error names its key path, the value
and the valid range (:class:`~vfcc.errors.ConfigError`). ``vfcc init FILE --example NAME`` writes a
commented project (:data:`EXAMPLES`); the paper's two buildings ship as ``sac9`` and ``sac20``.

Every default that the paper does not give is documented here and listed by
:meth:`Project.assumptions` (the report prints them):

- earthquakes without a record: seeded spectrum-compatible synthetic motions of the project's design
  spectrum (``[spectrum]``; default the paper's ASCE 7-16 spectrum, T_L = 8 s ASSUMED);
- blasts: Kingery–Bulmash on the building's own facade nodes; ``preset = "paper"`` (the pulse
  back-calculated to the paper's numbers, REFERENCE §7) is an explicit choice of the paper's projects;
- simulated durations (wind 600 s, blast 8 s, synthetic motions 40 s) and steps (2 ms seismic/wind,
  0.5 ms blast): :data:`vfcc.hazards.excitations.DEFAULT_DURATIONS`, ``DEFAULT_TIME_STEPS``;
- ``[control]`` (optional: the sensors of LQG, the actuator of the semi-active cases and one more law to
  simulate): sensor noise levels and sampling of :mod:`vfcc.control.estimation` and the actuator lag
  20 ms and full range in 0.1 s of :mod:`vfcc.control.laws` (all ASSUMED). Without the section the
  semi-active cases have the paper's ideal actuator.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    ValidationError,
    ValidationInfo,
    ValidatorFunctionWrapHandler,
    field_validator,
    model_validator,
)

from vfcc._toml import Integer, Real, format_validation_error, read_toml
from vfcc.config import BuildingFile, BuildingSection, CladdingSection, model_from_config, parse_building_file
from vfcc.control.cases import CaseOptions, ConnectionParameters
from vfcc.control.estimation import (
    DEFAULT_ACCELEROMETER_NOISE,
    DEFAULT_FORCE_NOISE,
    DEFAULT_SAMPLE_TIME,
    DEFAULT_STROKE_NOISE,
    SensorLayout,
)
from vfcc.control.laws import DEFAULT_ACTUATOR_FULL_RANGE_TIME, DEFAULT_ACTUATOR_TIME_CONSTANT, Actuator
from vfcc.control.lqr import LQRWeights
from vfcc.design.optimize import OBJECTIVES, DesignSpace, OptimizeSettings, SearchOptions
from vfcc.design.procedure import DesignOptions, Objectives
from vfcc.errors import ConfigError, InvalidInputError, VfccError
from vfcc.hazards.blast import BlastScenario, blast_preset
from vfcc.hazards.excitations import (
    DEFAULT_DURATIONS,
    DEFAULT_TIME_STEPS,
    WIND_FIELD_DT,
    BlastHazard,
    HazardSpec,
    SeismicHazard,
    SyntheticMotion,
    WindHazard,
)
from vfcc.hazards.seismic import DesignSpectrum
from vfcc.hazards.wind import WindSite
from vfcc.structure import PRESET_NAMES, BuildingPreset, StructureModel, get_preset, preset_model

SCHEMA_VERSION = 1

#: Example projects shipped with the package (``vfcc init FILE --example NAME``).
EXAMPLES: tuple[str, ...] = ("sac9", "sac20", "office12")

#: Open sections (dotted path → the library dataclass whose fields are their free keys, checked by
#: ``_dataclass``); :mod:`vfcc.project_reference` documents those fields. A new open section goes here.
OPEN_SECTIONS: dict[str, type] = {"design": DesignOptions, "options": CaseOptions, "wind": WindSite}

ConnectionSource = Literal["design", "given", "paper"]
CaseLabel = Literal["un", "on", "off", "lqr", "lqg", "bangbang", "mhf", "local"]
SemiActiveLabel = Literal["lqr", "lqg", "bangbang", "mhf", "local"]


class _Strict(BaseModel):
    # a key's docstring (the string under it) is its description in the project-file reference, read
    # there on demand (vfcc.project_reference.attribute_docstrings): pydantic's use_attribute_docstrings
    # would find each class's source at import, ≈ 0.3–0.6 s of every start-up
    model_config = ConfigDict(extra="forbid", frozen=True)


class _Open(BaseModel):
    """A section whose extra keys are checked against a dataclass of the library (see ``_dataclass``)."""

    model_config = ConfigDict(extra="allow", frozen=True)  # docstrings as in _Strict


class BuildingRef(_Strict):
    """``[building]``: ``preset = "sac9"``, ``file = "my-building.toml"``, or the inline fields."""

    preset: str | None = None
    """A shipped building: "sac9" or "sac20" (the paper's); one of preset, file or the inline fields."""
    file: str | None = None
    """A building TOML file (`vfcc.config` format), relative to the project file."""
    floor_masses: list[float] | None = None
    """Inline building: floor masses, floor 1 to roof [kg]."""
    story_heights: list[float] | None = None
    """Inline building: story heights, story 1 to top [m]."""
    story_stiffnesses: list[float] | None = None
    """Inline building: lateral story stiffnesses [N/m]."""
    damping_ratio: float = 0.02
    """Inline building: damping ratio of mode 1 [-] (ASSUMED 2 %)."""
    damping: Literal["stiffness", "rayleigh"] = "stiffness"
    """Inline building: stiffness-proportional or Rayleigh damping."""
    rayleigh_modes: tuple[int, int] = (1, 2)
    """Inline building: the two modes of Rayleigh damping [-]."""

    @model_validator(mode="after")
    def _one_source(self) -> BuildingRef:
        inline = [self.floor_masses, self.story_heights, self.story_stiffnesses]
        given = [self.preset is not None, self.file is not None, any(x is not None for x in inline)]
        if sum(given) != 1:
            raise ValueError("give exactly one of preset, file, or floor_masses/story_heights/story_stiffnesses")
        if given[2] and any(x is None for x in inline):
            raise ValueError("an inline building needs floor_masses, story_heights and story_stiffnesses")
        if self.preset is not None and self.preset.lower() not in PRESET_NAMES:
            raise ValueError(f"unknown preset {self.preset!r}; valid: {', '.join(PRESET_NAMES)}")
        return self


class ConnectionRef(_Strict):
    """``[connection]``: ``source = "design"`` (MBD procedure), ``"given"`` (these values) or ``"paper"``.

    Given values: ``tuning_ratio`` f (eq. 28) or ``k_ce`` [N/m]; ``capacity`` F_cp per connection [N];
    ``spacing`` l_c, ``gap`` l_cr, ``thickness`` l_r [m] (two of three); ``bumper_stiffness`` k_r
    [N/m^2.65] (default 10^4 k_c, the paper's rule). ``damping`` c_c0 per node [N s/m] (ASSUMED 0),
    ``conventional_connectors_per_floor`` for the UN case (ASSUMED 10), ``panel_mass``.
    """

    source: ConnectionSource = "design"
    """Where the connection comes from: the MBD procedure, the values below, or the paper's Table 2."""
    tuning_ratio: float | None = Field(default=None, gt=0)
    """Given: tuning ratio f of eq. 28 [-] (or k_ce)."""
    k_ce: float | None = Field(default=None, gt=0)
    """Given: modal cladding stiffness k_ce [N/m] (or tuning_ratio)."""
    capacity: float | None = Field(default=None, gt=0)
    """Given: friction capacity F_cp per connection [N]."""
    spacing: float | None = Field(default=None, gt=0)
    """Given: structure–cladding spacing l_c [m] (two of spacing, gap, thickness)."""
    gap: float | None = Field(default=None, gt=0)
    """Given: cladding–rubber distance l_cr [m]."""
    thickness: float | None = Field(default=None, gt=0)
    """Given: rubber bumper thickness l_r [m]."""
    bumper_stiffness: float | None = Field(default=None, gt=0)
    """Given: bumper stiffness k_r [N/m^2.65] (default 10^4 k_c, the paper's rule)."""
    damping: float = Field(default=0.0, ge=0)
    """Viscous damping c_c0 of a connection per node [N s/m] (ASSUMED 0)."""
    conventional_connectors_per_floor: int | None = Field(default=None, ge=1)
    """Conventional connectors per floor of the UN case [-] (ASSUMED 10 for a user building)."""
    panel_mass: Literal["lumped", "rigid_bar"] = "lumped"
    """Panel mass model: lumped at the nodes or a rigid bar."""

    @model_validator(mode="after")
    def _given_values(self) -> ConnectionRef:
        if self.source != "given":
            named = [k for k in ("tuning_ratio", "k_ce", "capacity", "spacing", "gap", "thickness",
                                 "bumper_stiffness") if getattr(self, k) is not None]  # fmt: skip
            if named:
                raise ValueError(f"{', '.join(named)} only with source = 'given' (source is {self.source!r})")
            return self
        if (self.tuning_ratio is None) == (self.k_ce is None):
            raise ValueError("source = 'given' needs exactly one of tuning_ratio and k_ce")
        if self.capacity is None:
            raise ValueError("source = 'given' needs capacity (F_cp per connection [N])")
        if sum(x is not None for x in (self.spacing, self.gap, self.thickness)) < 2:
            raise ValueError("source = 'given' needs two of spacing (l_c), gap (l_cr), thickness (l_r)")
        return self


class ObjectivesSection(_Strict):
    """``[objectives]`` (paper §4.2, §5.2.2): allowables and the facade spacing.

    ``wind_acceleration``: ``"eq27"`` (comfort limit of eq. 27 with ``return_period`` Q) or a value
    [m/s²]. ``spacing`` l_c and ``gap`` l_cr [m] are the design's structure–cladding and
    cladding–rubber spacings (defaults for a user building ASSUMED 0.45 / 0.30 m); ``spacing_max`` the
    upper bound of design option 1 [m]; ``bumper_ratio``: x_r,max ≤ ratio · l_r under blast.
    """

    wind_drift: float = Field(default=0.004, gt=0, lt=1)
    """Allowable interstory drift ratio under wind [-] (paper: 0.4 %)."""
    wind_acceleration: float | Literal["eq27"] = "eq27"
    """Allowable peak floor acceleration under wind [m/s²], or "eq27" (the comfort limit of eq. 27)."""
    return_period: float = Field(default=50.0, gt=0)
    """Return period Q of the eq. 27 comfort limit [yr]."""
    seismic_drift: float = Field(default=0.01, gt=0, lt=1)
    """Allowable interstory drift ratio under earthquakes [-] (paper: 1 %)."""
    spacing: float | None = Field(default=None, gt=0)
    """Structure–cladding spacing l_c of the design [m] (user building: ASSUMED 0.45 m)."""
    gap: float | None = Field(default=None, gt=0)
    """Cladding–rubber distance l_cr of the design [m] (user building: ASSUMED 0.30 m)."""
    spacing_max: float = Field(default=1.0, gt=0)
    """Upper bound of l_c in design option 1 [m]."""
    bumper_ratio: float = Field(default=0.8, gt=0, le=1)
    """Bumper limit under blast: x_r,max ≤ bumper_ratio · l_r [-]."""

    @model_validator(mode="after")
    def _positive_acceleration(self) -> ObjectivesSection:
        if isinstance(self.wind_acceleration, float) and not self.wind_acceleration > 0:
            raise ValueError(f"wind_acceleration = {self.wind_acceleration}; valid: 'eq27' or > 0 m/s2")
        return self


class WindEntry(_Open):
    """``[[wind]]``: ``name``, ``drag_coefficient`` C_d, ``duration`` [s], ``seed``, ``field_dt`` [s],
    ``start_at_mean``, and any :class:`vfcc.hazards.wind.WindSite` field (gust_speed, roughness_length…)."""

    name: str = "Wind"
    """Label of the event (file names, report rows)."""
    drag_coefficient: float | None = Field(default=None, gt=0)
    """Drag coefficient C_d of the facade [-] (presets: the paper's; user building ASSUMED 1.3)."""
    duration: float = Field(default=DEFAULT_DURATIONS["wind"], gt=0)
    """Simulated duration [s]."""
    seed: int = Field(default=1, ge=0)
    """Seed of the turbulent wind field [-]."""
    field_dt: float = Field(default=WIND_FIELD_DT, gt=0)
    """Time step of the generated wind field [s] (interpolated to the integration step)."""
    start_at_mean: bool = True
    """Start the building displaced under the mean wind (no start-up transient)."""


class SyntheticEntry(_Strict):
    """``synthetic = {seed = 1, duration = 40}`` of an earthquake: a motion of the project's spectrum."""

    seed: int = Field(default=2020, ge=0)
    """Seed of the synthetic motion [-]."""
    duration: float = Field(default=DEFAULT_DURATIONS["synthetic"], gt=0)
    """Duration of the motion [s]."""
    match_iterations: int = Field(default=6, ge=0)
    """Spectral-matching iterations to the design spectrum [-]."""


class EarthquakeEntry(_Strict):
    """``[[earthquake]]``: ``record`` (PEER AT2, relative to the project file) or ``synthetic``;
    ``scaling`` ``"factor"`` (× ``scale_factor``), ``"design"`` (to the spectrum at T1) or ``"none"``;
    ``duration`` truncates [s]."""

    name: str
    """Label of the event (file names, report rows)."""
    record: str | None = None
    """A PEER NGA AT2 record, relative to the project file (or synthetic)."""
    synthetic: SyntheticEntry | None = None
    """A synthetic motion of the project's design spectrum (or record)."""
    scaling: Literal["factor", "design", "none"] | None = None
    """Scaling: × scale_factor, to the design spectrum at T1, or none (default: factor when scale_factor
    or synthetic is given, else design)."""
    scale_factor: float | None = Field(default=None, gt=0)
    """Amplitude factor with scaling = "factor" [-]."""
    duration: float | None = Field(default=None, gt=0)
    """Truncate the record to this duration [s]."""

    @model_validator(mode="after")
    def _one_motion(self) -> EarthquakeEntry:
        if (self.record is None) == (self.synthetic is None):
            raise ValueError("give exactly one of record and synthetic")
        if self.scale_factor is not None and self.scaling not in (None, "factor"):
            raise ValueError(f"scale_factor only with scaling = 'factor' (scaling is {self.scaling!r})")
        return self


class EarthquakesSection(_Strict):
    """``[earthquakes]``: ``paper_suite = true`` adds the paper's EQ1–EQ6 (Table 1), found in the
    records folder (``vfcc run --records DIR``) or synthetic where absent; ``scaling`` of that suite
    (``"paper"``: Table 1 factors; ``"design"``: to the spectrum)."""

    paper_suite: bool = False
    """Add the paper's EQ1–EQ6 (Table 1): records from `vfcc run --records DIR`, synthetic where absent."""
    scaling: Literal["paper", "design"] = "paper"
    """Scaling of the suite: the Table 1 factors or to the design spectrum."""
    synthetic_seed: int = Field(default=2020, ge=0)
    """Seed of the synthetic stand-ins of absent records [-]."""
    synthetic_duration: float = Field(default=DEFAULT_DURATIONS["synthetic"], gt=0)
    """Duration of the synthetic stand-ins [s]."""
    record_duration: float | None = Field(default=None, gt=0)
    """Truncate the suite's records to this duration [s]."""


class SpectrumSection(_Strict):
    """``[spectrum]``: ASCE 7-16 design spectrum S_DS, S_D1 [g], T_L [s] (design, synthetic motions, scaling)."""

    sds: float = Field(default=0.667, gt=0)
    """Short-period design spectral acceleration S_DS [g]."""
    sd1: float = Field(default=0.267, gt=0)
    """One-second design spectral acceleration S_D1 [g]."""
    tl: float = Field(default=8.0, gt=0)
    """Long-period transition period T_L [s] (ASSUMED 8 s)."""


class BlastEntry(_Strict):
    """``[[blast]]``: ``charge_mass`` W [kg TNT], ``standoff`` R [m], ``charge_height`` [m] (Kingery–
    Bulmash on the facade nodes), or ``preset = "paper" | "standard"``; ``duration`` simulated [s]."""

    name: str = "Blast"
    """Label of the event (file names, report rows)."""
    preset: Literal["paper", "standard"] | None = None
    """A shipped scenario instead of charge_mass/standoff ("paper": the pulse
    back-calculated to the paper's numbers, RECONSTRUCTED)."""
    charge_mass: float | None = Field(default=None, gt=0)
    """TNT-equivalent charge mass W [kg]."""
    standoff: float | None = Field(default=None, gt=0)
    """Standoff distance R to the facade [m]."""
    charge_height: float = Field(default=0.0, ge=0)
    """Height of the charge above the ground [m]."""
    pressure_model: Literal["kb", "mills", "newmark", "kinney-graham"] = "kb"
    """Peak reflected pressure model (Kingery–Bulmash, Mills, Newmark, Kinney–Graham)."""
    duration_model: Literal["kb", "triangle", "kinney-graham"] = "kb"
    """Positive-phase duration model."""
    duration: float = Field(default=DEFAULT_DURATIONS["blast"], gt=0)
    """Simulated duration [s]."""

    @model_validator(mode="after")
    def _scenario(self) -> BlastEntry:
        if self.preset is None and (self.charge_mass is None or self.standoff is None):
            raise ValueError("give charge_mass and standoff, or preset = 'paper' | 'standard'")
        if self.preset is not None and (self.charge_mass is not None or self.standoff is not None):
            raise ValueError("give either a preset or charge_mass/standoff, not both")
        return self


class CasesSection(_Strict):
    """``[cases]``: control cases simulated under wind and earthquakes (``names``) and blasts
    (``blast``; the paper runs no LQR under blast); LQR ``weights`` ``"paper"`` (presets) or
    ``"uniform"`` with ``state_weight`` and ``input_weight`` (R_x = q I, R_f = r I)."""

    names: list[CaseLabel] = ["un", "on", "lqr"]
    """Control cases under wind and earthquakes: UN (conventional), ON, OFF, LQR."""
    blast: list[CaseLabel] = ["un", "on"]
    """Control cases under blast (the paper runs no LQR under blast)."""
    weights: Literal["paper", "uniform"] | None = None
    """LQR weights: the paper's (presets only) or uniform R_x = q I, R_f = r I (default: paper for presets,
    else uniform)."""
    state_weight: float = Field(default=1.0, gt=0)
    """Uniform LQR state weight q [-]."""
    input_weight: float | None = Field(default=None, gt=0)
    """Uniform LQR input weight r; required for uniform weights with an LQR case."""


class ControlSection(_Strict):
    """``[control]``: what the semi-active cases measure and actuate, and one more law to simulate.

    ``controller`` (``lqr``, ``lqg``, ``bangbang``, ``mhf`` or ``local``) is added to ``[cases] names``
    (wind and earthquakes). Sensors of LQG (:class:`vfcc.control.estimation.SensorLayout`):
    ``accelerometer_floors`` (1 = first floor … n = roof; default every floor), ``strokes`` (a stroke
    sensor on every connection), ``accelerometer_noise`` [m/s2 RMS], ``stroke_noise`` [m RMS],
    ``force_noise`` (load cells) [N RMS], ``sample_time`` [s], ``seed`` (simulated noise). Actuator of
    every semi-active case (:class:`vfcc.control.laws.Actuator`): ``actuator_time_constant`` τ [s] and
    ``actuator_full_range_time`` [s] (0 = ideal). Defaults ASSUMED (see the module notes).
    """

    controller: SemiActiveLabel | None = None
    """One more semi-active law, added to ``[cases] names`` (wind and earthquakes)."""
    accelerometer_floors: list[int] | None = None
    """LQG: floors with an accelerometer, 1 = first floor … n = roof [-] (default every floor)."""
    strokes: bool = True
    """LQG: a stroke sensor on every connection."""
    accelerometer_noise: float = DEFAULT_ACCELEROMETER_NOISE
    """LQG: accelerometer noise RMS [m/s2] (ASSUMED)."""
    stroke_noise: float = DEFAULT_STROKE_NOISE
    """LQG: stroke-sensor noise RMS [m] (ASSUMED)."""
    force_noise: float = DEFAULT_FORCE_NOISE
    """LQG: load-cell noise RMS [N] (ASSUMED)."""
    sample_time: float = DEFAULT_SAMPLE_TIME
    """LQG: sensor sampling interval [s] (ASSUMED)."""
    seed: int = 0
    """Seed of the simulated sensor noise [-]."""
    actuator_time_constant: float = DEFAULT_ACTUATOR_TIME_CONSTANT
    """Actuator lag τ of every semi-active case [s] (0 = ideal; ASSUMED)."""
    actuator_full_range_time: float = DEFAULT_ACTUATOR_FULL_RANGE_TIME
    """Actuator time from zero to full capacity [s] (0 = ideal; ASSUMED)."""


#: Sampling of the saved histories per hazard kind [s] (ASSUMED). Earthquakes and blasts: 20 ms (≥ 10
#: samples per period of every mode below 5 Hz). Wind: 0.1 s — its loads have no content above the
#: field's 5 Hz cut-off and the responses that matter (T1 = 2.3–3.8 s of the paper's buildings) get
#: ≥ 20 samples per period, while the six 600-s wind runs at 20 ms made 70 of the 124 MB ``vfcc reproduce``
#: wrote. Peaks are always taken over every integration step before the history is sampled.
DEFAULT_HISTORY_DTS: dict[str, float] = {"seismic": 0.02, "wind": 0.1, "blast": 0.02}


class NumericsSection(_Strict):
    """``[numerics]``: integration steps [s], history sampling per hazard [s], saved histories."""

    seismic_dt: float = Field(default=DEFAULT_TIME_STEPS["seismic"], gt=0)
    """Integration step under earthquakes [s]."""
    wind_dt: float = Field(default=DEFAULT_TIME_STEPS["wind"], gt=0)
    """Integration step under wind [s]."""
    blast_dt: float = Field(default=DEFAULT_TIME_STEPS["blast"], gt=0)
    """Integration step under blast [s]."""
    seismic_history_dt: float = Field(default=DEFAULT_HISTORY_DTS["seismic"], gt=0)
    """Sampling interval of the saved histories under earthquakes [s] (peaks use every step)."""
    wind_history_dt: float = Field(default=DEFAULT_HISTORY_DTS["wind"], gt=0)
    """Sampling interval of the saved histories under wind [s] (peaks use every step)."""
    blast_history_dt: float = Field(default=DEFAULT_HISTORY_DTS["blast"], gt=0)
    """Sampling interval of the saved histories under blast [s] (peaks use every step)."""
    history_dt: float | None = Field(default=None, gt=0)
    """One sampling interval for the histories of every hazard whose own ``*_history_dt`` is not set [s]."""
    save_histories: bool = True
    """Write the netCDF histories (histories/*.nc)."""

    def history_dts(self) -> dict[str, float]:
        """Sampling of the saved histories per hazard kind [s]: the kind's key if set in the file, else
        ``history_dt`` if set, else :data:`DEFAULT_HISTORY_DTS`."""
        given = self.model_fields_set
        out = {}
        for kind in DEFAULT_HISTORY_DTS:
            key = f"{kind}_history_dt"
            out[kind] = getattr(self, key) if key in given or self.history_dt is None else self.history_dt
        return out


_SPACE, _SEARCH = DesignSpace(), SearchOptions()
_BOUNDS = {"gt": ">", "ge": ">=", "lt": "<", "le": "<="}
_KINDS = {"int_type": "an integer", "float_type": "a number", "list_type": "a list", "string_type": "a name"}


class OptimizeSection(_Strict):
    """``[optimize]`` (``vfcc optimize PROJECT.toml --out DIR``): the Pareto search of the connection.

    The decision variables f, xi_c, l_cr, l_r and k_r are searched within ``[low, high]`` ranges
    (ASSUMED defaults, wide around the paper's designs) by NSGA-II on the analytical route, against
    every check of the MBD procedure with the project's ``[objectives]`` as allowables and its hazards
    as the design events. ``verify`` names the Pareto points then simulated on the project's hazards.
    """

    objectives: list[str] = Field(
        default=list(_SEARCH.objectives),
        description=f"Quantities minimised, 1 to {len(OBJECTIVES)} of: {', '.join(OBJECTIVES)} "
        "(l_c = l_cr + l_r [m], F_cp per connection [N], peak responses [-, m/s2, m]).",
    )
    f: list[Real] = Field(default=list(_SPACE.f), description="Range (low, high) of the tuning ratio f of eq. 28 [-].")
    xi_c: list[Real] = Field(
        default=list(_SPACE.xi_c), description="Range (low, high) of the connection damping ratio xi_c (eq. 30) [-]."
    )
    l_cr: list[Real] = Field(default=list(_SPACE.l_cr), description="Range (low, high) of the gap l_cr [m].")
    l_r: list[Real] = Field(default=list(_SPACE.l_r), description="Range (low, high) of the bumper thickness l_r [m].")
    k_r: list[Real] = Field(
        default=list(_SPACE.k_r),
        description="Range (low, high) of the bumper stiffness k_r, searched on log10 [N/m^2.65].",
    )
    pop_size: Integer = Field(default=_SEARCH.pop_size, ge=4, description="NSGA-II population [designs].")
    generations: Integer = Field(default=_SEARCH.generations, ge=1, description="NSGA-II generations [-].")
    seed: Integer = Field(default=_SEARCH.seed, ge=0, description="Seed of the optimiser's random draws [-].")
    clearance_margin: Real = Field(
        default=1.0, gt=0, le=1, description="No contact means l_cr,max <= margin x l_cr (< 1 covers the "
        "analytical route's optimism) [-].",
    )  # fmt: skip
    verify: list[str] = Field(
        default=[], description="Designs simulated on the project's hazards after the search: knee, reference "
        "(the project's own connection) and min_<objective> [-].",
    )  # fmt: skip

    @field_validator("*", mode="wrap")
    @classmethod
    def _name_the_value(cls, value: Any, handler: ValidatorFunctionWrapHandler, info: ValidationInfo) -> Any:
        """A bad value's message names the value and the valid range, as the library's errors do."""
        try:
            return handler(value)
        except ValidationError as exc:
            err = exc.errors()[0]
            ctx = err.get("ctx") or {}
            bound = next((f"{sym} {ctx[k]}" for k, sym in _BOUNDS.items() if k in ctx), None)
            why = bound or _KINDS.get(str(err["type"]), str(err["msg"]))
            if why == "a list":
                why = "a list of names" if info.field_name in ("objectives", "verify") else "a list [low, high]"
            raise ValueError(f"{value!r} is invalid; valid: {why}") from None


class ProjectFile(_Strict):
    """The whole project file (validated once; see the module docstring)."""

    schema_: int = Field(alias="schema")
    """Version of the project-file format [-]; required, must be 1."""
    name: str = "project"
    """Name of the project (report title, file names)."""
    description: str = ""
    """Free text shown in the report."""
    building: BuildingRef
    """The building: a preset, a building file, or inline floors."""
    cladding: CladdingSection | None = None
    """Cladding panels; required for an inline building, an override of a preset's or a file's otherwise."""
    connection: ConnectionRef = ConnectionRef()
    """The cladding connection."""
    objectives: ObjectivesSection = ObjectivesSection()
    """Performance objectives of the design."""
    design: _Open = _Open()
    """Options of the motion-based design procedure."""
    options: _Open = _Open()
    """Modelling choices of the control cases that the paper does not state (all ASSUMED, reported)."""
    spectrum: SpectrumSection = SpectrumSection()
    """The design spectrum."""
    wind: list[WindEntry] = []
    """Wind events (any number)."""
    earthquake: list[EarthquakeEntry] = []
    """Earthquake events (any number)."""
    earthquakes: EarthquakesSection = EarthquakesSection()
    """The paper's earthquake suite."""
    blast: list[BlastEntry] = []
    """Blast events (any number)."""
    cases: CasesSection = CasesSection()
    """Control cases and LQR weights."""
    control: ControlSection | None = None
    """What the semi-active cases measure and actuate (LQG sensors, the actuator), and one more law to simulate."""
    numerics: NumericsSection = NumericsSection()
    """Integration steps and saved outputs."""
    optimize: OptimizeSection = OptimizeSection()
    """The Pareto search of the connection (``vfcc optimize PROJECT.toml``)."""

    @model_validator(mode="after")
    def _schema(self) -> ProjectFile:
        if self.schema_ != SCHEMA_VERSION:
            raise ValueError(f"schema = {self.schema_}; valid: {SCHEMA_VERSION}")
        return self


# ------------------------------------------------------------------------------------------- resolved
@dataclass(frozen=True, eq=False)
class Numerics:
    """Integration steps and history sampling per hazard kind [s] and whether histories are kept."""

    time_steps: Mapping[str, float]
    history_dts: Mapping[str, float] = field(default_factory=lambda: dict(DEFAULT_HISTORY_DTS))
    save_histories: bool = True

    def history_dt(self, kind: str) -> float:
        """Sampling of the saved histories of a hazard of ``kind`` (``seismic``, ``wind``, ``blast``) [s]."""
        return float(self.history_dts.get(kind, DEFAULT_HISTORY_DTS[kind]))


@dataclass(frozen=True, eq=False)
class Project:
    """A validated project: everything :func:`vfcc.study.pipeline.run_project` needs.

    Attributes
    ----------
    name, description, source:
        Labels and the file it came from ("" when built in code).
    model:
        The structure–cladding model (its connection is the nominal one; cases rebuild it).
    preset:
        The preset behind the building, or None for a user building.
    connection_source:
        ``"design"``, ``"given"`` or ``"paper"``; ``connection`` holds the given/paper values.
    objectives, design_options:
        Inputs of :func:`vfcc.design.procedure.motion_based_design`.
    winds, earthquakes, blasts:
        Hazard specs of :mod:`vfcc.hazards.excitations` (the paper suite is added by the pipeline).
    spectrum:
        The design spectrum (design route, synthetic motions, design scaling).
    paper_suite:
        The ``[earthquakes]`` section (the paper's EQ1–EQ6 when ``paper_suite.paper_suite``).
    cases, blast_cases:
        Control cases simulated.
    weights:
        LQR weights (None: the paper's for presets).
    case_options:
        Unstated modelling choices (:class:`vfcc.control.cases.CaseOptions`).
    connectors_per_floor:
        Conventional connectors per floor of the UN case.
    numerics:
        :class:`Numerics`.
    assumed:
        Names of the defaults used that the paper does not give (the report lists them).
    optimize:
        The ``[optimize]`` search (:class:`vfcc.design.optimize.OptimizeSettings`; defaults when absent).
    explicit:
        Dotted keys the project file sets (``objectives.wind_drift``, ``wind[0].gust_speed``); the report's
        assumptions table marks them PROJECT and every other value as a default.
    """

    name: str
    description: str
    source: str
    model: StructureModel
    preset: BuildingPreset | None
    connection_source: ConnectionSource
    connection: ConnectionParameters | None
    objectives: Objectives
    design_options: DesignOptions
    winds: tuple[WindHazard, ...]
    earthquakes: tuple[SeismicHazard, ...]
    blasts: tuple[BlastHazard, ...]
    spectrum: DesignSpectrum
    paper_suite: EarthquakesSection
    cases: tuple[str, ...]
    blast_cases: tuple[str, ...]
    weights: LQRWeights | None
    case_options: CaseOptions
    connectors_per_floor: int | None
    numerics: Numerics
    assumed: tuple[str, ...] = field(default=())
    preset_exact: bool = False
    optimize: OptimizeSettings = field(default_factory=OptimizeSettings)
    explicit: frozenset[str] = frozenset()

    def uses_preset_model(self) -> bool:
        """True when the building is a preset exactly as shipped (no cladding override)."""
        return self.preset is not None and self.preset_exact

    @property
    def hazards(self) -> tuple[HazardSpec, ...]:
        """Winds, then earthquakes, then blasts (the paper suite not included)."""
        return (*self.winds, *self.earthquakes, *self.blasts)


def _dataclass(cls: type, values: Mapping[str, Any], where: str, source: str, **fixed: Any) -> Any:
    """``cls(**values, **fixed)`` with unknown keys and bad values as ConfigErrors naming ``where.key``."""
    names = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(values) - names)
    if unknown:
        raise ConfigError(source, f"unknown key '{where}.{unknown[0]}'; valid keys: {', '.join(sorted(names))}")
    try:
        return cls(**{k: (tuple(v) if isinstance(v, list) else v) for k, v in values.items()}, **fixed)
    except InvalidInputError as exc:
        raise ConfigError(source, f"'{where}.{exc.field}' = {exc.value!r}; valid: {exc.valid}") from None
    except (TypeError, ValueError) as exc:
        raise ConfigError(source, f"'{where}': {exc}") from None


def _model(cfg: ProjectFile, base: Path, source: str) -> tuple[StructureModel, BuildingPreset | None]:
    b = cfg.building
    if b.preset is not None:
        preset = get_preset(b.preset.lower())
        if cfg.cladding is not None:
            section = BuildingSection(
                floor_masses=list(preset.building.floor_masses), story_heights=list(preset.building.story_heights),
                story_stiffnesses=list(preset.building.story_stiffnesses),
                damping_ratio=preset.building.damping_ratio,
            )  # fmt: skip
            return model_from_config(BuildingFile(name=preset.name, building=section, cladding=cfg.cladding),
                                     source=source), preset  # fmt: skip
        return preset_model(preset.name), preset
    if b.file is not None:
        path = (base / b.file).resolve()
        building_file = parse_building_file(path)
        if cfg.cladding is not None:
            building_file = building_file.model_copy(update={"cladding": cfg.cladding})
        return model_from_config(building_file, source=str(path)), None
    if cfg.cladding is None:
        raise ConfigError(source, "missing key 'cladding' (facade_length [m]) for an inline building")
    section = BuildingSection(
        floor_masses=b.floor_masses or [], story_heights=b.story_heights or [],
        story_stiffnesses=b.story_stiffnesses or [], damping_ratio=b.damping_ratio, damping=b.damping,
        rayleigh_modes=b.rayleigh_modes,
    )  # fmt: skip
    return model_from_config(BuildingFile(name=cfg.name, building=section, cladding=cfg.cladding), source=source), None


def _connection(cfg: ProjectFile, model: StructureModel, preset: BuildingPreset | None, source: str) -> Any:
    c = cfg.connection
    if c.source == "paper":
        if preset is None:
            raise ConfigError(source, "'connection.source' = 'paper'; valid only for a preset building (sac9, sac20)")
        return ConnectionParameters.from_paper(preset)
    if c.source == "design":
        return None
    from vfcc.design.equations import cladding_modal_stiffness

    q = model.modal_quantities()
    k_ce = c.k_ce if c.k_ce is not None else cladding_modal_stiffness(f=float(c.tuning_ratio or 0.0), mu=q.mu,
                                                                       k_se=q.k_se)  # fmt: skip
    l_c, l_cr, l_r = c.spacing, c.gap, c.thickness
    l_c = l_c if l_c is not None else float(l_cr) + float(l_r)  # type: ignore[arg-type]
    l_cr = l_cr if l_cr is not None else l_c - float(l_r)  # type: ignore[arg-type]
    l_r = l_r if l_r is not None else l_c - l_cr
    k_r = c.bumper_stiffness if c.bumper_stiffness is not None else 1e4 * k_ce / 2.0  # paper: k_r = 10^4 k_c
    try:
        return ConnectionParameters(
            k_ce=k_ce, capacity=c.capacity, spacing=l_c, gap=l_cr, thickness=l_r,  # type: ignore[arg-type]
            bumper_stiffness=k_r, connection_damping=c.damping, source="project file (given)",
        )  # fmt: skip
    except InvalidInputError as exc:
        raise ConfigError(source, f"'connection.{exc.field}' = {exc.value!r}; valid: {exc.valid}") from None


def _objectives(cfg: ProjectFile, preset: BuildingPreset | None, conn: Any, source: str) -> Objectives:
    o = cfg.objectives
    defaults = (preset.paper.l_c, preset.paper.l_cr) if preset is not None else (0.45, 0.30)  # ASSUMED (user)
    if conn is not None:
        defaults = (conn.spacing, conn.gap)
    accel = None if o.wind_acceleration == "eq27" else float(o.wind_acceleration)
    try:
        return Objectives(
            l_c=o.spacing if o.spacing is not None else defaults[0],
            l_cr=o.gap if o.gap is not None else defaults[1],
            wind_drift=o.wind_drift, seismic_drift=o.seismic_drift, wind_accel=accel,
            return_period=o.return_period, l_c_max=o.spacing_max, bumper_ratio=o.bumper_ratio,
        )  # fmt: skip
    except InvalidInputError as exc:
        key = {"l_c": "spacing", "l_cr": "gap", "l_c_max": "spacing_max"}.get(exc.field, exc.field)
        raise ConfigError(source, f"'objectives.{key}' = {exc.value!r}; valid: {exc.valid}") from None


def _winds(cfg: ProjectFile, preset: BuildingPreset | None, source: str) -> tuple[WindHazard, ...]:
    out = []
    for i, w in enumerate(cfg.wind):
        site = _dataclass(WindSite, w.model_extra or {}, f"wind[{i}]", source)
        drag = w.drag_coefficient if w.drag_coefficient is not None else (
            preset.paper.drag_coefficient if preset is not None else 1.3)  # fmt: skip
        out.append(WindHazard(name=w.name, site=site, drag_coefficient=drag, duration=w.duration, seed=w.seed,
                              field_dt=w.field_dt, start_at_mean=w.start_at_mean))  # fmt: skip
    return tuple(out)


def _earthquakes(cfg: ProjectFile, base: Path, spectrum: DesignSpectrum, source: str) -> tuple[SeismicHazard, ...]:
    out = []
    for i, e in enumerate(cfg.earthquake):
        scaling = e.scaling or ("factor" if e.scale_factor is not None or e.synthetic is not None else "design")
        record = None
        if e.record is not None:
            record = (base / e.record).resolve()
            if not record.is_file():
                raise ConfigError(source, f"'earthquake[{i}].record' = {e.record!r}; valid: an existing AT2 file")
        syn = None
        if e.synthetic is not None:
            syn = SyntheticMotion(spectrum=spectrum, duration=e.synthetic.duration, seed=e.synthetic.seed,
                                  match_iterations=e.synthetic.match_iterations)  # fmt: skip
        out.append(SeismicHazard(name=e.name, record=record, synthetic=syn, scaling=scaling,
                                 scale_factor=e.scale_factor or 1.0, spectrum=spectrum,
                                 duration=e.duration))  # fmt: skip
    return tuple(out)


def _blasts(cfg: ProjectFile, source: str) -> tuple[BlastHazard, ...]:
    out = []
    for i, b in enumerate(cfg.blast):
        try:
            if b.preset is not None:
                scenario = blast_preset(b.preset)
            else:
                scenario = BlastScenario(
                    charge_mass=float(b.charge_mass), standoff=float(b.standoff),  # type: ignore[arg-type]
                    charge_height=b.charge_height, pressure_model=b.pressure_model,
                    duration_model=b.duration_model, name=b.name,
                )  # fmt: skip
        except InvalidInputError as exc:
            raise ConfigError(source, f"'blast[{i}].{exc.field}' = {exc.value!r}; valid: {exc.valid}") from None
        out.append(BlastHazard(name=b.name, scenario=scenario, duration=b.duration))
    return tuple(out)


def _weights(cfg: ProjectFile, model: StructureModel, preset: BuildingPreset | None, source: str) -> Any:
    c = cfg.cases
    kind = c.weights or ("paper" if preset is not None else "uniform")
    if kind == "paper":
        if preset is None:
            raise ConfigError(source, "'cases.weights' = 'paper'; valid only for presets; use 'uniform'")
        return None
    if c.input_weight is None:
        gain_laws = {"lqr", "lqg", "bangbang", "local"}  # designed from the LQR gain (vfcc.control.controllers)
        used = sorted(gain_laws & {*_case_names(cfg), *c.blast})
        if used:
            raise ConfigError(source, f"missing key 'cases.input_weight' (R_f = r I) for uniform LQR weights "
                                      f"(cases {', '.join(used)})")  # fmt: skip
        return None
    import numpy as np

    n = model.n
    return LQRWeights(state=c.state_weight * np.eye(6 * n), input=c.input_weight * np.eye(2 * n))


def _control_options(cfg: ProjectFile, options: CaseOptions, n_stories: int, source: str) -> CaseOptions:
    """``options`` with the sensors and actuator of ``[control]`` (unchanged without the section)."""
    c = cfg.control
    if c is None:
        return options
    sensors = {k: getattr(c, k) for k in ("accelerometer_floors", "strokes", "accelerometer_noise", "stroke_noise",
                                           "force_noise", "sample_time", "seed")}  # fmt: skip
    layout = _dataclass(SensorLayout, sensors, "control", source)
    try:
        layout.floors(n_stories)
        actuator = Actuator(time_constant=c.actuator_time_constant, full_range_time=c.actuator_full_range_time)
    except InvalidInputError as exc:
        key = exc.field if exc.field == "accelerometer_floors" else f"actuator_{exc.field}"
        raise ConfigError(source, f"'control.{key}' = {exc.value!r}; valid: {exc.valid}") from None
    return dataclasses.replace(options, sensors=layout, actuator=actuator)


def _case_names(cfg: ProjectFile) -> tuple[str, ...]:
    """``[cases] names`` and ``[control] controller`` (once each, in that order)."""
    extra = [cfg.control.controller] if cfg.control is not None and cfg.control.controller is not None else []
    return tuple(dict.fromkeys([*cfg.cases.names, *extra]))


def _assumed(cfg: ProjectFile, preset: BuildingPreset | None) -> tuple[str, ...]:
    notes = []
    if preset is None and cfg.objectives.spacing is None and cfg.connection.spacing is None:
        notes.append("objectives.spacing l_c = 0.45 m, gap l_cr = 0.30 m (ASSUMED for a user building)")
    if preset is None and cfg.connection.conventional_connectors_per_floor is None:
        notes.append("UN case: 10 conventional connectors per floor (ASSUMED)")
    if any(w.drag_coefficient is None for w in cfg.wind) and preset is None:
        notes.append("wind drag coefficient C_d = 1.3 (ASSUMED)")
    if cfg.spectrum == SpectrumSection():
        notes.append("design spectrum: the paper's S_DS = 0.667 g, S_D1 = 0.267 g, T_L = 8 s (T_L ASSUMED)")
    if any(b.preset == "paper" for b in cfg.blast):
        notes.append("blast: the paper's calibrated pulse (98.6 kPa, 15 ms at the ground node; RECONSTRUCTED)")
    c = cfg.control
    if c is not None:
        given = c.model_fields_set
        if not {"actuator_time_constant", "actuator_full_range_time"} <= given:
            notes.append(f"actuator of the semi-active cases: {c.actuator_time_constant * 1e3:g} ms lag, full range "
                         f"in {c.actuator_full_range_time:g} s (ASSUMED: no published VFCC actuator data)")  # fmt: skip
        if not {"accelerometer_noise", "stroke_noise", "force_noise", "sample_time"} <= given:
            notes.append("LQG sensor noise: accelerometers 0.01 m/s2, strokes 0.1 mm, load cells 100 N RMS at 2 ms "
                         "(ASSUMED, vfcc.control.estimation)")  # fmt: skip
    return tuple(notes)


def _optimize(cfg: ProjectFile, source: str) -> OptimizeSettings:
    """The ``[optimize]`` section resolved; its objectives must belong to hazards the project gives."""
    o = cfg.optimize
    space = _dataclass(DesignSpace, {k: getattr(o, k) for k in ("f", "xi_c", "l_cr", "l_r", "k_r")}, "optimize",
                       source)  # fmt: skip
    search = _dataclass(SearchOptions, {k: getattr(o, k) for k in ("objectives", "pop_size", "generations", "seed")},
                        "optimize", source)  # fmt: skip
    given = {"wind": bool(cfg.wind), "seismic": bool(cfg.earthquake) or cfg.earthquakes.paper_suite,
             "blast": bool(cfg.blast)}  # fmt: skip
    for name in search.objectives:
        hazard = name.split("_")[0]
        if hazard in given and not given[hazard]:
            raise ConfigError(source, f"'optimize.objectives' = {name!r}; valid: an objective of a hazard the "
                              f"project gives (it has no {hazard} hazard)")  # fmt: skip
    return _dataclass(OptimizeSettings, {"clearance_margin": o.clearance_margin, "verify": o.verify}, "optimize",
                      source, space=space, search=search)  # fmt: skip


def explicit_keys(model: BaseModel, prefix: str = "") -> frozenset[str]:
    """Dotted paths of every key set in the file (pydantic's ``model_fields_set`` and the open keys)."""
    keys: set[str] = set()
    for name in model.model_fields_set | set(model.model_extra or {}):
        info = type(model).model_fields.get(name)
        path = f"{prefix}{info.alias or name if info is not None else name}"
        keys.add(path)
        value = getattr(model, name, None)
        if isinstance(value, BaseModel):
            keys |= explicit_keys(value, f"{path}.")
        elif isinstance(value, list):
            for i, item in enumerate(value):
                if isinstance(item, BaseModel):
                    keys |= explicit_keys(item, f"{path}[{i}].")
    return frozenset(keys)


def build_project(cfg: ProjectFile, *, base: Path = Path("."), source: str = "project") -> Project:
    """Resolve a validated :class:`ProjectFile` into a :class:`Project` (paths relative to ``base``)."""
    try:
        model, preset = _model(cfg, base, source)
        conn = _connection(cfg, model, preset, source)
        spectrum = DesignSpectrum(sds=cfg.spectrum.sds, sd1=cfg.spectrum.sd1, tl=cfg.spectrum.tl)
        n = cfg.numerics
        per_floor = cfg.connection.conventional_connectors_per_floor
        if per_floor is None:
            per_floor = preset.paper.conventional_connectors_per_floor if preset is not None else 10
        project = Project(
            name=cfg.name, description=cfg.description, source=source, model=model, preset=preset,
            connection_source=cfg.connection.source, connection=conn,
            objectives=_objectives(cfg, preset, conn, source),
            design_options=_dataclass(DesignOptions, cfg.design.model_extra or {}, "design", source),
            winds=_winds(cfg, preset, source), earthquakes=_earthquakes(cfg, base, spectrum, source),
            blasts=_blasts(cfg, source), spectrum=spectrum, paper_suite=cfg.earthquakes,
            cases=_case_names(cfg), blast_cases=tuple(dict.fromkeys(cfg.cases.blast)),
            weights=_weights(cfg, model, preset, source),
            case_options=_control_options(cfg, _dataclass(CaseOptions, cfg.options.model_extra or {}, "options",
                                                          source, panel_mass=cfg.connection.panel_mass),
                                          model.n, source),
            connectors_per_floor=per_floor,
            numerics=Numerics(
                time_steps={"seismic": n.seismic_dt, "wind": n.wind_dt, "blast": n.blast_dt},
                history_dts=n.history_dts(), save_histories=n.save_histories,
            ),
            assumed=_assumed(cfg, preset),
            preset_exact=preset is not None and cfg.cladding is None,
            optimize=_optimize(cfg, source),
            explicit=explicit_keys(cfg),
        )  # fmt: skip
    except ConfigError:
        raise
    except VfccError as exc:
        raise ConfigError(source, str(exc)) from None
    if not (project.winds or project.earthquakes or project.blasts or project.paper_suite.paper_suite):
        raise ConfigError(source, "no hazard: add [[wind]], [[earthquake]], [[blast]] or earthquakes.paper_suite")
    return project


def parse_project(data: Mapping[str, Any], *, base: Path = Path("."), source: str = "project") -> Project:
    """Validate the parsed TOML ``data`` of a project and resolve it (:func:`build_project`)."""
    try:
        cfg = ProjectFile.model_validate(dict(data))
    except ValidationError as exc:
        raise ConfigError(source, format_validation_error(exc).replace("'schema_'", "'schema'")) from None
    return build_project(cfg, base=base, source=source)


def load_project(path: str | Path) -> Project:
    """Read a project TOML file (``schema = 1``), or a shipped example by name (:data:`EXAMPLES`)."""
    text = str(path)
    if text in EXAMPLES and not Path(text).exists():
        return parse_project(read_toml_text(example_text(text)), base=Path("."), source=f"example {text}")
    p = Path(text)
    if p.is_dir():
        raise ConfigError(str(p), "is a folder; valid: a project TOML file")
    return parse_project(read_toml(p), base=p.resolve().parent, source=str(p))


def example_text(name: str) -> str:
    """The commented TOML text of a shipped example project (:data:`EXAMPLES`)."""
    if name not in EXAMPLES:
        raise InvalidInputError("example", name, ", ".join(EXAMPLES))
    return resources.files("vfcc").joinpath("data", "projects", f"{name}.toml").read_text(encoding="utf-8")


def read_toml_text(text: str) -> dict[str, Any]:
    """Parse TOML text (the shipped examples)."""
    import tomllib

    return tomllib.loads(text)
