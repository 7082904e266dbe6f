"""Long nonlinear runs in time chunks: exact peaks over every step, histories kept every k-th step.

A 600-s wind run at 2 ms has 300 000 steps; its full-step histories (states, device variables, the
response Dataset, energies) take ≈ 1 GB per sac20 record. :func:`simulate_decimated` runs the same
compiled loop (:func:`vfcc.simulate._nonlinear.simulate_devices_compiled`) over chunks of steps, each
continued from the last state and device state of the one before (bit for bit the same run, see
``tests/simulate/test_kernel_regression.py``), and keeps of each chunk only

- the running peaks ``<variable>_peak`` = max over **every** step of |variable| per record and per
  story / floor / node, for :data:`PEAK_HISTORIES`;
- every ``keep_every``-th step of every history (the time axis of the result);
- the cumulative energies, exact at the kept steps (each chunk's sums continue the previous ones).

The consumers of peaks (:mod:`vfcc.metrics`, :mod:`vfcc.simulate.validity`) use ``<variable>_peak``
when a Dataset has it, so a decimated Dataset is never read as if its samples held the peaks.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import xarray as xr

from vfcc._validation import FloatArray, positive_int
from vfcc.control.semiactive import Controller
from vfcc.devices.connectors import DeviceSet
from vfcc.errors import SimulationError
from vfcc.metrics import peak_name
from vfcc.structure.model import StructureModel

from . import _kernels
from ._nonlinear import (
    _Batch,
    _Estimation,
    _initial_levels,
    _label,
    _prepare,
    controller_arrays,
    diverged,
    energy_histories,
    record_batch,
    record_lengths,
    simulate_devices_compiled,
)
from .discretize import DiscreteModel, discretize
from .loads import Excitation
from .response import loads_response_dataset, step_peaks

#: Histories whose peak over every step is kept (name → the dimension it keeps besides ``record``).
PEAK_HISTORIES: dict[str, str] = {
    "drift_ratio": "story",
    "floor_acceleration": "floor",
    "cladding_displacement": "node",
    "bumper_indentation": "node",
    "device_force": "node",
    "command": "node",
}
#: Full-step values (records × steps × states) held at once [-] (ASSUMED: 1.5e6 ≈ 12 MB of states, so a
#: chunk's arrays stay ≈ 50 MB for any batch; a chunk has at least ``keep_every`` steps). A memory / CPU
#: trade: measured on a 600-s sac20 wind ON run (300 001 steps, one record), chunks of 25 000 steps (3e6)
#: held 96 MB more at their peak than chunks of 12 500 steps (1.5e6), which cost ≈ 10 ms CPU per extra
#: chunk (+0.12 s of ≈ 7 s).
CHUNK_VALUES = 1_500_000
_CUMULATIVE = ("input_energy", "viscous_energy", "dissipated_energy")
#: The lockstep loop keeps the k-th steps and takes the peaks itself where it can (:func:`_in_loop_chunk`);
#: False: it writes every step and the chunk's peaks come from :func:`vfcc.simulate.response.step_peaks`
#: (the same numbers up to round-off; ``benchmarks/bench_batch.py`` times both).
IN_LOOP_KEEP = True


def simulate_decimated(
    model: StructureModel,
    batch: Sequence[Excitation],
    *,
    devices: DeviceSet,
    controller: Controller | None = None,
    keep_every: int,
    duration: float | None = None,
    initial_state: FloatArray | None = None,
    energy: bool = True,
    chunk_steps: int | None = None,
) -> xr.Dataset:
    """:func:`vfcc.simulate._nonlinear.simulate_with_devices` keeping every ``keep_every``-th step.

    Parameters
    ----------
    model, batch, devices, controller, duration, initial_state, energy:
        As :func:`vfcc.simulate.run.simulate` with devices.
    keep_every:
        Steps between kept samples (≥ 1); the result's time axis is 0, k dt, 2k dt, … [s] (uniform: the
        last step is kept when it falls on it; the peaks cover every step regardless).
    chunk_steps:
        Steps per chunk (default: :data:`CHUNK_VALUES` / (records × states)); only memory depends on it.

    Returns
    -------
    xarray.Dataset
        The variables of ``simulate`` at the kept steps, plus ``<variable>_peak`` (record, story | floor |
        node) = max over every step of |variable| for :data:`PEAK_HISTORIES`; attributes ``keep_every``
        and ``history_dt`` [s].
    """
    keep = positive_int("keep_every", keep_every, meaning="1 keeps every step")
    chunk_given = None if chunk_steps is None else positive_int("chunk_steps", chunk_steps)
    run = _prepare(model, batch, devices, controller, duration, initial_state)
    lengths = np.full(run.loads.shape[0], run.n_steps, dtype=np.int64)
    kept, found = _decimated_parts(model, run, devices, keep, lengths, energy, chunk_given, separate_noise=False)
    peaks = {name: np.concatenate([part[name] for part in found], axis=0) for name in PEAK_HISTORIES}
    return _kept_dataset(model, run, batch, devices, dict(kept.arrays), peaks, keep)


def simulate_decimated_records(
    model: StructureModel,
    batch: Sequence[Excitation],
    *,
    devices: DeviceSet,
    controller: Controller | None = None,
    keep_every: int,
    duration: float | None = None,
    initial_state: FloatArray | None = None,
    energy: bool = True,
    chunk_steps: int | None = None,
) -> list[xr.Dataset]:
    """:func:`simulate_decimated` of each excitation of ``batch`` for its own length, in one batched run.

    Returns one Dataset per excitation, what :func:`simulate_decimated` of that excitation alone (with
    the same arguments, its own row of ``initial_state``) returns: a record is simulated for its own
    samples (``duration`` None) or for ``duration``, never padded with free vibration. The records are
    still advanced together (lockstep groups of :func:`vfcc.simulate._nonlinear.simulate_devices_compiled`
    with per-record step counts; the time chunks end where each record ends), so the results differ
    from the single runs only in round-off (the summation order of the lockstep products). The LQG
    sensor noise of a record is the one its single run draws.
    """
    keep = positive_int("keep_every", keep_every, meaning="1 keeps every step")
    chunk_given = None if chunk_steps is None else positive_int("chunk_steps", chunk_steps)
    run = _prepare(model, batch, devices, controller, duration, initial_state)
    lengths = record_lengths(run, batch, duration)
    kept, peaks = _decimated_parts(model, run, devices, keep, lengths, energy, chunk_given, separate_noise=True)
    out = []
    for b, exc in enumerate(batch):
        one = record_batch(run, b, int(lengths[b]), exc)
        mine = {name: values[b : b + 1, : (lengths[b] - 1) // keep + 1] for name, values in kept.arrays.items()}
        out.append(_kept_dataset(model, one, [exc], devices, mine, peaks[b], keep))
    return out


def _decimated_parts(
    model: StructureModel,
    run: _Batch,
    devices: DeviceSet,
    keep: int,
    lengths: np.ndarray,
    energy: bool,
    chunk_given: int | None,
    *,
    separate_noise: bool,
) -> tuple[_KeptRows, list[dict[str, np.ndarray]]]:
    """The time chunks of ``run``, record b over its first ``lengths[b]`` steps: the kept histories of the
    records (:class:`_KeptRows`) and, per record, its peaks over every step (name → (1, dim)).

    A chunk runs the records that have steps left in it (each to its own end inside it), continued from
    the last state and device state of the chunk before; its size is :data:`CHUNK_VALUES` / (records
    running × states) unless ``chunk_given``, a multiple of ``keep``. ``separate_noise``: each record's
    LQG noise is drawn as for its own run (else the batch's draw, as :func:`simulate_with_devices`).

    Without ``energy``, a chunk of several records that all run to its end under a controller of the
    lockstep loop (not LQG) is kept by the loop itself (:func:`_in_loop_chunk`: it holds ``keep`` times more
    steps for the same memory); such a chunk ends at the first record's end, or before it on a kept step."""
    ctrl, dt, x = run.controller, run.dt, run.x0.copy()
    n_rec, nt = run.loads.shape[0], int(lengths.max())
    n_s = 6 * model.n
    discrete = discretize(model.state_space(), dt, active_inputs=run.active, include_devices=True)
    carry = _kernels.device_state0(n_rec, _initial_levels(devices, ctrl), controller_arrays(ctrl, n_s)[2])
    noise = _noise(model, run, lengths, separate_noise)
    kept = _KeptRows(n_rec, (nt - 1) // keep + 1)
    peaks: list[dict[str, np.ndarray]] = [{} for _ in range(n_rec)]
    offsets: list[dict[str, np.ndarray]] = [{} for _ in range(n_rec)]
    in_loop = IN_LOOP_KEEP and not energy and ctrl.observer is None
    k0 = 0
    while k0 < nt - 1:
        live = np.flatnonzero(lengths - 1 > k0)  # the records with steps left
        first, final = int(lengths[live].min()) - 1, int(lengths[live].max()) - 1
        limit = first if first == final else first // keep * keep  # (a later chunk starts on a kept step)
        whole = live.size == n_rec
        state = carry if whole else np.ascontiguousarray(carry[live])
        start = np.ascontiguousarray(x if whole else x[live])
        if in_loop and live.size > 1 and limit > k0:
            chunk = chunk_given if chunk_given is not None else CHUNK_VALUES * keep // (live.size * n_s)
            k1 = min(k0 + max(keep, chunk - chunk % keep), limit)
            loads = np.ascontiguousarray(run.loads[:, k0 : k1 + 1] if whole else run.loads[live, k0 : k1 + 1])
            x[live] = _in_loop_chunk(model, (discrete, run, devices), (k0, k1), loads, (start, state), keep, live,
                                     lengths, (kept, peaks))  # fmt: skip
        else:
            chunk = chunk_given if chunk_given is not None else CHUNK_VALUES // (live.size * n_s)
            k1 = min(k0 + max(keep, chunk - chunk % keep), nt - 1)
            ends = np.minimum(lengths[live] - 1, k1)  # each record's last step in this chunk
            steps = ends - k0 + 1
            loads = np.ascontiguousarray(run.loads[:, k0 : k1 + 1] if whole else run.loads[live, k0 : k1 + 1])
            out = simulate_devices_compiled(
                model, discrete, loads, start, devices, ctrl, device_state=state,
                noise=np.ascontiguousarray(noise[live, k0 : k1 + 1]), columns=run.columns,
                n_steps=None if np.all(steps == k1 - k0 + 1) else steps,
            )  # the run's load columns for every chunk (no scan per chunk)  # fmt: skip
            x[live] = out[0][np.arange(live.size), steps - 1]
            _keep_records(model, (run, devices), (k0, k1), loads, out, (live, steps, ends == lengths[live] - 1),
                          keep, energy, (kept, peaks, offsets))  # fmt: skip
        if not whole:
            carry[live] = state
        k0 = k1
    return kept, peaks


class _KeptRows:
    """The kept samples of a run's records, one array (B, (nt − 1) // keep + 1, …) per history, filled chunk by
    chunk: the kept steps of a chunk starting at step k0 (a multiple of ``keep``) are its rows from k0 / keep
    on (a record's rows beyond its own last kept step are never filled)."""

    def __init__(self, n_rec: int, n_kept: int) -> None:
        self.n_rec, self.n_kept = n_rec, n_kept
        self.arrays: dict[str, np.ndarray] = {}

    def put(self, name: str, records: slice | np.ndarray, row0: int, values: np.ndarray) -> None:
        """``values`` (records, rows, …) of history ``name`` into the ``records``' rows from ``row0`` on."""
        if name not in self.arrays:
            self.arrays[name] = np.empty((self.n_rec, self.n_kept, *values.shape[2:]), dtype=values.dtype)
        self.arrays[name][records, row0 : row0 + values.shape[1]] = values


def _keep_records(
    model: StructureModel,
    run_devices: tuple[_Batch, DeviceSet],
    steps: tuple[int, int],
    loads: FloatArray,
    out: tuple[FloatArray, FloatArray, FloatArray, FloatArray],
    records: tuple[np.ndarray, np.ndarray, np.ndarray],
    keep: int,
    energy: bool,
    into: tuple[_KeptRows, list[dict[str, np.ndarray]], list[dict[str, np.ndarray]]],
) -> None:
    """:func:`_keep_chunk` of one chunk (steps k0 … k1, the loop's every-step ``out``) for its ``records`` =
    (indices in the run, steps run in the chunk, whether it is their last chunk), one pass per run of
    adjacent records alike."""
    run, devices = run_devices
    k0, k1 = steps
    live, n_steps, last = records
    i0 = 0
    while i0 < live.size:
        i1 = i0 + 1
        while i1 < live.size and live[i1] == live[i1 - 1] + 1 and n_steps[i1] == n_steps[i0] and last[i1] == last[i0]:
            i1 += 1
        n_k = int(n_steps[i0])
        part = tuple(o[i0:i1, :n_k] if n_k == k1 - k0 + 1 else np.ascontiguousarray(o[i0:i1, :n_k]) for o in out)
        rows = np.arange(0, n_k if last[i0] else n_k - 1, keep)
        _keep_chunk(model, run, devices, (k0, k0 + n_k - 1), np.ascontiguousarray(loads[i0:i1, :n_k]), part,  # type: ignore[arg-type]
                    (rows, keep), energy, (int(live[i0]), int(live[i1 - 1]) + 1), into)  # fmt: skip
        i0 = i1


def _in_loop_chunk(
    model: StructureModel,
    context: tuple[DiscreteModel, _Batch, DeviceSet],
    steps: tuple[int, int],
    loads: FloatArray,
    start: tuple[FloatArray, FloatArray],
    keep: int,
    live: np.ndarray,
    lengths: np.ndarray,
    into: tuple[_KeptRows, list[dict[str, np.ndarray]]],
) -> FloatArray:
    """One chunk (steps k0 … k1, which every ``live`` record runs to its end) with its k-th steps kept and its
    peaks over every step taken by the lockstep loop (``keep`` and ``peaks`` of
    :func:`vfcc.simulate._nonlinear.simulate_devices_compiled`: nothing of the other steps is written), into
    each record's kept histories and peaks (``into``). ``start`` = (states, device states) at k0, the latter
    updated; returns the states at k1 (a kept step unless the chunk is the records' last)."""
    discrete, run, devices = context
    k1 = steps[1]
    n, nc = model.n, model.n_nodes
    x, state = start
    kept, peaks = into
    k0 = steps[0]
    found = np.zeros((live.size, 2 * n + 4 * nc))
    out = simulate_devices_compiled(model, discrete, loads, x, devices, run.controller, device_state=state,
                                    columns=run.columns, keep=keep, peaks=found)  # fmt: skip
    if not np.all(np.isfinite(found)):  # a non-finite state makes its drift peak non-finite
        raise diverged(model, devices, run.dt)
    widths = (("floor_acceleration", n), ("drift_ratio", n), ("cladding_displacement", nc), ("device_force", nc),
              ("command", nc), ("bumper_indentation", nc))  # the kernel's layout  # fmt: skip
    names = ("states", "device_force", "command", "bumper_indentation")
    last = lengths[live] - 1 == k1  # else k1 is the next chunk's first step
    whole = live.size == kept.n_rec and bool(np.all(last == last[0]))
    for name, values in zip(names, out, strict=True):
        if whole:  # (the common case: no fancy-index copies)
            kept.put(name, slice(None), k0 // keep, values if last[0] else values[:, :-1])
            continue
        for ends, part in ((last, values), (~last, values[:, :-1])):
            if np.any(ends):
                kept.put(name, live[ends], k0 // keep, part[ends])
    for i, b in enumerate(live):
        i0 = 0
        for name, width in widths:
            peak = found[i : i + 1, i0 : i0 + width]
            peaks[b][name] = np.maximum(peaks[b][name], peak) if name in peaks[b] else peak
            i0 += width
    return out[0][:, -1]


def _noise(model: StructureModel, run: _Batch, lengths: np.ndarray, separate: bool) -> FloatArray:
    """The LQG sensor noise of the run (B, nt, ·): the batch's draw, or (``separate``) each record's own
    draw over its ``lengths`` steps (zero after)."""
    ctrl, n_rec, nt = run.controller, run.loads.shape[0], run.n_steps
    if not separate or ctrl.observer is None:
        return _Estimation(model, ctrl, run.dt, run.active, (n_rec, nt)).noise
    rows = [_Estimation(model, ctrl, run.dt, run.active, (1, int(n))).noise[0] for n in lengths]
    noise = np.zeros((n_rec, nt, rows[0].shape[1]))
    for b, row in enumerate(rows):
        noise[b, : row.shape[0]] = row
    return noise


def _keep_chunk(
    model: StructureModel,
    run: _Batch,
    devices: DeviceSet,
    steps: tuple[int, int],
    loads: FloatArray,
    out: tuple[FloatArray, FloatArray, FloatArray, FloatArray],
    kept_rows: tuple[np.ndarray, int],
    energy: bool,
    records: tuple[int, int],
    into: tuple[_KeptRows, list[dict[str, np.ndarray]], list[dict[str, np.ndarray]]],
) -> None:
    """Of one chunk of the ``records`` b0 … b1 − 1 of ``run`` (steps k0 … k1; their compact ``loads`` and
    the loop's ``out``; ``kept_rows`` = (rows, keep)): the ``rows`` (steps) of the states and device
    variables (and, with ``energy``, of the cumulative energies, continued from the previous chunk's last
    values) into ``kept``, and the running peaks of :data:`PEAK_HISTORIES` over every step (1, dim) into its ``peaks``
    (``into`` = (kept, peaks, offsets), peaks and offsets per record of the run). No Dataset is built: the floor
    accelerations and drifts of every step are needed only for the peaks. A non-finite state is the
    run's divergence error."""
    kept, peaks, offsets = into
    rows, keep = kept_rows
    b0, b1 = records
    states, forces, commands, indents = out
    try:  # one compiled pass over the chunk, no history of the floor accelerations or drifts
        found = step_peaks(model, model.state_space(), states, loads, run.columns, (forces, commands, indents))
    except SimulationError:
        raise diverged(model, devices, run.dt) from None
    histories = {"states": states, "device_force": forces, "command": commands, "bumper_indentation": indents}
    if energy:
        k0, k1 = steps
        energies = energy_histories(model, states, run.inputs(k0, k1)[b0:b1], forces, run.dt, run.columns)
        histories.update(energies)
    row0 = steps[0] // keep  # (k0 is a multiple of keep)
    for i, b in enumerate(range(b0, b1)):
        for name in PEAK_HISTORIES:
            peak = found[name][i : i + 1]
            peaks[b][name] = np.maximum(peaks[b][name], peak) if name in peaks[b] else peak
    for name, values in histories.items():
        if name not in _CUMULATIVE:
            kept.put(name, slice(b0, b1), row0, values[:, rows])
            continue
        for i, b in enumerate(range(b0, b1)):  # each chunk's sums start at 0: continue the previous ones
            one = values[i : i + 1]
            if name in offsets[b]:
                one = one + offsets[b][name][:, None, ...]
            offsets[b][name] = one[:, -1].copy()
            kept.put(name, slice(b, b + 1), row0, one[:, rows])


def _kept_dataset(
    model: StructureModel,
    run: _Batch,
    batch: Sequence[Excitation],
    devices: DeviceSet,
    kept: dict[str, np.ndarray],
    peaks: dict[str, np.ndarray],
    keep: int,
) -> xr.Dataset:
    """The response Dataset of the kept steps (every ``keep``-th step of the run; ``kept`` holds their
    states, device variables and energies) with ``<variable>_peak`` over every step."""
    states = kept.pop("states")
    loads = np.ascontiguousarray(run.loads[:, ::keep])  # the kept steps are 0, keep, 2 keep, … of the run
    node_dims = ("record", "time", "node")
    variables: dict[str, tuple[tuple[str, ...], FloatArray]] = {
        name: (node_dims, kept.pop(name)) for name in ("device_force", "command", "bumper_indentation")
    }
    if kept:  # the energies, in the order of the full run's Dataset
        variables["dissipated_energy"] = (node_dims, kept.pop("dissipated_energy"))
        variables.update({name: (("record", "time"), values) for name, values in kept.items()})
    variables.update({peak_name(name): (("record", dim), peaks[name]) for name, dim in PEAK_HISTORIES.items()})
    result = loads_response_dataset(
        model, model.state_space(), states, loads, run.columns, run.dt, names=run.names,
        sources=[exc.source for exc in batch], device_forces=variables["device_force"][1], variables=variables,
        keep=keep,
    )  # fmt: skip
    _label(result, devices, run.controller)  # the device variables' units, which their peaks take
    for name in PEAK_HISTORIES:  # the Dataset is built once: the peaks' attributes follow their histories'
        result[peak_name(name)].attrs.update(
            units=result[name].attrs.get("units", ""), long_name=f"max over every step of |{name}|")
    result.attrs.update(keep_every=keep, history_dt=keep * run.dt)
    return result
