"""The numbers the paper prints in Tables 3, 4 and 5 (for side-by-side comparison in reports).

Units as printed: drift in %, acceleration in g, cladding displacement in m, J1/J2 in %. ``None`` marks a
cell the paper leaves empty (no LQR under blast). Table 1 (records and scale factors) lives with the
ground-motion suite, :data:`vfcc.hazards.suite.PAPER_EARTHQUAKES`.
"""

from __future__ import annotations

HAZARDS: tuple[str, ...] = ("Wind", "Blast", "EQ1", "EQ2", "EQ3", "EQ4", "EQ5", "EQ6")
CASES: tuple[str, ...] = ("UN", "ON", "LQR")


# Tables 3 (sac9) and 4 (sac20): hazard -> (drift % UN/ON/LQR, accel g UN/ON/LQR, l_c,max m ON/LQR)
_T = tuple[float | None, ...]
_TABLE34: dict[str, dict[str, tuple[_T, _T, _T]]] = {
    "sac9": {
        "Wind": ((0.15, 0.14, 0.14), (0.026, 0.019, 0.017), (0.23, 0.26)),
        "Blast": ((0.18, 0.14, None), (1.98, 0.26, None), (0.37, None)),
        "EQ1": ((0.66, 0.60, 0.47), (0.16, 0.15, 0.14), (0.06, 0.19)),
        "EQ2": ((0.76, 0.70, 0.62), (0.26, 0.24, 0.22), (0.18, 0.24)),
        "EQ3": ((0.79, 0.74, 0.50), (0.17, 0.15, 0.13), (0.15, 0.19)),
        "EQ4": ((0.85, 0.84, 0.80), (0.27, 0.25, 0.24), (0.16, 0.29)),
        "EQ5": ((0.66, 0.61, 0.50), (0.17, 0.17, 0.16), (0.08, 0.16)),
        "EQ6": ((0.80, 0.73, 0.56), (0.25, 0.24, 0.22), (0.14, 0.20)),
    },
    "sac20": {
        "Wind": ((0.28, 0.28, 0.25), (0.039, 0.027, 0.023), (0.26, 0.36)),
        "Blast": ((0.18, 0.16, None), (3.48, 0.20, None), (0.46, None)),
        "EQ1": ((0.85, 0.76, 0.54), (0.31, 0.28, 0.19), (0.15, 0.35)),
        "EQ2": ((0.82, 0.79, 0.68), (0.33, 0.31, 0.28), (0.15, 0.27)),
        "EQ3": ((0.80, 0.79, 0.58), (0.16, 0.16, 0.15), (0.02, 0.21)),
        "EQ4": ((0.73, 0.73, 0.69), (0.23, 0.23, 0.23), (0.05, 0.24)),
        "EQ5": ((1.02, 1.00, 0.71), (0.16, 0.16, 0.14), (0.02, 0.23)),
        "EQ6": ((0.81, 0.78, 0.63), (0.21, 0.19, 0.17), (0.03, 0.22)),
    },
}

# Table 5: hazard -> (J1 ON, J1 LQR, J2 ON, J2 LQR) in %, per building
_TABLE5: dict[str, dict[str, tuple[float | None, ...]]] = {
    "sac9": {
        "Wind": (3.6, 4.4, 29.6, 35.1),
        "Blast": (13.4, None, 85.6, None),
        "EQ1": (8.5, 32.9, 4.4, 13.2),
        "EQ2": (6.6, 19.0, 4.7, 14.4),
        "EQ3": (5.2, 36.3, 8.2, 21.0),
        "EQ4": (3.1, 6.9, 6.5, 9.0),
        "EQ5": (7.0, 25.5, 0.6, 8.4),
        "EQ6": (8.9, 29.2, 4.7, 12.1),
    },
    "sac20": {
        "Wind": (0.1, 13.0, 29.0, 39.6),
        "Blast": (10.4, None, 94.8, None),
        "EQ1": (7.0, 21.8, 10.3, 37.6),
        "EQ2": (2.1, 15.6, 6.0, 15.7),
        "EQ3": (1.5, 27.0, 1.5, 7.3),
        "EQ4": (0.8, 10.7, 1.2, 1.2),
        "EQ5": (1.4, 28.2, 1.3, 11.0),
        "EQ6": (4.2, 22.2, 8.0, 19.9),
    },
}


def paper_response(building: str, hazard: str, case: str, quantity: str) -> float | None:
    """A cell of Tables 3/4 in SI-free printed units.

    ``quantity``: ``"drift"`` [%], ``"accel"`` [g] or ``"cladding"`` [m] (l_c,max; only ON and LQR).
    Returns None for cells the paper does not give (or for unknown buildings).
    """
    table = _TABLE34.get(building, {}).get(hazard)
    if table is None:
        return None
    drift, accel, clad = table
    i = CASES.index(case)
    if quantity == "drift":
        return drift[i]
    if quantity == "accel":
        return accel[i]
    if quantity == "cladding":
        return None if case == "UN" else clad[i - 1]
    raise KeyError(quantity)


def paper_index(building: str, hazard: str, case: str, index: str) -> float | None:
    """A cell of Table 5 [%]: ``index`` is ``"J1"`` or ``"J2"``, ``case`` ``"ON"`` or ``"LQR"``."""
    row = _TABLE5.get(building, {}).get(hazard)
    if row is None or case not in ("ON", "LQR"):
        return None
    offset = 0 if index == "J1" else 2
    return row[offset + (0 if case == "ON" else 1)]
