"""Transfer functions (eqs. 21–26) against an independently assembled multi-DOF model.

The check model is written from Lagrange's equations, not from eqs. 8–9: the generalised coordinates
are the structural modal coordinate q_s (roof-normalised first mode) and the cladding displacements
q_c,i relative to their floors; the absolute cladding displacement is u_g + alpha_i q_s + q_c,i, so

    M = [[m_se + m_ce Gamma2, m_ce alpha^T], [m_ce alpha, m_ce I]],  K = diag(k_se, k_ce I),
    C = diag(c_se, c_ce I),  wind force = [alpha . p; p],
    ground force = -[Gamma_m m_se + m_ce Gamma1; m_ce 1] a_g.

The frequency response is solved with numpy.linalg.solve at each frequency.
"""

from __future__ import annotations

import numpy as np
import pytest

from vfcc.design.transfer import (
    TransferParameters,
    h_aw,
    h_cs,
    h_cw,
    h_ss,
    h_sw,
    modal_factors,
    wind_cladding_gains,
)
from vfcc.errors import InvalidInputError


def _system(n: int, rng: np.random.Generator, f: float, xi_c: float, xi_s: float):
    phi = np.sort(rng.uniform(0.1, 1.0, n))
    phi[-1] = 1.0
    masses = rng.uniform(0.8e6, 1.2e6, n)
    alpha, g1, g2, gm, m_se = modal_factors(phi=phi, floor_masses=masses)
    k_se = 3.0e7
    w_s = np.sqrt(k_se / m_se)
    m_ce = 0.015 * m_se
    mu = m_ce / m_se
    k_ce = mu * f**2 * k_se  # eq. 28
    w_c = np.sqrt(k_ce / m_ce)
    c_se = 2 * xi_s * m_se * w_s
    c_ce = 2 * xi_c * m_ce * w_c
    M = np.zeros((n + 1, n + 1))
    M[0, 0] = m_se + m_ce * alpha @ alpha
    M[0, 1:] = m_ce * alpha
    M[1:, 0] = m_ce * alpha
    M[1:, 1:] = m_ce * np.eye(n)
    K = np.diag(np.r_[k_se, np.full(n, k_ce)])
    C = np.diag(np.r_[c_se, np.full(n, c_ce)])
    params = TransferParameters(mu=mu, f=f, xi_c=xi_c, xi_s=xi_s, gamma1=g1, gamma2=g2, gamma_m=gm)
    return params, alpha, m_se, k_se, w_s, m_ce, M, K, C


@pytest.mark.parametrize(("n", "f", "xi_c", "xi_s"), [(1, 1.0, 0.1, 0.02), (9, 1.29, 0.33, 0.02), (20, 1.94, 0.8, 0.0)])
def test_transfer_functions_match_assembled_model(n: int, f: float, xi_c: float, xi_s: float) -> None:
    rng = np.random.default_rng(n)
    params, alpha, m_se, k_se, w_s, m_ce, M, K, C = _system(n, rng, f, xi_c, xi_s)
    lam = np.linspace(0.0, 4.0, 81)
    p = rng.uniform(0.5, 1.5, n)  # harmonic wind-load amplitudes [N]
    p_e = alpha @ p
    wind_force = np.r_[alpha @ p, p]
    ground_force = -np.r_[params.gamma_m * m_se + m_ce * alpha.sum(), np.full(n, m_ce)]
    hs_num, hc_num, hss_num, hcs_num = [], [], [], []
    for om in lam * w_s:
        Z = K + 1j * om * C - om**2 * M
        xw = np.linalg.solve(Z, wind_force)
        xg = np.linalg.solve(Z, ground_force)
        hs_num.append(xw[0] / (p_e / k_se))
        hc_num.append(xw[1:] / (p_e / k_se))
        hss_num.append(xg[0] / (m_se / k_se))
        hcs_num.append(xg[1:] / (m_se / k_se))
    np.testing.assert_allclose(h_sw(params, lam), hs_num, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(h_cw(params, lam, alpha=alpha, load_ratio=p / p_e), hc_num, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(h_ss(params, lam), hss_num, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(h_cs(params, lam, alpha=alpha), hcs_num, rtol=1e-10, atol=1e-12)
    # eq. 26: acceleration a = -Omega^2 q normalised by p_e/m_se
    acc = -((lam * w_s) ** 2) * np.array(hs_num) * (p_e / k_se) / (p_e / m_se)
    np.testing.assert_allclose(h_aw(params, lam), acc, rtol=1e-10, atol=1e-12)
    # matrix gains reproduce eq. 22 for the same load pattern
    gains = wind_cladding_gains(params, lam, alpha=alpha)
    np.testing.assert_allclose(gains @ (p / p_e), hc_num, rtol=1e-10, atol=1e-12)


def test_static_limits() -> None:
    params = TransferParameters(mu=0.0144, f=1.29, xi_c=0.33, xi_s=0.02, gamma1=5.3275, gamma2=3.9652, gamma_m=1.2914)
    alpha = np.linspace(0.1, 1.0, 9)
    assert h_sw(params, 0.0) == pytest.approx(1.0, rel=1e-14)
    assert h_ss(params, 0.0).real == pytest.approx(-(0.0144 * 5.3275 + 1.2914), rel=1e-14)
    np.testing.assert_allclose(h_cs(params, 0.0, alpha=alpha), -1 / 1.29**2, rtol=1e-14)
    assert h_aw(params, 0.0) == 0.0


def test_vectorised_shapes() -> None:
    params = TransferParameters(mu=0.01, f=1.0, xi_c=0.1, xi_s=0.02, gamma1=5.0, gamma2=4.0, gamma_m=1.3)
    lam = np.linspace(0, 3, 12).reshape(3, 4)
    assert h_sw(params, lam).shape == (3, 4)
    assert h_cs(params, lam, alpha=np.ones(5)).shape == (3, 4, 5)
    assert wind_cladding_gains(params, lam, alpha=np.ones(5)).shape == (3, 4, 5, 5)


@pytest.mark.parametrize(
    ("kwargs", "field", "fragment"),
    [
        ({"f": 0.0}, "f", "> 0"),
        ({"f": -1.0}, "f", "> 0"),
        ({"xi_c": -0.1}, "xi_c", "[0.0, 10.0]"),
        ({"xi_s": 1.0}, "xi_s", "[0.0, 1.0)"),
        ({"mu": -0.01}, "mu", "> 0"),
        ({"gamma_m": float("nan")}, "gamma_m", "finite"),
    ],
)
def test_bad_parameters_raise_typed_errors(kwargs: dict[str, float], field: str, fragment: str) -> None:
    base = {"mu": 0.01, "f": 1.0, "xi_c": 0.1, "xi_s": 0.02, "gamma1": 5.0, "gamma2": 4.0, "gamma_m": 1.3}
    base.update(kwargs)
    with pytest.raises(InvalidInputError) as info:
        TransferParameters(**base)
    assert info.value.field == field
    assert fragment in str(info.value)


def test_negative_frequency_ratio_and_bad_alpha() -> None:
    params = TransferParameters(mu=0.01, f=1.0, xi_c=0.1, xi_s=0.02, gamma1=5.0, gamma2=4.0, gamma_m=1.3)
    with pytest.raises(InvalidInputError, match="lam"):
        h_sw(params, [-1.0, 1.0])
    with pytest.raises(InvalidInputError, match="load_ratio"):
        h_cw(params, 1.0, alpha=np.ones(3), load_ratio=np.ones(2))
    with pytest.raises(InvalidInputError, match=r"floor_masses\[1\]"):
        modal_factors(phi=[0.5, 1.0], floor_masses=[1.0, -2.0])
