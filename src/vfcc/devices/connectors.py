"""The set of nonlinear devices at the cladding connection nodes.

Each of the 2n nodes may carry a LuGre friction element (the VFCC) and a rubber bumper. The linear
spring k_c and dashpot c_c0 of a connection are part of the structure model (its K and C, see
:class:`vfcc.structure.cladding.Connection`); the conventional connectors of the UN case are linear too
(:meth:`vfcc.structure.cladding.Connection.conventional`). Only friction and bumper forces enter
through E_f.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from vfcc._validation import FloatArray
from vfcc.errors import InvalidInputError, ShapeMismatchError

from .bumper import N_BUMPER_PARAMS, BumperParameters
from .lugre import N_LUGRE_PARAMS, LuGreParameters


@dataclass(frozen=True, eq=False)
class DeviceSet:
    """Friction elements and bumpers of the 2n connection nodes (node order of the structure model).

    Parameters
    ----------
    friction:
        One :class:`LuGreParameters` or None per node.
    bumpers:
        One :class:`BumperParameters` or None per node.
    """

    friction: tuple[LuGreParameters | None, ...]
    bumpers: tuple[BumperParameters | None, ...]

    def __post_init__(self) -> None:
        fr = tuple(self.friction)
        bu = tuple(self.bumpers)
        if not fr:
            raise InvalidInputError("friction", [], "one entry (LuGreParameters or None) per node")
        if len(fr) != len(bu):
            raise ShapeMismatchError("bumpers", f"{len(bu)} entries", f"one per node, like friction ({len(fr)})")
        for i, p in enumerate(fr):
            if p is not None and not isinstance(p, LuGreParameters):
                raise InvalidInputError(f"friction[{i}]", p, "LuGreParameters or None")
        for i, b in enumerate(bu):
            if b is not None and not isinstance(b, BumperParameters):
                raise InvalidInputError(f"bumpers[{i}]", b, "BumperParameters or None")
        object.__setattr__(self, "friction", fr)
        object.__setattr__(self, "bumpers", bu)

    @classmethod
    def uniform(
        cls,
        n_nodes: int,
        *,
        friction: LuGreParameters | None = None,
        bumper: BumperParameters | None = None,
    ) -> DeviceSet:
        """The same friction element and bumper at every node."""
        if int(n_nodes) < 1:
            raise InvalidInputError("n_nodes", n_nodes, ">= 1")
        return cls(friction=(friction,) * int(n_nodes), bumpers=(bumper,) * int(n_nodes))

    @classmethod
    def from_lists(
        cls,
        *,
        friction: Sequence[LuGreParameters | None],
        bumpers: Sequence[BumperParameters | None],
    ) -> DeviceSet:
        """Devices given node by node."""
        return cls(friction=tuple(friction), bumpers=tuple(bumpers))

    @property
    def n_nodes(self) -> int:
        """Number of connection nodes."""
        return len(self.friction)

    @property
    def has_friction(self) -> np.ndarray:
        """Boolean mask of the nodes with a friction element."""
        return np.array([p is not None for p in self.friction], dtype=bool)

    @property
    def has_bumper(self) -> np.ndarray:
        """Boolean mask of the nodes with a bumper."""
        return np.array([b is not None for b in self.bumpers], dtype=bool)

    @property
    def capacities(self) -> FloatArray:
        """F_cp of each node [N] (0 where there is no friction element)."""
        return np.array([0.0 if p is None else p.capacity for p in self.friction])

    def tables(self) -> tuple[FloatArray, np.ndarray, FloatArray, np.ndarray]:
        """Parameter tables for the kernels: (LuGre rows, has_friction, bumper rows, has_bumper)."""
        lugre = np.zeros((self.n_nodes, N_LUGRE_PARAMS))
        bump = np.zeros((self.n_nodes, N_BUMPER_PARAMS))
        for j, p in enumerate(self.friction):
            if p is not None:
                lugre[j] = p.as_row()
            else:  # harmless values, never used (avoids 0/0 if ever touched)
                lugre[j, 0] = lugre[j, 1] = lugre[j, 5] = lugre[j, 7] = 1.0
        for j, b in enumerate(self.bumpers):
            if b is not None:
                bump[j] = b.as_row()
        return lugre, self.has_friction, bump, self.has_bumper
