"""Coulomb friction (paper §3.1.1, passive-on VFCC under blast) and the passive states of the VFCC.

``F = F_c0 sgn(ẋ_c)`` (PAPER, the Coulomb model below eq. 5), optionally regularised as
``F_c0 tanh(ẋ_c / v_reg)`` for time stepping. In :func:`vfcc.simulate` the passive-on connection is the
LuGre model held at its capacity F_cp (its steady sliding force is this Coulomb level, see the tests),
and passive-off is the LuGre model held at its minimum level.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from vfcc._validation import FloatArray, positive_float


def coulomb_force(velocity: ArrayLike, *, level: float, regularization_velocity: float = 0.0) -> FloatArray:
    """Coulomb friction force opposing sliding [N].

    Parameters
    ----------
    velocity:
        Sliding velocity ẋ_c [m/s].
    level:
        Kinetic level F_c0 ≥ 0 [N].
    regularization_velocity:
        v_reg [m/s]; 0 (default) gives the discontinuous sign law (0 at v = 0), > 0 gives F_c0 tanh(v/v_reg).
    """
    f = positive_float("level", level, unit="N", allow_zero=True)
    v_reg = positive_float("regularization_velocity", regularization_velocity, unit="m/s", allow_zero=True)
    v = np.asarray(velocity, dtype=float)
    if v_reg == 0.0:
        return f * np.sign(v)
    return f * np.tanh(v / v_reg)
