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
    simulate_devices_compiled,
)
from .discretize import discretize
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


def _chunk_bounds(n_steps: int, keep_every: int, chunk: int) -> list[tuple[int, int]]:
    """[(k0, k1)] inclusive step ranges; every k0 is a multiple of ``keep_every``, chunks share k1 = next k0."""
    chunk = max(keep_every, chunk - chunk % keep_every)
    starts = list(range(0, n_steps - 1, chunk))
    return [(k0, min(k0 + chunk, n_steps - 1)) for k0 in starts]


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
    ctrl, dt, x = run.controller, run.dt, run.x0.copy()
    n_rec, nt = run.loads.shape[0], run.n_steps
    n_s = 6 * model.n
    chunk = chunk_given if chunk_given is not None else CHUNK_VALUES // (n_rec * n_s)
    discrete = discretize(model.state_space(), dt, active_inputs=run.active, include_devices=True)
    carry = _kernels.device_state0(n_rec, _initial_levels(devices, ctrl), controller_arrays(ctrl, n_s)[2])
    noise = _Estimation(model, ctrl, dt, run.active, (n_rec, nt)).noise
    kept: dict[str, list[np.ndarray]] = {}
    peaks: dict[str, np.ndarray] = {}
    offsets: dict[str, np.ndarray] = {}
    bounds = _chunk_bounds(nt, keep, chunk)
    for index, (k0, k1) in enumerate(bounds):
        loads = np.ascontiguousarray(run.loads[:, k0 : k1 + 1])
        out = simulate_devices_compiled(
            model, discrete, loads, np.ascontiguousarray(x), devices, ctrl, device_state=carry,
            noise=np.ascontiguousarray(noise[:, k0 : k1 + 1]), columns=run.columns,
        )  # the run's load columns for every chunk (no scan per chunk)  # fmt: skip
        x = out[0][:, -1].copy()
        last = index == len(bounds) - 1
        rows = np.arange(0, (k1 - k0 + 1) if last else (k1 - k0), keep)
        _keep_chunk(model, run, devices, (k0, k1), loads, out, rows, energy, (kept, peaks, offsets))
    return _kept_dataset(model, run, batch, devices, {name: np.concatenate(v, axis=1) for name, v in kept.items()},
                         peaks, keep)  # fmt: skip


def _keep_chunk(
    model: StructureModel,
    run: _Batch,
    devices: DeviceSet,
    steps: tuple[int, int],
    loads: FloatArray,
    out: tuple[FloatArray, FloatArray, FloatArray, FloatArray],
    rows: np.ndarray,
    energy: bool,
    into: tuple[dict[str, list[np.ndarray]], dict[str, np.ndarray], dict[str, np.ndarray]],
) -> None:
    """Of one chunk (steps k0 … k1 of ``run``; its compact ``loads`` and the loop's ``out``): the
    ``rows`` (steps) of the states and device variables (and, with ``energy``, of the cumulative
    energies, continued from the previous chunk's last values) into ``kept``, and the running peaks of
    :data:`PEAK_HISTORIES` over every step (record, dim) into ``peaks`` (``into`` = (kept, peaks, offsets)).
    No Dataset is built: the floor accelerations and drifts of every step are needed only for the peaks.
    A non-finite state is the run's divergence error."""
    kept, peaks, offsets = into
    states, forces, commands, indents = out
    try:  # one compiled pass over the chunk, no history of the floor accelerations or drifts
        found = step_peaks(model, model.state_space(), states, loads, run.columns, (forces, commands, indents))
    except SimulationError:
        raise diverged(model, devices, run.dt) from None
    for name in PEAK_HISTORIES:
        peak = found[name]
        peaks[name] = np.maximum(peaks[name], peak) if name in peaks else peak
    histories = {"states": states, "device_force": forces, "command": commands, "bumper_indentation": indents}
    if energy:
        k0, k1 = steps
        energies = energy_histories(model, states, run.inputs(k0, k1), forces, run.dt, run.columns)
        for name, values in energies.items():
            if name in _CUMULATIVE:  # each chunk's sums start at 0: continue the previous ones
                if name in offsets:
                    values = values + offsets[name][:, None, ...]
                offsets[name] = values[:, -1].copy()
            histories[name] = values
    for name, values in histories.items():
        kept.setdefault(name, []).append(values[:, rows])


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
