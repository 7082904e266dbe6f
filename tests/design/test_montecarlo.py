"""Response factors against Monte Carlo simulation of the linear reduced model.

The check model is the first structural mode plus one lumped cladding per story assembled from
Lagrange's equations (as in test_transfer), discretised exactly (matrix exponential, zero-order hold at
a step far below the periods) and driven by 50 synthetic records: stationary Gaussian ground
accelerations drawn from the spectrum-compatible PSD (random phases), and wind fields from the hazards
module's Deodatis simulation with linearised drag loads. The mean of the 50 simulated peaks must lie
within 15 % of the analytical prediction.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import expm

from vfcc.design.response import ReducedModel, seismic_response, wind_response
from vfcc.hazards.seismic import PAPER_DESIGN_SPECTRUM, spectrum_compatible_psd
from vfcc.hazards.wind import (
    WindSite,
    mean_wind_loads,
    mean_wind_speed,
    simulate_wind_field,
    wind_load_cross_spectrum,
)

N_RECORDS = 50
F, XI_C = 1.29, 0.33


def _matrices(model: ReducedModel, f: float, xi_c: float):
    n, a = model.n, model.alpha
    m_ce, m_se, k_se = model.m_ce, model.m_se, model.k_se
    w_s = np.sqrt(k_se / m_se)
    k_ce = model.mu * f**2 * k_se
    c_ce = 2 * xi_c * m_ce * f * w_s
    c_se = 2 * model.xi_s * m_se * w_s
    M = np.zeros((n + 1, n + 1))
    M[0, 0] = m_se + m_ce * a @ a
    M[0, 1:] = M[1:, 0] = m_ce * a
    M[1:, 1:] = m_ce * np.eye(n)
    K = np.diag(np.r_[k_se, np.full(n, k_ce)])
    C = np.diag(np.r_[c_se, np.full(n, c_ce)])
    return M, C, K


def _simulate(M, C, K, B_in, u, dt, x0=None):
    """x' = A x + B u, exact ZOH; returns displacements (nt, rec, ndof) and accelerations."""
    nd = M.shape[0]
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((nd, nd)), np.eye(nd)], [-Minv @ K, -Minv @ C]])
    B = np.vstack([np.zeros((nd, B_in.shape[1])), Minv @ B_in])
    big = np.zeros((2 * nd + B.shape[1],) * 2)
    big[: 2 * nd, : 2 * nd] = A * dt
    big[: 2 * nd, 2 * nd :] = B * dt
    E = expm(big)
    Ad, Bd = E[: 2 * nd, : 2 * nd], E[: 2 * nd, 2 * nd :]
    nt, nrec, _ = u.shape
    x = np.zeros((nrec, 2 * nd)) if x0 is None else np.tile(x0, (nrec, 1))
    disp = np.empty((nt, nrec, nd))
    acc = np.empty((nt, nrec, nd))
    for k in range(nt):
        disp[k] = x[:, :nd]
        acc[k] = x @ A[nd:].T + u[k] @ B[nd:].T
        x = x @ Ad.T + u[k] @ Bd.T
    return disp, acc


@pytest.fixture(scope="module")
def model() -> ReducedModel:
    return ReducedModel.from_preset("sac9")


def test_seismic_peaks_against_monte_carlo(model: ReducedModel) -> None:
    omega, psd = spectrum_compatible_psd(PAPER_DESIGN_SPECTRUM)
    pred = seismic_response(model, f=F, xi_c=XI_C, omega=omega, psd=psd, duration=20.0, p=0.5)
    # stationary Gaussian records: a(t) = sum sqrt(2 G dw) cos(w t + phi), by FFT (period 2pi/dw)
    dw = omega[1] - omega[0]
    m_pts = 2**14
    dt = 2 * np.pi / (m_pts * dw)
    k = np.rint(omega / dw).astype(int)
    rng = np.random.default_rng(20240613)
    spec = np.zeros((N_RECORDS, m_pts // 2 + 1), dtype=complex)
    phases = rng.uniform(0, 2 * np.pi, (N_RECORDS, k.size))
    spec[:, k] = np.sqrt(2 * psd * dw) * np.exp(1j * phases)
    ag = np.fft.irfft(spec, n=m_pts, axis=1) * (m_pts / 2)  # sum of cosines, (rec, nt)
    t_warm, t_win = 60.0, 20.0
    nt = int((t_warm + t_win) / dt)
    M, C, K = _matrices(model, F, XI_C)
    load = -np.r_[model.gamma_m * model.m_se + model.m_ce * model.alpha.sum(), np.full(model.n, model.m_ce)]
    disp, _ = _simulate(M, C, K, load[:, None], ag[:, :nt].T[:, :, None], dt)
    win = slice(int(t_warm / dt), nt)
    roof_peaks = np.abs(disp[win, :, 0]).max(axis=0)
    clad_peaks = np.abs(disp[win, :, 1:]).max(axis=0)  # (rec, n)
    assert roof_peaks.mean() == pytest.approx(pred.roof.peak, rel=0.15)
    top = model.n - 1
    assert clad_peaks[:, top].mean() == pytest.approx(pred.cladding[top].peak, rel=0.15)
    assert clad_peaks.max(axis=1).mean() == pytest.approx(pred.cladding_max, rel=0.15)
    # the r.m.s. (no peak factor involved) agrees much better
    sigma_sim = disp[win, :, 0].std()
    assert sigma_sim == pytest.approx(pred.roof.rms, rel=0.05)


def test_wind_peaks_against_monte_carlo(model: ReducedModel) -> None:
    site = WindSite()
    cd = 1.4
    z, areas = model.floor_elevations, model.panel_areas
    cutoff = 2 * np.pi * 2.0  # [rad/s] the simulated band; the prediction integrates the same band
    omega = np.linspace(1e-3, cutoff, 6000)
    s_p = wind_load_cross_spectrum(site, z, areas, cd, omega)
    p_mean = mean_wind_loads(site, z, areas, cd)
    window = 600.0
    pred = wind_response(model, f=F, xi_c=XI_C, omega=omega, mean_loads=p_mean, load_cross_spectrum=s_p,
                         duration=window)  # fmt: skip
    dt, t_warm = 0.1, 100.0
    seeds = np.random.SeedSequence(7).spawn(N_RECORDS)
    k_lin = site.air_density * cd * areas * mean_wind_speed(site, z)  # p_i = rho C_d A_i V_i v_i
    loads = []
    for seed in seeds:
        wf = simulate_wind_field(site, z, duration=t_warm + window, dt=dt, seed=seed, cutoff_frequency=cutoff)
        loads.append(wf.fluctuation * k_lin)
    p = np.stack(loads, axis=1)  # (nt, rec, n)
    n = model.n
    B = np.vstack([model.alpha[None, :], np.eye(n)])  # generalised forces [alpha . p; p]
    M, C, K = _matrices(model, F, XI_C)
    x_static = np.linalg.solve(K, B @ p_mean)
    x0 = np.r_[x_static, np.zeros(n + 1)]
    u = p + p_mean  # mean + fluctuating loads
    disp, acc = _simulate(M, C, K, B, u, dt, x0=x0)
    win = slice(int(t_warm / dt), disp.shape[0])
    roof = disp[win, :, 0].max(axis=0)
    accel = acc[win, :, 0].max(axis=0)
    clad = disp[win, :, 1:].max(axis=0)
    assert roof.mean() == pytest.approx(pred.roof.peak, rel=0.15)
    assert accel.mean() == pytest.approx(pred.accel.peak, rel=0.15)
    assert clad.max(axis=1).mean() == pytest.approx(pred.cladding_max, rel=0.15)
    # fluctuation r.m.s. of the roof (no peak factor)
    assert disp[win, :, 0].std() == pytest.approx(pred.roof.rms, rel=0.05)
