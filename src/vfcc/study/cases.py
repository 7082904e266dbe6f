"""The paper's three control cases for a building: UN, ON and LQR (paper §5.1.3).

- **UN** (uncontrolled): the cladding hangs on conventional bearing and tie-back connectors; linear.
- **ON** (passive-on): the VFCC at constant maximum capacity F_cp (LuGre at full level) plus bumpers.
- **LQR** (semi-active): the VFCC level follows the clipped LQR law (eq. 36) with the paper's weights.

:class:`ConnectionParameters` carries what the cases need — from the paper's Table 2 (reproduction) or
from a :class:`vfcc.design.procedure.Design`.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Literal

from vfcc.control.lqr import LQRWeights, lqr_gain, paper_weights
from vfcc.control.semiactive import Controller
from vfcc.devices.bumper import BumperParameters, Unloading
from vfcc.devices.connectors import DeviceSet
from vfcc.devices.lugre import LuGreParameters
from vfcc.errors import InvalidInputError, UnknownPresetError
from vfcc.structure import (
    BuildingPreset,
    Cladding,
    Connection,
    StructureModel,
    get_preset,
)
from vfcc.structure.cladding import ConventionalSplit

CaseName = Literal["UN", "ON", "LQR"]
CASE_NAMES: tuple[CaseName, ...] = ("UN", "ON", "LQR")


@dataclass(frozen=True)
class ConnectionParameters:
    """The VFCC connection of one building.

    Attributes
    ----------
    k_ce:
        Cladding modal stiffness k_ce [N/m]; k_c = k_ce/2 per node (paper §3.1.2).
    capacity:
        Friction capacity F_cp of one connection [N] (Table 2's value, which is per connection,
        REFERENCE I-4).
    spacing, gap, thickness:
        l_c, l_cr and l_r [m].
    bumper_stiffness:
        k_r [N/m^2.65] (REFERENCE I-6).
    connection_damping:
        c_c0 per node [N s/m] (ASSUMED 0: the connection's damping comes from friction).
    source:
        Where the values come from, for reports.
    """

    k_ce: float
    capacity: float
    spacing: float
    gap: float
    thickness: float
    bumper_stiffness: float
    connection_damping: float = 0.0
    source: str = ""

    @classmethod
    def from_paper(cls, preset: BuildingPreset) -> ConnectionParameters:
        """Table 2 of the paper for ``preset``."""
        p = preset.paper
        return cls(
            k_ce=p.k_ce,
            capacity=p.F_cp,
            spacing=p.l_c,
            gap=p.l_cr,
            thickness=p.l_r,
            bumper_stiffness=p.k_r,
            source="paper Table 2",
        )


@dataclass(frozen=True)
class CaseOptions:
    """Modelling choices of the cases that the paper does not state (all ASSUMED, reported).

    Attributes
    ----------
    conventional_split:
        How the UN connectors' stiffness is split over the nodes (see ``Connection.conventional``).
    bearing_stiffness, tieback_stiffness:
        Stiffness of one conventional connector [N/m] (REFERENCE I-7: 2335 and 39 kN/mm).
    bumper_unloading:
        ``"damped"`` (eq. 2) or ``"elastic"``.
    bumper_restitution:
        c_r0 of eq. 2 [-].
    bumper_sides:
        Bumpers on ``"both"`` sides of each connection or only the ``"positive"`` (blast) side.
    lqr_weight_scale:
        Factor on the paper's R_x (1.0 = as printed).
    """

    conventional_split: ConventionalSplit = "by_type"
    bearing_stiffness: float = 2335e6
    tieback_stiffness: float = 39e6
    bumper_unloading: Unloading = "damped"
    bumper_restitution: float = 0.6
    bumper_sides: Literal["both", "positive", "negative"] = "both"
    lqr_weight_scale: float = 1.0

    def describe(self) -> list[str]:
        """Human-readable list of the choices, for reports."""
        return [
            f"UN connectors: bearing {self.bearing_stiffness / 1e6:g} kN/mm, tie-back "
            f"{self.tieback_stiffness / 1e6:g} kN/mm (REFERENCE I-7), split '{self.conventional_split}'",
            f"bumper unloading '{self.bumper_unloading}' (c_r0 = {self.bumper_restitution}), "
            f"bumpers on side(s) '{self.bumper_sides}'",
            f"LQR state weight scale {self.lqr_weight_scale:g} × the paper's R_x",
        ]


@dataclass(frozen=True, eq=False)
class CaseSetup:
    """Everything ``simulate`` needs for one case."""

    case: CaseName
    model: StructureModel
    devices: DeviceSet | None
    controller: Controller | None
    description: str
    extra: dict[str, object] = field(default_factory=dict)


def resolve_case_name(name: str) -> CaseName:
    """``"un"``, ``"ON"``, ``"lqr"`` … → the canonical case name."""
    key = str(name).upper()
    if key not in CASE_NAMES:
        raise UnknownPresetError("case", str(name), CASE_NAMES)
    return key


class CaseBuilder:
    """Builds the UN/ON/LQR setups of one building (the LQR gain is computed once)."""

    def __init__(
        self,
        preset: BuildingPreset | str,
        connection: ConnectionParameters | None = None,
        options: CaseOptions | None = None,
        *,
        weights: LQRWeights | None = None,
    ) -> None:
        self.preset = get_preset(preset) if isinstance(preset, str) else preset
        self.connection = connection or ConnectionParameters.from_paper(self.preset)
        self.options = options or CaseOptions()
        if self.connection.gap >= self.connection.spacing:
            raise InvalidInputError(
                "gap", self.connection.gap, f"< spacing l_c = {self.connection.spacing} m (l_cr < l_c)"
            )
        self._weights = weights
        self._gain: object | None = None
        building = self.preset.building
        self.cladding = Cladding.from_facade(building, facade_length=self.preset.facade_length)
        n_nodes = 2 * building.n_stories
        self.vfcc_model = StructureModel(
            building=building,
            cladding=self.cladding,
            connection=Connection.from_modal(
                n_nodes,
                k_ce=self.connection.k_ce,
                c_ce=2.0 * self.connection.connection_damping,
                label=f"VFCC k_c = {self.connection.k_ce / 2e3:.1f} kN/m per node ({self.connection.source})",
            ),
        )
        o = self.options
        self.un_model = StructureModel(
            building=building,
            cladding=self.cladding,
            connection=Connection.conventional(
                building.n_stories,
                connectors_per_floor=self.preset.paper.conventional_connectors_per_floor,
                bearing_stiffness=o.bearing_stiffness,
                tieback_stiffness=o.tieback_stiffness,
                split=o.conventional_split,
            ),
        )

    def devices(self) -> DeviceSet:
        """LuGre friction at F_cp and rubber bumpers at every node."""
        c = self.connection
        friction = LuGreParameters.from_capacity(capacity=c.capacity, mass=self.cladding.m_b)
        bumper = BumperParameters(
            gap=c.gap,
            thickness=c.thickness,
            stiffness=c.bumper_stiffness,
            restitution=self.options.bumper_restitution,
            unloading=self.options.bumper_unloading,
            sides=self.options.bumper_sides,
        )
        return DeviceSet.uniform(self.vfcc_model.n_nodes, friction=friction, bumper=bumper)

    def lqr_controller(self) -> Controller:
        """Clipped LQR (eq. 36) with the paper's weights (scaled by ``lqr_weight_scale``)."""
        if self._gain is None:
            weights = self._weights or paper_weights(self.preset.name, n_stories=self.preset.building.n_stories)
            ss = self.vfcc_model.state_space()
            self._gain = lqr_gain(
                A=ss.A,
                B=ss.B_f,
                state_weight=self.options.lqr_weight_scale * weights.state,
                input_weight=weights.input,
            )
        return Controller.clipped_lqr(self._gain)  # type: ignore[arg-type]

    def setup(self, case: str) -> CaseSetup:
        """The model, devices and controller of ``case`` (UN, ON or LQR)."""
        name = resolve_case_name(case)
        if name == "UN":
            return CaseSetup(
                case=name,
                model=self.un_model,
                devices=None,
                controller=None,
                description=self.un_model.connection.label,
            )
        devices = self.devices()
        controller = Controller.passive_on() if name == "ON" else self.lqr_controller()
        what = "passive-on at F_cp" if name == "ON" else "clipped LQR (eq. 36), paper weights"
        return CaseSetup(
            case=name,
            model=self.vfcc_model,
            devices=devices,
            controller=controller,
            description=f"VFCC {what}; F_cp = {self.connection.capacity / 1e3:.1f} kN per connection",
        )

    def with_options(self, **changes: object) -> CaseBuilder:
        """A builder with some :class:`CaseOptions` changed (for sensitivity studies)."""
        return CaseBuilder(self.preset, self.connection, replace(self.options, **changes), weights=self._weights)  # type: ignore[arg-type]
