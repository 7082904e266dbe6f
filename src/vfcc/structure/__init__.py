"""Buildings, cladding and the assembled structure–cladding model."""

from __future__ import annotations

from typing import Literal

from .building import ModalProperties, ShearBuilding
from .cladding import PAPER_AREAL_MASS, PAPER_PANEL_LAYERS, Cladding, Connection, PanelLayer, areal_mass
from .model import ModalQuantities, PanelMassModel, StateSpace, StructureModel
from .presets import PRESET_NAMES, BuildingPreset, PaperValues, get_preset

ConnectionChoice = Literal["vfcc", "conventional"]

__all__ = [
    "PAPER_AREAL_MASS",
    "PAPER_PANEL_LAYERS",
    "PRESET_NAMES",
    "BuildingPreset",
    "Cladding",
    "Connection",
    "ModalProperties",
    "ModalQuantities",
    "PanelLayer",
    "PaperValues",
    "ShearBuilding",
    "StateSpace",
    "StructureModel",
    "areal_mass",
    "get_preset",
    "paper_connection",
    "preset_model",
]


def paper_connection(preset: BuildingPreset, kind: ConnectionChoice = "vfcc") -> Connection:
    """The connection the paper uses for ``preset``.

    ``"vfcc"``: k_c = k_ce/2 per node with Table 2's k_ce and c_c0 = 0 (ASSUMED: the paper's connection
    damping is provided by friction, REFERENCE §7). ``"conventional"``: the UN case's bearing and
    tie-back connectors (:meth:`Connection.conventional`).
    """
    n = preset.building.n_stories
    if kind == "vfcc":
        return Connection.from_modal(
            2 * n, k_ce=preset.paper.k_ce, label=f"VFCC, Table 2 k_ce = {preset.paper.k_ce / 1e3:.1f} kN/m"
        )
    if kind == "conventional":
        return Connection.conventional(n, connectors_per_floor=preset.paper.conventional_connectors_per_floor)
    from vfcc.errors import InvalidInputError

    raise InvalidInputError("connection", kind, "'vfcc' or 'conventional'")


def preset_model(
    name: str,
    *,
    connection: ConnectionChoice | Connection = "vfcc",
    panel_mass: PanelMassModel = "lumped",
) -> StructureModel:
    """The structure–cladding model of example building ``name`` (``"sac9"`` or ``"sac20"``)."""
    preset = get_preset(name)
    cladding = Cladding.from_facade(preset.building, facade_length=preset.facade_length)
    conn = connection if isinstance(connection, Connection) else paper_connection(preset, connection)
    return StructureModel(building=preset.building, cladding=cladding, connection=conn, panel_mass=panel_mass)
