"""Nonlinear time stepping: exact linear step + VFCC friction, rubber bumpers and the controller.

Each step k (REFERENCE §10):

1. the device forces F_k are computed from the state X_k: the controller's command (passive-on,
   passive-off, the clipped LQR of eq. 36 with F_req = −G_f X_k, or a law of
   :mod:`vfcc.control.semiactive`: LQG on the Kalman estimate X̂_k, bang-bang, MHF, local), the LuGre
   friction at the commanded level (through the actuator's lag and rate limit when it has them) with its
   exact bristle update, and the bumper contact force (eqs. 1–2);
2. F_k is held over the step (zero-order hold through the exact discrete Γ_f), the exogenous loads vary
   linearly (first-order hold), and the linear part is advanced exactly:
   X_{k+1} = Φ X_k + G0 u_k + G1 u_{k+1} + Γ_f F_k.

The linear spring k_c and dashpot c_c0 of each connection are already in the model's K and C.

Output feedback (LQG): the sensors of the controller's layout are simulated on the simulated model
(y_k = C X_k + D F_k + E u_k + v_k, seeded noise), and the continuous Kalman estimator of the
controller's own model (:class:`vfcc.control.estimation.Observer`) is discretised exactly with y and the
measured force held over the step; the command at step k uses X̂_k (built from y_0 … y_{k−1}).

The compiled loop (:func:`vfcc.simulate._kernels.nonlinear_kernel`) runs on the physical state (default:
the whole history is needed anyway) or on the real modal coordinates of the linear model (the
block-diagonal Φ of :mod:`vfcc.simulate.modal`, then transformed back); :func:`simulate_devices_numpy`
is its plain-numpy twin (physical coordinates, dense products, all records advanced together). Where the
compiled loop changes the round-off, and why that is harmless (checked by
``tests/simulate/test_kernel_regression.py`` on every paper case: peaks within 1e-6 relative):

- the products are sparse and reordered (:func:`_loop_maps`): entries of Φ, Γ_f and the
  LQR gain below 1e-19 of their row's largest (in balanced units) are dropped — far below the 1e-14
  round-off of the dense sums — and the sums are reassociated (vectorised): the step is summed by
  groups of four columns (:class:`vfcc.simulate._kernels.ColumnBands`), the read-outs row by row;
- with several inputs (:data:`DRIVE_MIN_INPUTS`: wind, blast) the loads' drive G0 u_k + G1 u_{k+1} (it
  does not depend on the state) is computed ahead in blocks of steps by BLAS (dense, nothing dropped) and
  added to the step product: the sum Φ s + Γ_f F + drive is
  associated differently from one dense product, a change at round-off level. It takes the 2m load
  columns out of the per-step product, whose memory traffic bounds the loop (sac20 wind: 12 810 → 11 306
  stored entries per step);
- the device laws use a table exponential within 2 ulp of libm;
- records are split among threads (one record's arithmetic never depends on the split).

Device forces are held over a step (explicit coupling). The exact bristle update keeps sliding stable
at any step, but a stiff bumper contact needs ω_r dt ≲ 0.5 (:func:`bumper_time_step_limit`: 4.9 ms for
sac9, 5.4 ms for sac20 with Table 2's k_r); the defaults (2 ms seismic and wind, 0.5 ms blast) are
justified by dt-halving tests (peak changes < 1 %).

Energy bookkeeping (relative coordinates, eq. 31 multiplied by ẋᵀ):
E_in = ∫ ẋᵀ(−M E_g a_g + E_w p_w + E_b p_b) dt = ½ẋᵀMẋ + ½xᵀKx + ∫ẋᵀCẋ dt + Σ_nodes ∫ F ẋ_c dt.
The device work per node is exact for a held force (Σ F_k Δx_c); the input and viscous integrals use
the trapezoidal rule on the exact states.
"""

from __future__ import annotations

import weakref
from collections.abc import Callable, Hashable, Sequence
from dataclasses import dataclass, field
from typing import TypeVar

import numpy as np
import scipy.sparse
import scipy.sparse.csgraph
import xarray as xr

from vfcc._validation import FloatArray, as_float_array
from vfcc.control.estimation import Observer, measurement_model
from vfcc.control.semiactive import Controller, update_peak_stroke
from vfcc.devices import _kernels as dk
from vfcc.devices.bumper import MIN_IMPACT_VELOCITY, indentation, rubber_force
from vfcc.devices.connectors import DeviceSet
from vfcc.devices.lugre import P_CAPACITY, P_MIN_LEVEL, actuator_update, clamp_level, lugre_force, lugre_update
from vfcc.errors import InvalidInputError, ShapeMismatchError, SimulationError
from vfcc.structure.model import StructureModel

from . import _kernels
from .discretize import DiscreteModel, discretize, foh_zoh_matrices
from .loads import Excitation
from .modal import ModalForm, modal_form
from .response import batch_loads, loads_response_dataset, output_maps, response_dataset

_P = TypeVar("_P", bound=Hashable)

#: Fewest exogenous inputs for which the compiled loop takes the loads' drive G0 u_k + G1 u_{k+1} out of its
#: step product (:func:`vfcc.simulate._kernels.nonlinear_kernel`; MEASURED on this machine, 17 Dec, kernel
#: alone on the study's sac20 runs, three interleaved rounds: with the 20 floor loads of a wind run the
#: loop is 10–20 % faster, with the one column of a ground motion ≈ 5 % slower, so one input stays in the
#: step product).
DRIVE_MIN_INPUTS = 2

#: Default integration steps per hazard [s] (REFERENCE §12; justified by the dt-halving tests).
DEFAULT_TIME_STEPS: dict[str, float] = {"seismic": 0.002, "blast": 0.0005, "wind": 0.002}

_DEVICE_UNITS = {
    "device_force": ("N", "friction + bumper force, positive opposes positive x_c; held over a step"),
    "command": ("N", "controller command F_act (eq. 36; F_cp for passive-on, 0 for passive-off)"),
    "bumper_indentation": ("m", "rubber bumper indentation x_r"),
    "dissipated_energy": ("J", "cumulative work absorbed by the node's devices (incl. stored energy)"),
    "input_energy": ("J", "work of the external loads, relative coordinates, cumulative"),
    "kinetic_energy": ("J", "kinetic energy 1/2 v'Mv (relative coordinates)"),
    "strain_energy": ("J", "strain energy 1/2 x'Kx"),
    "viscous_energy": ("J", "energy dissipated by the linear dashpots, cumulative"),
}


#: The parameter tables of recent device sets (immutable objects), built once per set: the loop is called once
#: per time chunk and per run with the same devices (``DeviceSet.tables`` costs ≈ 0.6 ms for sac20's 40 nodes).
_TABLES: weakref.WeakKeyDictionary[DeviceSet, tuple[FloatArray, np.ndarray, FloatArray, np.ndarray]] = (
    weakref.WeakKeyDictionary()
)


def _device_tables(devices: DeviceSet) -> tuple[FloatArray, np.ndarray, FloatArray, np.ndarray]:
    """``devices.tables()`` (LuGre rows, has_friction, bumper rows, has_bumper), memoised per device set; the
    callers only read them."""
    tables = _TABLES.get(devices)
    if tables is None:
        tables = _TABLES[devices] = devices.tables()
    return tables


def _initial_levels(devices: DeviceSet, controller: Controller) -> FloatArray:
    lugre, has, _, _ = _device_tables(devices)
    if controller.kind == "passive_on":
        return np.where(has, lugre[:, P_CAPACITY], lugre[:, P_MIN_LEVEL])
    return lugre[:, P_MIN_LEVEL].copy()


def _check(model: StructureModel, devices: DeviceSet, controller: Controller) -> None:
    if devices.n_nodes != model.n_nodes:
        raise ShapeMismatchError(
            "devices", f"{devices.n_nodes} nodes", f"one entry per connection node ({model.n_nodes})"
        )
    if controller.gain is not None and controller.gain.shape != (model.n_nodes, 6 * model.n):
        raise ShapeMismatchError(
            "controller.gain", f"shape {controller.gain.shape}", f"({model.n_nodes}, {6 * model.n})"
        )
    if controller.stroke_gain is not None and controller.stroke_gain.shape != (model.n_nodes,):
        raise ShapeMismatchError(
            "controller.stroke_gain", f"shape {controller.stroke_gain.shape}", f"({model.n_nodes},)"
        )


def controller_arrays(controller: Controller, n_states: int) -> tuple[FloatArray, FloatArray, FloatArray]:
    """What the compiled loop needs of a controller: (read-out map Q (r, 6n), parameters, initial state).

    Each step the loop computes q = Q X and hands it to :func:`vfcc.devices._kernels.controller_commands`
    with the parameters and the controller's persistent state. The gain laws (clipped LQR, bang-bang,
    local) read F_req = −G X (eq. 34); MHF reads x_c (parameters g, state [x_c at the last reversal,
    previous ẋ_c]); LQG reads nothing from X: its parameters are −G_f and its state the estimate X̂
    (F_req = −G_f X̂, the loop's estimator updates it); the passive kinds read nothing.
    """
    n_c = n_states // 3
    if controller.kind in ("clipped_lqr", "bang_bang", "local"):
        assert controller.gain is not None
        return -np.asarray(controller.gain, dtype=float), np.zeros((0, 0)), np.zeros(0)
    if controller.kind == "clipped_lqg":
        assert controller.gain is not None
        return np.zeros((0, n_states)), -np.ascontiguousarray(controller.gain, dtype=float), np.zeros(n_states)
    if controller.kind == "mhf":
        assert controller.stroke_gain is not None
        select = np.zeros((n_c, n_states))
        select[np.arange(n_c), n_states // 6 + np.arange(n_c)] = 1.0  # x_c
        return select, np.asarray(controller.stroke_gain, dtype=float)[None, :], np.zeros(2 * n_c)
    return np.zeros((0, n_states)), np.zeros((0, 0)), np.zeros(0)


#: The estimators discretised at a step, per observer object (dropped with it): dt → (Φ_obs, Γ_obs).
_ESTIMATORS: weakref.WeakKeyDictionary[Observer, dict[float, tuple[FloatArray, FloatArray]]] = (
    weakref.WeakKeyDictionary()
)


class _Estimation:
    """The LQG estimator discretised at the simulation step, the true sensors and their noise."""

    def __init__(
        self,
        model: StructureModel,
        controller: Controller,
        dt: float,
        active: np.ndarray,
        shape: tuple[int, int],
        noise: FloatArray | None = None,
    ) -> None:
        obs = controller.observer
        nc = model.n_nodes
        m = int(active.sum())
        if obs is None:
            self.phi = np.zeros((0, 0))
            self.gamma = np.zeros((0, 0))
            self.C = np.zeros((0, 6 * model.n))
            self.D = np.zeros((0, nc))
            self.E = np.zeros((0, m))
            self.noise = np.zeros((shape[0], shape[1], 0)) if noise is None else noise
            return
        meas = measurement_model(model.state_space(), obs.layout)  # the simulated building's sensors
        if obs.B_obs.shape[1] != nc + meas.n_outputs:
            raise ShapeMismatchError(
                "controller.observer", f"{obs.B_obs.shape[1]} inputs", f"2n + ny = {nc + meas.n_outputs}"
            )
        per_dt = _ESTIMATORS.setdefault(obs, {})  # discretised once per observer and step (time chunks)
        if dt not in per_dt:
            per_dt[dt] = foh_zoh_matrices(obs.A_obs, obs.B_obs, dt)[:2]
        self.phi, self.gamma = per_dt[dt]
        self.C, self.D = meas.C, meas.D
        self.E = np.ascontiguousarray(meas.E[:, active])
        if noise is not None:  # given (a continued run): none drawn
            self.noise = noise
            return
        scale = np.sqrt(obs.layout.sample_time / dt)  # same noise intensity at any step
        std = scale * np.concatenate([np.full(nc, obs.layout.force_noise), meas.noise])
        rng = np.random.default_rng(obs.layout.seed)
        self.noise = rng.standard_normal((shape[0], shape[1], std.size)) * std

    def on_w(self, maps: _LoopMaps) -> _kernels.Segmented:
        """y = C X + D F + E u_k as a map of the loop's working vector."""
        q = np.zeros((self.C.shape[0], maps.size))
        q[:, maps.layout[0]] = self.C @ maps.to_loop
        q[:, maps.layout[1]] = self.D
        q[:, maps.layout[2]] = self.E
        return _kernels.segmented(q, tolerance=0.0, merge_gap=10**9)


@dataclass(frozen=True, eq=False)
class _LoopMaps:
    """The constant maps of the compiled loop for one discrete model and input set (see
    :func:`vfcc.simulate._kernels.nonlinear_kernel`)."""

    step: _kernels.ColumnBands  # s_{k+1} = step · w_k + G0 u_k + G1 u_{k+1} (step: the state and force columns)
    row_state: np.ndarray  # the state of each row of step (and of each column of load_t)
    load_t: tuple[FloatArray, FloatArray]  # (G0ᵀ, G1ᵀ) of the active inputs in loop coordinates, (m, N)
    step_t: FloatArray  # the dense step over w, transposed (physical coordinates; lockstep groups), else empty
    layout: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]  # positions in w of s, F, u_k, u_{k+1}
    read_index: np.ndarray  # indices in s of [x_c; ẋ_c] (physical coordinates), else empty
    read: _kernels.Segmented  # [x_c; ẋ_c] = read · s (modal coordinates)
    to_loop: FloatArray  # X = to_loop · s (identity or the modal T)
    state_scale: FloatArray  # typical magnitude of each physical state (for dropping entries)
    size: int  # length of w
    controllers: dict[int, tuple[Controller, _kernels.ColumnBands, FloatArray, FloatArray]] = field(
        default_factory=dict
    )

    def on_state(self, matrix: FloatArray) -> _kernels.ColumnBands:
        """A read-out ``matrix`` · X (r × 6n) as a column-banded map of the loop state s where w holds it
        (its first slots, in row order)."""
        on_s = matrix @ self.to_loop
        q = np.zeros((on_s.shape[0], int(self.layout[0].max(initial=-1)) + 1))
        q[:, self.layout[0]] = on_s
        if self.read_index.size == 0:  # modal: exact
            return _kernels.banded(q, tolerance=0.0)
        scale = np.ones(q.shape[1])
        scale[self.layout[0]] = self.state_scale
        return _kernels.banded(q, scale)


def _w_positions(order: np.ndarray, n_s: int, nc: int, m: int) -> np.ndarray:
    """Position in w of each state, force and load (in that order): w = [states | pad | forces | u_k | u_{k+1}].

    The states and the forces each keep their relative ``order`` (reverse Cuthill–McKee over both, or
    the modal order), the states first, so that the step writes s_{k+1} straight into the next working
    vector; a zero pad rounds them to whole groups of :data:`vfcc.simulate._kernels.BAND_GROUP` (the
    read-outs read whole groups of s).
    """
    order = np.asarray(order)
    padded = -(-n_s // _kernels.BAND_GROUP) * _kernels.BAND_GROUP
    position = np.empty(n_s + nc + 2 * m, dtype=np.int64)
    position[order[order < n_s]] = np.arange(n_s)
    position[order[order >= n_s]] = padded + np.arange(nc)
    position[n_s + nc :] = padded + nc + np.arange(2 * m)
    return position


def _loop_maps(discrete: DiscreteModel, active: np.ndarray, form: ModalForm | None, n: int, nc: int) -> _LoopMaps:
    """Maps of the compiled loop, memoised on ``discrete``.

    Physical coordinates: entries of [Φ | Γ_f | G0 | G1] that are negligible once the units are balanced
    are dropped (:data:`vfcc.simulate._kernels.DROP_TOLERANCE`, round-off level), and the states and forces
    are each ordered by reverse Cuthill–McKee (:func:`_w_positions`) so that each group of columns of
    the step touches one short band of rows (over a 5 ms step Φ couples a story only with the ~10 nearest).
    Modal coordinates: the exact block-diagonal D and the dense transformed input matrices.
    """
    key = ("nonlinear-loop", form is not None, active.tobytes())
    cached = discrete._cache.get(key)
    if cached is not None:
        return cached  # type: ignore[return-value]
    n_s = discrete.Ad.shape[0]
    inputs = np.hstack([discrete.Gf, discrete.G0[:, active], discrete.G1[:, active]])
    size = n_s + inputs.shape[1]
    m = int(active.sum())
    drive = m >= DRIVE_MIN_INPUTS
    select = np.zeros((2 * nc, n_s))
    select[np.arange(nc), n + np.arange(nc)] = 1.0  # x_c
    select[nc + np.arange(nc), 4 * n + np.arange(nc)] = 1.0  # ẋ_c
    if form is None:
        square = np.eye(size)
        square[:n_s, :n_s] = discrete.Ad
        square[:n_s, n_s:] = inputs
        scale = _kernels.balanced_scale(square)
        keep = _kernels.kept_entries(square, scale)[1]
        coupled = n_s + nc  # states and forces are ordered by RCM; the (dense) load columns stay last
        pattern = keep[:coupled, :coupled]
        order = scipy.sparse.csgraph.reverse_cuthill_mckee(
            scipy.sparse.csr_matrix(pattern | pattern.T | np.eye(coupled, dtype=bool)), symmetric_mode=True
        )
        position = _w_positions(order, n_s, nc, m)
        size = int(position.max()) + 1
        step_dense = np.zeros((n_s, size))
        step_dense[:, position] = square[:n_s]
        w_scale = np.ones(size)
        w_scale[position] = scale
        cols = size - 2 * m if drive else size  # with a drive, the load columns are in load_t
        row_state = np.argsort(position[:n_s])  # rows ordered like their states in w: short column bands
        step = _kernels.banded(step_dense[row_state, :cols], w_scale[:cols])
        load_rows = np.eye(n_s)
        read_index = np.concatenate([n + np.arange(nc), 4 * n + np.arange(nc)]).astype(np.int64)
        read = _kernels.segmented(np.zeros((0, n_s)))
        to_loop, state_scale = np.eye(n_s), scale[:n_s]
        step_t = np.ascontiguousarray(step_dense.T)
    else:
        d = np.zeros((n_s, n_s))
        for p, i in enumerate(form.pair_index):
            d[i : i + 2, i : i + 2] = form.pair_coef[p].reshape(2, 2)
        for p, i in enumerate(form.single_index):
            d[i, i] = form.single_coef[p]
        position = _w_positions(np.arange(n_s + nc), n_s, nc, m)
        size = int(position.max()) + 1
        row_state = np.arange(n_s)
        step_modal = np.zeros((n_s, size - 2 * m if drive else size))
        modal_inputs = form.T_inv @ (discrete.Gf if drive else inputs)
        step_modal[:, position[: n_s + modal_inputs.shape[1]]] = np.hstack([d, modal_inputs])
        step = _kernels.banded(step_modal, tolerance=0.0)
        load_rows = form.T_inv
        read_index = np.zeros(0, dtype=np.int64)
        read = _kernels.segmented(select @ form.T, tolerance=0.0)
        to_loop, state_scale = form.T, np.ones(n_s)
        step_t = np.zeros((size, 0))
    layout = (
        np.ascontiguousarray(position[:n_s]),
        np.ascontiguousarray(position[n_s : n_s + nc]),
        np.ascontiguousarray(position[n_s + nc : n_s + nc + m]),
        np.ascontiguousarray(position[n_s + nc + m :]),
    )
    if drive:
        load_t = (np.ascontiguousarray((load_rows @ discrete.G0[:, active])[row_state].T),
                  np.ascontiguousarray((load_rows @ discrete.G1[:, active])[row_state].T))  # fmt: skip
    else:
        load_t = (np.zeros((0, n_s)), np.zeros((0, n_s)))
    row_state = np.ascontiguousarray(row_state, dtype=np.int64)
    out = _LoopMaps(step, row_state, load_t, step_t, layout, read_index, read, to_loop, state_scale, size)
    discrete._cache[key] = out
    return out


def _controller_maps(
    maps: _LoopMaps, controller: Controller, n_states: int
) -> tuple[_kernels.ColumnBands, FloatArray, FloatArray]:
    """:func:`controller_arrays` with the read-out as a column-banded map of the loop state (memoised on
    ``maps`` per controller object)."""
    cached = maps.controllers.get(id(controller))
    if cached is None or cached[0] is not controller:
        q_map, params, cstate = controller_arrays(controller, n_states)
        cached = (controller, maps.on_state(q_map), params, cstate)
        if len(maps.controllers) > 16:
            maps.controllers.clear()
        maps.controllers[id(controller)] = cached
    return cached[1], cached[2], cached[3]


def simulate_devices_compiled(
    model: StructureModel,
    discrete: DiscreteModel,
    inputs: FloatArray,
    x0: FloatArray,
    devices: DeviceSet,
    controller: Controller,
    *,
    a: FloatArray | None = None,
    threads: int | None = None,
    lockstep: bool | None = None,
    device_state: FloatArray | None = None,
    noise: FloatArray | None = None,
    columns: np.ndarray | None = None,
    n_steps: np.ndarray | None = None,
    keep: int = 1,
    peaks: FloatArray | None = None,
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """States (B, nt, 6n), device forces, commands and bumper indentations (B, nt, 2n), compiled.

    ``inputs`` (B, nt, 1 + 3n) are the exogenous samples u = [a_g, p_w, p_b]; only the columns that are
    not identically zero are used. With ``a`` (the continuous state matrix) the loop runs in the real
    modal coordinates when they are well conditioned (else in physical coordinates); without it, in
    physical coordinates (the default of :func:`simulate_with_devices`: no back-transformation of the
    whole history is needed, which makes it the faster choice). The records are shared among
    ``threads`` threads (default :func:`vfcc.simulate._kernels.thread_count`).

    ``lockstep`` (default: when there are several records, physical coordinates and no LQG estimator)
    advances the records in groups (:func:`vfcc.simulate._kernels.lockstep_group`) with one
    matrix-matrix product per step (:func:`vfcc.simulate._kernels.nonlinear_kernel_lockstep`); the
    groups are fixed by the record index, so the results do not depend on ``threads``.

    Continuing a run (time chunks): ``device_state`` (B, 3·2n + c, see
    :func:`vfcc.simulate._kernels.nonlinear_kernel`; default: at rest) is read at the first step and
    overwritten with the state at the start of the last step; with x0 = the last state it continues the
    same run. ``noise`` (B, nt, 2n + ny) replaces the LQG noise of these steps (default: the seeded
    noise from the first step).

    ``columns`` (increasing indices into u = [a_g, p_w, p_b], as :func:`vfcc.simulate.response.batch_loads`
    gives them) says that ``inputs`` (B, nt, m) holds only those columns (no scan, no copy).

    ``n_steps`` (B,) (default: nt for every record): record b runs its first ``n_steps[b]`` steps only,
    as its own run of that length would (no free vibration after its end): its outputs beyond are NaN
    and its ``device_state`` is taken at the start of its own last step. In lockstep the records are
    sorted by length, a group's finished records drop out of its products, and the longest record of a
    group continues alone in the one-record loop once the others have ended (:func:`_run_lockstep`).

    ``keep`` > 1 or ``peaks`` (lockstep only): the outputs hold only the steps 0, ``keep``, 2 ``keep``, …
    ((B, (nt − 1) // keep + 1, ·)), and ``peaks`` (B, 2n + 4·2n) receives the max over every step of |·| of
    the floor accelerations, drift ratios, cladding displacements, forces, commands and indentations
    (:func:`vfcc.simulate._kernels.nonlinear_kernel_lockstep`; it must start at 0 or hold earlier peaks):
    nothing of the other steps is written. A group's longest record then stays in the group to its end.
    """
    _check(model, devices, controller)
    n, nc = model.n, model.n_nodes
    n_s = 6 * n
    n_rec, nt, _ = inputs.shape
    lengths = _record_steps(n_steps, n_rec, nt)
    uniform = bool(np.all(lengths == nt))
    lugre, has_l, bump, has_b = _device_tables(devices)
    if columns is None:
        active = np.any(inputs != 0.0, axis=(0, 1))
        u = np.ascontiguousarray(inputs[:, :, active])
    else:
        cols = np.asarray(columns, dtype=np.int64)
        if cols.shape != (inputs.shape[2],) or np.any(np.diff(cols) <= 0) or (cols.size and cols[-1] > 3 * n):
            valid = f"{inputs.shape[2]} increasing indices < {3 * n + 1}"
            raise ShapeMismatchError("columns", f"{cols.tolist()}", valid)
        active = np.zeros(1 + 3 * n, dtype=bool)
        active[cols] = True
        u = np.ascontiguousarray(inputs)
    form = modal_form(a, discrete) if a is not None else None
    maps = _loop_maps(discrete, active, form, n, nc)
    ctrl, params, cstate = _controller_maps(maps, controller, n_s)
    est = _Estimation(model, controller, discrete.dt, active, (n_rec, nt), noise)
    meas = est.on_w(maps)
    s0 = np.ascontiguousarray(x0 if form is None else x0 @ form.T_inv.T)
    nodes = dk.node_arrays(lugre, has_l, discrete.dt)
    decay = dk.separate_decay(lugre, has_l)
    limits = dk.contact_limits(bump, has_b)
    if device_state is None:
        device_state = _kernels.device_state0(n_rec, _initial_levels(devices, controller), cstate)
    elif device_state.shape != (n_rec, 3 * nc + cstate.size) or not device_state.flags.c_contiguous:
        raise ShapeMismatchError(
            "device_state", f"shape {device_state.shape}", f"C-contiguous ({n_rec}, {3 * nc + cstate.size})"
        )
    lqg = controller.code == dk.KIND_CLIPPED_LQG
    if lockstep is None:
        lockstep = n_rec > 1 and form is None and not lqg
    if lockstep and (form is not None or lqg):
        raise InvalidInputError("lockstep", lockstep, "False with modal coordinates or an LQG estimator")
    in_loop = keep != 1 or peaks is not None
    if in_loop and not lockstep:
        raise InvalidInputError("keep", keep, "1 and no peaks unless the records run in lockstep")
    if peaks is not None and peaks.shape != (n_rec, 2 * n + 4 * nc):
        raise ShapeMismatchError("peaks", f"shape {peaks.shape}", f"({n_rec}, {2 * n + 4 * nc})")
    n_kept = (nt - 1) // keep + 1
    states = np.empty((n_rec, n_kept, n_s))
    forces = np.zeros((n_rec, n_kept, nc))
    commands = np.zeros((n_rec, n_kept, nc))
    indents = np.zeros((n_rec, n_kept, nc))

    def one_record(b0: int, b1: int, k0: int, k1: int, start: FloatArray) -> None:
        """Records b0 … b1 − 1 over steps k0 … k1 − 1 from the loop states ``start`` (b1 − b0, N)."""
        _kernels.nonlinear_kernel(
            maps.step.arrays(), maps.row_state, maps.layout, maps.read_index, maps.read.arrays(), ctrl.arrays(),
            u[b0:b1, k0:k1], maps.load_t, start, controller.code, params, device_state[b0:b1],
            est.phi, est.gamma, meas.arrays(), est.noise[b0:b1, k0:k1], 4 * n,
            nodes, decay, bump, has_b, limits, discrete.dt,
            states[b0:b1, k0:k1], forces[b0:b1, k0:k1], commands[b0:b1, k0:k1], indents[b0:b1, k0:k1],
        )  # fmt: skip

    if lockstep:
        kept = (keep, peaks, _acceleration_step(model, discrete, maps, active) if peaks is not None else None)
        _run_lockstep(maps, controller, (u, s0, params, device_state, discrete.dt, threads),
                      (nodes, decay, bump, has_b, limits, lugre.shape[1]), (states, forces, commands, indents),
                      lengths, one_record, kept)  # fmt: skip
    elif uniform:
        _kernels.run_parallel(lambda b0, b1: one_record(b0, b1, 0, nt, s0[b0:b1]), n_rec, threads)
    else:  # each record over its own steps

        def each(b0: int, b1: int) -> None:
            for b in range(b0, b1):
                one_record(b, b + 1, 0, int(lengths[b]), s0[b : b + 1])

        _kernels.run_parallel(each, n_rec, threads)
    for b in range(n_rec):
        if form is not None:
            states[b, : lengths[b]] = states[b, : lengths[b]] @ form.T.T
        if lengths[b] < nt:  # no free vibration after a record's end
            for out in (states, forces, commands, indents):
                out[b, (lengths[b] - 1) // keep + 1 :] = np.nan
    return states, forces, commands, indents


def _record_steps(n_steps: np.ndarray | None, n_rec: int, nt: int) -> np.ndarray:
    """The steps of each record (B,) int64: ``n_steps`` checked (integers 1 … nt), or nt for every record."""
    if n_steps is None:
        return np.full(n_rec, nt, dtype=np.int64)
    values = np.asarray(n_steps)
    if values.shape != (n_rec,):
        raise ShapeMismatchError("n_steps", f"shape {values.shape}", f"({n_rec},): one step count per record")
    if values.dtype.kind not in "iu" or np.any(values < 1) or np.any(values > nt):
        raise InvalidInputError("n_steps", values.tolist(), f"integers from 1 to the {nt} steps of the inputs")
    return values.astype(np.int64)


def _run_lockstep(
    maps: _LoopMaps,
    controller: Controller,
    run: tuple[FloatArray, FloatArray, FloatArray, FloatArray, float, int | None],
    tables: tuple[FloatArray, bool, FloatArray, np.ndarray, FloatArray, int],
    outputs: tuple[FloatArray, FloatArray, FloatArray, FloatArray],
    lengths: np.ndarray,
    one_record: Callable[[int, int, int, int, FloatArray], None],
    kept: tuple[int, FloatArray | None, tuple[FloatArray, FloatArray] | None] = (1, None, None),
) -> None:
    """The records of ``run`` = (u, s0, controller parameters, device_state, dt, threads) in lockstep
    groups (:func:`vfcc.simulate._kernels.nonlinear_kernel_lockstep`), the groups shared among threads,
    each record for its ``lengths`` steps.

    The records are taken longest first (a stable sort: equal lengths keep their order, so a batch of
    equal lengths is grouped by its record index). Where a group's longest record outlasts the others
    (or is alone), it runs in the group only until the next longest ends and then continues from that
    step alone in the one-record loop ``one_record(b, b + 1, k0, k1, start)``, continued exactly as a time
    chunk is (its state and device state at that step). The node ``tables`` (nodes, decay, bumpers,
    has_bumper, contact limits, columns of the LuGre table) are repeated once per record of a group (the
    kernel's lanes, :func:`_lane_tables`). ``kept`` = (keep, peaks, the step with the floor accelerations'
    columns): the kernel's kept steps and peaks (no record then continues in the one-record loop)."""
    u, s0, params, device_state, dt, threads = run
    nodes, decay, bump, has_b, limits, lugre_width = tables
    states, forces, commands, indents = outputs
    n_rec, nc = u.shape[0], forces.shape[2]
    group = _kernels.lockstep_group(n_rec)
    keep, peaks, step_acc = kept
    order = np.argsort(-lengths, kind="stable").astype(np.int64)
    in_group = lengths.copy()  # the steps each record runs in its group
    tails: list[tuple[int, int]] = []  # (record, first step alone)
    if np.any(lengths != lengths[0]) and keep == 1 and peaks is None:
        for r0 in range(0, n_rec, group):
            lead = int(order[r0])
            second = int(lengths[order[r0 + 1]]) if r0 + 1 < min(n_rec, r0 + group) else 0
            if lengths[lead] > second:
                in_group[lead] = second
                tails.append((lead, max(second - 1, 0)))
    order = order[in_group[order] > 0]  # (only a last group of one record leaves entirely)
    ctrl_t = np.ascontiguousarray(controller_arrays(controller, states.shape[2])[0].T)
    lane_nodes, lane_params, lane_bump, lane_has_bump, lane_limits = _lane_tables(
        (nodes, params, bump, has_b, limits), group, dt, lugre_width)

    no_peaks = np.zeros((n_rec, 0))

    def run_groups(g0: int, g1: int) -> None:
        _kernels.nonlinear_kernel_lockstep(
            maps.step_t if step_acc is None else step_acc[0], maps.layout, maps.read_index, ctrl_t, u, s0, in_group,
            order[g0 * group : g1 * group], group, controller.code, lane_params, device_state, lane_nodes, decay,
            lane_bump, lane_has_bump, lane_limits, dt, states, forces, commands, indents, keep,
            no_peaks if peaks is None else peaks, np.zeros(0) if step_acc is None else step_acc[1],
        )  # fmt: skip

    def run_tails(t0: int, t1: int) -> None:
        for b, k0 in tails[t0:t1]:
            start = s0[b : b + 1] if k0 == 0 else states[b : b + 1, k0].copy()
            one_record(b, b + 1, k0, int(lengths[b]), start)

    assert ctrl_t.shape[1] in (0, nc) and (device_state.shape[1] - 3 * nc) % nc == 0
    _kernels.run_parallel(run_groups, -(-order.size // group), threads)
    if tails:
        _kernels.run_parallel(run_tails, len(tails), threads)


def _acceleration_step(
    model: StructureModel, discrete: DiscreteModel, maps: _LoopMaps, active: np.ndarray
) -> tuple[FloatArray, FloatArray]:
    """The lockstep step with the floor accelerations' columns (size × (6n + n): [``maps.step_t`` | A_wᵀ] with
    A_w w_k = C X_k + E F_k + D u_k, :func:`vfcc.simulate.response.output_maps` placed at the positions of w)
    and the story heights [m] (memoised on ``discrete``)."""
    key = ("lockstep-accelerations", active.tobytes())
    cached = discrete._cache.get(key)
    if cached is None:
        out = output_maps(model, model.state_space())
        state_pos, force_pos, u0_pos, _ = maps.layout
        acc = np.zeros((maps.step_t.shape[0], model.n))
        acc[state_pos] = out.accel.T
        acc[force_pos] = out.accel_forces.T
        acc[u0_pos] = out.accel_loads[:, active].T
        heights = np.ascontiguousarray(model.building.story_heights, dtype=float)
        cached = discrete._cache[key] = (np.ascontiguousarray(np.hstack([maps.step_t, acc])), heights)
    return cached  # type: ignore[return-value]


def _lane_tables(
    tables: tuple[FloatArray, FloatArray, FloatArray, np.ndarray, FloatArray], group: int, dt: float, lugre_width: int
) -> tuple[FloatArray, FloatArray, FloatArray, np.ndarray, FloatArray]:
    """The node ``tables`` (friction node arrays, controller parameters, bumper rows, has_bumper, contact
    limits) of one record repeated ``group`` times along the nodes and padded with nodes without any
    device to a multiple of :data:`vfcc.simulate._kernels.LANE_ALIGN` lanes (the lockstep kernel's lanes)."""
    nodes, params, bump, has_b, limits = tables
    nc = has_b.shape[0]
    pad = -(group * nc) % _kernels.LANE_ALIGN
    none = np.zeros(pad, dtype=bool)
    pad_nodes = dk.node_arrays(np.ones((pad, lugre_width)), none, dt)  # no friction
    pad_limits = np.vstack([np.full(pad, np.inf), np.full(pad, -np.inf)])  # never in contact
    return (
        np.hstack([np.tile(nodes, (1, group)), pad_nodes]),
        np.hstack([np.tile(params, (1, group)), np.zeros((params.shape[0], pad))]),
        np.vstack([np.tile(bump, (group, 1)), np.zeros((pad, bump.shape[1]))]),
        np.concatenate([np.tile(has_b, group), none]),
        np.hstack([np.tile(limits, (1, group)), pad_limits]),
    )


def simulate_devices_numpy(
    model: StructureModel,
    discrete: DiscreteModel,
    inputs: FloatArray,
    x0: FloatArray,
    devices: DeviceSet,
    controller: Controller,
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Plain-numpy twin of :func:`simulate_devices_compiled` (physical coordinates, records together)."""
    _check(model, devices, controller)
    n, nc = model.n, model.n_nodes
    drive = np.stack([_kernels.exogenous_drive(discrete.G0, discrete.G1, inputs[b]) for b in range(inputs.shape[0])])
    n_rec, nt1, n_s = drive.shape
    nt = nt1 + 1
    dt = discrete.dt
    capacity = devices.capacities
    states = np.empty((n_rec, nt, n_s))
    forces = np.zeros((n_rec, nt, nc))
    commands = np.zeros((n_rec, nt, nc))
    indents = np.zeros((n_rec, nt, nc))
    states[:, 0] = x0
    z = np.zeros((n_rec, nc))
    level = np.broadcast_to(_initial_levels(devices, controller), (n_rec, nc)).copy()
    v_imp = np.zeros((n_rec, nc))
    friction_groups = _groups(devices.friction)
    bumper_groups = _groups(devices.bumpers)
    ad_t = discrete.Ad.T
    gf_t = discrete.Gf.T
    active = np.any(inputs != 0.0, axis=(0, 1))
    est = _Estimation(model, controller, dt, active, (n_rec, nt))
    x_hat = np.zeros((n_rec, n_s))  # the estimator starts at rest
    peak = np.zeros((n_rec, nc))
    v_prev = np.zeros((n_rec, nc))
    lqg = controller.observer is not None
    for k in range(nt):
        x = states[:, k]
        xc = x[:, n : 3 * n]
        vc = x[:, 4 * n :]
        seen = x_hat if lqg else x  # what the law sees
        peak = update_peak_stroke(peak, seen[:, n : 3 * n], seen[:, 4 * n :], v_prev)
        v_prev = seen[:, 4 * n :].copy()
        law = controller.command(state=seen, capacity=capacity, peak_stroke=peak)
        cmd = np.where(devices.has_friction, law, 0.0)
        f = np.zeros((n_rec, nc))
        for p, idx in friction_groups:
            lev = level[:, idx] if p.has_actuator_dynamics else clamp_level(cmd[:, idx], p)
            f_fr, _ = lugre_force(z[:, idx], vc[:, idx], lev, p)
            f[:, idx] += f_fr
            z[:, idx] = lugre_update(z[:, idx], vc[:, idx], lev, p, dt=dt)
            level[:, idx] = actuator_update(lev, cmd[:, idx], p, dt=dt)
        for bp, idx in bumper_groups:
            x_r, xd, side = indentation(xc[:, idx], vc[:, idx], bp)
            new = (side != 0) & (v_imp[:, idx] == 0.0)
            v_new = np.where(new, np.maximum(np.abs(xd), MIN_IMPACT_VELOCITY), v_imp[:, idx])
            v_imp[:, idx] = np.where(side != 0, v_new, 0.0)
            f[:, idx] += side * rubber_force(x_r, xd, v_imp[:, idx], bp)
            indents[:, k, idx] = x_r
        forces[:, k] = f
        commands[:, k] = cmd
        if k < nt - 1:
            states[:, k + 1] = x @ ad_t + drive[:, k] + f @ gf_t
            if lqg:
                y = x @ est.C.T + f @ est.D.T + inputs[:, k][:, active] @ est.E.T + est.noise[:, k, nc:]
                obs_in = np.hstack([f + est.noise[:, k, :nc], y])
                x_hat = x_hat @ est.phi.T + obs_in @ est.gamma.T
    return states, forces, commands, indents


def _groups(items: Sequence[_P | None]) -> list[tuple[_P, np.ndarray]]:
    """Nodes grouped by equal parameter objects (to apply the vectorised laws group by group)."""
    groups: dict[_P, list[int]] = {}
    for j, p in enumerate(items):
        if p is not None:
            groups.setdefault(p, []).append(j)
    return [(p, np.array(idx)) for p, idx in groups.items()]


def _entries(matrix: FloatArray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(rows, columns, values) of the nonzero entries of ``matrix`` (int64, int64, float64)."""
    rows, cols = np.nonzero(matrix)
    return rows.astype(np.int64), cols.astype(np.int64), np.ascontiguousarray(matrix[rows, cols], dtype=np.float64)


def _exogenous_map(
    model: StructureModel, inputs: FloatArray, columns: np.ndarray | None = None
) -> tuple[FloatArray, FloatArray]:
    """Active inputs u (B, nt, m) and the map e (3n, m) with f_ext = e u = −M E_g a_g + E_w p_w + E_b p_b.

    ``columns``: the input columns that are not zero throughout, when known (else found by a scan);
    ``inputs`` (B, nt, 1 + 3n), or (B, nt, m) holding only those m columns.
    """
    e_exo = np.hstack([-(model.M @ model.E_g)[:, None], model.E_w, model.E_b])
    active = np.flatnonzero(np.any(inputs != 0.0, axis=(0, 1))) if columns is None else columns
    compact = columns is not None and inputs.shape[2] == active.size  # already the compact loads
    return np.ascontiguousarray(inputs if compact else inputs[:, :, active]), np.ascontiguousarray(e_exo[:, active])


def energy_histories(
    model: StructureModel,
    states: FloatArray,
    inputs: FloatArray,
    forces: FloatArray,
    dt: float,
    columns: np.ndarray | None = None,
) -> dict[str, FloatArray]:
    """Cumulative energy terms (B, nt) and per-node device work (B, nt, 2n) [J] (compiled).

    ``columns``: the input columns that are not zero throughout, when known (else found by a scan);
    with them ``inputs`` may be the full u (B, nt, 1 + 3n) or only those columns (B, nt, m).
    """
    n_rec, nt, _ = states.shape
    out = {name: np.empty((n_rec, nt)) for name in ("kinetic", "strain", "viscous", "input")}
    work = np.empty_like(forces)
    u, e_exo = _exogenous_map(model, inputs, columns)
    dk.energy_kernel(
        np.ascontiguousarray(states), _entries(model.M), _entries(model.K), _entries(model.C), _entries(e_exo),
        u, np.ascontiguousarray(forces), model.n, dt,
        out["kinetic"], out["strain"], out["viscous"], out["input"], work,
    )  # fmt: skip
    return {
        "input_energy": out["input"],
        "kinetic_energy": out["kinetic"],
        "strain_energy": out["strain"],
        "viscous_energy": out["viscous"],
        "dissipated_energy": work,
    }


def energy_histories_numpy(
    model: StructureModel,
    states: FloatArray,
    inputs: FloatArray,
    forces: FloatArray,
    dt: float,
) -> dict[str, FloatArray]:
    """Plain-numpy twin of :func:`energy_histories`."""
    n3 = model.n_dof
    x = states[..., :n3]
    v = states[..., n3:]
    kinetic = 0.5 * np.einsum("bti,ij,btj->bt", v, model.M, v)
    strain = 0.5 * np.einsum("bti,ij,btj->bt", x, model.K, x)
    p_visc = np.einsum("bti,ij,btj->bt", v, model.C, v)
    u, e_exo = _exogenous_map(model, inputs)
    p_in = np.einsum("btj,btj->bt", v, u @ e_exo.T)

    def cumtrapz(p: FloatArray) -> FloatArray:
        out = np.zeros_like(p)
        out[:, 1:] = np.cumsum(0.5 * (p[:, 1:] + p[:, :-1]) * dt, axis=1)
        return out

    n = model.n
    dx = np.diff(states[:, :, n:n3], axis=1)
    work = np.zeros_like(forces)
    work[:, 1:] = np.cumsum(forces[:, :-1] * dx, axis=1)
    return {
        "input_energy": cumtrapz(p_in),
        "kinetic_energy": kinetic,
        "strain_energy": strain,
        "viscous_energy": cumtrapz(p_visc),
        "dissipated_energy": work,
    }


def bumper_time_step_limit(model: StructureModel, devices: DeviceSet) -> float | None:
    """Largest step [s] advisable with bumpers: 0.5/ω_r, ω_r² = n k_r x_r,u^(n−1) / m_node (None without).

    Device forces are held over a step (explicit coupling); a contact stiffer than ω_r dt ≈ 0.5 gains
    energy and can diverge (the tests use 0.5 ms for blast, where impacts happen).
    """
    node_mass = np.diag(model.M)[model.n :]
    limits = [
        0.5 / np.sqrt(b.exponent * b.stiffness * b.ultimate_indentation ** (b.exponent - 1.0) / node_mass[j])
        for j, b in enumerate(devices.bumpers)
        if b is not None
    ]
    return float(min(limits)) if limits else None


@dataclass(frozen=True, eq=False)
class _Batch:
    """A checked batch of a nonlinear run: controller, step [s], the nonzero load columns of
    u = [a_g, p_w, p_b] (m,), their samples ``loads`` (B, nt, m), the mask of those columns in u, the
    initial states (B, 6n) and the record names."""

    controller: Controller
    dt: float
    columns: np.ndarray
    loads: FloatArray
    active: np.ndarray
    x0: FloatArray
    names: list[str]

    @property
    def n_steps(self) -> int:
        """Time steps of the run (samples per record)."""
        return int(self.loads.shape[1])

    def inputs(self, k0: int = 0, k1: int | None = None, every: int = 1) -> FloatArray:
        """The full inputs u (B, ·, 1 + 3n) of the steps k0, k0 + every, … ≤ k1 (default: every step of the
        run), zero where no load acts: built per time chunk (or for the kept steps only), so a long run
        never holds its full-width inputs at once."""
        stop = self.n_steps if k1 is None else k1 + 1
        loads = self.loads[:, k0:stop:every]
        out = np.zeros((*loads.shape[:2], self.active.size))
        out[:, :, self.columns] = loads
        return out


def record_lengths(run: _Batch, batch: Sequence[Excitation], duration: float | None) -> np.ndarray:
    """Steps of each record's own run (B,): its own samples, or ``duration``'s steps when given (never more
    than ``run.n_steps``)."""
    own = [exc.n_samples for exc in batch] if duration is None else [run.n_steps] * len(batch)
    return np.minimum(np.asarray(own, dtype=np.int64), run.n_steps)


def record_batch(run: _Batch, b: int, n_steps: int, excitation: Excitation) -> _Batch:
    """Record b of ``run`` over its first ``n_steps`` steps as the batch of its own run (its ``excitation``
    alone): its own nonzero load columns, initial state and name."""
    loads = run.loads[b : b + 1, :n_steps]
    own = np.flatnonzero(np.any(loads != 0.0, axis=(0, 1)))
    active = np.zeros_like(run.active)
    active[run.columns[own]] = True
    name = excitation.name or "excitation 1"
    return _Batch(run.controller, run.dt, run.columns[own], np.ascontiguousarray(loads[:, :, own]), active,
                  run.x0[b : b + 1].copy(), [name])  # fmt: skip


def _prepare(
    model: StructureModel,
    batch: Sequence[Excitation],
    devices: DeviceSet,
    controller: Controller | None,
    duration: float | None,
    initial_state: FloatArray | None,
) -> _Batch:
    """The checks and inputs every nonlinear driver starts from (typed errors before any work)."""
    if not isinstance(devices, DeviceSet):
        raise InvalidInputError("devices", devices, "a vfcc.devices.connectors.DeviceSet")
    ctrl = Controller.passive_on() if controller is None else controller
    if not isinstance(ctrl, Controller):
        raise InvalidInputError("controller", controller, "a vfcc.control.semiactive.Controller")
    dt, columns, loads = batch_loads(model, list(batch), duration)
    active = np.zeros(1 + 3 * model.n, dtype=bool)
    active[columns] = True
    n_rec, n_s = loads.shape[0], 6 * model.n
    x0 = np.zeros((n_rec, n_s))
    if initial_state is not None:
        x_init = as_float_array("initial_state", initial_state)
        if x_init.shape not in ((n_s,), (n_rec, n_s)):
            raise ShapeMismatchError("initial_state", f"shape {x_init.shape}", f"({n_s},) or ({n_rec}, {n_s})")
        x0[:] = x_init
    names = [exc.name or f"excitation {i + 1}" for i, exc in enumerate(batch)]
    if len(set(names)) != len(names):
        names = [f"{name} #{i + 1}" for i, name in enumerate(names)]
    return _Batch(ctrl, dt, columns, loads, active, x0, names)


def _label(ds: xr.Dataset, devices: DeviceSet, controller: Controller) -> xr.Dataset:
    """Units and descriptions of the device variables, and the run's device attributes."""
    for name, (unit, text) in _DEVICE_UNITS.items():
        if name in ds:
            ds.variables[name].attrs.update(units=unit, long_name=text)  # the Variable: no DataArray built
    ds.attrs.update(
        controller=controller.kind,
        friction_nodes=int(devices.has_friction.sum()),
        bumper_nodes=int(devices.has_bumper.sum()),
    )
    return ds


def _device_dataset(
    model: StructureModel,
    out: tuple[FloatArray, FloatArray, FloatArray, FloatArray],
    inputs: FloatArray,
    run: _Batch,
    batch: Sequence[Excitation],
    devices: DeviceSet,
    *,
    energy: bool,
    numpy_twin: bool = False,
) -> xr.Dataset:
    """The response Dataset of a nonlinear run (or of one time chunk of it: times from 0) with the device
    variables and, with ``energy``, the energy histories; a run that diverged is a SimulationError.

    ``inputs``: the compact loads ``run.loads`` (B, nt, m) of the compiled loop, or the full inputs
    (B, nt, 1 + 3n) of the numpy twin (``numpy_twin``)."""
    states, forces, commands, indents = out
    dt = run.dt
    node_dims = ("record", "time", "node")
    new_vars: dict[str, tuple[tuple[str, ...], FloatArray]] = {
        "device_force": (node_dims, forces),
        "command": (node_dims, commands),
        "bumper_indentation": (node_dims, indents),
    }
    if energy:  # (non-finite states are caught by the response pass below; their energies are not used)
        if numpy_twin:
            energies = energy_histories_numpy(model, states, inputs, forces, dt)
        else:
            energies = energy_histories(model, states, inputs, forces, dt, run.columns)
        new_vars["dissipated_energy"] = (node_dims, energies.pop("dissipated_energy"))
        new_vars.update({name: (("record", "time"), values) for name, values in energies.items()})
    sources = [exc.source for exc in batch]
    try:  # the response pass also checks that every state is finite
        if numpy_twin:
            ds = response_dataset(model, model.state_space(), states, inputs, dt, names=run.names, sources=sources,
                                  device_forces=forces, variables=new_vars, columns=run.columns)  # fmt: skip
        else:
            ds = loads_response_dataset(model, model.state_space(), states, inputs, run.columns, dt, names=run.names,
                                        sources=sources, device_forces=forces, variables=new_vars)  # fmt: skip
    except SimulationError:
        raise diverged(model, devices, dt) from None
    return _label(ds, devices, run.controller)


def diverged(model: StructureModel, devices: DeviceSet, dt: float) -> SimulationError:
    """The error of a nonlinear run at step ``dt`` [s] whose states became non-finite (with the step the
    bumpers' held contact force needs, when they set one)."""
    limit = bumper_time_step_limit(model, devices)
    hint = f"; with these bumpers the held contact force needs dt <= ~{limit:.2g} s" if limit else ""
    return SimulationError(f"the nonlinear simulation diverged at dt = {dt:g} s{hint}; reduce dt")


def simulate_with_devices(
    model: StructureModel,
    batch: Sequence[Excitation],
    *,
    devices: DeviceSet,
    controller: Controller | None = None,
    duration: float | None = None,
    initial_state: FloatArray | None = None,
    method: str = "auto",
    energy: bool = True,
) -> xr.Dataset:
    """The nonlinear counterpart of :func:`vfcc.simulate.run.simulate` (same Dataset plus device variables).

    ``controller`` defaults to passive-on; ``energy=False`` skips the energy histories (the device
    variables ``device_force``, ``command`` and ``bumper_indentation`` are always there).
    ``method``: ``"auto"``/``"compiled"`` compiled loop in physical coordinates (fastest when whole
    histories are returned), ``"modal"`` compiled loop in the real modal coordinates (when well
    conditioned, else physical), ``"numpy"`` the plain-numpy twin.
    """
    if method not in ("auto", "modal", "compiled", "numpy"):
        raise InvalidInputError("method", method, "'auto', 'modal', 'compiled' or 'numpy'")
    run = _prepare(model, batch, devices, controller, duration, initial_state)
    state_space = model.state_space()
    discrete = discretize(state_space, run.dt, active_inputs=run.active, include_devices=True)
    inputs = run.inputs() if method == "numpy" else run.loads  # the compiled path never builds the full u
    if method == "numpy":
        out = simulate_devices_numpy(model, discrete, inputs, run.x0, devices, run.controller)
    else:
        a = state_space.A if method == "modal" else None
        out = simulate_devices_compiled(
            model, discrete, run.loads, run.x0, devices, run.controller, a=a, columns=run.columns
        )  # the known load columns: no scan in the loop
    return _device_dataset(model, out, inputs, run, batch, devices, energy=energy, numpy_twin=method == "numpy")


def simulate_with_devices_records(
    model: StructureModel,
    batch: Sequence[Excitation],
    *,
    devices: DeviceSet,
    controller: Controller | None = None,
    duration: float | None = None,
    initial_state: FloatArray | None = None,
    method: str = "auto",
    energy: bool = True,
) -> list[xr.Dataset]:
    """:func:`simulate_with_devices` of each excitation of ``batch`` for its own length, in one batched run.

    One Dataset per excitation, what :func:`simulate_with_devices` of it alone returns (its own samples,
    or ``duration``; never padded with free vibration): the compiled loop runs each record for its own
    steps (``n_steps`` of :func:`simulate_devices_compiled`; in lockstep groups when there are several),
    so a result differs from the single run only in round-off (the summation order of the lockstep
    products). ``method="numpy"`` runs the records one by one.
    """
    if method not in ("auto", "modal", "compiled", "numpy"):
        raise InvalidInputError("method", method, "'auto', 'modal', 'compiled' or 'numpy'")
    kw = {"devices": devices, "controller": controller, "duration": duration, "energy": energy}
    if method == "numpy" or len(batch) == 1:
        starts = _record_starts(initial_state, len(batch), 6 * model.n)
        return [simulate_with_devices(model, [exc], initial_state=x, method=method, **kw)  # type: ignore[arg-type]
                for exc, x in zip(batch, starts, strict=True)]  # fmt: skip
    run = _prepare(model, batch, devices, controller, duration, initial_state)
    lengths = record_lengths(run, batch, duration)
    state_space = model.state_space()
    discrete = discretize(state_space, run.dt, active_inputs=run.active, include_devices=True)
    out = simulate_devices_compiled(model, discrete, run.loads, run.x0, devices, run.controller,
                                    a=state_space.A if method == "modal" else None, columns=run.columns,
                                    n_steps=lengths)  # fmt: skip
    result = []
    for b, exc in enumerate(batch):
        one = record_batch(run, b, int(lengths[b]), exc)
        mine = (o[b : b + 1, : lengths[b]] for o in out)
        result.append(_device_dataset(model, tuple(mine), one.loads, one, [exc], devices, energy=energy))  # type: ignore[arg-type]
    return result


def _record_starts(initial_state: FloatArray | None, n_rec: int, n_s: int) -> list[FloatArray | None]:
    """Each record's own ``initial_state`` (None, one for all (6n,), or one row each (B, 6n))."""
    if initial_state is None:
        return [None] * n_rec
    x = as_float_array("initial_state", initial_state)
    if x.shape not in ((n_s,), (n_rec, n_s)):
        raise ShapeMismatchError("initial_state", f"shape {x.shape}", f"({n_s},) or ({n_rec}, {n_s})")
    return [x if x.ndim == 1 else x[b] for b in range(n_rec)]
