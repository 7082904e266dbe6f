"""Benchmark: Deodatis wind field for 20 floors, 3600 s at dt = 0.1 s (goal: < 2 s).

The reference measured in the same run is the straightforward double sum of Deodatis (1996)
(no FFT; cos evaluated for every time, frequency and (j, m) pair) on a short window, scaled
linearly to 3600 s (its cost is proportional to the number of time samples). Not a test.

Run: python benchmarks/bench_wind.py
"""

from __future__ import annotations

import math
import time

import numpy as np

from vfcc.hazards.wind import WindSite, simulate_wind_field, wind_cross_spectral_matrix


def direct_double_sum(
    site: WindSite, z: np.ndarray, n_freq: int, dw: float, t: np.ndarray, seed: int
) -> np.ndarray:
    """f_j(t) = 2 Σ_m Σ_l |H_jm(w_ml)| sqrt(dw) cos(w_ml t − θ_jm + Φ_ml), evaluated term by term."""
    n = z.size
    phases = np.random.default_rng(seed).uniform(0.0, 2 * np.pi, size=(n, n_freq))
    out = np.zeros((t.size, n))
    for m in range(n):
        w_ml = dw * np.arange(n_freq) + (m + 1) * dw / n
        h = np.linalg.cholesky(wind_cross_spectral_matrix(site, z, w_ml))
        arg = np.cos(np.outer(t, w_ml) + phases[m])  # θ = 0 or π is carried by the sign of H
        for j in range(m, n):
            out[:, j] += arg @ (2.0 * h[:, j, m] * math.sqrt(dw))
    return out


def main() -> None:
    site = WindSite()
    z = 5.49 + 3.96 * np.arange(20)  # 20-story floor elevations [m]
    duration, dt = 3600.0, 0.1
    simulate_wind_field(site, z, duration=10.0, dt=dt, seed=0)  # warm-up
    runs = []
    for k in range(3):
        t0 = time.perf_counter()
        field = simulate_wind_field(site, z, duration=duration, dt=dt, seed=k)
        runs.append(time.perf_counter() - t0)
    fft_time = min(runs)
    n_freq = field.n_frequencies
    dw = field.cutoff_frequency / n_freq
    window = 30.0
    t = dt * np.arange(round(window / dt) + 1)
    t0 = time.perf_counter()
    ref = direct_double_sum(site, z, n_freq, dw, t, seed=0)
    direct_time = (time.perf_counter() - t0) * (duration / window)
    check = simulate_wind_field(site, z, duration=duration, dt=dt, seed=0).fluctuation[: t.size]
    err = float(np.max(np.abs(check - ref)) / np.max(np.abs(ref)))
    shape = field.fluctuation.shape
    print(f"wind field: {z.size} floors, {duration:.0f} s at dt = {dt} s, N = {n_freq}, shape {shape}")
    print(f"  FFT (Deodatis 1996, vfcc): {fft_time:.3f} s (best of 3; goal < 2 s)")
    print(f"  direct double sum ({window:.0f} s window scaled to {duration:.0f} s): {direct_time:.1f} s")
    print(f"  speed-up vs reference: {direct_time / fft_time:.0f}x")
    print(f"  max |FFT - direct| / max |direct| over the window: {err:.1e}")


if __name__ == "__main__":
    main()
