"""The response Dataset of a simulation: exogenous inputs of a batch and the labelled, unit-carrying output.

Shared by the linear path (:mod:`vfcc.simulate.run`) and the nonlinear one (:mod:`._nonlinear`), so
neither imports the other's module for it.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import xarray as xr
from xarray.backends import BackendArray
from xarray.core import indexing

from vfcc._validation import FloatArray, positive_float
from vfcc.budget import check_memory
from vfcc.errors import InvalidInputError, ShapeMismatchError, SimulationError
from vfcc.structure.model import StateSpace, StructureModel

from .loads import Excitation

#: Units of the Dataset variables.
UNITS = {
    "time": "s",
    "floor_displacement": "m",
    "drift_ratio": "1",
    "floor_acceleration": "m/s2",
    "cladding_displacement": "m",
    "cladding_velocity": "m/s",
    "ground_acceleration": "m/s2",
}

_DESCRIPTIONS = {
    "floor_displacement": "floor displacement relative to the ground x_s",
    "drift_ratio": "interstory drift ratio (x_s,i - x_s,i-1)/h_i",
    "floor_acceleration": "absolute floor acceleration (relative acceleration + a_g)",
    "cladding_displacement": "cladding node displacement relative to its floor x_c",
    "cladding_velocity": "cladding node velocity relative to its floor",
    "ground_acceleration": "ground acceleration a_g",
}


def exogenous_inputs(model: StructureModel, excitation: Excitation) -> FloatArray:
    """Stack an excitation's loads as ``u = [a_g, p_w (n), p_b (2n)]`` per sample → (nt, 1 + 3n)."""
    n, nn = model.n, model.n_nodes
    nt = excitation.n_samples
    u = np.zeros((nt, 1 + n + nn))
    if excitation.ground_acceleration is not None:
        u[:, 0] = excitation.ground_acceleration
    if excitation.floor_loads is not None:
        if excitation.floor_loads.shape[1] != n:
            raise ShapeMismatchError(
                f"{excitation.name or 'excitation'}.floor_loads",
                f"{excitation.floor_loads.shape[1]} columns",
                f"one column per story ({n})",
            )
        u[:, 1 : 1 + n] = excitation.floor_loads
    if excitation.node_loads is not None:
        if excitation.node_loads.shape[1] != nn:
            raise ShapeMismatchError(
                f"{excitation.name or 'excitation'}.node_loads",
                f"{excitation.node_loads.shape[1]} columns",
                f"one column per cladding node ({nn})",
            )
        u[:, 1 + n :] = excitation.node_loads
    return u


def _batch_inputs(
    model: StructureModel, excitations: Sequence[Excitation], duration: float | None
) -> tuple[float, FloatArray]:
    if not excitations:
        raise InvalidInputError("excitations", [], "at least one Excitation")
    dts = {exc.dt for exc in excitations}
    if len(dts) > 1:
        raise InvalidInputError(
            "excitations.dt",
            sorted(dts),
            "one common time step (resample with Excitation.resampled(dt) first)",
        )
    dt = dts.pop()
    if duration is None:
        nt = max(exc.n_samples for exc in excitations)
    else:
        duration = positive_float("duration", duration, unit="s")
        nt = int(np.floor(duration / dt + 1e-9)) + 1
        if nt < 2:
            raise InvalidInputError("duration", duration, f">= one step ({dt} s)")
    check_memory("the time histories", 8.0 * len(excitations) * nt * (24 * model.n + 7), {"duration": (nt - 1) * dt})
    inputs = np.zeros((len(excitations), nt, 1 + 3 * model.n))
    for b, exc in enumerate(excitations):
        u = exogenous_inputs(model, exc)
        k = min(nt, u.shape[0])
        inputs[b, :k] = u[:k]
    return dt, inputs


#: Status of a response Dataset before :mod:`vfcc.simulate.validity` has assessed it (never "ok").
UNCHECKED = "unchecked"


@dataclass(frozen=True, eq=False)
class OutputMaps:
    """The derived outputs as linear maps: y = C X + D u + E F of the state X (6n), the exogenous loads
    u = [a_g, p_w (n), p_b (2n)] and the device forces F (2n) held over the step.

    Attributes
    ----------
    accel:
        C of the absolute floor accelerations (n × 6n): the floor rows of A.
    accel_loads:
        D of the absolute floor accelerations (n × (1 + 3n)): the floor rows of [B_g, B_w, B_b] plus 1 in
        the a_g column (absolute = relative + a_g; for the floors B_g = −1, so that entry is exactly 0).
    accel_forces:
        E of the absolute floor accelerations (n × 2n): the floor rows of B_f.
    """

    accel: FloatArray
    accel_loads: FloatArray
    accel_forces: FloatArray


def output_maps(model: StructureModel, state_space: StateSpace) -> OutputMaps:
    """The :class:`OutputMaps` of ``model`` (memoised on ``state_space``)."""
    key = ("output maps", model.n)
    cached = state_space._cache.get(key)
    if cached is None:
        n, n3 = model.n, model.n_dof
        rows = slice(n3, n3 + n)
        loads = np.hstack([state_space.B_g, state_space.B_w, state_space.B_b])[rows].copy()
        loads[:, 0] += 1.0
        cached = OutputMaps(
            accel=np.ascontiguousarray(state_space.A[rows]),
            accel_loads=loads,
            accel_forces=np.ascontiguousarray(state_space.B_f[rows]),
        )
        state_space._cache[key] = cached
    return cached  # type: ignore[return-value]


def drift_ratios(floor_displacement: FloatArray, heights: FloatArray) -> FloatArray:
    """Interstory drift ratios (x_s,i − x_s,i−1)/h_i (x_s,0 = 0: the ground) of (..., n) floor
    displacements [m] and story heights h (n,) [m]."""
    drift = np.empty_like(floor_displacement)
    drift[..., 0] = floor_displacement[..., 0]
    np.subtract(floor_displacement[..., 1:], floor_displacement[..., :-1], out=drift[..., 1:])
    drift /= heights
    return drift


class ModalHistory(BackendArray):
    """A (record, time, column) output history y = C z (+ D u) of modal histories z, computed when read.

    Only the records, steps and columns that are read are computed (one matrix product); xarray caches a
    variable once it is read whole (:class:`xarray.core.indexing.MemoryCachedArray`).
    """

    def __init__(
        self, z: FloatArray, c_map: FloatArray, u: FloatArray | None = None, d_map: FloatArray | None = None
    ) -> None:
        self.z = z
        self.c_map = np.ascontiguousarray(c_map)
        self.u = u
        self.d_map = d_map
        self.shape = (z.shape[0], z.shape[1], c_map.shape[0])
        self.dtype = np.dtype(np.float64)

    def __getitem__(self, key: indexing.ExplicitIndexer) -> np.ndarray:
        return indexing.explicit_indexing_adapter(key, self.shape, indexing.IndexingSupport.BASIC, self._get)

    def _get(self, key: tuple[Any, ...]) -> np.ndarray:
        b, t, c = key
        y = np.matmul(self.z[b, t], self.c_map[c].T)
        if self.u is not None and self.d_map is not None:
            y += np.matmul(self.u[b, t], self.d_map[c].T)
        return np.asarray(y)


class DriftHistory(BackendArray):
    """The drift ratios (:func:`drift_ratios`) of a lazy floor-displacement history, computed when read
    from the whole floor displacements (which are then cached in their own variable)."""

    def __init__(self, floor_displacement: indexing.MemoryCachedArray, heights: FloatArray) -> None:
        self.floor_displacement = floor_displacement
        self.heights = heights
        self.shape = floor_displacement.shape
        self.dtype = np.dtype(np.float64)

    def __getitem__(self, key: indexing.ExplicitIndexer) -> np.ndarray:
        return indexing.explicit_indexing_adapter(key, self.shape, indexing.IndexingSupport.BASIC, self._get)

    def _get(self, key: tuple[Any, ...]) -> np.ndarray:
        b, t, c = key
        x_s = np.asarray(self.floor_displacement.get_duck_array())
        return np.asarray(drift_ratios(x_s[b, t], self.heights)[..., c])


def _lazy(array: BackendArray) -> indexing.MemoryCachedArray:
    return indexing.MemoryCachedArray(indexing.LazilyIndexedArray(array))


def modal_response_dataset(
    model: StructureModel,
    state_space: StateSpace,
    transform: FloatArray,
    z: FloatArray,
    inputs: FloatArray,
    dt: float,
    *,
    names: Sequence[str],
    sources: Sequence[str],
) -> xr.Dataset:
    """The response Dataset of modal histories z (B, nt, 6n) with X = ``transform`` z: as
    :func:`response_dataset`, with every (record, time, ...) variable computed from z when first read.

    Non-finite histories raise :class:`~vfcc.errors.SimulationError` here, before any variable is read.
    """
    if not np.isfinite(np.sum(z)):
        raise SimulationError("the simulation produced non-finite states; check dt and the model inputs")
    n, n3 = model.n, model.n_dof
    maps = output_maps(model, state_space)
    active = np.flatnonzero(np.any(inputs != 0.0, axis=(0, 1)))
    u = np.ascontiguousarray(inputs[:, :, active]) if active.size else None
    d_acc = np.ascontiguousarray(maps.accel_loads[:, active]) if active.size else None
    x_s = _lazy(ModalHistory(z, transform[:n]))
    histories = {
        "floor_displacement": x_s,
        "drift_ratio": _lazy(DriftHistory(x_s, np.asarray(model.building.story_heights, dtype=float))),
        "floor_acceleration": _lazy(ModalHistory(z, maps.accel @ transform, u, d_acc)),
        "cladding_displacement": _lazy(ModalHistory(z, transform[n:n3])),
        "cladding_velocity": _lazy(ModalHistory(z, transform[n3 + n :])),
    }
    return _assemble(model, histories, inputs[:, :, 0], dt, names, sources)


def response_dataset(
    model: StructureModel,
    state_space: StateSpace,
    states: FloatArray,
    inputs: FloatArray,
    dt: float,
    *,
    names: Sequence[str],
    sources: Sequence[str],
    device_forces: FloatArray | None = None,
    variables: Mapping[str, tuple[tuple[str, ...], FloatArray]] | None = None,
) -> xr.Dataset:
    """Turn state histories (B, nt, 6n) and inputs (B, nt, 1+3n) into the response Dataset.

    ``device_forces`` (B, nt, 2n) [N], if given, are the forces held over each step; they enter the
    floor accelerations through B_f. Reused by the nonlinear driver, which passes its own ``variables``
    (name → (dims, values)) to be put in the same Dataset. The floor accelerations are matrix products
    with the :class:`OutputMaps` (only the load columns that act on the floors).
    """
    n, n3 = model.n, model.n_dof
    maps = output_maps(model, state_space)
    if not np.isfinite(np.sum(states)):  # one pass, no temporary: NaN and ±inf propagate
        raise SimulationError("the simulation produced non-finite states; check dt and the model inputs")
    active = np.flatnonzero(np.any(inputs != 0.0, axis=(0, 1)))  # loads that are zero cost nothing
    accel = np.matmul(states, maps.accel.T)
    if device_forces is not None:
        accel += device_forces @ maps.accel_forces.T
    loads = maps.accel_loads[:, active]
    for c in np.flatnonzero(np.any(loads != 0.0, axis=0)):  # for the floors the a_g column is exactly 0
        accel += inputs[:, :, active[c], None] * loads[:, c]
    histories = {
        "floor_displacement": states[:, :, :n],
        "drift_ratio": drift_ratios(states[:, :, :n], model.building.story_heights),
        "floor_acceleration": accel,
        "cladding_displacement": states[:, :, n:n3],
        "cladding_velocity": states[:, :, n3 + n :],
    }
    return _assemble(model, histories, inputs[:, :, 0], dt, names, sources, variables)


_HISTORY_DIMS = {
    "floor_displacement": "floor",
    "drift_ratio": "story",
    "floor_acceleration": "floor",
    "cladding_displacement": "node",
    "cladding_velocity": "node",
}


def _assemble(
    model: StructureModel,
    histories: dict[str, Any],
    a_g: FloatArray,
    dt: float,
    names: Sequence[str],
    sources: Sequence[str],
    variables: Mapping[str, tuple[tuple[str, ...], FloatArray]] | None = None,
) -> xr.Dataset:
    """The response Dataset of (record, time, ...) ``histories``, the ground acceleration (B, nt) and
    further ``variables`` (name → (dims, values))."""
    n, nn = model.n, model.n_nodes
    n_rec, nt = a_g.shape
    node_floor = np.empty(nn, dtype=int)
    node_floor[0::2] = np.arange(n)  # floor index 0 = ground
    node_floor[1::2] = np.arange(1, n + 1)
    coords = {
        "record": list(names),
        "time": np.arange(nt) * dt,
        "floor": np.arange(1, n + 1),
        "story": np.arange(1, n + 1),
        "node": np.arange(1, nn + 1),
        "source": ("record", list(sources)),
        "node_floor": ("node", node_floor),
        "node_panel": ("node", np.repeat(np.arange(1, n + 1), 2)),
        "node_elevation": ("node", model.node_elevations),
        # filled in place by the validity checks (vfcc.simulate.validity.annotate); until then not valid
        "status": ("record", np.full(n_rec, UNCHECKED, dtype=object)),
        "status_reason": ("record", np.full(n_rec, "the validity checks have not run", dtype=object)),
    }
    data: dict[str, Any] = {
        name: (("record", "time", _HISTORY_DIMS[name]), values) for name, values in histories.items()
    }
    data["ground_acceleration"] = (("record", "time"), a_g)
    data.update(variables or {})
    ds = xr.Dataset(data, coords=coords)
    for name, var in ds.variables.items():
        if name in UNITS:
            var.attrs["units"] = UNITS[name]
        if name in _DESCRIPTIONS:
            var.attrs["long_name"] = _DESCRIPTIONS[name]
    ds["node_elevation"].attrs["units"] = "m"
    ds.attrs.update(
        building=model.building.name,
        n_stories=n,
        dt=dt,
        panel_mass=model.panel_mass,
        connection=model.connection.label,
        integrator="exact matrix exponential; first-order hold for loads, zero-order hold for device forces",
        status=UNCHECKED,
        status_reason="the validity checks have not run",
    )
    return ds
