"""Hazards turned into excitations of a structure model."""

from __future__ import annotations

import numpy as np
import pytest

from vfcc.errors import InvalidInputError
from vfcc.hazards.blast import blast_preset, nodal_blast_pulses
from vfcc.hazards.excitations import blast_excitation, seismic_excitation, static_wind_state, wind_excitation
from vfcc.hazards.records import GroundMotion
from vfcc.hazards.wind import WindSite, mean_wind_loads
from vfcc.simulate import Excitation, simulate
from vfcc.structure import preset_model


def test_seismic_excitation_interpolates_scales_and_truncates() -> None:
    t = np.arange(0, 2.0, 0.01)
    motion = GroundMotion(acceleration=np.sin(3 * t), dt=0.01, name="sine", source="synthetic")
    exc = seismic_excitation(motion, dt=0.002, scale=2.0, duration=1.0)
    assert exc.dt == 0.002 and exc.duration == pytest.approx(1.0)
    # on the record's own samples the interpolant equals the record
    np.testing.assert_allclose(exc.ground_acceleration[::5], 2.0 * np.sin(3 * t[:101]), rtol=1e-12)
    assert exc.source == "synthetic"
    with pytest.raises(InvalidInputError, match=r"dt = 0\.0"):
        seismic_excitation(motion, dt=0.0)


def test_blast_excitation_puts_the_nodal_peaks_at_t0() -> None:
    model = preset_model("sac9")
    exc = blast_excitation(blast_preset("paper"), model, dt=5e-4, duration=0.1)
    peaks, t_p = nodal_blast_pulses(blast_preset("paper"), model.node_elevations, model.node_areas)
    np.testing.assert_allclose(exc.node_loads[0], peaks)
    assert np.all(exc.node_loads[-1] == 0.0) and t_p.max() < 0.1


def test_wind_excitation_mean_and_static_start_has_no_transient() -> None:
    model = preset_model("sac9")
    site = WindSite()
    exc, mean = wind_excitation(site, model, 1.4, duration=20.0, dt=0.01, seed=3)
    expected = mean_wind_loads(site, model.building.floor_elevations, model.cladding.panel_areas, 1.4)
    np.testing.assert_allclose(mean, expected, rtol=1e-12)
    assert exc.dt == 0.01 and exc.floor_loads.shape == (2001, model.n)
    np.testing.assert_allclose(exc.floor_loads.mean(axis=0), mean, rtol=0.2)
    # constant mean load from the static state: the model stays where it is
    steady = Excitation(dt=0.01, floor_loads=np.tile(mean, (500, 1)))
    ds = simulate(model, steady, initial_state=static_wind_state(model, mean))
    x = ds.floor_displacement.values[0]
    assert np.abs(x - x[0]).max() < 1e-9 * np.abs(x[0]).max()
