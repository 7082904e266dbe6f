"""Exogenous excitations of the structure–cladding model, sampled on a uniform time grid.

Every hazard (a ground-motion record, a wind field, a blast pulse) becomes an :class:`Excitation`.
Between samples the loads are interpolated linearly (first-order hold) by the integrator.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from vfcc._validation import FloatArray, as_float_array, positive_float
from vfcc.errors import InvalidInputError, ShapeMismatchError


@dataclass(frozen=True, eq=False)
class Excitation:
    """Loads sampled every ``dt`` seconds, starting at t = 0.

    Parameters
    ----------
    dt:
        Sampling interval [s] (also the integration step).
    ground_acceleration:
        a_g(t) [m/s2], shape (nt,), or None.
    floor_loads:
        Wind load on the panel of each story p_w,i(t) [N], shape (nt, n), or None. Half of each panel's
        load goes to each of its two nodes (E_w).
    node_loads:
        Load on each cladding node p_b,j(t) [N], shape (nt, 2n), or None (blast).
    name:
        Label of the excitation (record name, "wind seed=1", "blast:paper").
    source:
        Provenance: "record", "substitute", "synthetic", "wind", "blast" or "" (free text).
    sampling_dt:
        The load's own resolution [s], or None when ``dt`` is it: the record's DT, the wind field's
        step, t_p/10 of the shortest blast pulse. A step coarser than it is checked by
        :mod:`vfcc.simulate.validity`.
    """

    dt: float
    ground_acceleration: FloatArray | None = None
    floor_loads: FloatArray | None = None
    node_loads: FloatArray | None = None
    name: str = ""
    source: str = ""
    sampling_dt: float | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "dt", positive_float("dt", self.dt, unit="s"))
        if self.sampling_dt is not None:
            object.__setattr__(self, "sampling_dt", positive_float("sampling_dt", self.sampling_dt, unit="s"))
        lengths: dict[str, int] = {}
        if self.ground_acceleration is not None:
            ag = as_float_array("ground_acceleration", self.ground_acceleration, ndim=1)
            object.__setattr__(self, "ground_acceleration", ag)
            lengths["ground_acceleration"] = ag.shape[0]
        for field_name in ("floor_loads", "node_loads"):
            value = getattr(self, field_name)
            if value is not None:
                arr = as_float_array(field_name, value)
                if arr.ndim == 1:
                    raise ShapeMismatchError(field_name, f"shape {arr.shape}", "a (time, location) array")
                if arr.ndim != 2:
                    raise ShapeMismatchError(field_name, f"shape {arr.shape}", "a (time, location) array")
                object.__setattr__(self, field_name, arr)
                lengths[field_name] = arr.shape[0]
        if not lengths:
            raise InvalidInputError(
                "excitation", "no loads", "at least one of ground_acceleration, floor_loads, node_loads"
            )
        if len(set(lengths.values())) > 1:
            detail = ", ".join(f"{k}: {v} samples" for k, v in lengths.items())
            raise ShapeMismatchError("excitation", detail, "all loads sampled on the same time grid")
        if min(lengths.values()) < 2:
            raise InvalidInputError("excitation", f"{min(lengths.values())} samples", ">= 2 samples")

    @property
    def n_samples(self) -> int:
        """Number of time samples nt."""
        for value in (self.ground_acceleration, self.floor_loads, self.node_loads):
            if value is not None:
                return int(value.shape[0])
        raise AssertionError("unreachable: validated in __post_init__")

    @property
    def duration(self) -> float:
        """Time of the last sample [s]."""
        return (self.n_samples - 1) * self.dt

    @property
    def time(self) -> FloatArray:
        """Sample times [s]."""
        return np.arange(self.n_samples, dtype=np.float64) * self.dt

    def resampled(self, dt: float) -> Excitation:
        """The same loads linearly interpolated on a grid of step ``dt`` [s] over the same duration."""
        dt = positive_float("dt", dt, unit="s")
        nt = int(np.floor(self.duration / dt + 1e-9)) + 1
        t_new = np.arange(nt) * dt
        t_old = self.time

        def interp(values: FloatArray | None) -> FloatArray | None:
            if values is None:
                return None
            if values.ndim == 1:
                return np.interp(t_new, t_old, values)
            return interp_columns(t_new, t_old, values)

        return Excitation(
            dt=dt,
            ground_acceleration=interp(self.ground_acceleration),
            floor_loads=interp(self.floor_loads),
            node_loads=interp(self.node_loads),
            name=self.name,
            source=self.source,
            sampling_dt=self.sampling_dt,
        )

    def padded(self, n_samples: int) -> Excitation:
        """The excitation followed by zeros up to ``n_samples`` samples (free vibration afterwards)."""
        extra = int(n_samples) - self.n_samples
        if extra < 0:
            raise InvalidInputError("n_samples", n_samples, f">= {self.n_samples} (the current length)")

        def pad(values: FloatArray | None) -> FloatArray | None:
            if values is None or extra == 0:
                return values
            widths = ((0, extra),) if values.ndim == 1 else ((0, extra), (0, 0))
            return np.pad(values, widths)

        return Excitation(
            dt=self.dt,
            ground_acceleration=pad(self.ground_acceleration),
            floor_loads=pad(self.floor_loads),
            node_loads=pad(self.node_loads),
            name=self.name,
            source=self.source,
            sampling_dt=self.sampling_dt,
        )


def interp_columns(x: np.ndarray, xp: np.ndarray, fp: np.ndarray) -> FloatArray:
    """``np.interp(x, xp, fp[:, j])`` of every column j of ``fp`` (len(xp), m), as one (len(x), m) array.

    The same values bit for bit (the arithmetic of numpy's ``interp``: the interval of each x found once
    for all columns, then slope · (x − xp_j) + fp_j), without the per-column passes and the stacking copy.
    ``xp`` (≥ 2 values) must increase; the interval of each x is found by a walk from the previous x's (one
    step per abscissa passed: a single pass when ``x`` increases, as a resampling grid does; any order works).
    """
    x = np.ascontiguousarray(x, dtype=np.float64)
    xp = np.ascontiguousarray(xp, dtype=np.float64)
    fp = np.ascontiguousarray(fp, dtype=np.float64)
    if xp.ndim != 1 or fp.ndim != 2 or fp.shape[0] != xp.shape[0] or xp.shape[0] < 2:
        raise ShapeMismatchError("fp", f"shape {fp.shape} for {xp.shape[0]} abscissae", "(len(xp) >= 2, m)")
    out = np.empty((x.shape[0], fp.shape[1]))
    _interp_columns(x, xp, fp, out)
    return out


@njit(cache=True, nogil=True)
def _interp_columns(x: FloatArray, xp: FloatArray, fp: FloatArray, out: FloatArray) -> None:  # pragma: no cover
    """out[i, :] = the linear interpolation of ``fp`` at x[i], with j = the last index with xp[j] <= x[i]
    (−1: below xp[0]; ``numpy.searchsorted(xp, x, side="right") − 1``, found by walking from the previous
    x's j). numpy's ``interp`` branches: below / at or above the last abscissa the end values,
    an abscissa hit exactly its value, else slope (fp[j+1] − fp[j]) / (xp[j+1] − xp[j]) (computed once
    per interval, as numpy does when there are fewer abscissae than points) times (x − xp[j]) plus fp[j],
    from the other end when that is NaN."""
    n, m = fp.shape
    slopes = np.empty((n - 1, m))
    for j in range(n - 1):
        for c in range(m):
            slopes[j, c] = (fp[j + 1, c] - fp[j, c]) / (xp[j + 1] - xp[j])
    j = -1
    for i in range(x.shape[0]):
        xi = x[i]
        while j >= 0 and xp[j] > xi:
            j -= 1
        while j + 1 < n and xp[j + 1] <= xi:
            j += 1
        if xi != xi:
            out[i] = xi
        elif j < 0:
            out[i] = fp[0]
        elif j >= n - 1:
            out[i] = fp[n - 1]
        elif xp[j] == xi:
            out[i] = fp[j]
        else:
            dx = xi - xp[j]
            for c in range(m):
                out[i, c] = slopes[j, c] * dx + fp[j, c]
            for c in range(m):
                if out[i, c] != out[i, c]:
                    v = slopes[j, c] * (xi - xp[j + 1]) + fp[j + 1, c]
                    out[i, c] = fp[j, c] if v != v and fp[j, c] == fp[j + 1, c] else v


def nonzero_columns(values: np.ndarray) -> np.ndarray:
    """Whether each column of ``values`` (nt, m) has a sample that is not 0 (NaN counts as not 0): the
    value of ``np.any(values != 0.0, axis=0)``, from a scan of each column that stops at its first such
    sample (a wind or blast load's first samples), without the (nt, m) temporary."""
    arr = np.asarray(values, dtype=np.float64)
    if arr.ndim != 2:
        raise ShapeMismatchError("values", f"shape {arr.shape}", "a (time, column) array")
    found = np.zeros(arr.shape[1], dtype=np.bool_)
    _nonzero_columns(arr, found)
    return found


@njit(cache=True, nogil=True)
def _nonzero_columns(values: FloatArray, found: np.ndarray) -> None:  # pragma: no cover - compiled
    """found[j] = any(values[:, j] != 0), row by row until every column has one."""
    left = values.shape[1]
    for i in range(values.shape[0]):
        if left == 0:
            return
        for j in range(values.shape[1]):
            if not found[j] and values[i, j] != 0.0:
                found[j] = True
                left -= 1
