"""PEER AT2 reader, response spectra (against pyrotd and closed forms) and scaling."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from vfcc.errors import InvalidInputError, NonFiniteInputError, RecordFormatError
from vfcc.hazards import _kernels
from vfcc.hazards.records import (
    GroundMotion,
    read_at2,
    response_spectrum,
    spectral_response,
)
from vfcc.hazards.seismic import DesignSpectrum, G, scale_factor_to_spectrum

NGA_TEXT = """PEER NGA STRONG MOTION DATABASE RECORD
Test quake, 1/1/2000, Station X, 90
ACCELERATION TIME SERIES IN UNITS OF G
NPTS=      7, DT=   .0100 SEC
  .1000000E-01  -.2000000E-01   .3000000E-01   .0000000E+00  -.5000000E-02
  .2500000E-01   .1000000E-02
"""

LEGACY_TEXT = """PEER STRONG MOTION DATABASE RECORD. PROCESSING BY PACIFIC ENGINEERING.
TEST 01/01/00, STATION, 000
ACCELERATION TIME HISTORY IN UNITS OF G
    7    0.0200    NPTS, DT
  .1000000E-01  -.2000000E-01   .3000000E-01   .0000000E+00  -.5000000E-02
  .2500000E-01   .1000000E-02
"""

VALUES_G = np.array([0.01, -0.02, 0.03, 0.0, -0.005, 0.025, 0.001])


def _write(tmp_path: Path, text: str, name: str = "rec.AT2") -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


def test_read_nga_west2_header(tmp_path: Path) -> None:
    m = read_at2(_write(tmp_path, NGA_TEXT))
    assert m.dt == 0.01 and m.npts == 7
    np.testing.assert_allclose(m.acceleration, VALUES_G * 9.80665)
    assert m.pga_g == pytest.approx(0.03)
    assert m.source == "record" and m.path is not None and m.name == "rec"


def test_read_legacy_header(tmp_path: Path) -> None:
    m = read_at2(_write(tmp_path, LEGACY_TEXT))
    assert m.dt == 0.02 and m.npts == 7
    np.testing.assert_allclose(m.acceleration, VALUES_G * 9.80665)
    np.testing.assert_allclose(m.time[-1], 0.12)


def test_read_header_with_dt_before_npts(tmp_path: Path) -> None:
    text = NGA_TEXT.replace("NPTS=      7, DT=   .0100 SEC", "DT= .0100 SEC, NPTS= 7")
    m = read_at2(_write(tmp_path, text))
    assert m.dt == 0.01 and m.npts == 7


def test_read_glued_fixed_width_numbers(tmp_path: Path) -> None:
    text = NGA_TEXT.replace("  .1000000E-01  -.2000000E-01", "  .1000000E-01-.2000000E-01")
    np.testing.assert_allclose(read_at2(_write(tmp_path, text)).acceleration, VALUES_G * 9.80665)


def test_unsigned_glued_numbers_are_garbled_not_split(tmp_path: Path) -> None:
    """Fixed-width numbers glue only at a sign: "1.2.3" is not 1.2 and .3 (hypothesis found it)."""
    text = NGA_TEXT.replace("  .1000000E-01  -.2000000E-01", "  1.2.3")
    with pytest.raises(RecordFormatError, match=r"not a number: '1\.2\.3'"):
        read_at2(_write(tmp_path, text))


def test_read_cm_per_s2_units(tmp_path: Path) -> None:
    text = NGA_TEXT.replace("UNITS OF G", "UNITS OF CM/S/S")
    np.testing.assert_allclose(read_at2(_write(tmp_path, text)).acceleration, VALUES_G * 0.01)


def test_truncated_file_names_npts_and_line(tmp_path: Path) -> None:
    text = NGA_TEXT.rsplit("\n", 2)[0] + "\n"  # drop the last data line
    msg = r"line 5: truncated: 5 values read, the header says NPTS = 7"
    with pytest.raises(RecordFormatError, match=msg):
        read_at2(_write(tmp_path, text))


def test_garbled_value_names_the_line(tmp_path: Path) -> None:
    text = NGA_TEXT.replace("-.5000000E-02", "-.50x0000E-02")
    with pytest.raises(RecordFormatError, match=r"line 5: not a number: '-.50x0000E-02'") as info:
        read_at2(_write(tmp_path, text))
    assert info.value.line == 5


def test_extra_values_are_an_error(tmp_path: Path) -> None:
    text = NGA_TEXT + "  .1000000E-01\n"
    with pytest.raises(RecordFormatError, match=r"line 7: more values than NPTS = 7"):
        read_at2(_write(tmp_path, text))


def test_missing_npts_header(tmp_path: Path) -> None:
    text = NGA_TEXT.replace("NPTS=      7, DT=   .0100 SEC", "SEVEN POINTS AT 0.01 S")
    with pytest.raises(RecordFormatError, match=r"line 4: no 'NPTS= n, DT= dt'"):
        read_at2(_write(tmp_path, text))


def test_bad_dt_and_short_file_and_unknown_unit(tmp_path: Path) -> None:
    with pytest.raises(RecordFormatError, match=r"DT = \.0000"):
        read_at2(_write(tmp_path, NGA_TEXT.replace("DT=   .0100", "DT=   .0000")))
    with pytest.raises(RecordFormatError, match="4 header lines"):
        read_at2(_write(tmp_path, "only\ntwo lines\n"))
    with pytest.raises(RecordFormatError, match=r"unknown acceleration units 'FURLONGS'"):
        read_at2(_write(tmp_path, NGA_TEXT.replace("UNITS OF G", "UNITS OF FURLONGS")))
    with pytest.raises(RecordFormatError, match="cannot read the file"):
        read_at2(tmp_path / "absent.AT2")


def test_ground_motion_value_checks() -> None:
    m = GroundMotion(acceleration=[0.0, 1.0, -2.0], dt=0.01, name="x", source="synthetic")
    assert m.pga == 2.0
    s = m.scaled(1.5)
    assert s.scale_factor == 1.5 and s.pga == 3.0 and m.pga == 2.0
    with pytest.raises(ValueError, match="read-only"):
        m.acceleration[0] = 1.0
    with pytest.raises(InvalidInputError, match="dt"):
        GroundMotion(acceleration=[0.0, 1.0], dt=-0.01)
    with pytest.raises(NonFiniteInputError, match=r"acceleration\[1\]"):
        GroundMotion(acceleration=[0.0, float("nan")], dt=0.01)
    with pytest.raises(InvalidInputError, match="source"):
        GroundMotion(acceleration=[0.0, 1.0], dt=0.01, source="guess")  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match="factor"):
        m.scaled(0.0)


def test_spectrum_of_a_ramp_matches_closed_form() -> None:
    # undamped oscillator under a_g = r t (exactly piecewise linear): u = -(r/w^2) (t - sin(w t)/w)
    r, period, dt = 0.7, 0.8, 0.01
    t = dt * np.arange(401)
    w = 2 * math.pi / period
    exact = np.max(np.abs(-(r / w**2) * (t - np.sin(w * t) / w)))
    res = spectral_response(r * t, dt, [period], damping=0.0, tail=0.0)
    assert res.sd[0] == pytest.approx(exact, rel=1e-9)


def test_steady_state_harmonic_amplitude() -> None:
    # long harmonic input at resonance: steady amplitude a0 / (2 xi w^2)
    xi, period, dt, a0 = 0.05, 1.0, 0.002, 1.0
    w = 2 * math.pi / period
    t = dt * np.arange(int(120 / dt))
    res = spectral_response(a0 * np.sin(w * t), dt, [period], damping=xi, tail=0.0)
    assert res.sd[0] == pytest.approx(a0 / (2 * xi * w**2), rel=5e-3)


def test_numba_kernel_matches_numpy_twin() -> None:
    rng = np.random.default_rng(3)
    acc = rng.normal(size=300)
    periods = [0.05, 0.3, 1.0, 4.0]
    fast = spectral_response(acc, 0.01, periods, tail=0.0, compiled=True)
    slow = spectral_response(acc, 0.01, periods, tail=0.0, compiled=False)
    np.testing.assert_allclose(fast.sd, slow.sd, rtol=1e-12)
    np.testing.assert_allclose(fast.sa, slow.sa, rtol=1e-12)
    assert _kernels.sdof_peaks_py is not None


def test_response_spectrum_rejects_bad_input() -> None:
    with pytest.raises(InvalidInputError, match=r"dt = 0\.0"):
        response_spectrum([0.0, 1.0, 0.0], 0.0, [1.0])
    with pytest.raises(NonFiniteInputError, match=r"acceleration\[1\]"):
        response_spectrum([0.0, float("nan"), 0.0], 0.01, [1.0])
    with pytest.raises(InvalidInputError, match=r"periods\[0\]"):
        response_spectrum([0.0, 1.0, 0.0], 0.01, [0.0])
    with pytest.raises(InvalidInputError, match="damping"):
        response_spectrum([0.0, 1.0, 0.0], 0.01, [1.0], damping=1.0)


def _records(directory: Path) -> list[Path]:
    return sorted(directory.rglob("*.AT2"))


@pytest.mark.records
def test_response_spectra_match_pyrotd_within_1_percent(ground_motion_dir: Path) -> None:
    pyrotd = pytest.importorskip("pyrotd")
    for path in _records(ground_motion_dir):
        m = read_at2(path)
        # same zero-padded input for both programs (pyrotd's FFT is circular)
        acc = np.concatenate([m.acceleration, np.zeros(int(80 / m.dt))])
        periods = np.geomspace(max(0.1, 25 * m.dt), 5.0, 25)
        ours = response_spectrum(acc, m.dt, periods, tail=0.0)
        ref = pyrotd.calc_spec_accels(m.dt, acc / G, 1.0 / periods, 0.05).spec_accel * G
        np.testing.assert_allclose(ours, ref, rtol=0.01, err_msg=path.name)


@pytest.mark.records
@pytest.mark.xfail(strict=True, reason="T < 25 dt: linear vs pyrotd's band-limited input differ > 1 %")
def test_short_periods_of_coarse_records_differ_from_pyrotd(ground_motion_dir: Path) -> None:
    pyrotd = pytest.importorskip("pyrotd")
    path = next(p for p in _records(ground_motion_dir) if "LANDERS" in p.name)
    m = read_at2(path)
    acc = np.concatenate([m.acceleration, np.zeros(int(80 / m.dt))])
    periods = np.array([0.05, 0.06, 0.08])
    ours = response_spectrum(acc, m.dt, periods, tail=0.0)
    ref = pyrotd.calc_spec_accels(m.dt, acc / G, 1.0 / periods, 0.05).spec_accel * G
    np.testing.assert_allclose(ours, ref, rtol=0.01)


@pytest.mark.records
def test_shared_records_parse_as_documented(ground_motion_dir: Path) -> None:
    # SOURCES.md: NPTS, DT and PGA [g] found by an independent parse of each file
    documented = {
        "CHY093-N.AT2": (37500, 0.004, 0.0703),
        "RSN1059_NORTHR_PTH090.AT2": (2000, 0.02, 0.103),
        "RSN15_KERN_TAF021.AT2": (5435, 0.01, 0.159),
        "RSN884_LANDERS_PSA000.AT2": (3000, 0.02, 0.076),
        "RSN181_IMPVALL.H_H-E06140.AT2": (7817, 0.005, 0.447),
    }
    for path in _records(ground_motion_dir):
        npts, dt, pga = documented[path.name]
        m = read_at2(path)
        assert m.npts == npts and m.dt == dt
        assert m.pga_g == pytest.approx(pga, abs=6e-4)


@pytest.mark.records
def test_chy093_scale_factors_as_in_sources(ground_motion_dir: Path) -> None:
    # SOURCES.md: SF 2.21 (9-story, T1 = 2.27 s) and 1.60 (20-story, T1 = 3.78 s)
    m = read_at2(ground_motion_dir / "CHY093-N.AT2")
    sf = scale_factor_to_spectrum(m, DesignSpectrum(), [2.27, 3.78])
    np.testing.assert_allclose(sf, [2.21, 1.60], atol=0.006)
    assert isinstance(scale_factor_to_spectrum(m, DesignSpectrum(), 2.27), float)


def test_fast_value_path_accepts_exactly_the_peer_number_forms() -> None:
    """The one-pass reading of well-formed data lines gives what the token-by-token reader gives, and
    leaves every other spelling (nan, inf, 1_0, glued or garbled numbers, a wrong count) to it."""
    from vfcc.hazards.records import _parse_float, _well_formed_values

    for good in ("-.1234E-03", "1.5", "2D-3", "5.", "+7", "0.25d+1"):
        assert _well_formed_values([f" {good}  {good}"], 2) == [_parse_float(good)] * 2, good
    for bad in ("nan", "inf", "1_0", "1.2.3", "-.1E-01-.5E-01", "1e", "E1", "٣"):
        assert _well_formed_values([bad], 1) is None, bad
    assert _well_formed_values(["1.0 2.0"], 3) is None
