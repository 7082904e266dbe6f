"""Nonlinear devices of the cladding connections: LuGre VFCC friction, Coulomb friction, rubber bumpers.

- :class:`LuGreParameters` and the LuGre laws (exact bristle update, commanded kinetic level);
- :class:`BumperParameters` and the rubber impact law (paper eqs. 1–3);
- :func:`coulomb_force` (passive-on Coulomb law of eq. 5);
- :class:`DeviceSet`: the devices of the 2n connection nodes, passed to ``vfcc.simulate.simulate``;
- :func:`figure_2` (in :mod:`vfcc.devices.figures`): the paper's Figure 2 loops.
"""

from .bumper import BumperParameters, effective_restitution, impact_damping, rubber_force
from .connectors import DeviceSet
from .coulomb import coulomb_force
from .lugre import LuGreParameters, lugre_force, lugre_response, lugre_update

__all__ = [
    "BumperParameters",
    "DeviceSet",
    "LuGreParameters",
    "coulomb_force",
    "effective_restitution",
    "impact_damping",
    "lugre_force",
    "lugre_response",
    "lugre_update",
    "rubber_force",
]
