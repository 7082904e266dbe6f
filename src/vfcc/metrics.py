"""Response metrics of simulations (paper §5.3, eqs. 39–40) and the energy balance.

All functions take the ``xarray.Dataset`` returned by :func:`vfcc.simulate.run.simulate` (dims
``record``, ``time``, ``floor``, ``story``, ``node``) and return one value per record as an
``xarray.DataArray`` (dim ``record``), or a float where noted.

- peak interstory drift ratio max_{i,t} |Δ_i(t)| [-], Δ_i = (x_s,i − x_s,i−1)/h_i;
- peak absolute floor acceleration max_{i,t} |ẍ_s,i + a_g| [m/s²] (REFERENCE I-11: eq. 40 omits a_g);
- peak cladding relative displacement max_{j,t} |x_c,j(t)| [m] (the tables' l_c,max);
- J1, J2 (eqs. 39–40): reductions of the peak drift and peak acceleration against the UN case [-];
- the energy balance E_in + E_k(0) + E_s(0) = E_k + E_s + E_visc + E_dev (relative coordinates).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import xarray as xr
from numba import njit

from vfcc.errors import InvalidInputError

_ENERGY_VARIABLES = ("input_energy", "kinetic_energy", "strain_energy", "viscous_energy", "dissipated_energy")


def _require(ds: xr.Dataset, name: str) -> xr.DataArray:
    if name not in ds:
        raise InvalidInputError("dataset", f"variables {sorted(map(str, ds.data_vars))}", f"a dataset with {name!r}")
    return ds[name]


def _peak(da: xr.DataArray, over: tuple[str, ...]) -> xr.DataArray:
    dims = tuple(d for d in over if d in da.dims)
    return abs(da).max(dim=dims)


def peak_name(variable: str) -> str:
    """Name of the variable with the peak over every step of ``variable``: ``<variable>_peak``.

    Datasets whose histories are kept only every k-th step (``simulate(..., keep_every=k)``) carry
    these (record, story | floor | node); every peak below is taken from them when present.
    """
    return f"{variable}_peak"


def _peak_in(ds: xr.Dataset, variable: str, over: tuple[str, ...]) -> xr.DataArray:
    """max |variable| over the dimensions ``over``, over every step (from ``<variable>_peak`` if there)."""
    name = peak_name(variable)
    if "time" in over and name in ds:
        return _peak(ds[name], tuple(d for d in over if d != "time"))
    return _peak(_require(ds, variable), over)


def _record_first(ds: xr.Dataset, name: str) -> np.ndarray:
    """The values of the variable ``name`` of ``ds`` with the record dimension first (from the Variable:
    no DataArray, whose transpose would transpose every coordinate too, is built)."""
    return ds.variables[name].transpose("record", ...).values


def _time_peaks(ds: xr.Dataset, variable: str) -> np.ndarray | None:
    """(record, …) peaks over every step of ``variable`` from ``<variable>_peak``, else None."""
    name = peak_name(variable)
    return _record_first(ds, name) if name in ds else None


#: Peak quantities → the Dataset variable whose peak |value| they are: drift [-], absolute floor
#: acceleration [m/s²], cladding displacement (l_c,max) [m], bumper indentation x_r [m], device force [N].
PEAK_VARIABLES: dict[str, str] = {
    "drift_max": "drift_ratio",
    "accel_max": "floor_acceleration",
    "cladding_max": "cladding_displacement",
    "indentation_max": "bumper_indentation",
    "force_max": "device_force",
}

#: Peak profiles → variable and the dimension they keep (paper Figures 8–9).
PROFILE_VARIABLES: dict[str, tuple[str, str]] = {
    "drift": ("drift_ratio", "story"),
    "accel": ("floor_acceleration", "floor"),
    "cladding": ("cladding_displacement", "node"),
}


@njit(cache=True, nogil=True)
def _abs_peaks(values: np.ndarray) -> np.ndarray:  # pragma: no cover - compiled
    """max_t |values[b, t, j]| for every record b and column j, in one pass (no temporaries, any layout;
    a NaN propagates)."""
    n_rec, n_t, n_col = values.shape
    out = np.zeros((n_rec, n_col))
    for b in range(n_rec):
        for t in range(n_t):
            for j in range(n_col):
                a = abs(values[b, t, j])
                if a > out[b, j] or a != a:
                    out[b, j] = a
    return out


def time_peaks(ds: xr.Dataset, variable: str) -> np.ndarray:
    """(record, column) peaks max_t |variable| of a (record, time[, column]) variable over every step:
    from ``<variable>_peak`` when the histories are kept only every k-th step, else one pass."""
    name = peak_name(variable)
    if name in ds:
        return np.asarray(_record_first(ds, name), dtype=float)
    x = record_time_values(ds, variable)
    return _abs_peaks(x.reshape(*x.shape[:2], -1))


def peak_and_profile_values(ds: xr.Dataset) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """(:func:`peak_values`, :func:`peak_profile_values`) from one pass over each variable: the
    profiles' maxima are the peaks."""
    for var, _ in PROFILE_VARIABLES.values():
        if peak_name(var) not in ds:
            _require(ds, var)
    columns = {var: time_peaks(ds, var) for var in PEAK_VARIABLES.values() if var in ds}
    n_rec = ds.sizes.get("record", 1)
    peaks = {
        name: columns[var].max(axis=1) if var in columns else np.full(n_rec, np.nan)
        for name, var in PEAK_VARIABLES.items()
    }
    return peaks, {name: columns[var] for name, (var, _) in PROFILE_VARIABLES.items()}


def peak_values(ds: xr.Dataset) -> dict[str, np.ndarray]:
    """Every peak of :data:`PEAK_VARIABLES` as a plain array, one value per record (NaN when absent)."""
    n_rec = ds.sizes.get("record", 1)
    return {
        name: time_peaks(ds, var).max(axis=1) if var in ds else np.full(n_rec, np.nan)
        for name, var in PEAK_VARIABLES.items()
    }


def peak_profile_values(ds: xr.Dataset) -> dict[str, np.ndarray]:
    """Peak |value| over time per story / floor / node (record, n) of :data:`PROFILE_VARIABLES`."""
    out: dict[str, np.ndarray] = {}
    for name, (var, _) in PROFILE_VARIABLES.items():
        if peak_name(var) not in ds:
            _require(ds, var)
        out[name] = time_peaks(ds, var)
    return out


def peak_drift_ratio(ds: xr.Dataset) -> xr.DataArray:
    """max over stories and time of |interstory drift ratio| [-] per record."""
    return _peak_in(ds, "drift_ratio", ("time", "story")).rename("drift_max")


def peak_floor_acceleration(ds: xr.Dataset) -> xr.DataArray:
    """max over floors and time of |absolute floor acceleration| [m/s²] per record."""
    return _peak_in(ds, "floor_acceleration", ("time", "floor")).rename("accel_max")


def peak_cladding_displacement(ds: xr.Dataset) -> xr.DataArray:
    """max over nodes and time of |cladding displacement relative to its floor| [m] per record."""
    return _peak_in(ds, "cladding_displacement", ("time", "node")).rename("cladding_max")


def peak_profiles(ds: xr.Dataset) -> xr.Dataset:
    """Peak response profiles (paper Figures 8–9): drift per story [-], acceleration per floor [m/s²]."""
    return xr.Dataset(
        {
            "drift_max": _peak_in(ds, "drift_ratio", ("time",)),
            "accel_max": _peak_in(ds, "floor_acceleration", ("time",)),
        }
    )


def peak_responses(ds: xr.Dataset) -> dict[str, xr.DataArray]:
    """Peak responses of Tables 3–4: ``drift_max`` [-], ``accel_max`` [m/s²], ``cladding_max`` [m]."""
    return {
        "drift_max": peak_drift_ratio(ds),
        "accel_max": peak_floor_acceleration(ds),
        "cladding_max": peak_cladding_displacement(ds),
    }


def reduction_index(controlled: xr.DataArray | float, uncontrolled: xr.DataArray | float) -> xr.DataArray | float:
    """(UN − controlled)/UN of two peaks [-]: J1 for drifts (eq. 39), J2 for accelerations (eq. 40)."""
    un = uncontrolled
    if np.any(np.asarray(un) <= 0):
        raise InvalidInputError("uncontrolled peak", un, "> 0 (J1/J2 divide by the UN peak)")
    return (un - controlled) / un


def j1(controlled: xr.Dataset, uncontrolled: xr.Dataset) -> xr.DataArray | float:
    """J1 (eq. 39): relative reduction of the peak interstory drift against the UN case [-]."""
    return reduction_index(peak_drift_ratio(controlled), peak_drift_ratio(uncontrolled))


def j2(controlled: xr.Dataset, uncontrolled: xr.Dataset) -> xr.DataArray | float:
    """J2 (eq. 40): relative reduction of the peak absolute floor acceleration against the UN case [-]."""
    return reduction_index(peak_floor_acceleration(controlled), peak_floor_acceleration(uncontrolled))


@dataclass(frozen=True, eq=False)
class EnergyBalance:
    """Energy terms at the end of the record and the worst closure error (one entry per record).

    Attributes
    ----------
    input:
        Work of the external loads E_in [J] (relative coordinates:
        −∫ẋᵀ M E_g a_g dt + ∫ẋᵀ(E_w p_w + E_b p_b) dt).
    kinetic, strain:
        ½ ẋᵀ M ẋ and ½ xᵀ K x [J].
    viscous:
        ∫ ẋᵀ C ẋ dt [J].
    devices:
        Work absorbed by all devices ∫ Fᵀ ẋ_c dt (friction + bumper) [J].
    relative_error:
        max_t |E_in + E_k(0) + E_s(0) − E_k − E_s − E_visc − E_dev| / max_t max(|E_in|, E_k + E_s) [-]
        (the initial kinetic and strain energy count: a wind run starts from the static deflection).
    """

    input: np.ndarray
    kinetic: np.ndarray
    strain: np.ndarray
    viscous: np.ndarray
    devices: np.ndarray
    relative_error: np.ndarray


def record_time_values(ds: xr.Dataset, name: str) -> np.ndarray:
    """The variable ``name`` of ``ds`` as a float numpy array ordered (record, time, other dims...).

    No coordinate alignment and no copy when it is already in that order (the simulate layout).
    """
    var = ds.variables[name]  # the Variable: no DataArray (coordinates, indexes) is built
    order = ("record", "time", *(d for d in var.dims if d not in ("record", "time")))
    return np.asarray(var.values if var.dims == order else var.transpose(*order).values, dtype=float)


@njit(cache=True, nogil=True)
def _closure(
    e_in: np.ndarray, kinetic: np.ndarray, strain: np.ndarray, viscous: np.ndarray, dissipated: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # pragma: no cover - compiled
    """Per record: max_t |residual|, the scale max_t max(|E_in|, E_k + E_s), and E_dev at the end [J].

    One pass over (record, time[, node]) without temporaries; residual
    E_in + E_k(0) + E_s(0) − E_k − E_s − E_visc − Σ_nodes E_dev.
    """
    n_rec, n_t, n_node = dissipated.shape
    worst = np.zeros(n_rec)
    scale = np.zeros(n_rec)
    final_dev = np.zeros(n_rec)
    for b in range(n_rec):
        initial = kinetic[b, 0] + strain[b, 0]
        e_dev = 0.0
        for t in range(n_t):
            e_dev = 0.0
            for j in range(n_node):
                e_dev += dissipated[b, t, j]
            mechanical = kinetic[b, t] + strain[b, t]
            residual = abs(e_in[b, t] + initial - mechanical - viscous[b, t] - e_dev)
            worst[b] = max(worst[b], residual)
            scale[b] = max(scale[b], abs(e_in[b, t]), mechanical)
        final_dev[b] = e_dev
    return worst, scale, final_dev


def energy_balance(ds: xr.Dataset) -> EnergyBalance:
    """Energy balance of a simulation with devices (needs the energy variables of the nonlinear driver)."""
    for name in _ENERGY_VARIABLES:
        _require(ds, name)

    e_in, kinetic, strain, viscous = (record_time_values(ds, n) for n in _ENERGY_VARIABLES[:4])
    worst, scale, e_dev = _closure(e_in, kinetic, strain, viscous, record_time_values(ds, "dissipated_energy"))
    if np.any(scale <= 0):
        raise InvalidInputError("input_energy", float(scale.min()), "> 0 J (no load, no balance to check)")
    return EnergyBalance(
        input=e_in[:, -1],
        kinetic=kinetic[:, -1],
        strain=strain[:, -1],
        viscous=viscous[:, -1],
        devices=e_dev,
        relative_error=worst / scale,
    )
