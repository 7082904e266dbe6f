"""The Deodatis field's memoised Cholesky factors (issue 12): the same field as the plain algorithm (within
round-off), and a changed input never meets a stale memo entry.

The reference below is the simulation written plainly, frequency by frequency: the Kaimal spectrum and
Davenport coherence from their published formulas (REFERENCE §5), one Cholesky factorisation per
frequency, one FFT per (j, m) pair; nothing of :mod:`vfcc.hazards.wind` but the mean speeds and the phase
draw order.
"""

from __future__ import annotations

import math
import threading
from dataclasses import replace

import numpy as np
import pytest

from vfcc.hazards import wind
from vfcc.hazards.wind import WindSite, factor_columns, mean_wind_speed, shear_velocity, simulate_wind_field

Z = 5.49 + 3.96 * np.arange(6)  # six floor elevations [m]
N_FREQ = 256  # frequencies of the 300-s fields below (their period 2π n/ΔΩ = 307 s covers 300 s)


def _plain_cross_spectrum(site: WindSite, z: np.ndarray, omega: float) -> np.ndarray:
    """S_il(Ω) = sqrt(S_i S_l) exp(−C_z n |z_i − z_l| / ½(V_i + V_l)), Kaimal two-sided S in Ω, n = Ω/2π."""
    v, u2 = mean_wind_speed(site, z), shear_velocity(site) ** 2
    n = omega / (2 * math.pi)
    s = 200.0 * u2 * (z / v) / (1.0 + 50.0 * n * z / v) ** (5.0 / 3.0) / (4 * math.pi)  # n S_1 / v*² → S(Ω)
    out = np.empty((z.size, z.size))
    for i in range(z.size):
        for j in range(z.size):
            coh = math.exp(-site.coherence_decay * n * abs(z[i] - z[j]) / (0.5 * (v[i] + v[j])))
            out[i, j] = math.sqrt(s[i] * s[j]) * coh
    return out


def _plain_field(site: WindSite, z: np.ndarray, duration: float, dt: float, seed: int) -> np.ndarray:
    """f_j(t) = Re Σ_m Σ_l 2 H_jm(Ω_ml) sqrt(ΔΩ) e^{i Φ_ml} e^{i Ω_ml t}, by FFT, one Cholesky per frequency."""
    n, nt = z.size, round(duration / dt) + 1
    n_freq, m_fft, dw = wind._frequency_plan(n, duration, dt, 2 * math.pi * 5.0, N_FREQ)
    phases = np.random.default_rng(seed).uniform(0.0, 2.0 * np.pi, size=(n, n_freq))
    t = dt * np.arange(nt)
    out = np.zeros((nt, n))
    for m in range(n):
        h = np.zeros((n_freq, n))
        for ll in range(n_freq):
            w = ll * dw + (m + 1) * dw / n
            s = _plain_cross_spectrum(site, z, w)
            try:
                h[ll] = np.linalg.cholesky(s)[:, m]
            except np.linalg.LinAlgError:  # rank one (full coherence): the documented jitter
                h[ll] = np.linalg.cholesky(s + 1e-12 * np.trace(s) / n * np.eye(n))[:, m]
        b = np.zeros((m_fft, n), dtype=complex)
        b[:n_freq] = 2.0 * h * math.sqrt(dw) * np.exp(1j * phases[m])[:, None]
        g = np.fft.ifft(b, axis=0) * m_fft
        out += np.real(g[np.arange(nt) % m_fft] * np.exp(1j * (m + 1) * dw * t / n)[:, None])
    return out


def _stacked_field(site: WindSite, z: np.ndarray, duration: float, dt: float, seed: int) -> np.ndarray:
    """The field as computed before the memo (one stacked Cholesky of eq. 37 over all frequencies of each
    m, jittered when any fails), kept here as the reference of bit-identity."""
    n, nt = z.size, round(duration / dt) + 1
    n_freq, m_fft, dw = wind._frequency_plan(n, duration, dt, 2 * math.pi * 5.0, N_FREQ)
    phases = np.random.default_rng(seed).uniform(0.0, 2.0 * np.pi, size=(n, n_freq))
    q, t = np.arange(nt) % m_fft, dt * np.arange(nt)
    out = np.zeros((nt, n))
    for m in range(n):
        s = wind.wind_cross_spectral_matrix(site, z, dw * np.arange(n_freq) + (m + 1) * dw / n)
        try:
            h = np.linalg.cholesky(s)[:, :, m]
        except np.linalg.LinAlgError:
            jitter = 1e-12 * np.maximum(np.einsum("kii->k", s) / n, np.finfo(float).tiny)
            h = np.linalg.cholesky(s + jitter[:, None, None] * np.eye(n))[:, :, m]
        b = np.zeros((m_fft, n), dtype=np.complex128)
        b[:n_freq, m:] = 2.0 * h[:, m:] * math.sqrt(dw) * np.exp(1j * phases[m])[:, None]
        g = np.fft.ifft(b, axis=0) * m_fft
        out[:, m:] += np.real(g[q, m:] * np.exp(1j * (m + 1) * dw * t / n)[:, None])
    return out


@pytest.mark.parametrize("decay", [10.0, 3.0, 0.0])  # 0: full coherence, every S0 of rank one (the jitter)
def test_the_field_equals_the_plain_per_frequency_algorithm(decay: float) -> None:
    """Against the plain algorithm within 1e-12 of the peak; with full coherence the factors of the rank-one
    S0 + 1e-12 jitter are ill-conditioned (an ulp of S0 moves the field by ~1e-9 of its peak: the plain
    formulas round differently), so there within 1e-8. Against the stacked algorithm (LAPACK's Cholesky of
    the same S0; the field factors S0 in its own compiled loop since issue 12, session 8: round-off only)
    within 1e-14 of the peak (measured ≤ 1.2e-15, as the stacked and plain ones differ), with full
    coherence within 1e-9 (measured 1.5e-10)."""
    site = WindSite(coherence_decay=decay)
    wind._FACTORS.clear()
    for seed in (3, 4):  # the second seed reuses the memoised factors
        got = simulate_wind_field(site, Z, duration=300.0, dt=0.05, seed=seed, n_frequencies=N_FREQ).fluctuation
        want = _plain_field(site, Z, 300.0, 0.05, seed)
        tol = 1e-12 if decay > 0 else 1e-8
        np.testing.assert_allclose(got, want, rtol=0.0, atol=tol * np.abs(want).max())
        stacked = _stacked_field(site, Z, 300.0, 0.05, seed)
        near = 1e-14 if decay > 0 else 1e-9
        np.testing.assert_allclose(got, stacked, rtol=0.0, atol=near * np.abs(stacked).max())


CHANGES = [
    ("coherence_decay", 10.0 * (1 + 1e-9)),
    ("gust_to_mean", 1.43),
    ("spectrum", "asce7"),
    ("coherence_model", "krenk"),
    ("roughness_length", 0.3 * (1 + 1e-9)),
    ("lateral_decay", 16.0),
]


@pytest.mark.parametrize(("field", "value"), CHANGES)
def test_a_changed_site_never_meets_a_stale_memo_entry(field: str, value: object) -> None:
    base = WindSite()
    changed = replace(base, **{field: value, **({"facade_width": 30.0} if field == "lateral_decay" else {})})
    kw = {"duration": 120.0, "dt": 0.05, "seed": 1}
    first = simulate_wind_field(base, Z, **kw).fluctuation  # fills the memo for the base site
    memo = simulate_wind_field(changed, Z, **kw).fluctuation
    wind._FACTORS.clear()
    fresh = simulate_wind_field(changed, Z, **kw).fluctuation
    np.testing.assert_array_equal(memo, fresh)
    assert not np.array_equal(memo, first)


def test_changed_heights_and_frequency_plans_are_new_entries() -> None:
    site = WindSite()
    z2 = Z.copy()
    z2[3] += 1e-9
    kw = {"duration": 120.0, "dt": 0.05, "seed": 2}
    base = simulate_wind_field(site, Z, **kw).fluctuation
    for z, extra in ((z2, {}), (Z, {"n_frequencies": 4096}), (Z, {"cutoff_frequency": 2 * math.pi * 4.0})):
        memo = simulate_wind_field(site, z, **kw, **extra).fluctuation
        wind._FACTORS.clear()
        simulate_wind_field(site, Z, **kw)  # the base entry back in the memo
        fresh_cache = dict(wind._FACTORS)
        wind._FACTORS.clear()
        fresh = simulate_wind_field(site, z, **kw, **extra).fluctuation
        np.testing.assert_array_equal(memo, fresh)
        assert not np.array_equal(memo, base)
        assert len(fresh_cache) == 1


def test_equal_sites_share_read_only_factors_and_the_memo_is_bounded() -> None:
    wind._FACTORS.clear()
    n_freq, _, dw = wind._frequency_plan(Z.size, 120.0, 0.05, 2 * math.pi * 5.0, None)
    a = factor_columns(WindSite(), Z, n_freq, dw)
    b = factor_columns(WindSite(), Z.copy(), n_freq, dw)  # equal values, other objects: the same entry
    assert all(x is y for x, y in zip(a, b, strict=True))
    assert [c.shape for c in a] == [(n_freq, Z.size - m) for m in range(Z.size)]
    with pytest.raises(ValueError, match="read-only"):
        a[0][0, 0] = 1.0
    for k in range(wind.FACTOR_ENTRIES + 3):
        factor_columns(WindSite(coherence_decay=5.0 + k), Z, n_freq, dw)
    assert len(wind._FACTORS) == wind.FACTOR_ENTRIES


def test_concurrent_fields_equal_serial_ones() -> None:
    sites = [WindSite(), WindSite(coherence_model="iec"), WindSite()]
    kw = {"duration": 120.0, "dt": 0.05}
    wind._FACTORS.clear()
    serial = [simulate_wind_field(s, Z, seed=k, **kw).fluctuation for k, s in enumerate(sites)]
    wind._FACTORS.clear()
    out: dict[int, np.ndarray] = {}

    def run(k: int, site: WindSite) -> None:
        out[k] = simulate_wind_field(site, Z, seed=k, **kw).fluctuation

    threads = [threading.Thread(target=run, args=(k, s)) for k, s in enumerate(sites)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    for k, want in enumerate(serial):
        np.testing.assert_array_equal(out[k], want)


def _as_kernel_inputs(s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(root (N, n), coherence (N, P)) with S_jk = root_j root_k coherence_p for the stack s (N, n, n)."""
    root = np.sqrt(np.einsum("fii->fi", s))
    i, l = np.tril_indices(s.shape[1])
    return np.ascontiguousarray(root), np.ascontiguousarray(s[:, i, l] / (root[:, i] * root[:, l]))


def test_the_compiled_cholesky_columns_factor_positive_definite_matrices_and_refuse_others() -> None:
    from vfcc.hazards._kernels import cholesky_column_nb

    rng = np.random.default_rng(7)
    a = rng.standard_normal((50, 8, 11))
    s = a @ a.transpose(0, 2, 1)  # symmetric positive definite
    want = np.linalg.cholesky(s)
    root, coh = _as_kernel_inputs(s)
    for m in range(8):
        out = np.empty((50, 8 - m))
        assert cholesky_column_nb(root, coh, m, False, out)
        np.testing.assert_allclose(out, want[:, m:, m], rtol=0.0, atol=1e-12 * np.abs(want).max())
    u = rng.standard_normal((50, 8, 1))
    rank_one = u @ u.transpose(0, 2, 1)  # positive semi-definite, singular: no factor without the jitter
    root, coh = _as_kernel_inputs(rank_one)
    out = np.empty((50, 8))
    assert not cholesky_column_nb(root, coh, 0, False, out)
    assert cholesky_column_nb(root, coh, 0, True, out)
    jittered = rank_one + 1e-12 * (np.einsum("fii->f", rank_one) / 8)[:, None, None] * np.eye(8)
    np.testing.assert_allclose(out, np.linalg.cholesky(jittered)[:, :, 0], rtol=1e-12, atol=0.0)
    s[3, 2, 2] = -1.0  # an indefinite matrix in the stack: refused
    root = np.sqrt(np.abs(np.einsum("fii->fi", s)))
    i, l = np.tril_indices(8)
    coh = np.ascontiguousarray(s[:, i, l] / (root[:, i] * root[:, l]))
    assert not cholesky_column_nb(root, coh, 5, False, np.empty((50, 3)))
