"""The public time-history simulation of the structure–cladding model.

``simulate(model, excitations)`` integrates eq. 32 exactly for loads that vary linearly between samples
(first-order hold) and returns an :class:`xarray.Dataset` of the responses. Several excitations are run
in one batched call.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Literal, overload

import numpy as np
import xarray as xr

from vfcc._validation import FloatArray, as_float_array, positive_int
from vfcc.errors import InvalidInputError, ShapeMismatchError
from vfcc.structure.model import StructureModel

if TYPE_CHECKING:
    from vfcc.control.semiactive import Controller
    from vfcc.devices.connectors import DeviceSet

from . import _kernels
from .discretize import DiscreteModel, discretize
from .loads import Excitation
from .modal import modal_form, modal_run, simulate_states_modal
from .response import (
    UNITS,
    batch_loads,
    exogenous_inputs,
    keep_steps,
    modal_kept_dataset,
    modal_response_dataset,
    response_dataset,
)
from .response import _batch_inputs as _batch_inputs  # the tests build batches with it
from .validity import checked

__all__ = ["UNITS", "Method", "exogenous_inputs", "response_dataset", "simulate", "simulate_states"]

Method = Literal["auto", "modal", "compiled", "numpy"]

def _initial_states(initial_state: FloatArray | None, n_rec: int, n_states: int) -> FloatArray:
    """X(0) per record (B, N): zeros, or ``initial_state`` (N,) / (B, N) checked and broadcast."""
    x0 = np.zeros((n_rec, n_states))
    if initial_state is not None:
        x_init = as_float_array("initial_state", initial_state)
        if x_init.shape not in ((n_states,), (n_rec, n_states)):
            raise ShapeMismatchError(
                "initial_state", f"shape {x_init.shape}", f"({n_states},) or ({n_rec}, {n_states})"
            )
        x0[:] = x_init
    return x0


def simulate_states(
    discrete: DiscreteModel,
    inputs: FloatArray,
    *,
    initial_state: FloatArray | None = None,
    method: Method = "compiled",
    a: FloatArray | None = None,
) -> FloatArray:
    """State histories (B, nt, N) of the linear model for inputs (B, nt, m).

    ``method``: ``"compiled"`` dense numba loop; ``"numpy"`` its plain-numpy twin; ``"modal"`` the real
    block-diagonal form (needs the continuous ``a``; falls back to ``"compiled"`` when the modal
    transformation is ill-conditioned); ``"auto"`` = ``"modal"`` when ``a`` is given.
    """
    if method not in ("auto", "modal", "compiled", "numpy"):
        raise InvalidInputError("method", method, "'auto', 'modal', 'compiled' or 'numpy'")
    n_rec, nt, _ = inputs.shape
    n_states = discrete.Ad.shape[0]
    x0 = _initial_states(initial_state, n_rec, n_states)
    if method in ("auto", "modal") and a is not None:
        form = modal_form(a, discrete)
        if form is not None:
            return simulate_states_modal(form, discrete, inputs, x0)
    drive = np.ascontiguousarray(
        np.stack([_kernels.exogenous_drive(discrete.G0, discrete.G1, inputs[b]) for b in range(n_rec)])
    )
    states = np.empty((n_rec, nt, n_states))
    if method == "numpy":
        _kernels.advance_linear_batch_numpy(discrete.Ad, drive, x0, states)
    else:
        _kernels.advance_linear_batch(discrete.Ad, drive, x0, states)
    return states


@overload
def simulate(
    model: StructureModel,
    excitations: Excitation | Sequence[Excitation],
    *,
    duration: float | None = None,
    initial_state: FloatArray | None = None,
    method: Method = "auto",
    devices: DeviceSet | None = None,
    controller: Controller | None = None,
    energy: bool = True,
    keep_every: int = 1,
    separate: Literal[False] = False,
) -> xr.Dataset: ...


@overload
def simulate(
    model: StructureModel,
    excitations: Excitation | Sequence[Excitation],
    *,
    duration: float | None = None,
    initial_state: FloatArray | None = None,
    method: Method = "auto",
    devices: DeviceSet | None = None,
    controller: Controller | None = None,
    energy: bool = True,
    keep_every: int = 1,
    separate: Literal[True],
) -> list[xr.Dataset]: ...


@overload
def simulate(
    model: StructureModel,
    excitations: Excitation | Sequence[Excitation],
    *,
    duration: float | None = None,
    initial_state: FloatArray | None = None,
    method: Method = "auto",
    devices: DeviceSet | None = None,
    controller: Controller | None = None,
    energy: bool = True,
    keep_every: int = 1,
    separate: bool = False,
) -> xr.Dataset | list[xr.Dataset]: ...


@checked
def simulate(
    model: StructureModel,
    excitations: Excitation | Sequence[Excitation],
    *,
    duration: float | None = None,
    initial_state: FloatArray | None = None,
    method: Method = "auto",
    devices: DeviceSet | None = None,
    controller: Controller | None = None,
    energy: bool = True,
    keep_every: int = 1,
    separate: bool = False,
) -> xr.Dataset | list[xr.Dataset]:
    """Time-history response of the structure–cladding model, linear or with devices.

    Parameters
    ----------
    model:
        The assembled structure–cladding model.
    excitations:
        One excitation or several sharing one time step; shorter ones are padded with zeros.
    duration:
        Simulated time [s]; default the longest excitation. Longer than an excitation means free
        vibration after it; shorter truncates.
    initial_state:
        X(0) = [x_s, x_c, ẋ_s, ẋ_c] (6n,) or one per excitation (B, 6n); default at rest.
    method:
        ``"auto"`` (default: the real modal form when it is well conditioned, else the dense kernel),
        ``"modal"``, ``"compiled"`` (dense numba kernel) or ``"numpy"`` (its plain-numpy twin).
    devices:
        Nonlinear devices at the connection nodes (:class:`vfcc.devices.connectors.DeviceSet`: LuGre
        friction and rubber bumpers). When given, the run is nonlinear (:mod:`vfcc.simulate._nonlinear`)
        and the Dataset also has ``device_force`` [N], ``command`` [N], ``bumper_indentation`` [m],
        ``dissipated_energy`` per node [J] and the energy terms ``input_energy``, ``kinetic_energy``,
        ``strain_energy``, ``viscous_energy`` [J].
    controller:
        How the friction devices are commanded (:class:`vfcc.control.semiactive.Controller`:
        passive-on, passive-off or the clipped LQR of eq. 36); default passive-on. Needs ``devices``.
    energy:
        With devices: also return the energy histories (``False`` saves their cost when only responses
        are needed).
    keep_every:
        Keep every k-th step of the histories (default 1: all); the peaks over every step are in
        ``<variable>_peak`` (record, story | floor | node), which :mod:`vfcc.metrics` and the validity
        checks use; attributes ``keep_every`` and ``history_dt`` [s]. With devices the run is made in
        time chunks (:func:`vfcc.simulate.chunks.simulate_decimated`); a linear modal run keeps the k-th
        steps and the peaks in one pass (:func:`vfcc.simulate.response.modal_kept_dataset`). Either way
        memory stays bounded on long runs.
    separate:
        Return one Dataset per excitation, each what ``simulate`` of that excitation alone returns (its
        own length, or ``duration``; its own row of ``initial_state``): no padding, no free vibration
        after a shorter record. With devices the records still run together, each for its own steps
        (lockstep groups, :func:`vfcc.simulate._nonlinear.simulate_with_devices_records`), equal to the
        single runs up to round-off (the summation order of the lockstep products); linear records run
        one by one.

    Returns
    -------
    xarray.Dataset or list of xarray.Dataset
        Dims ``record``, ``time``, ``floor``, ``story``, ``node``; variables ``floor_displacement`` [m],
        ``drift_ratio`` [-], ``floor_acceleration`` (absolute) [m/s2], ``cladding_displacement`` [m],
        ``cladding_velocity`` [m/s], ``ground_acceleration`` [m/s2]. A list of one-record Datasets, in
        the order of ``excitations``, with ``separate``.
    """
    batch = [excitations] if isinstance(excitations, Excitation) else list(excitations)
    keep = positive_int("keep_every", keep_every, meaning="1 keeps every step")
    if separate:
        return _separate_runs(model, batch, duration=duration, initial_state=initial_state, method=method,
                              devices=devices, controller=controller, energy=energy, keep_every=keep)  # fmt: skip
    if keep != 1 and devices is not None:
        from .chunks import simulate_decimated

        if method == "numpy":
            raise InvalidInputError("method", method, "'auto', 'modal' or 'compiled' with keep_every > 1")
        return simulate_decimated(
            model, batch, devices=devices, controller=controller, keep_every=keep_every,
            duration=duration, initial_state=initial_state, energy=energy,
        )  # fmt: skip
    if devices is not None:
        from ._nonlinear import simulate_with_devices

        return simulate_with_devices(
            model,
            batch,
            devices=devices,
            controller=controller,
            duration=duration,
            initial_state=initial_state,
            method=method,
            energy=energy,
        )
    if controller is not None:
        raise InvalidInputError("controller", controller.kind, "None unless devices are given")
    if method not in ("auto", "modal", "compiled", "numpy"):
        raise InvalidInputError("method", method, "'auto', 'modal', 'compiled' or 'numpy'")
    dt, columns, loads = batch_loads(model, batch, duration)
    state_space = model.state_space()
    active = np.zeros(1 + 3 * model.n, dtype=bool)
    active[columns] = True
    discrete = discretize(state_space, dt, active_inputs=active, include_devices=False)
    names = [exc.name or f"excitation {i + 1}" for i, exc in enumerate(batch)]
    if len(set(names)) != len(names):
        names = [f"{name} #{i + 1}" for i, name in enumerate(names)]
    sources = [exc.source for exc in batch]
    x0 = _initial_states(initial_state, len(batch), discrete.Ad.shape[0])
    form = modal_form(state_space.A, discrete) if method in ("auto", "modal") else None
    peaks = _kept_peaks() if keep != 1 else {}
    if form is not None:  # only the floor displacements are stored; the rest is computed when read
        run = modal_run(form, discrete, loads, x0, columns)
        if keep != 1:  # one pass: every k-th step and the peaks over every step
            return modal_kept_dataset(
                model, state_space, run, loads, columns, dt, keep, names=names, sources=sources, peaks=peaks
            )
        return modal_response_dataset(model, state_space, run, loads, columns, dt, names=names, sources=sources)
    inputs = np.zeros((len(batch), loads.shape[1], 1 + 3 * model.n))
    inputs[:, :, columns] = loads
    states = simulate_states(discrete, inputs, initial_state=x0, method=method, a=state_space.A)
    ds = response_dataset(model, state_space, states, inputs, dt, names=names, sources=sources)
    return ds if keep == 1 else keep_steps(ds, keep, peaks)


def _separate_runs(
    model: StructureModel,
    batch: list[Excitation],
    *,
    duration: float | None,
    initial_state: FloatArray | None,
    method: Method,
    devices: DeviceSet | None,
    controller: Controller | None,
    energy: bool,
    keep_every: int,
) -> list[xr.Dataset]:
    """:func:`simulate` with ``separate``: one Dataset per excitation (not yet assessed by validity)."""
    if not batch:
        raise InvalidInputError("excitations", [], "at least one Excitation")
    if devices is None or len(batch) == 1:  # one by one (linear runs gain nothing from a batch)
        x0 = _initial_states(initial_state, len(batch), 6 * model.n)
        given = initial_state is not None
        return [simulate.__wrapped__(model, exc, duration=duration, initial_state=x0[b] if given else None,  # type: ignore[attr-defined]
                                     method=method, devices=devices, controller=controller, energy=energy,
                                     keep_every=keep_every) for b, exc in enumerate(batch)]  # fmt: skip
    if keep_every != 1:
        from .chunks import simulate_decimated_records

        if method == "numpy":
            raise InvalidInputError("method", method, "'auto', 'modal' or 'compiled' with keep_every > 1")
        return simulate_decimated_records(model, batch, devices=devices, controller=controller,
                                          keep_every=keep_every, duration=duration, initial_state=initial_state,
                                          energy=energy)  # fmt: skip
    from ._nonlinear import simulate_with_devices_records

    return simulate_with_devices_records(model, batch, devices=devices, controller=controller, duration=duration,
                                         initial_state=initial_state, method=method, energy=energy)  # fmt: skip


def _kept_peaks() -> dict[str, str]:
    """The histories whose peaks over every step a run keeping every k-th step carries (name → dimension):
    those of :data:`vfcc.simulate.chunks.PEAK_HISTORIES` that a linear run has."""
    from .chunks import PEAK_HISTORIES

    return dict(PEAK_HISTORIES)


# foundation: done
