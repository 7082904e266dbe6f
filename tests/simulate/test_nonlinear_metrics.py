"""Metrics (peak responses, J1/J2 of eqs. 39–40, energy balance) on hand-made datasets."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from vfcc.errors import InvalidInputError
from vfcc.metrics import (
    energy_balance,
    j1,
    j2,
    peak_cladding_displacement,
    peak_drift_ratio,
    peak_floor_acceleration,
    peak_profiles,
    peak_responses,
)


def dataset(scale: float) -> xr.Dataset:
    t = np.linspace(0.0, 1.0, 11)
    drift = scale * np.array([[np.sin(2 * np.pi * t), -2 * np.sin(2 * np.pi * t)]]).transpose(0, 2, 1) * 1e-3
    acc = scale * np.array([[np.cos(2 * np.pi * t), 0.5 * np.cos(2 * np.pi * t)]]).transpose(0, 2, 1)
    xc = np.array([[t, -3 * t, t]]).transpose(0, 2, 1) * 0.1
    return xr.Dataset(
        {
            "drift_ratio": (("record", "time", "story"), drift),
            "floor_acceleration": (("record", "time", "floor"), acc),
            "cladding_displacement": (("record", "time", "node"), xc),
        },
        coords={"record": ["r"], "time": t},
    )


def test_peaks_by_hand() -> None:
    ds = dataset(1.0)
    assert float(peak_drift_ratio(ds)[0]) == pytest.approx(2e-3 * np.sin(2 * np.pi * 0.2), rel=1e-12)
    assert float(peak_floor_acceleration(ds)[0]) == pytest.approx(1.0)
    assert float(peak_cladding_displacement(ds)[0]) == pytest.approx(0.3)
    assert set(peak_responses(ds)) == {"drift_max", "accel_max", "cladding_max"}
    prof = peak_profiles(ds)
    np.testing.assert_allclose(prof.accel_max.values[0], [1.0, 0.5])


def test_j1_j2_eqs_39_40() -> None:
    un = dataset(1.0)
    controlled = dataset(0.75)
    assert float(j1(controlled, un)[0]) == pytest.approx(0.25)
    assert float(j2(controlled, un)[0]) == pytest.approx(0.25)
    assert float(j1(dataset(1.2), un)[0]) == pytest.approx(-0.2)  # amplification is negative


def test_energy_balance_closure_and_errors() -> None:
    t = np.linspace(0, 1, 5)
    e_in = np.array([[0.0, 1.0, 2.0, 3.0, 4.0]])
    ds = xr.Dataset(
        {
            "input_energy": (("record", "time"), e_in),
            "kinetic_energy": (("record", "time"), 0.5 * e_in),
            "strain_energy": (("record", "time"), 0.25 * e_in),
            "viscous_energy": (("record", "time"), 0.2 * e_in),
            "dissipated_energy": (("record", "time", "node"), np.stack([0.05 * e_in, 0.01 * e_in], axis=2)),
        },
        coords={"record": ["r"], "time": t},
    )
    eb = energy_balance(ds)
    assert float(eb.relative_error[0]) == pytest.approx(0.01 * 4 / 4)
    assert float(eb.devices[0]) == pytest.approx(0.24)
    with pytest.raises(InvalidInputError, match="input_energy"):
        energy_balance(ds.drop_vars("input_energy"))
    with pytest.raises(InvalidInputError, match="UN peak"):
        j1(dataset(1.0), dataset(0.0))
