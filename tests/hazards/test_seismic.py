"""Design spectrum, peak factor, spectrum-compatible PSD and synthetic motions (REFERENCE §6)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vfcc.errors import InvalidInputError, NonFiniteInputError
from vfcc.hazards.records import response_spectrum
from vfcc.hazards.seismic import (
    DesignSpectrum,
    Envelope,
    G,
    psd_response_spectrum,
    spectrum_compatible_psd,
    synthetic_ground_motion,
    vanmarcke_peak_factor,
)

T1_9, T1_20 = 2.27, 3.78


def test_design_spectrum_corner_values_asce7() -> None:
    s = DesignSpectrum()
    # REFERENCE §6: T_S = 0.40 s, T_0 = 0.08 s
    assert s.ts == pytest.approx(0.40, abs=5e-4)
    assert s.t0 == pytest.approx(0.08, abs=1e-4)
    sa = s.sa([0.0, s.t0 / 2, 0.2, 1.0, 2.27, 8.0, 10.0])
    expected = [0.4 * 0.667, 0.667 * (0.4 + 0.3), 0.667, 0.267, 0.267 / 2.27, 0.267 / 8, 0.267 * 8 / 100]
    np.testing.assert_allclose(sa, expected, rtol=1e-12)
    np.testing.assert_allclose(s.sa_si([1.0]), [0.267 * 9.80665])


def test_design_spectrum_is_continuous_at_corners() -> None:
    s = DesignSpectrum()
    for t in (s.t0, s.ts, s.tl):
        lo, hi = s.sa([t * (1 - 1e-9), t * (1 + 1e-9)])
        assert lo == pytest.approx(hi, rel=1e-6)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [({"sds": -0.1}, "sds"), ({"sd1": 0.0}, "sd1"), ({"tl": float("nan")}, "tl"), ({"tl": 0.2}, "tl")],
)
def test_design_spectrum_rejects_bad_parameters(kwargs: dict[str, float], field: str) -> None:
    with pytest.raises(InvalidInputError, match=field):
        DesignSpectrum(**kwargs)


def test_design_spectrum_rejects_negative_and_nan_periods() -> None:
    with pytest.raises(InvalidInputError, match="periods"):
        DesignSpectrum().sa([-1.0])
    with pytest.raises(NonFiniteInputError, match="periods"):
        DesignSpectrum().sa([1.0, float("nan")])


def test_vanmarcke_peak_factor_against_hand_computation() -> None:
    # independent evaluation of the printed formula at w = 2pi rad/s, xi = 0.05, T_s = 20 s, p = 0.5
    xi = 0.05
    delta = math.sqrt(1 - (1 - (2 / math.pi) * math.atan(xi / math.sqrt(1 - xi**2))) ** 2 / (1 - xi**2))
    n = 20 / (2 * math.pi) * 2 * math.pi / math.log(2)
    arg = 2 * n * (1 - math.exp(-(delta**1.2) * math.sqrt(math.pi * math.log(2 * n))))
    assert vanmarcke_peak_factor([2 * math.pi])[0] == pytest.approx(math.sqrt(2 * math.log(arg)), rel=1e-12)
    # below about 0.36 rad/s the factor is undefined (REFERENCE: w_0 ≈ 0.36 rad/s)
    eta = vanmarcke_peak_factor([0.30, 0.36, 0.40])
    assert np.isnan(eta[0]) and np.isnan(eta[1]) and eta[2] > 0


def test_vanmarcke_peak_factor_rejects_bad_input() -> None:
    with pytest.raises(InvalidInputError, match="damping"):
        vanmarcke_peak_factor([1.0], damping=1.5)
    with pytest.raises(InvalidInputError, match=r"p = 1\.0"):
        vanmarcke_peak_factor([1.0], p=1.0)
    with pytest.raises(InvalidInputError, match=r"omega\[0\]"):
        vanmarcke_peak_factor([-1.0])


@pytest.fixture(scope="module")
def paper_psd() -> tuple[np.ndarray, np.ndarray]:
    return spectrum_compatible_psd(DesignSpectrum())


def test_psd_implied_spectrum_within_3_percent(paper_psd: tuple[np.ndarray, np.ndarray]) -> None:
    w, g = paper_psd
    periods = np.geomspace(0.1, 5.0, 60)
    implied = psd_response_spectrum(w, g, periods)
    target = DesignSpectrum().sa_si(periods)
    assert np.max(np.abs(implied / target - 1)) < 0.03


def test_cacciola_recursion_alone_is_close_and_correction_improves_it() -> None:
    s = DesignSpectrum()
    periods = np.geomspace(0.1, 5.0, 40)
    target = s.sa_si(periods)
    w0, g0 = spectrum_compatible_psd(s, iterations=0)
    w5, g5 = spectrum_compatible_psd(s, iterations=5)
    e0 = np.max(np.abs(psd_response_spectrum(w0, g0, periods) / target - 1))
    e5 = np.max(np.abs(psd_response_spectrum(w5, g5, periods) / target - 1))
    assert e0 < 0.10
    assert e5 < min(e0, 0.01)


def test_psd_is_one_sided_nonnegative_and_zero_below_w0(paper_psd: tuple[np.ndarray, np.ndarray]) -> None:
    w, g = paper_psd
    assert np.all(g >= 0)
    assert np.all(g[w <= 0.36] == 0)
    # the variance of a stationary process with this PSD gives a plausible median PGA:
    # eta(≈ high frequency) * sigma_a should be near 0.4 S_DS (ZPA of the design spectrum)
    sigma = math.sqrt(np.trapezoid(g, w))
    assert 0.5 < 3.0 * sigma / (0.4 * 0.667 * G) < 1.5


def test_psd_rejects_bad_grid() -> None:
    with pytest.raises(InvalidInputError, match="omega"):
        spectrum_compatible_psd(DesignSpectrum(), omega=[0.1, 0.2, 0.5, 0.6, 0.7, 0.8, 0.9, 1, 1.1, 1.2])
    with pytest.raises(InvalidInputError, match="iterations"):
        spectrum_compatible_psd(DesignSpectrum(), iterations=-1)
    with pytest.raises(InvalidInputError, match="spectrum"):
        spectrum_compatible_psd("ASCE")  # type: ignore[arg-type]


@pytest.mark.parametrize("t1", [T1_9, T1_20])
def test_mean_spectrum_of_20_synthetic_motions_within_10_percent(
    paper_psd: tuple[np.ndarray, np.ndarray], t1: float
) -> None:
    s = DesignSpectrum()
    periods = np.geomspace(0.2 * t1, 1.5 * t1, 15)
    spectra = []
    for seed in range(20):
        m = synthetic_ground_motion(s, duration=30.0, dt=0.01, seed=seed, psd=paper_psd)
        assert m.source == "synthetic"
        spectra.append(response_spectrum(m.acceleration, m.dt, periods))
    ratio = np.mean(spectra, axis=0) / s.sa_si(periods)
    assert np.max(np.abs(ratio - 1)) < 0.10


def test_synthetic_motion_is_seeded_and_enveloped(paper_psd: tuple[np.ndarray, np.ndarray]) -> None:
    s = DesignSpectrum()
    a = synthetic_ground_motion(s, duration=30.0, dt=0.01, seed=7, psd=paper_psd)
    b = synthetic_ground_motion(s, duration=30.0, dt=0.01, rng=np.random.default_rng(7), psd=paper_psd)
    c = synthetic_ground_motion(s, duration=30.0, dt=0.01, seed=8, psd=paper_psd)
    np.testing.assert_array_equal(a.acceleration, b.acceleration)
    assert not np.allclose(a.acceleration, c.acceleration)
    assert a.acceleration[0] == 0.0
    # the envelope's build-up: the first 0.5 s is much weaker than the strong phase
    assert np.max(np.abs(a.acceleration[:50])) < 0.2 * np.max(np.abs(a.acceleration))
    assert a.npts == 3001


def test_envelope_shape() -> None:
    env = Envelope(rise=2.0, strong_duration=10.0, decay_rate=0.5)
    np.testing.assert_allclose(env([0.0, 1.0, 2.0, 5.0, 12.0, 14.0]), [0, 0.25, 1, 1, 1, math.exp(-1)])


def test_synthetic_motion_requires_explicit_randomness() -> None:
    s = DesignSpectrum()
    with pytest.raises(InvalidInputError, match="seed"):
        synthetic_ground_motion(s, duration=10.0, dt=0.01)
    with pytest.raises(InvalidInputError, match="either seed or rng"):
        synthetic_ground_motion(s, duration=10.0, dt=0.01, seed=1, rng=np.random.default_rng(1))
    with pytest.raises(InvalidInputError, match="dt"):
        synthetic_ground_motion(s, duration=10.0, dt=0.0, seed=1)
    with pytest.raises(NonFiniteInputError, match="duration"):
        synthetic_ground_motion(s, duration=float("nan"), dt=0.01, seed=1)


def test_oscillator_variance_white_noise_and_numpy_twin() -> None:
    """One-sided white noise G = 1: ∫_0^∞ |H|² dw = π / (4 ξ w³) (closed form), less the bands beyond the
    grid's end W (≈ 1/(3 W³)) and below its start w0 (≈ w0 / w⁴); the compiled sum equals the numpy twin."""
    from vfcc.hazards import _kernels
    from vfcc.hazards.seismic import _oscillator_variance_factor

    w = np.linspace(0.05, 400.0, 8000)
    wo, xi = np.array([2.0, 5.0, 10.0]), 0.05
    exact = np.pi / (4 * xi * wo**3) - 1 / (3 * w[-1] ** 3) - w[0] / wo**4
    np.testing.assert_allclose(_oscillator_variance_factor(w, np.ones_like(w), wo, xi), exact, rtol=2e-6)
    rng = np.random.default_rng(5)
    wf, gw = np.linspace(0.1, 60.0, 5003), rng.uniform(0.0, 1.0, 5003)
    np.testing.assert_allclose(_kernels.oscillator_variance_nb(wf, gw, wo, xi),
                               _kernels.oscillator_variance_py(wf, gw, wo, xi), rtol=1e-13)  # fmt: skip
