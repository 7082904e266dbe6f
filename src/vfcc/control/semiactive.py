"""Semi-active control laws of the VFCC and the paper's control cases (paper §5.1.3, eq. 36).

Sign convention (fixed once, REFERENCE §3): a positive device force opposes positive relative motion
(``E_f = [0; −I]``), so a device force F dissipates energy when ``F ẋ_c > 0``.

Clipped law (eq. 36, with the sign fix of REFERENCE I-9)::

    F_act = F_req              if |F_req| < F_cp and F_req ẋ_c > 0
    F_act = F_cp sgn(F_req)    if |F_req| ≥ F_cp and F_req ẋ_c > 0
    F_act = 0                  if F_req ẋ_c ≤ 0

The friction device then runs at the kinetic level F_c(t) = |F_act(t)| (kept above the device's small
minimum). The paper's cases:

- ``"un"``: conventional stiff connectors, no VFCC (the linear model with ``Connection.conventional``);
- ``"on"``: passive-on, VFCC locked at its capacity F_cp;
- ``"off"``: passive-off, VFCC at its minimum level (not in the paper; a bound);
- ``"lqr"``: semi-active, F_req = −G_f X (eq. 34) clipped by eq. 36.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from vfcc._validation import FloatArray, as_float_array
from vfcc.errors import InvalidInputError, ShapeMismatchError, UnknownPresetError

CaseName = Literal["un", "on", "off", "lqr"]
#: Control cases selectable by name.
CASE_NAMES: tuple[str, ...] = ("un", "on", "off", "lqr")

ControllerKind = Literal["passive_on", "passive_off", "clipped_lqr"]
# Integer codes used by the compiled loop.
KIND_CODES: dict[str, int] = {"passive_on": 0, "passive_off": 1, "clipped_lqr": 2}


def resolve_case(name: str) -> CaseName:
    """Normalise a case name (``"UN"``, ``"on"``, ``"LQR"``…); UnknownPresetError for anything else."""
    key = str(name).strip().lower()
    if key not in CASE_NAMES:
        raise UnknownPresetError("control case", str(name), CASE_NAMES)
    return key  # type: ignore[return-value]


def clipped_command(*, required: ArrayLike, velocity: ArrayLike, capacity: ArrayLike) -> FloatArray:
    """Actual force command F_act of eq. 36 (with sgn on the saturated branch) [N].

    Parameters
    ----------
    required:
        F_req = −G_f X, one per connection [N].
    velocity:
        Relative velocity ẋ_c of each connection [m/s].
    capacity:
        F_cp of each connection (or one scalar) [N].
    """
    f_req = np.asarray(required, dtype=float)
    v = np.asarray(velocity, dtype=float)
    f_cp = np.asarray(capacity, dtype=float)
    if np.any(f_cp < 0):
        raise InvalidInputError("capacity", float(np.min(f_cp)), ">= 0 N (friction capacity F_cp)")
    dissipative = f_req * v > 0.0
    saturated = np.abs(f_req) >= f_cp
    return np.where(dissipative, np.where(saturated, f_cp * np.sign(f_req), f_req), 0.0)


@dataclass(frozen=True, eq=False)
class Controller:
    """How the command of each VFCC is produced.

    Use :meth:`passive_on`, :meth:`passive_off` or :meth:`clipped_lqr` rather than the constructor.

    Attributes
    ----------
    kind:
        ``"passive_on"``, ``"passive_off"`` or ``"clipped_lqr"``.
    gain:
        G_f (2n × 6n) for ``"clipped_lqr"`` [N/m, N s/m], else None.
    """

    kind: ControllerKind
    gain: FloatArray | None = None

    def __post_init__(self) -> None:
        if self.kind not in KIND_CODES:
            raise InvalidInputError("kind", self.kind, "'passive_on', 'passive_off' or 'clipped_lqr'")
        if self.kind == "clipped_lqr":
            if self.gain is None:
                raise InvalidInputError("gain", None, "a (2n × 6n) LQR gain for the clipped_lqr controller")
            g = as_float_array("gain", self.gain, ndim=2)
            if g.shape[1] != 3 * g.shape[0]:
                raise ShapeMismatchError("gain", f"shape {g.shape}", "(2n, 6n): 2n connections, 6n states")
            g.setflags(write=False)
            object.__setattr__(self, "gain", g)

    @classmethod
    def passive_on(cls) -> Controller:
        """VFCC locked at its capacity F_cp (the paper's ON case)."""
        return cls(kind="passive_on")

    @classmethod
    def passive_off(cls) -> Controller:
        """VFCC released to its minimum level."""
        return cls(kind="passive_off")

    @classmethod
    def clipped_lqr(cls, gain: ArrayLike) -> Controller:
        """F_req = −G_f X clipped by eq. 36 (the paper's LQR case)."""
        return cls(kind="clipped_lqr", gain=np.asarray(gain, dtype=float))

    @property
    def code(self) -> int:
        """Integer code used by the compiled stepping loop."""
        return KIND_CODES[self.kind]

    def command(self, *, state: ArrayLike, capacity: ArrayLike) -> FloatArray:
        """Force command F_act of each connection for the state X [N] (plain numpy).

        ``state`` may be (6n,) or (..., 6n); ``capacity`` is F_cp per connection (2n,) [N]. For passive
        cases the command is the capacity (ON) or 0 (OFF; the device then uses its minimum level).
        """
        x = np.asarray(state, dtype=float)
        f_cp = np.asarray(capacity, dtype=float)
        n_c = f_cp.shape[-1] if f_cp.ndim else x.shape[-1] // 3
        if self.kind == "passive_on":
            return np.broadcast_to(f_cp, (*x.shape[:-1], n_c)).copy()
        if self.kind == "passive_off":
            return np.zeros((*x.shape[:-1], n_c))
        assert self.gain is not None
        n = self.gain.shape[0]
        f_req = -(x @ self.gain.T)  # eq. 34
        xdot_c = _node_velocity(x, n)
        return clipped_command(required=f_req, velocity=xdot_c, capacity=f_cp)


def _node_velocity(state: FloatArray, n_nodes: int) -> FloatArray:
    """ẋ_c from X = [x_s (n), x_c (2n), ẋ_s (n), ẋ_c (2n)]."""
    return state[..., state.shape[-1] - n_nodes :]
