"""The response Dataset of a simulation: exogenous inputs of a batch and the labelled, unit-carrying output.

Shared by the linear path (:mod:`vfcc.simulate.run`) and the nonlinear one (:mod:`._nonlinear`), so
neither imports the other's module for it.
"""

from __future__ import annotations

import weakref
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd
import xarray as xr
from numba import njit
from xarray.backends import BackendArray
from xarray.core import indexing
from xarray.core.indexes import PandasIndex

from vfcc._validation import FloatArray, positive_float
from vfcc.budget import check_memory
from vfcc.devices._kernels import FASTMATH
from vfcc.errors import InvalidInputError, ShapeMismatchError, SimulationError
from vfcc.metrics import peak_name, time_peaks
from vfcc.structure.model import StateSpace, StructureModel

from ._kernels import run_parallel
from .loads import Excitation, nonzero_columns
from .modal import ModalRun, abs_max_into, drift_rows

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
    their samples (B, nt, m): the nonzero part of :func:`_batch_inputs`, without the zero columns.

    A batch of one excitation whose only load is floor or node loads, all of them nonzero, gets a view of
    them (no copy: 48 MB for 600 s of sac20's wind at 2 ms); the callers only read the loads."""
    dt, nt = _batch_steps(model, excitations, duration)
    per_record = [_load_blocks(model, exc) for exc in excitations]
    nonzero = [c0 + np.flatnonzero(nonzero_columns(values[:nt])) for blocks in per_record for c0, values in blocks]
    columns = np.unique(np.concatenate(nonzero)).astype(np.int64) if nonzero else np.zeros(0, dtype=np.int64)
    if len(per_record) == 1 and len(per_record[0]) == 1 and per_record[0][0][0] > 0:  # one wind or blast load
        c0, values = per_record[0][0]
        if values.shape[0] >= nt and np.array_equal(columns, c0 + np.arange(values.shape[1])):  # all of it
            return dt, columns, np.ascontiguousarray(values[None, :nt])
    loads = np.zeros((len(excitations), nt, columns.size))
    for b, blocks in enumerate(per_record):
        for c0, values in blocks:
            k = min(nt, values.shape[0])
            kept = np.isin(c0 + np.arange(values.shape[1]), columns)  # the columns not zero in the batch
            j = np.searchsorted(columns, c0 + np.flatnonzero(kept))  # where they go
            if kept.all() and j[-1] - j[0] == j.size - 1:  # a block of adjacent columns: one copy
                loads[b, :k, j[0] : j[-1] + 1] = values[:k]
            elif j.size:
                loads[b, :k, j] = values[:k, kept]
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
    displacements [m] and story heights h (n,) [m] (:func:`vfcc.simulate.modal.drift_rows`, one pass)."""
    x = np.asarray(floor_displacement, dtype=float)
    rows = x.reshape(-1, x.shape[-1])  # a view for the (record, time, floor) slices of the states
    drift = np.empty(rows.shape)
    drift_rows(rows, np.ascontiguousarray(heights, dtype=float), 0, rows.shape[0], drift)
    return drift.reshape(x.shape)


def _entries(matrix: FloatArray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(rows, columns, values) of the nonzero entries of ``matrix`` (int64, int64, float64)."""
    rows, cols = np.nonzero(matrix)
    return rows.astype(np.int64), cols.astype(np.int64), np.ascontiguousarray(matrix[rows, cols], dtype=np.float64)


#: Steps per block of :func:`_floor_accelerations` (the block's transposed histories stay in L1).
ACCEL_BLOCK = 32


@njit(cache=True, nogil=True, fastmath=FASTMATH, error_model="numpy", inline="always")
def _transposed_block(source: FloatArray, b: int, t0: int, nb: int, out: FloatArray) -> float:  # pragma: no cover
    """out[c, l] = source[b, t0 + l, c] for the nb steps of a block (rows read whole, in order); returns
    the sum of the block's values."""
    total = 0.0
    for ll in range(nb):
        row = source[b, t0 + ll]
        for c in range(row.shape[0]):
            out[c, ll] = row[c]
            total += row[c]
    return total


@njit(cache=True, nogil=True, fastmath=FASTMATH, error_model="numpy", inline="always")
def _add_entries(
    block: FloatArray, entries: tuple[np.ndarray, np.ndarray, np.ndarray], nb: int, acc: FloatArray
) -> None:  # pragma: no cover - compiled
    """acc[i, l] += w block[c, l] for every entry (i, c, w) and the nb steps of a transposed block."""
    rows, cols, vals = entries
    for e in range(vals.shape[0]):
        w, i, c = vals[e], rows[e], cols[e]
        for ll in range(nb):
            acc[i, ll] += w * block[c, ll]


@njit(cache=True, nogil=True, fastmath=FASTMATH, error_model="numpy", inline="always")
def _floor_block(
    states: FloatArray,
    maps: tuple[tuple[np.ndarray, np.ndarray, np.ndarray], ...],
    forces: FloatArray,
    loads: FloatArray,
    b: int,
    t0: int,
    nb: int,
    work: tuple[FloatArray, FloatArray, FloatArray],
    acc: FloatArray,
) -> float:  # pragma: no cover - compiled
    """acc[:, l] = C X + E F + D u at the nb steps t0 + l of record b (``maps`` = the entries of C, E, D;
    ``work`` = three transposed-block buffers): the one implementation of the floor accelerations of
    :func:`_floor_accelerations` and :func:`_step_peaks`. Returns the sum of the block's states."""
    state_map, force_map, load_map = maps
    xt, ft, ut = work
    acc[:, :nb] = 0.0
    total = _transposed_block(states, b, t0, nb, xt)
    _add_entries(xt, state_map, nb, acc)
    if force_map[2].shape[0] > 0:
        _transposed_block(forces, b, t0, nb, ft)
        _add_entries(ft, force_map, nb, acc)
    if load_map[2].shape[0] > 0:
        _transposed_block(loads, b, t0, nb, ut)
        _add_entries(ut, load_map, nb, acc)
    return total


@njit(cache=True, nogil=True, fastmath=FASTMATH, error_model="numpy")
def _floor_accelerations(
    states: FloatArray,
    state_map: tuple[np.ndarray, np.ndarray, np.ndarray],
    forces: FloatArray,
    force_map: tuple[np.ndarray, np.ndarray, np.ndarray],
    loads: FloatArray,
    load_map: tuple[np.ndarray, np.ndarray, np.ndarray],
    heights: FloatArray,
    accel: FloatArray,
    drift: FloatArray,
) -> float:  # pragma: no cover - compiled
    """accel (B, nt, n) = C X + E F + D u over states (B, nt, 6n), forces (B, nt, 2n), loads (B, nt, m),
    and the drift ratios (B, nt, n) of the floor displacements X[..., :n] and story ``heights`` [m].

    The maps are the nonzero entries (row, column, value) of the :class:`OutputMaps` matrices. Each block
    of :data:`ACCEL_BLOCK` steps of the histories is transposed once, then each entry updates the block's
    steps at once (contiguous, independent sums: vectorised; :func:`_floor_block`); the drifts come from
    :func:`vfcc.simulate.modal.drift_rows` on the same block of states.
    Returns the sum of all states (non-finite when any state is), taken in the same pass.
    """
    blk = ACCEL_BLOCK
    n = accel.shape[2]
    acc = np.empty((n, blk))
    work = (np.empty((states.shape[2], blk)), np.empty((forces.shape[2], blk)), np.empty((loads.shape[2], blk)))
    maps = (state_map, force_map, load_map)
    total = 0.0
    for b in range(states.shape[0]):
        for t0 in range(0, states.shape[1], blk):
            nb = min(blk, states.shape[1] - t0)
            total += _floor_block(states, maps, forces, loads, b, t0, nb, work, acc)
            for ll in range(nb):
                for i in range(n):
                    accel[b, t0 + ll, i] = acc[i, ll]
            drift_rows(states[b], heights, t0, t0 + nb, drift[b])
    return total


@njit(cache=True, nogil=True, fastmath=FASTMATH, error_model="numpy")
def _step_peaks(
    states: FloatArray,
    maps: tuple[tuple[np.ndarray, np.ndarray, np.ndarray], ...],
    forces: FloatArray,
    loads: FloatArray,
    heights: FloatArray,
    node_histories: tuple[FloatArray, FloatArray],
    n_floors: int,
    peaks: tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray],
) -> float:  # pragma: no cover - compiled
    """Max over every step of |history| per record and column, in one pass over the steps: the floor
    accelerations and drift ratios of :func:`_floor_accelerations` (same blocks, same arithmetic), the
    cladding displacements X[..., n:3n], the forces and the two ``node_histories`` (commands,
    indentations) (B, nt, 2n), into ``peaks`` = (accel, drift (B, n), cladding, force, command,
    indentation (B, 2n)), which start at 0. No history is written. Returns the sum of all states."""
    blk = ACCEL_BLOCK
    n = n_floors
    acc = np.empty((n, blk))
    work = (np.empty((states.shape[2], blk)), np.empty((forces.shape[2], blk)), np.empty((loads.shape[2], blk)))
    drift = np.empty((blk, n))
    p_acc, p_drift, p_clad, p_force, p_cmd, p_ind = peaks
    commands, indents = node_histories
    total = 0.0
    for b in range(states.shape[0]):
        for t0 in range(0, states.shape[1], blk):
            nb = min(blk, states.shape[1] - t0)
            total += _floor_block(states, maps, forces, loads, b, t0, nb, work, acc)
            drift_rows(states[b, t0 : t0 + nb], heights, 0, nb, drift)
            for ll in range(nb):
                for i in range(n):
                    abs_max_into(acc[i, ll], p_acc[b], i)
                    abs_max_into(drift[ll, i], p_drift[b], i)
                x = states[b, t0 + ll]
                for j in range(p_clad.shape[1]):
                    abs_max_into(x[n + j], p_clad[b], j)
                    abs_max_into(forces[b, t0 + ll, j], p_force[b], j)
                    abs_max_into(commands[b, t0 + ll, j], p_cmd[b], j)
                    abs_max_into(indents[b, t0 + ll, j], p_ind[b], j)
    return total


class ModalOutputs:
    """The histories y = C X (+ D u) of one modal run that are computed when read (name → maps).

    The first whole read of any of them computes all of them in one pass over the steps: the maps of the
    first ``split`` names stacked into one product, the others into a second one (default: all in one);
    a partial read computes only the records and columns it reads.
    """

    def __init__(
        self,
        run: ModalRun,
        maps: Mapping[str, tuple[FloatArray, FloatArray | None, FloatArray | None]],
        split: int | None = None,
    ) -> None:
        self.run = run
        self.maps = {name: (np.ascontiguousarray(c), u, d) for name, (c, u, d) in maps.items()}
        self.split = len(self.maps) if split is None else split
        self._whole: dict[str, np.ndarray] | None = None

    def whole(self, name: str) -> np.ndarray:
        """The whole (B, nt, r) history ``name``."""
        if self._whole is None:
            names = list(self.maps)
            groups = (names[: self.split], names[self.split :])
            first, second = (np.vstack([self.maps[k][0] for k in g] or [np.zeros((0, self.run.w0.shape[1]))])
                             for g in groups)  # fmt: skip
            ys = self.run.two_outputs(first, second, range(self.run.shape[0]))[:2]
            self._whole = {}
            for group, y in zip(groups, ys, strict=True):
                bounds = np.cumsum([0] + [self.maps[k][0].shape[0] for k in group])
                for k, lo, hi in zip(group, bounds[:-1], bounds[1:], strict=True):
                    values = y[:, :, lo:hi]  # views of one array, as the physical path's are of the states
                    _, u, d = self.maps[k]
                    if u is not None and d is not None:
                        values += np.matmul(u, d.T)
                    self._whole[k] = values
        return self._whole[name]

    def part(self, name: str, records: np.ndarray, columns: np.ndarray) -> np.ndarray:
        """The history ``name`` of some records and columns only (len(records), nt, len(columns))."""
        c_map, u, d = self.maps[name]
        y, _, _ = self.run.outputs(c_map[columns], list(records))
        if u is not None and d is not None:
            y += np.matmul(u[records], d[columns].T)
        return y


class ModalHistory(BackendArray):
    """One (record, time, column) history of :class:`ModalOutputs`, computed when read; xarray caches a
    variable once it is read whole (:class:`xarray.core.indexing.MemoryCachedArray`)."""

    def __init__(self, outputs: ModalOutputs, name: str) -> None:
        self.outputs = outputs
        self.name = name
        self.shape = (*outputs.run.shape, outputs.maps[name][0].shape[0])
        self.dtype = np.dtype(np.float64)

    def __getitem__(self, key: indexing.ExplicitIndexer) -> np.ndarray:
        return indexing.explicit_indexing_adapter(key, self.shape, indexing.IndexingSupport.BASIC, self._get)

    def _get(self, key: tuple[Any, ...]) -> np.ndarray:
        b, t, c = key
        records = np.atleast_1d(np.arange(self.shape[0])[b])
        columns = np.atleast_1d(np.arange(self.shape[2])[c])
        if (records.size == self.shape[0] and columns.size == self.shape[2]) or self.outputs._whole is not None:
            return np.asarray(self.outputs.whole(self.name)[b, t, c])
        y = self.outputs.part(self.name, records, columns)[:, t]
        if isinstance(c, int | np.integer):
            y = y[..., 0]
        return np.asarray(y[0] if isinstance(b, int | np.integer) else y)


def floor_histories(
    model: StructureModel,
    state_space: StateSpace,
    states: FloatArray,
    loads: FloatArray,
    columns: np.ndarray,
    device_forces: FloatArray | None = None,
) -> tuple[FloatArray, FloatArray]:
    """Absolute floor accelerations [m/s²] and story drift ratios [-] (B, nt, n) of state histories
    (B, nt, 6n) under the compact ``loads`` (B, nt, m: the input ``columns`` of u = [a_g, p_w, p_b]) and
    the ``device_forces`` (B, nt, 2n) [N] held over each step — the two histories of
    :func:`response_dataset` that are not views of the states, without a Dataset (one compiled pass,
    records on the loop's threads). A non-finite state is a :class:`~vfcc.errors.SimulationError`."""
    maps = output_maps(model, state_space)
    d_acc, acting = _acting_loads(maps, np.asarray(columns, dtype=np.int64))
    return _floor_pass(model, maps, states, _load_columns(loads, acting), d_acc[:, acting], device_forces)


def _floor_pass(
    model: StructureModel,
    maps: OutputMaps,
    states: FloatArray,
    u: FloatArray,
    load_map: FloatArray,
    device_forces: FloatArray | None,
) -> tuple[FloatArray, FloatArray]:
    """(accel, drift) (B, nt, n) of :func:`_floor_accelerations` over the acting loads ``u`` (B, nt, m')
    with their map (n, m'), the records shared among the loop's threads; checks that every state is finite."""
    n = model.n
    n_rec, nt, _ = states.shape
    x, f, entries = _pass_arrays(maps, states, load_map, device_forces)
    heights = np.ascontiguousarray(model.building.story_heights, dtype=float)
    accel, drift = np.empty((n_rec, nt, n)), np.empty((n_rec, nt, n))
    totals = np.zeros(n_rec)

    def records(b0: int, b1: int) -> None:  # the records are independent: shared among the loop's threads
        totals[b0] = _floor_accelerations(x[b0:b1], entries[0], f[b0:b1], entries[1], u[b0:b1], entries[2],
                                          heights, accel[b0:b1], drift[b0:b1])  # fmt: skip

    run_parallel(records, n_rec)
    _check_finite(totals)
    return accel, drift


def _pass_arrays(
    maps: OutputMaps, states: FloatArray, load_map: FloatArray, device_forces: FloatArray | None
) -> tuple[FloatArray, FloatArray, tuple[tuple[np.ndarray, np.ndarray, np.ndarray], ...]]:
    """The contiguous states and forces ((B, nt, 0) without devices) of a pass over the steps, and the
    entries of its maps (C, E, D)."""
    n_rec, nt, _ = states.shape
    forces = np.zeros((n_rec, nt, 0)) if device_forces is None else device_forces
    force_map = maps.accel_forces if device_forces is not None else np.zeros((maps.accel.shape[0], 0))
    entries = (_entries(maps.accel), _entries(force_map), _entries(load_map))
    return np.ascontiguousarray(states), np.ascontiguousarray(forces), entries


def _check_finite(totals: FloatArray) -> None:
    """A :class:`~vfcc.errors.SimulationError` unless the states' sums are finite."""
    if not np.isfinite(float(totals.sum())):  # NaN and ±inf propagate through the sum
        raise SimulationError("the simulation produced non-finite states; check dt and the model inputs")


def step_peaks(
    model: StructureModel,
    state_space: StateSpace,
    states: FloatArray,
    loads: FloatArray,
    columns: np.ndarray,
    device_histories: tuple[FloatArray, FloatArray, FloatArray],
) -> dict[str, FloatArray]:
    """Max over every step of |history| (record, column) of a nonlinear run's states (B, nt, 6n) under the
    compact ``loads`` (B, nt, m: the input ``columns`` of u = [a_g, p_w, p_b]) and its
    ``device_histories`` (forces [N], commands [N], bumper indentations [m], each (B, nt, 2n)), by
    Dataset variable name: ``floor_acceleration`` [m/s²] and ``drift_ratio`` [-] (B, n),
    ``cladding_displacement`` [m], ``device_force``, ``command``, ``bumper_indentation`` (B, 2n).

    Equal to the peaks of :func:`floor_histories` and the device histories (the same arithmetic), from
    one compiled pass that writes no history (records on the loop's threads). A non-finite state is a
    :class:`~vfcc.errors.SimulationError`."""
    maps = output_maps(model, state_space)
    d_acc, acting = _acting_loads(maps, np.asarray(columns, dtype=np.int64))
    u = _load_columns(loads, acting)
    forces, commands, indents = (np.ascontiguousarray(h) for h in device_histories)
    x, f, entries = _pass_arrays(maps, states, d_acc[:, acting], forces)
    heights = np.ascontiguousarray(model.building.story_heights, dtype=float)
    n_rec, n, nc = states.shape[0], model.n, forces.shape[2]
    names = ("floor_acceleration", "drift_ratio", "cladding_displacement", "device_force", "command",
             "bumper_indentation")  # fmt: skip
    peaks = {name: np.zeros((n_rec, n if i < 2 else nc)) for i, name in enumerate(names)}
    totals = np.zeros(n_rec)

    def records(b0: int, b1: int) -> None:
        p_acc, p_drift, p_clad, p_force, p_cmd, p_ind = (peaks[name][b0:b1] for name in names)
        totals[b0] = _step_peaks(x[b0:b1], entries, f[b0:b1], u[b0:b1], heights, (commands[b0:b1], indents[b0:b1]),
                                 n, (p_acc, p_drift, p_clad, p_force, p_cmd, p_ind))  # fmt: skip

    run_parallel(records, n_rec)
    _check_finite(totals)
    return peaks


def _lazy(array: BackendArray) -> indexing.MemoryCachedArray:
    return indexing.MemoryCachedArray(indexing.LazilyIndexedArray(array))


def _acting_loads(maps: OutputMaps, columns: np.ndarray) -> tuple[FloatArray, np.ndarray]:
    """The floor accelerations' load map of the load ``columns`` of u = [a_g, p_w, p_b] (n, m), and the
    positions in ``columns`` of the loads that act on them (for the floors the a_g column is exactly 0)."""
    d_acc = maps.accel_loads[:, columns]
    return d_acc, np.flatnonzero(np.any(d_acc != 0.0, axis=0))


def _load_columns(loads: FloatArray, acting: np.ndarray) -> FloatArray:
    """loads[:, :, acting] as a C-contiguous array; ``loads`` itself (no copy) when ``acting`` (increasing)
    is every column, as for the 20 floor loads of a wind run (48 MB for 600 s of sac20 at 2 ms)."""
    if acting.size == loads.shape[2] and loads.flags.c_contiguous:
        return loads
    return np.ascontiguousarray(loads[:, :, acting])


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
    n_rec = run.shape[0]
    select = np.zeros((n, 6 * n))
    select[np.arange(n), np.arange(n)] = 1.0
    x_s, totals, drift = run.outputs(select, range(n_rec), model.building.story_heights)
    if not np.isfinite(np.sum(totals)):
        raise SimulationError("the simulation produced non-finite states; check dt and the model inputs")
    maps = output_maps(model, state_space)
    d_acc, acting = _acting_loads(maps, columns)
    u = _load_columns(loads, acting) if acting.size else None
    eye = np.eye(6 * n)
    later = ModalOutputs(
        run,
        {
            "floor_acceleration": (maps.accel, u, d_acc[:, acting] if acting.size else None),
            "cladding_displacement": (eye[n:n3], None, None),
            "cladding_velocity": (eye[n3 + n :], None, None),
        },
        split=2,  # the products of modal_kept_dataset: [accelerations, cladding displacements], velocities
    )
    histories: dict[str, Any] = {"floor_displacement": x_s, "drift_ratio": drift}
    histories.update({name: _lazy(ModalHistory(later, name)) for name in later.maps})
    return _assemble(model, histories, _ground_acceleration(loads, columns), dt, names, sources)


def modal_kept_dataset(
    model: StructureModel,
    state_space: StateSpace,
    run: ModalRun,
    loads: FloatArray,
    columns: np.ndarray,
    dt: float,
    keep: int,
    *,
    names: Sequence[str],
    sources: Sequence[str],
    peaks: Mapping[str, str],
) -> xr.Dataset:
    """The response Dataset of a modal run at every ``keep``-th step, from one pass over the steps.

    The variables and semantics of ``simulate(..., keep_every=k)`` with devices
    (:func:`vfcc.simulate.chunks.simulate_decimated`): the histories at the steps 0, k, 2k… (time axis
    0, k dt, 2k dt… [s]), ``<variable>_peak`` (record, story | floor | node) = max over EVERY step of
    |variable| for the histories named in ``peaks`` (name → dimension), attributes ``keep_every`` and
    ``history_dt`` [s]. Values equal the full run's (:func:`modal_response_dataset`) at those steps:
    the same blocks and products; the load term of the floor accelerations is summed per block instead
    of over the whole run (round-off of the products only). ``loads`` (B, nt, m) are the samples of the
    load columns ``columns``; non-finite histories raise :class:`~vfcc.errors.SimulationError`.
    """
    n, n3 = model.n, model.n_dof
    eye = np.eye(6 * n)
    maps = output_maps(model, state_space)
    d_acc, acting = _acting_loads(maps, columns)
    u, d_u = (_load_columns(loads, acting), d_acc[:, acting]) if acting.size else (None, None)
    c_y = np.vstack([maps.accel, eye[n:n3], eye[n3 + n :]])  # the accelerations first: the load term's rows
    bounds = {"floor_acceleration": (0, n), "cladding_displacement": (n, n3), "cladding_velocity": (n3, n3 + 2 * n)}
    # two products, as modal_response_dataset's: the velocities only in the blocks with a kept step unless
    # their peaks are asked for
    rest_peaks = "cladding_velocity" in peaks
    out = run.kept_outputs(eye[:n], model.building.story_heights, c_y, u, d_u, keep, n3, rest_peaks)
    every = n3 + (2 * n if rest_peaks else 0)
    if not np.isfinite(np.sum(out.totals)):
        raise SimulationError("the simulation produced non-finite states; check dt and the model inputs")
    histories: dict[str, Any] = {"floor_displacement": out.floor, "drift_ratio": out.drift}
    histories.update({name: out.other[:, :, lo:hi] for name, (lo, hi) in bounds.items()})
    peak_of = {"drift_ratio": out.drift_peak}
    peak_of.update({name: out.other_peak[:, lo:hi] for name, (lo, hi) in bounds.items() if hi <= every})
    a_g = _ground_acceleration(loads, columns, keep)
    variables = {peak_name(name): (("record", dim), peak_of[name]) for name, dim in peaks.items() if name in peak_of}
    ds = _assemble(model, histories, a_g, dt, names, sources, variables, keep=keep)
    return _label_kept(ds, keep, dt)


def keep_steps(ds: xr.Dataset, keep: int, peaks: Mapping[str, str]) -> xr.Dataset:
    """A full-step response Dataset ``ds`` reduced to every ``keep``-th step, with the ``<variable>_peak``
    over every step of the histories named in ``peaks`` (name → dimension) and the attributes of
    :func:`modal_kept_dataset` (the same result, for the runs without a modal form)."""
    found = {peak_name(name): (("record", dim), time_peaks(ds, name)) for name, dim in peaks.items() if name in ds}
    out = ds.isel(time=slice(None, None, keep)).assign(
        {name: xr.Variable(dims, values) for name, (dims, values) in found.items()}
    )
    return _label_kept(out, keep, float(ds.attrs["dt"]))


def _label_kept(ds: xr.Dataset, keep: int, dt: float) -> xr.Dataset:
    """Units and description of each ``<variable>_peak`` of ``ds``; attributes ``keep_every``, ``history_dt`` [s]."""
    for name in UNITS:
        if peak_name(name) in ds:
            ds[peak_name(name)].attrs.update(units=UNITS[name], long_name=f"max over every step of |{name}|")
    ds.attrs.update(keep_every=keep, history_dt=keep * dt)
    return ds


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
    columns: np.ndarray | None = None,
    keep: int = 1,
) -> xr.Dataset:
    """Turn state histories (B, nt, 6n) and inputs (B, nt, 1+3n) into the response Dataset.

    ``device_forces`` (B, nt, 2n) [N], if given, are the forces held over each step; they enter the
    floor accelerations through B_f. Reused by the nonlinear driver, which passes its own ``variables``
    (name → (dims, values)) to be put in the same Dataset, and the ``columns`` of the inputs that are
    not zero throughout (default: found by a scan). The floor accelerations come from one compiled pass
    with the sparse :class:`OutputMaps`, which also checks that every state is finite. ``keep``: the
    samples are every ``keep``-th step of ``dt`` [s] (the time coordinate 0, keep dt, 2 keep dt, …).
    :func:`loads_response_dataset` is the same from the compact loads.
    """
    maps = output_maps(model, state_space)
    if columns is None:
        columns = np.flatnonzero(np.any(inputs != 0.0, axis=(0, 1)))  # loads that are zero cost nothing
    d_acc, acting = _acting_loads(maps, columns)
    u = np.ascontiguousarray(inputs[:, :, columns[acting]])
    return _states_dataset(model, maps, states, (u, d_acc[:, acting]), inputs[:, :, 0], dt, (names, sources),
                           device_forces, variables, keep)  # fmt: skip


def loads_response_dataset(
    model: StructureModel,
    state_space: StateSpace,
    states: FloatArray,
    loads: FloatArray,
    columns: np.ndarray,
    dt: float,
    *,
    names: Sequence[str],
    sources: Sequence[str],
    device_forces: FloatArray | None = None,
    variables: Mapping[str, tuple[tuple[str, ...], FloatArray]] | None = None,
    keep: int = 1,
) -> xr.Dataset:
    """:func:`response_dataset` from the compact ``loads`` (B, nt, m): the samples of the load ``columns``
    (m increasing indices into u = [a_g, p_w, p_b], as :func:`batch_loads` gives them), without the
    full-width inputs (for a batch of 64 sac20 records of 60 s at 5 ms those are 375 MB of mostly zeros)."""
    maps = output_maps(model, state_space)
    d_acc, acting = _acting_loads(maps, columns)
    u = _load_columns(loads, acting)
    a_g = _ground_acceleration(loads, columns)
    return _states_dataset(model, maps, states, (u, d_acc[:, acting]), a_g, dt, (names, sources),
                           device_forces, variables, keep)  # fmt: skip


def _ground_acceleration(loads: FloatArray, columns: np.ndarray, every: int = 1) -> FloatArray:
    """a_g (B, ·) [m/s²] at every ``every``-th sample of the compact ``loads`` (B, nt, m) of ``columns``
    (zeros when no ground motion acts)."""
    where = np.flatnonzero(columns == 0)
    if where.size:
        return loads[:, ::every, where[0]]
    return np.zeros((loads.shape[0], -(-loads.shape[1] // every)))


def _states_dataset(
    model: StructureModel,
    maps: OutputMaps,
    states: FloatArray,
    acting: tuple[FloatArray, FloatArray],
    a_g: FloatArray,
    dt: float,
    labels: tuple[Sequence[str], Sequence[str]],
    device_forces: FloatArray | None,
    variables: Mapping[str, tuple[tuple[str, ...], FloatArray]] | None,
    keep: int,
) -> xr.Dataset:
    """The response Dataset of state histories (B, nt, 6n) under the ``acting`` loads (their samples
    (B, nt, m') and map on the floor accelerations (n, m')) and the ground acceleration ``a_g`` (B, nt),
    with the records' ``labels`` (names, sources)."""
    n, n3 = model.n, model.n_dof
    accel, drift = _floor_pass(model, maps, states, acting[0], acting[1], device_forces)
    histories = {
        "floor_displacement": states[:, :, :n],
        "drift_ratio": drift,
        "floor_acceleration": accel,
        "cladding_displacement": states[:, :, n:n3],
        "cladding_velocity": states[:, :, n3 + n :],
    }
    return _assemble(model, histories, a_g, dt, labels[0], labels[1], variables, keep=keep)


_HISTORY_DIMS = {
    "floor_displacement": "floor",
    "drift_ratio": "story",
    "floor_acceleration": "floor",
    "cladding_displacement": "node",
    "cladding_velocity": "node",
}


#: The model-specific coordinates of a response Dataset (floor, story, node; built once per model).
_MODEL_COORDS: weakref.WeakKeyDictionary[StructureModel, xr.Coordinates] = weakref.WeakKeyDictionary()
#: The time indexes of recent (steps, dt) (pandas indexes are immutable: Datasets may share them).
_TIME_INDEXES: dict[tuple[int, float, int], PandasIndex] = {}


def _model_coords(model: StructureModel) -> xr.Coordinates:
    """The floor / story / node coordinates of ``model``'s Datasets, with the nodes' floor, panel and
    elevation [m] (memoised per model; each Dataset gets its own copies of the variables)."""
    coords = _MODEL_COORDS.get(model)
    if coords is None:
        n, nn = model.n, model.n_nodes
        node_floor = np.empty(nn, dtype=int)
        node_floor[0::2] = np.arange(n)  # floor index 0 = ground
        node_floor[1::2] = np.arange(1, n + 1)
        coords = xr.Coordinates({
            "floor": np.arange(1, n + 1),
            "story": np.arange(1, n + 1),
            "node": np.arange(1, nn + 1),
            "node_floor": ("node", node_floor),
            "node_panel": ("node", np.repeat(np.arange(1, n + 1), 2)),
            "node_elevation": ("node", np.asarray(model.node_elevations, dtype=float), {"units": "m"}),
        })  # fmt: skip
        _MODEL_COORDS[model] = coords
    return coords


def _time_index(nt: int, dt: float, keep: int = 1) -> PandasIndex:
    """The index of the time coordinate k dt [s], k = 0, keep, 2 keep… (nt values; memoised for the
    last few (nt, dt, keep)): the times of the full run's steps, whichever are kept."""
    key = (nt, dt, keep)
    index = _TIME_INDEXES.get(key)
    if index is None:
        if len(_TIME_INDEXES) >= 8:
            _TIME_INDEXES.clear()
        index = PandasIndex(pd.Index(np.arange(0, nt * keep, keep) * dt), "time")
        index = _TIME_INDEXES[key] = index
    return index


def _coordinates(
    model: StructureModel, nt: int, dt: float, names: Sequence[str], sources: Sequence[str], keep: int = 1
) -> xr.Coordinates:
    """The coordinates of a response Dataset: record (its ``names`` and ``sources``, and the status
    placeholders the validity checks fill in place, fresh for every Dataset), time (nt samples every
    ``keep`` steps of ``dt`` [s]), floor, story, node."""
    n_rec = len(names)
    record = xr.Variable("record", np.asarray(list(names)))
    indexes: dict[str, Any] = {"record": PandasIndex.from_variables({"record": record}, options={})}
    indexes["time"] = _time_index(nt, dt, keep)
    static = _model_coords(model)
    indexes.update(static.xindexes)
    variables: dict[str, xr.Variable] = {}
    for index in indexes.values():
        variables.update(index.create_variables())
    variables["time"].attrs["units"] = UNITS["time"]
    variables.update({str(k): v.copy(deep=False) for k, v in static.variables.items() if k not in indexes})
    # filled in place by the validity checks (vfcc.simulate.validity.annotate); until then not valid.
    # Object arrays of str: fastpath skips xarray's inference of object dtypes (the values are str).
    variables["source"] = xr.Variable("record", np.asarray(list(sources)))
    variables["status"] = xr.Variable("record", np.full(n_rec, UNCHECKED, dtype=object), fastpath=True)
    reason = np.full(n_rec, "the validity checks have not run", dtype=object)
    variables["status_reason"] = xr.Variable("record", reason, fastpath=True)
    order = ("record", "time", "floor", "story", "node", "source", "node_floor", "node_panel", "node_elevation")
    return xr.Coordinates({name: variables[name] for name in (*order, "status", "status_reason")}, indexes=indexes)


def _assemble(
    model: StructureModel,
    histories: dict[str, Any],
    a_g: FloatArray,
    dt: float,
    names: Sequence[str],
    sources: Sequence[str],
    variables: Mapping[str, tuple[tuple[str, ...], FloatArray]] | None = None,
    keep: int = 1,
) -> xr.Dataset:
    """The response Dataset of (record, time, ...) ``histories``, the ground acceleration (B, nt) and
    further ``variables`` (name → (dims, values)): built once from prepared variables and coordinates
    (the samples every ``keep`` steps of ``dt`` [s])."""
    n = model.n
    nt = a_g.shape[1]
    data: dict[str, xr.Variable] = {}

    def add(name: str, dims: tuple[str, ...], values: Any) -> None:
        attrs = {"units": UNITS[name]} if name in UNITS else {}
        if name in _DESCRIPTIONS:
            attrs["long_name"] = _DESCRIPTIONS[name]
        data[name] = xr.Variable(dims, values, attrs)

    for name, values in histories.items():
        add(name, ("record", "time", _HISTORY_DIMS[name]), values)
    add("ground_acceleration", ("record", "time"), a_g)
    for name, (dims, values) in (variables or {}).items():
        add(name, dims, values)
    attrs = {
        "building": model.building.name,
        "n_stories": n,
        "dt": dt,
        "panel_mass": model.panel_mass,
        "connection": model.connection.label,
        "integrator": "exact matrix exponential; first-order hold for loads, zero-order hold for device forces",
        "status": UNCHECKED,
        "status_reason": "the validity checks have not run",
    }
    return xr.Dataset(data, coords=_coordinates(model, nt, dt, names, sources, keep), attrs=attrs)
