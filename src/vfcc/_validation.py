"""Input checks shared by all of vfcc.

Each function converts the input to a float numpy array (or float), checks it, and raises a typed
:mod:`vfcc.errors` exception naming the field, the value and the valid range.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vfcc.errors import InvalidInputError, NonFiniteInputError, ShapeMismatchError

FloatArray = NDArray[np.float64]


def as_float_array(name: str, values: ArrayLike, *, ndim: int | None = None) -> FloatArray:
    """Return ``values`` as a float64 array, checking dimension and finiteness."""
    try:
        arr = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(name, values, "an array of real numbers") from exc
    if ndim is not None and arr.ndim != ndim:
        raise ShapeMismatchError(name, f"array of shape {arr.shape}", f"a {ndim}-dimensional array")
    if not np.all(np.isfinite(arr)):
        bad = np.flatnonzero(~np.isfinite(arr.ravel()))[0]
        index = np.unravel_index(bad, arr.shape) if arr.ndim else ()
        label = f"{name}[{', '.join(str(int(i)) for i in index)}]" if index else name
        raise NonFiniteInputError(label, float(arr.ravel()[bad]), "a finite number (no NaN or inf)")
    return arr


def positive_array(name: str, values: ArrayLike, *, unit: str = "", allow_zero: bool = False) -> FloatArray:
    """1-D array of strictly positive (or non-negative) finite numbers."""
    arr = as_float_array(name, values, ndim=1)
    if arr.size == 0:
        raise InvalidInputError(name, [], "a non-empty list")
    bad = arr < 0 if allow_zero else arr <= 0
    if np.any(bad):
        i = int(np.flatnonzero(bad)[0])
        rel = ">= 0" if allow_zero else "> 0"
        raise InvalidInputError(f"{name}[{i}]", float(arr[i]), f"{rel} {unit}".strip())
    return arr


def finite_float(name: str, value: Any, *, unit: str = "") -> float:
    """A single finite real number."""
    try:
        x = float(value)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(name, value, f"a real number {unit}".strip()) from exc
    if not np.isfinite(x):
        raise NonFiniteInputError(name, x, "a finite number (no NaN or inf)")
    return x


def positive_float(name: str, value: Any, *, unit: str = "", allow_zero: bool = False) -> float:
    """A single strictly positive (or non-negative) finite number."""
    x = finite_float(name, value, unit=unit)
    if x < 0 or (x == 0 and not allow_zero):
        rel = ">= 0" if allow_zero else "> 0"
        raise InvalidInputError(name, x, f"{rel} {unit}".strip())
    return x


def positive_int(name: str, value: Any, *, meaning: str = "") -> int:
    """An integer ≥ 1 (bools and non-integral numbers are refused); ``meaning`` is added to the message."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise InvalidInputError(name, value, f"an integer >= 1{f' ({meaning})' if meaning else ''}")
    return int(value)


def float_in_range(
    name: str,
    value: Any,
    low: float,
    high: float,
    *,
    unit: str = "",
    low_inclusive: bool = True,
    high_inclusive: bool = True,
) -> float:
    """A finite number within ``[low, high]`` (bounds inclusive or not)."""
    x = finite_float(name, value, unit=unit)
    ok_low = x >= low if low_inclusive else x > low
    ok_high = x <= high if high_inclusive else x < high
    if not (ok_low and ok_high):
        lb = "[" if low_inclusive else "("
        hb = "]" if high_inclusive else ")"
        raise InvalidInputError(name, x, f"{lb}{low}, {high}{hb} {unit}".strip())
    return x


def same_length(names: Sequence[str], arrays: Sequence[FloatArray]) -> int:
    """Check that 1-D arrays share one length; return it."""
    lengths = [len(a) for a in arrays]
    if len(set(lengths)) > 1:
        detail = ", ".join(f"{n}: {k}" for n, k in zip(names, lengths, strict=True))
        raise ShapeMismatchError(
            names[-1], f"length {lengths[-1]}", f"the same length as {names[0]} ({lengths[0]}); got {detail}"
        )
    return lengths[0]
