"""Cladding panels and their lateral connections.

Panel i (story i) spans floor i-1 (the ground for i = 1) and floor i. Each panel has two connection
nodes: its bottom node tied to floor i-1 and its top node tied to floor i. In 0-based arrays, node 2i is
the bottom of panel i and node 2i+1 its top, so the 2n nodes are ordered bottom → top.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from vfcc._validation import FloatArray, positive_array, positive_float, same_length
from vfcc.errors import InvalidInputError

from .building import ShearBuilding


@dataclass(frozen=True)
class PanelLayer:
    """One material of a cladding panel.

    Parameters
    ----------
    thickness:
        Layer thickness [m].
    density:
        Material density [kg/m3].
    area_fraction:
        Fraction of the panel face covered by this material [-].
    name:
        Label, e.g. ``"precast concrete"``.
    """

    thickness: float
    density: float
    area_fraction: float
    name: str = ""

    def __post_init__(self) -> None:
        positive_float(f"{self.name or 'layer'}.thickness", self.thickness, unit="m")
        positive_float(f"{self.name or 'layer'}.density", self.density, unit="kg/m3")
        frac = positive_float(f"{self.name or 'layer'}.area_fraction", self.area_fraction)
        if frac > 1.0:
            raise InvalidInputError(f"{self.name or 'layer'}.area_fraction", frac, "(0, 1]")


#: The paper's panels (§5.1.1): 0.20 m precast concrete (2400 kg/m3) with 30 % window area of 0.01 m
#: glass (2800 kg/m3).
PAPER_PANEL_LAYERS: tuple[PanelLayer, ...] = (
    PanelLayer(thickness=0.20, density=2400.0, area_fraction=0.7, name="precast concrete"),
    PanelLayer(thickness=0.01, density=2800.0, area_fraction=0.3, name="glass"),
)


def areal_mass(layers: Sequence[PanelLayer]) -> float:
    """Mass per unit facade area of a panel made of ``layers`` [kg/m2].

    The area fractions must add up to 1 (within 1e-9).
    """
    if not layers:
        raise InvalidInputError("layers", [], "at least one PanelLayer")
    total = sum(layer.area_fraction for layer in layers)
    if abs(total - 1.0) > 1e-9:
        raise InvalidInputError("layers.area_fraction (sum)", total, "1.0")
    return float(sum(layer.thickness * layer.density * layer.area_fraction for layer in layers))


#: 0.7·0.20·2400 + 0.3·0.01·2800 = 344.4 kg/m2 (REFERENCE §2).
PAPER_AREAL_MASS: float = areal_mass(PAPER_PANEL_LAYERS)


@dataclass(frozen=True, eq=False)
class Cladding:
    """Rigid cladding panels, one per story.

    Parameters
    ----------
    panel_masses:
        Mass of the panel of each story, story 1 → top [kg].
    panel_areas:
        Facade area of each panel [m2] (used for wind and blast loads).
    """

    panel_masses: FloatArray
    panel_areas: FloatArray

    def __post_init__(self) -> None:
        masses = positive_array("panel_masses", self.panel_masses, unit="kg")
        areas = positive_array("panel_areas", self.panel_areas, unit="m2")
        same_length(["panel_masses", "panel_areas"], [masses, areas])
        masses.setflags(write=False)
        areas.setflags(write=False)
        object.__setattr__(self, "panel_masses", masses)
        object.__setattr__(self, "panel_areas", areas)

    @classmethod
    def from_facade(
        cls,
        building: ShearBuilding,
        *,
        facade_length: float,
        areal_mass: float = PAPER_AREAL_MASS,
    ) -> Cladding:
        """Panels of area L·h_i covering the facade of ``building``.

        Parameters
        ----------
        facade_length:
            Total cladded facade length per floor L [m] (both facades lumped, paper §5.1.4.2).
        areal_mass:
            Panel mass per facade area [kg/m2]; default 344.4 kg/m2, the paper's panels.
        """
        length = positive_float("facade_length", facade_length, unit="m")
        rho_a = positive_float("areal_mass", areal_mass, unit="kg/m2")
        areas = length * building.story_heights
        return cls(panel_masses=rho_a * areas, panel_areas=areas)

    @property
    def n_panels(self) -> int:
        """Number of panels (= stories)."""
        return int(self.panel_masses.size)

    @property
    def m_ce(self) -> float:
        """Cladding modal mass m_ce = mean panel mass per story [kg] (REFERENCE I-2)."""
        return float(np.mean(self.panel_masses))

    @property
    def m_b(self) -> float:
        """Blast design mass per node m_b = m_c/2 of the story-1 panel [kg] (paper §3.2.1, I-1)."""
        return float(self.panel_masses[0] / 2.0)

    @property
    def node_areas(self) -> FloatArray:
        """Tributary facade area of each of the 2n nodes: half its panel [m2]."""
        return np.repeat(self.panel_areas / 2.0, 2)


ConventionalSplit = Literal["by_type", "uniform"]


@dataclass(frozen=True, eq=False)
class Connection:
    """Linear part of the cladding connections, one spring and dashpot per node.

    Parameters
    ----------
    stiffness:
        k_c of each of the 2n nodes [N/m].
    damping:
        c_c0 of each node [N s/m] (may be zero).
    label:
        Description shown in reports (e.g. ``"VFCC k_c = 411.4 kN/m"``).
    """

    stiffness: FloatArray
    damping: FloatArray
    label: str = ""

    def __post_init__(self) -> None:
        k = positive_array("connection.stiffness", self.stiffness, unit="N/m")
        c = positive_array("connection.damping", self.damping, unit="N s/m", allow_zero=True)
        same_length(["connection.stiffness", "connection.damping"], [k, c])
        k.setflags(write=False)
        c.setflags(write=False)
        object.__setattr__(self, "stiffness", k)
        object.__setattr__(self, "damping", c)

    @property
    def n_nodes(self) -> int:
        """Number of connection nodes (2n)."""
        return int(self.stiffness.size)

    @classmethod
    def uniform(cls, n_nodes: int, *, stiffness: float, damping: float = 0.0, label: str = "") -> Connection:
        """The same k_c [N/m] and c_c0 [N s/m] at every node."""
        if int(n_nodes) < 2 or int(n_nodes) % 2:
            raise InvalidInputError("n_nodes", n_nodes, "an even number >= 2 (two nodes per panel)")
        k = positive_float("stiffness", stiffness, unit="N/m")
        c = positive_float("damping", damping, unit="N s/m", allow_zero=True)
        return cls(stiffness=np.full(int(n_nodes), k), damping=np.full(int(n_nodes), c), label=label)

    @classmethod
    def from_modal(cls, n_nodes: int, *, k_ce: float, c_ce: float = 0.0, label: str = "") -> Connection:
        """Per-node k_c = k_ce/2 and c_c0 = c_ce/2 from the cladding modal values (paper §3.1.2)."""
        return cls.uniform(n_nodes, stiffness=k_ce / 2.0, damping=c_ce / 2.0, label=label)

    @classmethod
    def conventional(
        cls,
        n_stories: int,
        *,
        connectors_per_floor: int,
        bearing_stiffness: float = 2335e6,
        tieback_stiffness: float = 39e6,
        split: ConventionalSplit = "by_type",
        damping: float = 0.0,
    ) -> Connection:
        """The UN case: conventional bearing and tie-back connectors (paper §5.1.3).

        The paper gives 10 (9-story) or 24 (20-story) connectors per floor with lateral stiffness
        "2335 KN/mm and 39 KN/mm"; following REFERENCE I-7 this is read as bearing 2335 kN/mm and
        tie-back 39 kN/mm (ASSUMED). Half the connectors of a floor are bearing connectors (bottom of
        the panel above) and half tie-backs (top of the panel below).

        Parameters
        ----------
        n_stories:
            Number of stories n (2n nodes).
        connectors_per_floor:
            Connectors per floor (even) [-].
        bearing_stiffness, tieback_stiffness:
            Lateral stiffness of one connector [N/m].
        split:
            ``"by_type"`` (default, ASSUMED): bottom nodes get the bearing connectors
            (connectors_per_floor/2 × bearing), top nodes the tie-backs; ``"uniform"``: every node gets
            half the floor's summed stiffness, k_c = (sum of the floor's connectors)/2.
        damping:
            Dashpot per node [N s/m] (ASSUMED 0).
        """
        count = int(connectors_per_floor)
        if count < 2 or count % 2:
            raise InvalidInputError("connectors_per_floor", connectors_per_floor, "an even number >= 2")
        kb = positive_float("bearing_stiffness", bearing_stiffness, unit="N/m")
        kt = positive_float("tieback_stiffness", tieback_stiffness, unit="N/m")
        n_nodes = 2 * int(n_stories)
        half = count // 2
        if split == "by_type":
            k = np.empty(n_nodes)
            k[0::2] = half * kb
            k[1::2] = half * kt
        elif split == "uniform":
            k = np.full(n_nodes, half * (kb + kt))
        else:
            raise InvalidInputError("split", split, "'by_type' or 'uniform'")
        c = positive_float("damping", damping, unit="N s/m", allow_zero=True)
        label = (
            f"conventional: {count} connectors/floor, bearing {kb / 1e6:g} kN/mm, "
            f"tie-back {kt / 1e6:g} kN/mm, split {split}"
        )
        return cls(stiffness=k, damping=np.full(n_nodes, c), label=label)
