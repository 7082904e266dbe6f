"""TOML descriptions of buildings (and their cladding and connections), validated strictly.

A misspelled key is an error, never silently ignored. The section models (:class:`BuildingSection`,
:class:`CladdingSection`, :class:`ConnectionSection`) and :func:`model_from_sections` are public so that
a project file embedding the same sections validates and builds them the same way. Example (SI units)::

    name = "office-5"

    [building]
    floor_masses = [6.0e5, 6.0e5, 6.0e5, 6.0e5, 5.5e5]     # kg, floor 1 -> roof
    story_heights = [4.5, 3.8, 3.8, 3.8, 3.8]              # m
    story_stiffnesses = [4e8, 3.6e8, 3.2e8, 2.6e8, 2.0e8]  # N/m
    damping_ratio = 0.02                                   # mode 1
    damping = "stiffness"                                  # or "rayleigh" with rayleigh_modes = [1, 2]

    [cladding]
    facade_length = 40.0        # m; panels of area L*h_i
    areal_mass = 344.4          # kg/m2 (default: the paper's panels)
    # panel_masses = [...]      # kg, instead of areal_mass

    [connection]
    tuning_ratio = 1.3          # f of eq. 28: k_ce = mu f^2 k_se (k_c = k_ce/2 per node)
    # stiffness = 4.0e5         # N/m per node, instead of tuning_ratio
    damping = 0.0               # N s/m per node
    panel_mass = "lumped"       # or "rigid_bar"
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from vfcc._toml import Integer, Real, format_validation_error, read_toml
from vfcc.design.equations import CONNECTIONS_PER_PANEL, cladding_modal_stiffness
from vfcc.errors import ConfigError, InvalidInputError, UnknownPresetError, VfccError
from vfcc.structure import (
    PAPER_AREAL_MASS,
    PRESET_NAMES,
    Cladding,
    Connection,
    ShearBuilding,
    StructureModel,
    preset_model,
)

#: Tuning ratio used when a TOML building gives no connection (ASSUMED; run the design to size it).
DEFAULT_TUNING_RATIO = 1.0


class _Strict(BaseModel):
    # a key's docstring (the string under it) is its description in the project-file reference, read
    # there on demand (vfcc.project_reference.attribute_docstrings): pydantic's use_attribute_docstrings
    # would find each class's source at import, ≈ 0.3–0.6 s of every start-up
    model_config = ConfigDict(extra="forbid", frozen=True)


class BuildingSection(_Strict):
    """``[building]``: the shear building."""

    floor_masses: list[Real]
    story_heights: list[Real]
    story_stiffnesses: list[Real]
    damping_ratio: Real = Field(default=0.02, ge=0, lt=1)
    damping: Literal["stiffness", "rayleigh"] = "stiffness"
    rayleigh_modes: tuple[Integer, Integer] = (1, 2)


class CladdingSection(_Strict):
    """``[cladding]``: panels from the facade length, or explicit panel masses."""

    facade_length: Real = Field(gt=0, le=1e4)  # m (plausible range, ASSUMED)
    """Facade length L of a floor [m]; panel i has the area L h_i (upper bound a plausibility check, ASSUMED)."""
    areal_mass: Real | None = Field(default=None, gt=0, le=1e5)  # kg/m2
    """Mass per facade area [kg/m²] (default: the paper's panels, 344.4 kg/m²); or panel_masses."""
    panel_masses: list[Real] | None = None
    """Mass of each floor's panel, floor 1 to roof [kg]; instead of areal_mass."""

    @model_validator(mode="after")
    def _one_mass_source(self) -> CladdingSection:
        if self.areal_mass is not None and self.panel_masses is not None:
            raise ValueError("give either areal_mass or panel_masses, not both")
        return self


class ConnectionSection(_Strict):
    """``[connection]``: per-node stiffness, or the tuning ratio f of eq. 28."""

    tuning_ratio: Real | None = Field(default=None, gt=0, le=100)
    stiffness: Real | list[Real] | None = None
    damping: Real | list[Real] = 0.0
    panel_mass: Literal["lumped", "rigid_bar"] = "lumped"

    @model_validator(mode="after")
    def _one_stiffness_source(self) -> ConnectionSection:
        if self.tuning_ratio is not None and self.stiffness is not None:
            raise ValueError("give either tuning_ratio or stiffness, not both")
        return self


class BuildingFile(_Strict):
    """A whole building description file."""

    name: str = "custom"
    building: BuildingSection
    cladding: CladdingSection
    connection: ConnectionSection = ConnectionSection()


def parse_building_file(path: str | Path) -> BuildingFile:
    """Read and validate a building TOML file (unknown keys are errors)."""
    p = Path(path)
    raw = read_toml(p)
    try:
        return BuildingFile.model_validate(raw)
    except ValidationError as exc:
        raise ConfigError(str(p), format_validation_error(exc)) from None


#: Plausible ranges of building data (ASSUMED, far wider than any building; outside them the linear
#: algebra underflows or overflows, or the file has a unit error).
PLAUSIBLE_RANGES = {
    "building.floor_masses": (1.0, 1e10, "kg"),
    "building.story_heights": (0.1, 1000.0, "m"),
    "building.story_stiffnesses": (1.0, 1e15, "N/m"),
    "cladding.panel_masses": (1.0, 1e9, "kg"),
    "connection.stiffness": (1.0, 1e15, "N/m"),
    "connection.damping": (0.0, 1e12, "N s/m"),
}


def _in_range(key: str, values: list[float]) -> None:
    low, high, unit = PLAUSIBLE_RANGES[key]
    for i, x in enumerate(values):
        if not low <= x <= high:
            raise InvalidInputError(f"{key}[{i}]", x, f"[{low:g}, {high:g}] {unit}")


def _per_node(key: str, value: float | list[float], n_nodes: int) -> Any:
    """One value per connection node: a number for all, or a list of exactly ``n_nodes`` (2 per story)."""
    if isinstance(value, list) and len(value) != n_nodes:
        raise InvalidInputError(key, f"a list of {len(value)} values", f"one number, or {n_nodes} values (2 per story)")
    _in_range(key, value if isinstance(value, list) else [value])
    return np.broadcast_to(np.asarray(value, dtype=float), (n_nodes,)).copy()


def _check_lengths(b: BuildingSection, c: CladdingSection) -> None:
    """List lengths agree with the number of stories and values are plausible (the key is named)."""
    for key, values in (("building.floor_masses", b.floor_masses), ("building.story_heights", b.story_heights),
                        ("building.story_stiffnesses", b.story_stiffnesses)):  # fmt: skip
        _in_range(key, values)
    if c.panel_masses is not None:
        _in_range("cladding.panel_masses", c.panel_masses)
    n = len(b.floor_masses)
    lists: tuple[tuple[str, list[float] | None], ...] = (
        ("building.story_heights", b.story_heights),
        ("building.story_stiffnesses", b.story_stiffnesses),
        ("cladding.panel_masses", c.panel_masses),
    )
    for key, given in lists:
        if given is not None and len(given) != n:
            valid = f"{n} values, the same length as floor_masses (one per story)"
            raise InvalidInputError(key, f"a list of {len(given)} values", valid)


def model_from_sections(
    building: BuildingSection,
    cladding: CladdingSection,
    connection: ConnectionSection | None = None,
    *,
    name: str = "custom",
    source: str = "config",
) -> StructureModel:
    """The structure–cladding model of the ``[building]``, ``[cladding]`` and ``[connection]`` sections.

    The sections are the pydantic models of this module; a project file that embeds them validates
    them with the same models and builds its model here. Bad values (negative masses, wrong lengths)
    raise :class:`ConfigError` naming ``source`` and the field.
    """
    conn_cfg = connection if connection is not None else ConnectionSection()
    try:
        b = building
        _check_lengths(b, cladding)
        shear = ShearBuilding(
            floor_masses=b.floor_masses,  # type: ignore[arg-type]
            story_heights=b.story_heights,  # type: ignore[arg-type]
            story_stiffnesses=b.story_stiffnesses,  # type: ignore[arg-type]
            damping_ratio=b.damping_ratio,
            damping=b.damping,
            rayleigh_modes=b.rayleigh_modes,
            name=name,
        )
        panels = _cladding(shear, cladding)
        return StructureModel(
            building=shear,
            cladding=panels,
            connection=_connection(shear, panels, conn_cfg),
            panel_mass=conn_cfg.panel_mass,
        )
    except ValueError as exc:
        if isinstance(exc, VfccError):
            if isinstance(exc, InvalidInputError):
                raise ConfigError(source, str(exc)) from exc
            raise
        raise ConfigError(source, str(exc)) from exc


def _cladding(building: ShearBuilding, c: CladdingSection) -> Cladding:
    if c.panel_masses is not None:
        return Cladding(
            panel_masses=c.panel_masses,  # type: ignore[arg-type]
            panel_areas=c.facade_length * building.story_heights,
        )
    areal_mass = PAPER_AREAL_MASS if c.areal_mass is None else c.areal_mass  # 0 is an error, not the default
    return Cladding.from_facade(building, facade_length=c.facade_length, areal_mass=areal_mass)


def _connection(building: ShearBuilding, cladding: Cladding, conn: ConnectionSection) -> Connection:
    n_nodes = 2 * building.n_stories
    damping = _per_node("connection.damping", conn.damping, n_nodes)
    if conn.stiffness is not None:
        stiffness = _per_node("connection.stiffness", conn.stiffness, n_nodes)
        return Connection(stiffness=stiffness, damping=damping, label="from file")
    f = conn.tuning_ratio if conn.tuning_ratio is not None else DEFAULT_TUNING_RATIO
    modes = building.modal()
    mu = cladding.m_ce / modes.modal_masses[0]
    k_ce = cladding_modal_stiffness(f=f, mu=mu, k_se=modes.modal_stiffnesses[0])  # eq. 28
    label = f"tuning ratio f = {f:g} (eq. 28)"
    if conn.tuning_ratio is None:
        label += " (ASSUMED default; run the design procedure to size it)"
    return Connection(stiffness=np.full(n_nodes, k_ce / CONNECTIONS_PER_PANEL), damping=damping, label=label)


def model_from_config(cfg: BuildingFile, *, source: str = "config") -> StructureModel:
    """Build the structure–cladding model a :class:`BuildingFile` describes."""
    return model_from_sections(cfg.building, cfg.cladding, cfg.connection, name=cfg.name, source=source)


__all__ = [
    "DEFAULT_TUNING_RATIO",
    "BuildingFile",
    "BuildingSection",
    "CladdingSection",
    "ConnectionSection",
    "is_preset",
    "load_model",
    "model_from_config",
    "model_from_sections",
    "parse_building_file",
]


def is_preset(name_or_path: str | Path) -> bool:
    """True when ``name_or_path`` names a building preset (``sac9``, ``sac20``), not a file."""
    return str(name_or_path).lower() in PRESET_NAMES


def load_model(name_or_path: str | Path) -> StructureModel:
    """A preset name (``sac9``, ``sac20``) or the path of a building TOML file → model.

    Presets get the paper's Table 2 VFCC connection (k_c = k_ce/2 per node, c_c0 = 0).
    """
    text = str(name_or_path)
    if text.lower() in PRESET_NAMES:
        return preset_model(text.lower())
    path = Path(text)
    if path.suffix.lower() == ".toml" or path.exists():
        return model_from_config(parse_building_file(path), source=str(path))
    raise UnknownPresetError("building preset", text, (*PRESET_NAMES, "<file>.toml"))
