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


# ---------------------------------------------------------------- record manifests
def _write_at2(path, n: int = 400, dt: float = 0.01) -> None:  # type: ignore[no-untyped-def]
    t = np.arange(n) * dt
    values = 0.1 * np.sin(2 * np.pi * 1.5 * t) * np.exp(-t)
    lines = ["PEER TEST", "test record", "ACCELERATION TIME SERIES IN UNITS OF G", f"NPTS= {n}, DT= {dt:.4f} SEC"]
    lines += ["  ".join(f"{v: .6E}" for v in values[i : i + 5]) for i in range(0, n, 5)]
    path.write_text("\n".join(lines) + "\n")


def test_manifest_maps_earthquakes_to_files_and_scale_factors(tmp_path) -> None:  # type: ignore[no-untyped-def]
    from vfcc.hazards.suite import MANIFEST_NAME, paper_suite

    _write_at2(tmp_path / "mine.AT2")
    (tmp_path / MANIFEST_NAME).write_text('[EQ2]\nfile = "mine.AT2"\nscale_factor = 2.5\n')
    suite = paper_suite("sac9", record_dir=tmp_path)
    e = suite["EQ2"]
    assert e.source == "record" and e.scale_factor == 2.5 and "manifest" in e.note
    t = np.arange(400) * 0.01
    expected_pga = 2.5 * 0.1 * np.abs(np.sin(2 * np.pi * 1.5 * t) * np.exp(-t)).max()
    np.testing.assert_allclose(e.motion.pga_g, expected_pga, rtol=1e-5)
    assert suite["EQ1"].source == "synthetic"  # not listed, not found by name


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ('[EQ9]\nfile = "mine.AT2"\n', "unknown earthquake 'EQ9'"),
        ('[EQ2]\nfile = "mine.AT2"\nfactor = 2\n', "unknown key 'EQ2.factor'"),
        ('[EQ2]\nfile = "missing.AT2"\n', "no such file"),
        ('[EQ2]\nfile = "mine.AT2"\nscale_factor = -1\n', "scale_factor"),
        ('[EQ2]\nscale_factor = 1\n', "missing key 'EQ2.file'"),
    ],
)
def test_bad_manifests_are_config_errors(tmp_path, text: str, message: str) -> None:  # type: ignore[no-untyped-def]
    from vfcc.errors import ConfigError
    from vfcc.hazards.suite import MANIFEST_NAME, load_record_manifest

    _write_at2(tmp_path / "mine.AT2")
    (tmp_path / MANIFEST_NAME).write_text(text)
    with pytest.raises(ConfigError, match=message):
        load_record_manifest(tmp_path / MANIFEST_NAME)
