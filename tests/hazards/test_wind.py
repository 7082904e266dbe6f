"""Wind: mean profile, Kaimal spectrum, Davenport coherence, Deodatis simulation, loads (REFERENCE §5)."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from scipy import integrate, signal

from vfcc.errors import InvalidInputError, NonFiniteInputError, ShapeMismatchError
from vfcc.hazards.wind import (
    WindSite,
    coherence,
    mean_wind_loads,
    mean_wind_speed,
    shear_velocity,
    simulate_wind_field,
    wind_cross_spectral_matrix,
    wind_floor_loads,
    wind_load_components,
    wind_load_cross_spectrum,
    wind_speed_psd,
    wind_speed_variance,
)

SITE = WindSite()
HEIGHTS = np.array([20.0, 24.0, 60.0])


def test_mean_profile_closed_form() -> None:
    # REFERENCE §5: V10 = 33/1.52; v*0 = V10/(2.5 ln(10/0.05)); v* = 1.15 v*0; V(z) = 2.5 v* ln(z/0.3)
    v10 = 33.0 / 1.52
    vstar = 1.15 * v10 / (2.5 * math.log(10 / 0.05))
    assert shear_velocity(SITE) == pytest.approx(vstar, rel=1e-12)
    np.testing.assert_allclose(
        mean_wind_speed(SITE, [10.0, 41.13]), 2.5 * vstar * np.log(np.array([10, 41.13]) / 0.3)
    )
    # no conversion: the gust is used as the mean speed
    assert shear_velocity(WindSite(gust_to_mean=1.0)) == pytest.approx(1.52 * vstar)


def test_kaimal_spectrum_integrates_to_six_vstar_squared() -> None:
    u = shear_velocity(SITE)
    for z in (10.0, 40.0, 80.0):
        val, _ = integrate.quad(lambda w, z=z: wind_speed_psd(SITE, [z], [w])[0, 0], 0, np.inf, limit=200)
        assert 2 * val == pytest.approx(6 * u * u, rel=1e-6)  # two-sided: integral over −∞..∞
    beta_site = WindSite(spectrum_scaling="beta")
    assert wind_speed_variance(beta_site, [30.0])[0] == pytest.approx(5.25 * u * u)
    # truncated closed form against quadrature
    wc = 2 * math.pi * 5
    val, _ = integrate.quad(lambda w: wind_speed_psd(SITE, [40.0], [w])[0, 0], 0, wc, limit=200)
    assert wind_speed_variance(SITE, [40.0], wc)[0] == pytest.approx(2 * val, rel=1e-8)


def test_kaimal_spectrum_published_form_in_hz() -> None:
    # n S(n)/u*^2 = 200 f/(1+50 f)^(5/3), f = n z/V (one-sided in Hz); S_1(n) = 4 pi S(2 pi n)
    z, n = 35.0, 0.2
    v = mean_wind_speed(SITE, [z])[0]
    f = n * z / v
    one_sided = 200 * f / (1 + 50 * f) ** (5 / 3) * shear_velocity(SITE) ** 2 / n
    assert 4 * math.pi * wind_speed_psd(SITE, [z], [2 * math.pi * n])[0, 0] == pytest.approx(one_sided)


def test_coherence_and_cross_spectral_matrix() -> None:
    w = np.array([0.0, 1.0, 5.0])
    coh = coherence(SITE, HEIGHTS, w)
    v = mean_wind_speed(SITE, HEIGHTS)
    expected = math.exp(-10 * (5.0 / (2 * math.pi)) * 4.0 / (0.5 * (v[0] + v[1])))
    assert coh[2, 0, 1] == pytest.approx(expected)
    assert np.all(coh[0] == 1.0)
    s = wind_cross_spectral_matrix(SITE, HEIGHTS, w)
    assert s.shape == (3, 3, 3)
    np.testing.assert_allclose(s, np.swapaxes(s, 1, 2))
    np.testing.assert_allclose(np.diagonal(s, axis1=1, axis2=2), wind_speed_psd(SITE, HEIGHTS, w))
    assert np.all(np.linalg.eigvalsh(s) > -1e-12)


def test_mean_loads_and_load_cross_spectrum() -> None:
    areas = np.array([100.0, 120.0, 90.0])
    v = mean_wind_speed(SITE, HEIGHTS)
    np.testing.assert_allclose(mean_wind_loads(SITE, HEIGHTS, areas, 1.4), 0.5 * 1.225 * 1.4 * areas * v**2)
    w = np.array([0.3, 2.0])
    sp = wind_load_cross_spectrum(SITE, HEIGHTS, areas, 1.4, w)
    sv = wind_cross_spectral_matrix(SITE, HEIGHTS, w)
    i, l = 0, 2
    assert sp[1, i, l] == pytest.approx((1.225 * 1.4) ** 2 * areas[i] * areas[l] * v[i] * v[l] * sv[1, i, l])


def _direct_deodatis(
    site: WindSite, z: np.ndarray, n_freq: int, dw: float, t: np.ndarray, seed: int
) -> np.ndarray:
    """Independent direct double-sum of Deodatis (1996), same phase draw as the library."""
    n = z.size
    phases = np.random.default_rng(seed).uniform(0.0, 2 * np.pi, size=(n, n_freq))
    out = np.zeros((t.size, n))
    for m in range(n):
        w_ml = dw * np.arange(n_freq) + (m + 1) * dw / n
        h = np.linalg.cholesky(wind_cross_spectral_matrix(site, z, w_ml))
        for j in range(m, n):
            amp = 2 * np.abs(h[:, j, m]) * math.sqrt(dw)
            theta = np.arctan2(0.0, h[:, j, m])
            out[:, j] += np.cos(np.outer(t, w_ml) - theta + phases[m]) @ amp
    return out


def test_fft_form_equals_direct_double_sum() -> None:
    dt, n_freq = 0.25, 64
    f = simulate_wind_field(
        SITE, HEIGHTS, duration=60.0, dt=dt, seed=11, cutoff_frequency=2 * math.pi * 1.0, n_frequencies=n_freq
    )
    dw = f.cutoff_frequency / n_freq
    ref = _direct_deodatis(SITE, HEIGHTS, n_freq, dw, f.time, 11)
    np.testing.assert_allclose(f.fluctuation, ref, atol=1e-9 * np.abs(ref).max())


def _full_period_field(seed: int):  # type: ignore[no-untyped-def]
    # dt = 0.1 s, 5 Hz cut-off, N = 2048 → M = 4096, T0 = n M dt = 1228.8 s
    return simulate_wind_field(SITE, HEIGHTS, duration=1228.7, dt=0.1, seed=seed, n_frequencies=2048)


def test_mean_and_variance_within_5_percent_over_one_period() -> None:
    f = _full_period_field(1)
    assert f.period == pytest.approx(1228.8)
    target = wind_speed_variance(SITE, HEIGHTS, f.cutoff_frequency)
    np.testing.assert_allclose(f.fluctuation.var(axis=0), target, rtol=0.05)
    assert np.all(np.abs(f.fluctuation.mean(axis=0)) < 0.05 * np.sqrt(target))


def test_welch_auto_and_cross_spectra_within_10_percent() -> None:
    # long ergodic fields (N = 8192, T0 = 4915 s), Welch segments of 409.6 s, averaged over realisations
    nper, n_real = 4096, 6
    acc: dict[tuple[int, int], np.ndarray] = {}
    freqs = np.zeros(0)
    for seed in range(n_real):
        f = simulate_wind_field(SITE, HEIGHTS, duration=4915.1, dt=0.1, seed=100 + seed, n_frequencies=8192)
        x = f.fluctuation
        for pair in ((0, 0), (1, 1), (2, 2), (0, 1), (1, 2)):
            freqs, p = signal.csd(x[:, pair[0]], x[:, pair[1]], fs=10.0, nperseg=nper)
            acc[pair] = acc.get(pair, 0.0) + np.real(p) / n_real
    keep = (freqs >= 0.01) & (freqs <= 1.0)
    fk = freqs[keep]
    target = 4 * math.pi * wind_cross_spectral_matrix(SITE, HEIGHTS, 2 * math.pi * fk)  # one-sided, Hz
    edges = np.geomspace(0.01, 1.0, 8)  # 7 bands over 0.01–1 Hz
    edges[-1] *= 1.0001
    checked = 0
    for pair, est in acc.items():
        e = est[keep]
        tt = target[:, pair[0], pair[1]]
        for lo, hi in itertools.pairwise(edges):
            band = (fk >= lo) & (fk < hi)
            coh = (
                tt[band].mean()
                / np.sqrt(target[band, pair[0], pair[0]] * target[band, pair[1], pair[1]]).mean()
            )
            if coh < 0.3:  # a nearly incoherent cross-spectrum is ~0; its relative error is meaningless
                continue
            checked += 1
            ratio = e[band].mean() / tt[band].mean()
            assert abs(ratio - 1) < 0.10, (pair, lo, hi, ratio)
    assert checked >= 3 * 7 + 7 + 2


def test_same_seed_same_field_and_generator_equivalence() -> None:
    kw = {"duration": 100.0, "dt": 0.1}
    a = simulate_wind_field(SITE, HEIGHTS, seed=5, **kw)
    b = simulate_wind_field(SITE, HEIGHTS, seed=5, **kw)
    c = simulate_wind_field(SITE, HEIGHTS, rng=np.random.default_rng(5), **kw)
    d = simulate_wind_field(SITE, HEIGHTS, seed=6, **kw)
    np.testing.assert_array_equal(a.fluctuation, b.fluctuation)
    np.testing.assert_array_equal(a.fluctuation, c.fluctuation)
    assert not np.allclose(a.fluctuation, d.fluctuation)
    assert a.fluctuation.shape == (1001, 3)


def test_floor_loads_eq38_and_their_mean() -> None:
    areas = np.array([100.0, 120.0, 90.0])
    hist = wind_load_components(
        SITE, HEIGHTS, areas, 1.3, duration=1228.7, dt=0.1, seed=3, n_frequencies=2048
    )
    v = mean_wind_speed(SITE, HEIGHTS)
    k = 0.5 * 1.225 * 1.3 * areas
    np.testing.assert_allclose(hist.total, k * (v + hist.field.fluctuation) ** 2)
    np.testing.assert_allclose(hist.mean, mean_wind_loads(SITE, HEIGHTS, areas, 1.3))
    # E[P] = k (V^2 + sigma^2) (closed form), over one period
    sigma2 = wind_speed_variance(SITE, HEIGHTS, hist.field.cutoff_frequency)
    np.testing.assert_allclose(hist.total.mean(axis=0), k * (v**2 + sigma2), rtol=0.01)
    np.testing.assert_allclose(hist.fluctuating, hist.total - hist.mean)
    direct = wind_floor_loads(SITE, HEIGHTS, areas, 1.3, duration=1228.7, dt=0.1, seed=3, n_frequencies=2048)
    np.testing.assert_array_equal(direct, hist.total)


def test_bad_wind_inputs_raise_typed_errors() -> None:
    with pytest.raises(InvalidInputError, match="gust_speed"):
        WindSite(gust_speed=-1.0)
    with pytest.raises(InvalidInputError, match="gust_to_mean"):
        WindSite(gust_to_mean=0.8)
    with pytest.raises(InvalidInputError, match="spectrum_scaling"):
        WindSite(spectrum_scaling="li2011")  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match=r"heights\[0\] = 0.2"):
        mean_wind_speed(SITE, [0.2, 10.0])
    with pytest.raises(NonFiniteInputError, match=r"heights\[1\]"):
        mean_wind_speed(SITE, [5.0, float("nan")])
    with pytest.raises(ShapeMismatchError, match="areas"):
        mean_wind_loads(SITE, HEIGHTS, [1.0, 2.0], 1.4)
    with pytest.raises(InvalidInputError, match="drag_coefficient"):
        mean_wind_loads(SITE, HEIGHTS, [1.0, 2.0, 3.0], 0.0)
    with pytest.raises(InvalidInputError, match=r"dt = 0\.2"):
        simulate_wind_field(SITE, HEIGHTS, duration=10.0, dt=0.2, seed=1)  # pi/dt < 5 Hz cut-off
    with pytest.raises(InvalidInputError, match="dt"):
        simulate_wind_field(SITE, HEIGHTS, duration=10.0, dt=-0.1, seed=1)
    with pytest.raises(InvalidInputError, match="seed"):
        simulate_wind_field(SITE, HEIGHTS, duration=10.0, dt=0.1)
    with pytest.raises(InvalidInputError, match="n_frequencies"):
        simulate_wind_field(SITE, HEIGHTS, duration=3600.0, dt=0.1, seed=1, n_frequencies=64)
