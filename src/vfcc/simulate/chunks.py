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

from vfcc._validation import FloatArray, as_float_array, positive_int
from vfcc.control.semiactive import Controller
from vfcc.devices.connectors import DeviceSet
from vfcc.errors import InvalidInputError, ShapeMismatchError, SimulationError
from vfcc.metrics import peak_name
from vfcc.structure.model import StructureModel

from . import _kernels
from ._nonlinear import (
    _DEVICE_UNITS,
    _Estimation,
    _initial_levels,
    bumper_time_step_limit,
    controller_arrays,
    energy_histories,
    simulate_devices_compiled,
)
from .discretize import discretize
from .loads import Excitation
from .response import _batch_inputs, response_dataset

#: Histories whose peak over every step is kept (name → the dimension it keeps besides ``record``).
PEAK_HISTORIES: dict[str, str] = {
    "drift_ratio": "story",
    "floor_acceleration": "floor",
    "cladding_displacement": "node",
    "bumper_indentation": "node",
    "device_force": "node",
    "command": "node",
}
#: Full-step values (records × steps × states) held at once [-] (ASSUMED: 3e6 ≈ 24 MB of states, so a
#: chunk's arrays stay ≈ 0.1 GB for any batch); a chunk has at least ``keep_every`` steps.
CHUNK_VALUES = 3_000_000
_CUMULATIVE = ("input_energy", "viscous_energy", "dissipated_energy")


def _chunk_bounds(n_steps: int, keep_every: int, chunk: int) -> list[tuple[int, int]]:
    """[(k0, k1)] inclusive step ranges; every k0 is a multiple of ``keep_every``, chunks share k1 = next k0."""
    chunk = max(keep_every, chunk - chunk % keep_every)
    starts = list(range(0, n_steps - 1, chunk))
    return [(k0, min(k0 + chunk, n_steps - 1)) for k0 in starts]


def _chunk_dataset(
    model: StructureModel,
    out: tuple[FloatArray, FloatArray, FloatArray, FloatArray],
    inputs: FloatArray,
    dt: float,
    batch: Sequence[Excitation],
    names: Sequence[str],
    energy: bool,
) -> xr.Dataset:
    """The response Dataset of one chunk (times from 0) with the device variables and energies."""
    states, forces, commands, indents = out
    ds = response_dataset(
        model, model.state_space(), states, inputs, dt,
        names=names, sources=[exc.source for exc in batch], device_forces=forces,
    )  # fmt: skip
    node_dims = ("record", "time", "node")
    new_vars: dict[str, tuple[tuple[str, ...], FloatArray]] = {
        "device_force": (node_dims, forces),
        "command": (node_dims, commands),
        "bumper_indentation": (node_dims, indents),
    }
    if energy:
        energies = energy_histories(model, states, inputs, forces, dt)
        new_vars["dissipated_energy"] = (node_dims, energies.pop("dissipated_energy"))
        new_vars.update({name: (("record", "time"), values) for name, values in energies.items()})
    return ds.assign(new_vars)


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
    if not isinstance(devices, DeviceSet):
        raise InvalidInputError("devices", devices, "a vfcc.devices.connectors.DeviceSet")
    ctrl = Controller.passive_on() if controller is None else controller
    if not isinstance(ctrl, Controller):
        raise InvalidInputError("controller", controller, "a vfcc.control.semiactive.Controller")
    dt, inputs = _batch_inputs(model, list(batch), duration)
    n_rec, nt, _ = inputs.shape
    n_s = 6 * model.n
    x = np.zeros((n_rec, n_s))
    if initial_state is not None:
        x_init = as_float_array("initial_state", initial_state)
        if x_init.shape not in ((n_s,), (n_rec, n_s)):
            raise ShapeMismatchError("initial_state", f"shape {x_init.shape}", f"({n_s},) or ({n_rec}, {n_s})")
        x[:] = x_init
    chunk = chunk_given if chunk_given is not None else CHUNK_VALUES // (n_rec * n_s)
    active = np.any(inputs != 0.0, axis=(0, 1))
    discrete = discretize(model.state_space(), dt, active_inputs=active, include_devices=True)
    carry = _kernels.device_state0(
        n_rec, _initial_levels(devices, ctrl), controller_arrays(ctrl, n_s)[2]
    )
    noise = _Estimation(model, ctrl, dt, active, (n_rec, nt)).noise
    names = [exc.name or f"excitation {i + 1}" for i, exc in enumerate(batch)]
    if len(set(names)) != len(names):
        names = [f"{name} #{i + 1}" for i, name in enumerate(names)]
    pieces: list[xr.Dataset] = []
    peaks: dict[str, np.ndarray] = {}
    offsets: dict[str, xr.DataArray] = {}
    bounds = _chunk_bounds(nt, keep, chunk)
    for index, (k0, k1) in enumerate(bounds):
        part = np.ascontiguousarray(inputs[:, k0 : k1 + 1])
        out = simulate_devices_compiled(
            model, discrete, part, np.ascontiguousarray(x), devices, ctrl,
            device_state=carry, noise=np.ascontiguousarray(noise[:, k0 : k1 + 1]),
        )  # fmt: skip
        if not np.isfinite(np.sum(out[0])):
            limit = bumper_time_step_limit(model, devices)
            hint = f"; with these bumpers the held contact force needs dt <= ~{limit:.2g} s" if limit else ""
            raise SimulationError(f"the nonlinear simulation diverged at dt = {dt:g} s{hint}; reduce dt")
        x = out[0][:, -1].copy()
        ds = _chunk_dataset(model, out, part, dt, batch, names, energy)
        for name in _CUMULATIVE:  # each chunk's sums start at 0: continue the previous ones
            if name in ds:
                if name in offsets:
                    ds[name] = ds[name] + offsets[name]
                offsets[name] = ds[name].isel(time=-1, drop=True)
        for name, dim in PEAK_HISTORIES.items():
            values = np.abs(ds[name].transpose("record", "time", dim).values).max(axis=1)
            peaks[name] = np.maximum(peaks[name], values) if name in peaks else values
        last = index == len(bounds) - 1
        rows = np.arange(0, (k1 - k0 + 1) if last else (k1 - k0), keep)
        piece = ds.isel(time=rows)
        pieces.append(piece.assign_coords(time=(k0 + rows) * dt))
    result = xr.concat(pieces, dim="time", data_vars="minimal", coords="minimal", compat="override")
    for name, dim in PEAK_HISTORIES.items():
        values = peaks[name]
        result[peak_name(name)] = (("record", dim), values)
        result[peak_name(name)].attrs.update(
            units=result[name].attrs.get("units", ""),
            long_name=f"max over every step of |{name}|",
        )
    for name, (unit, text) in _DEVICE_UNITS.items():
        if name in result:
            result[name].attrs.update(units=unit, long_name=text)
    result.attrs.update(
        controller=ctrl.kind,
        friction_nodes=int(devices.has_friction.sum()),
        bumper_nodes=int(devices.has_bumper.sum()),
        keep_every=keep,
        history_dt=keep * dt,
    )
    return result
