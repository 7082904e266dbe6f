"""The paper's control cases (§5.1.3) assembled for an example building: model, devices, controller.

- ``"un"``: conventional bearing/tie-back connectors (:meth:`Connection.conventional`), no VFCC and no
  bumper (the devices set is empty, so the run still reports device and energy variables);
- ``"on"``: VFCC connection (k_c = k_ce/2, c_c0 = 0, ASSUMED) with LuGre friction at the capacity F_cp
  and rubber bumpers;
- ``"off"``: the same devices at the minimum friction level (a bound, not in the paper);
- ``"lqr"``: the same devices, F_req = −G_f X with the paper's weights, clipped by eq. 36.

Defaults are the paper's Table 2 values of the building (F_cp per connection, k_ce, l_cr, l_r, k_r,
m_b), each overridable.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from vfcc._validation import positive_float
from vfcc.devices.bumper import DEFAULT_RESTITUTION, BumperParameters, BumperSides, Unloading
from vfcc.devices.connectors import DeviceSet
from vfcc.devices.lugre import LuGreParameters
from vfcc.structure import Connection, StructureModel, get_preset, preset_model
from vfcc.structure.model import PanelMassModel

from .lqr import LQRWeights, lqr_gain, paper_weights
from .semiactive import CaseName, Controller, resolve_case


@dataclass(frozen=True, eq=False)
class CaseSetup:
    """Everything :func:`vfcc.simulate.run.simulate` needs for one control case.

    Call ``simulate(setup.model, excitation, devices=setup.devices, controller=setup.controller)``.
    """

    name: CaseName
    model: StructureModel
    devices: DeviceSet
    controller: Controller
    description: str


def paper_case(
    building: str,
    case: str,
    *,
    capacity: float | None = None,
    k_ce: float | None = None,
    connection_damping: float = 0.0,
    gap: float | None = None,
    thickness: float | None = None,
    bumper_stiffness: float | None = None,
    bumper: bool = True,
    restitution: float = DEFAULT_RESTITUTION,
    unloading: Unloading = "damped",
    bumper_sides: BumperSides = "both",
    lugre_options: dict[str, Any] | None = None,
    weights: LQRWeights | None = None,
    panel_mass: PanelMassModel = "lumped",
) -> CaseSetup:
    """Model, devices and controller of ``case`` (``"un"``, ``"on"``, ``"off"``, ``"lqr"``) for ``building``.

    Parameters
    ----------
    building:
        ``"sac9"`` or ``"sac20"``.
    case:
        Control case name (case-insensitive).
    capacity:
        F_cp per connection [N]; default Table 2 (27.2 kN, 34.3 kN; REFERENCE I-4).
    k_ce:
        Connection modal stiffness [N/m] (k_c = k_ce/2 per node); default Table 2.
    connection_damping:
        c_c0 per node [N s/m] (ASSUMED 0).
    gap, thickness:
        l_cr and l_r [m]; default Table 2.
    bumper_stiffness:
        k_r [N/m^2.65]; default Table 2 (I-6).
    bumper:
        Include the rubber bumpers (ON, OFF, LQR).
    restitution, unloading, bumper_sides:
        See :class:`vfcc.devices.bumper.BumperParameters`.
    lugre_options:
        Extra :meth:`LuGreParameters.from_capacity` options (``static_ratio``, ``stribeck_velocity``,
        ``presliding_displacement``, ``actuator_time_constant``…).
    weights:
        LQR weights; default the paper's (§5.1.3).
    panel_mass:
        ``"lumped"`` (default) or ``"rigid_bar"``.
    """
    name = resolve_case(case)
    preset = get_preset(building)
    paper = preset.paper
    n = preset.building.n_stories
    if name == "un":
        model = preset_model(building, connection="conventional", panel_mass=panel_mass)
        return CaseSetup(
            name=name,
            model=model,
            devices=DeviceSet.uniform(model.n_nodes),
            controller=Controller.passive_off(),
            description=f"UN: {model.connection.label}",
        )
    k = paper.k_ce if k_ce is None else positive_float("k_ce", k_ce, unit="N/m")
    c = positive_float("connection_damping", connection_damping, unit="N s/m", allow_zero=True)
    connection = Connection.from_modal(
        2 * n, k_ce=k, c_ce=2.0 * c, label=f"VFCC k_c = {k / 2e3:.1f} kN/m, c_c0 = {c:g} N s/m"
    )
    model = preset_model(building, connection=connection, panel_mass=panel_mass)
    f_cp = paper.F_cp if capacity is None else positive_float("capacity", capacity, unit="N")
    friction = LuGreParameters.from_capacity(capacity=f_cp, mass=model.cladding.m_b, **(lugre_options or {}))
    bump = None
    if bumper:
        bump = BumperParameters(
            gap=paper.l_cr if gap is None else gap,
            thickness=paper.l_r if thickness is None else thickness,
            stiffness=paper.k_r if bumper_stiffness is None else bumper_stiffness,
            restitution=restitution,
            unloading=unloading,
            sides=bumper_sides,
        )
    devices = DeviceSet.uniform(model.n_nodes, friction=friction, bumper=bump)
    if name == "on":
        controller = Controller.passive_on()
    elif name == "off":
        controller = Controller.passive_off()
    else:
        w = paper_weights(preset.name, n_stories=n) if weights is None else weights
        w.check_sizes(n_states=6 * n, n_inputs=2 * n)
        ss = model.state_space()
        controller = Controller.clipped_lqr(lqr_gain(A=ss.A, B=ss.B_f, state_weight=w.state, input_weight=w.input))
    text = f"{name.upper()}: LuGre F_cp = {f_cp / 1e3:.1f} kN per connection, " + (
        f"bumper l_cr = {bump.gap} m, l_r = {bump.thickness} m, {unloading} unloading" if bump else "no bumper"
    )
    return CaseSetup(name=name, model=model, devices=devices, controller=controller, description=text)
