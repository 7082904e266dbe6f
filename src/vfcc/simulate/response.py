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
from .modal import ModalRun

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


def _load_blocks(model: StructureModel, excitation: Excitation) -> list[tuple[int, FloatArray]]:
    """(first column in u = [a_g, p_w (n), p_b (2n)], samples (nt, k)) of each load of ``excitation``."""
    n, nn = model.n, model.n_nodes
    blocks: list[tuple[int, FloatArray]] = []
    if excitation.ground_acceleration is not None:
        blocks.append((0, excitation.ground_acceleration[:, None]))
    if excitation.floor_loads is not None:
        if excitation.floor_loads.shape[1] != n:
            raise ShapeMismatchError(
                f"{excitation.name or 'excitation'}.floor_loads",
                f"{excitation.floor_loads.shape[1]} columns",
                f"one column per story ({n})",
            )
        blocks.append((1, excitation.floor_loads))
    if excitation.node_loads is not None:
        if excitation.node_loads.shape[1] != nn:
            raise ShapeMismatchError(
                f"{excitation.name or 'excitation'}.node_loads",
                f"{excitation.node_loads.shape[1]} columns",
                f"one column per cladding node ({nn})",
            )
        blocks.append((1 + n, excitation.node_loads))
    return blocks


def exogenous_inputs(model: StructureModel, excitation: Excitation) -> FloatArray:
    """Stack an excitation's loads as ``u = [a_g, p_w (n), p_b (2n)]`` per sample → (nt, 1 + 3n)."""
    u = np.zeros((excitation.n_samples, 1 + model.n + model.n_nodes))
    for c0, values in _load_blocks(model, excitation):
        u[:, c0 : c0 + values.shape[1]] = values
    return u


def _batch_steps(model: StructureModel, excitations: Sequence[Excitation], duration: float | None) -> tuple[float, int]:
    """The common step dt [s] and the number of samples of a batch (checked, within the memory budget)."""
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
    return dt, nt


def _batch_inputs(
    model: StructureModel, excitations: Sequence[Excitation], duration: float | None
) -> tuple[float, FloatArray]:
    dt, nt = _batch_steps(model, excitations, duration)
    inputs = np.zeros((len(excitations), nt, 1 + 3 * model.n))
    for b, exc in enumerate(excitations):
        u = exogenous_inputs(model, exc)
        k = min(nt, u.shape[0])
        inputs[b, :k] = u[:k]
    return dt, inputs


def batch_loads(
    model: StructureModel, excitations: Sequence[Excitation], duration: float | None
) -> tuple[float, np.ndarray, FloatArray]:
    """dt [s], the columns of u = [a_g, p_w, p_b] that are not zero throughout the batch (m,), and
    their samples (B, nt, m): the nonzero part of :func:`_batch_inputs`, without the zero columns."""
    dt, nt = _batch_steps(model, excitations, duration)
    per_record = [_load_blocks(model, exc) for exc in excitations]
    nonzero = [
        c0 + np.flatnonzero(np.any(values[:nt] != 0.0, axis=0)) for blocks in per_record for c0, values in blocks
    ]
    columns = np.unique(np.concatenate(nonzero)).astype(np.int64) if nonzero else np.zeros(0, dtype=np.int64)
    position = {int(c): j for j, c in enumerate(columns)}
    loads = np.zeros((len(excitations), nt, columns.size))
    for b, blocks in enumerate(per_record):
        for c0, values in blocks:
            k = min(nt, values.shape[0])
            for c in range(values.shape[1]):
                j = position.get(c0 + c)
                if j is not None:
                    loads[b, :k, j] = values[:k, c]
    return dt, columns, loads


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
    """A (record, time, column) output history y = C X (+ D u) of a modal run, computed when read.

    Only the records and columns that are read are computed (the steps are recomputed from the modal
    run, :meth:`vfcc.simulate.modal.ModalRun.outputs`); xarray caches a variable once it is read whole
    (:class:`xarray.core.indexing.MemoryCachedArray`).
    """

    def __init__(
        self, run: ModalRun, c_map: FloatArray, u: FloatArray | None = None, d_map: FloatArray | None = None
    ) -> None:
        self.run = run
        self.c_map = np.ascontiguousarray(c_map)
        self.u = u
        self.d_map = d_map
        self.shape = (*run.shape, c_map.shape[0])
        self.dtype = np.dtype(np.float64)

    def __getitem__(self, key: indexing.ExplicitIndexer) -> np.ndarray:
        return indexing.explicit_indexing_adapter(key, self.shape, indexing.IndexingSupport.BASIC, self._get)

    def _get(self, key: tuple[Any, ...]) -> np.ndarray:
        b, t, c = key
        records = np.atleast_1d(np.arange(self.shape[0])[b])
        columns = np.atleast_1d(np.arange(self.shape[2])[c])
        y, _ = self.run.outputs(self.c_map[columns], list(records))
        if self.u is not None and self.d_map is not None:
            y += np.matmul(self.u[records], self.d_map[columns].T)
        y = y[:, t]
        if isinstance(c, int | np.integer):
            y = y[..., 0]
        return np.asarray(y[0] if isinstance(b, int | np.integer) else y)


def _lazy(array: BackendArray) -> indexing.MemoryCachedArray:
    return indexing.MemoryCachedArray(indexing.LazilyIndexedArray(array))


def modal_response_dataset(
    model: StructureModel,
    state_space: StateSpace,
    run: ModalRun,
    loads: FloatArray,
    columns: np.ndarray,
    dt: float,
    *,
    names: Sequence[str],
    sources: Sequence[str],
) -> xr.Dataset:
    """The response Dataset of a modal run: as :func:`response_dataset`, with the floor displacements
    computed now (the validity checks need the drift of every step) and every other (record, time, ...)
    history computed from the modal run when first read.

    ``loads`` (B, nt, m) are the samples of the load columns ``columns`` of u = [a_g, p_w, p_b].
    Non-finite histories raise :class:`~vfcc.errors.SimulationError`.
    """
    n, n3 = model.n, model.n_dof
    n_rec, nt = run.shape
    select = np.zeros((n, 6 * n))
    select[np.arange(n), np.arange(n)] = 1.0
    x_s, totals = run.outputs(select, range(n_rec))
    if not np.isfinite(np.sum(totals)):
        raise SimulationError("the simulation produced non-finite states; check dt and the model inputs")
    maps = output_maps(model, state_space)
    d_acc = maps.accel_loads[:, columns]
    acting = np.flatnonzero(np.any(d_acc != 0.0, axis=0))  # for the floors the a_g column is exactly 0
    u = np.ascontiguousarray(loads[:, :, acting]) if acting.size else None
    eye = np.eye(6 * n)
    histories = {
        "floor_displacement": x_s,
        "drift_ratio": drift_ratios(x_s, model.building.story_heights),
        "floor_acceleration": _lazy(ModalHistory(run, maps.accel, u, d_acc[:, acting] if acting.size else None)),
        "cladding_displacement": _lazy(ModalHistory(run, eye[n:n3])),
        "cladding_velocity": _lazy(ModalHistory(run, eye[n3 + n :])),
    }
    where = np.flatnonzero(columns == 0)
    a_g = loads[:, :, where[0]] if where.size else np.zeros((n_rec, nt))
    return _assemble(model, histories, a_g, dt, names, sources)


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
