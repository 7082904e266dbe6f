"""Rubber bumper (eqs. 1–3): force law, contact, impact energy loss against the closed form."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.integrate
from hypothesis import given, settings
from hypothesis import strategies as st

from vfcc.devices import _kernels as K
from vfcc.devices.bumper import (
    BumperParameters,
    effective_restitution,
    impact_damping,
    indentation,
    rubber_force,
)
from vfcc.errors import InvalidInputError

K_R = 4114e6  # paper Table 2, 9-story [N/m^2.65]


def bumper(**kw: object) -> BumperParameters:
    base: dict[str, object] = {"gap": 0.3, "thickness": 0.15, "stiffness": K_R}
    base.update(kw)
    return BumperParameters(**base)  # type: ignore[arg-type]


def test_loading_law_values() -> None:
    b = bumper()
    x = np.array([0.001, 0.01, 0.065, 0.12])
    f = rubber_force(x, np.ones_like(x), 1.0, b)
    # hand values of k_r x^2.65
    expected = K_R * np.array([1e-3**2.65, 1e-2**2.65, 0.065**2.65, 0.12**2.65])
    np.testing.assert_allclose(f, expected, rtol=1e-13)
    assert f[1] == pytest.approx(4114e6 * 10 ** (-5.3), rel=1e-12)


def test_post_yield_branch_is_linear_and_continuous() -> None:
    b = bumper()
    x_u = 0.8 * 0.15
    assert b.ultimate_indentation == pytest.approx(x_u)
    k_ry = 10 * 2.65 * K_R * x_u**1.65
    assert b.yield_stiffness == pytest.approx(k_ry, rel=1e-12)
    f = rubber_force(np.array([x_u, x_u + 0.01, x_u + 0.02]), np.ones(3), 1.0, b)
    assert f[0] == pytest.approx(K_R * x_u**2.65, rel=1e-12)
    assert f[1] - f[0] == pytest.approx(0.01 * k_ry, rel=1e-9)
    assert f[2] - f[1] == pytest.approx(0.01 * k_ry, rel=1e-9)


def test_unloading_below_loading_and_never_negative() -> None:
    b = bumper(restitution=0.5)
    x = np.linspace(0.001, 0.1, 50)
    load = rubber_force(x, np.full_like(x, 1.0), 2.0, b)
    unload = rubber_force(x, np.full_like(x, -1.0), 2.0, b)
    c_r = 3 * (1 - 0.25) / (2 * 0.5 * 2.0)  # eq. 2 by hand
    np.testing.assert_allclose(unload, load * max(1 - c_r, 0.0), rtol=1e-13)
    very_fast = rubber_force(x, np.full_like(x, -100.0), 2.0, b)
    assert np.all(very_fast == 0.0)
    assert float(impact_damping(2.0, 0.5)) == pytest.approx(c_r)


def test_no_force_before_contact_and_sides() -> None:
    b = bumper()
    x = np.array([-0.3, -0.1, 0.0, 0.2, 0.3])
    x_r, _, side = indentation(x, np.ones_like(x), b)
    assert np.all(x_r == 0.0) and np.all(side == 0.0)
    assert np.all(rubber_force(x_r, np.ones_like(x), 1.0, b) == 0.0)
    for xi in x:
        f, xr, v_imp = K.bumper_step(float(xi), 1.0, 0.0, b.as_row())
        assert f == 0.0 and xr == 0.0 and v_imp == 0.0
    x_r, xd, side = indentation(np.array([0.31, -0.31]), np.array([1.0, -1.0]), b)
    np.testing.assert_allclose(x_r, [0.01, 0.01])
    np.testing.assert_allclose(xd, [1.0, 1.0])  # both are closing
    np.testing.assert_allclose(side, [1.0, -1.0])
    only_pos = bumper(sides="positive")
    x_r, _, side = indentation(np.array([0.31, -0.31]), np.zeros(2), only_pos)
    np.testing.assert_allclose(x_r, [0.01, 0.0])


def test_kernel_matches_numpy_twin() -> None:
    rng = np.random.default_rng(3)
    for b in (bumper(), bumper(unloading="elastic", sides="negative"), bumper(restitution=0.9)):
        row = b.as_row()
        for _ in range(400):
            x = rng.uniform(-0.45, 0.45)
            v = rng.normal(scale=2.0)
            v_imp = rng.uniform(0.1, 5.0)
            f_k, xr_k, v_imp_k = K.bumper_step(x, v, v_imp, row)
            x_r, xd, side = indentation(x, v, b)
            f_n = float(side) * float(rubber_force(x_r, xd, v_imp, b))
            assert f_k == pytest.approx(f_n, rel=1e-12, abs=1e-9)
            assert xr_k == pytest.approx(float(x_r), abs=1e-15)
            assert v_imp_k == (v_imp if side != 0 else 0.0)


def _impact(b: BumperParameters, mass: float, v0: float) -> float:
    """Exit speed of a free mass hitting the bumper at v0 (integrated with scipy, eq. 1 with eq. 2)."""

    def rhs(_t: float, y: np.ndarray) -> list[float]:
        f = float(rubber_force(y[0], y[1], v0, b))
        return [y[1], -f / mass]

    def leave(_t: float, y: np.ndarray) -> float:
        return y[0]

    leave.terminal = True  # type: ignore[attr-defined]
    leave.direction = -1  # type: ignore[attr-defined]
    sol = scipy.integrate.solve_ivp(rhs, (0.0, 10.0), [1e-14, v0], events=leave, rtol=1e-11, atol=1e-13, max_step=1e-4)
    assert sol.status == 1
    return -float(sol.y_events[0][0][1])


@pytest.mark.parametrize(("c_r0", "mass", "v0"), [(0.6, 43.3e3, 3.0), (0.5, 1e3, 0.8), (0.8, 43.3e3, 4.0)])
def test_energy_lost_per_impact_matches_closed_form(c_r0: float, mass: float, v0: float) -> None:
    b = bumper(restitution=c_r0)
    v_out = _impact(b, mass, v0)
    e = effective_restitution(c_r0)
    assert v_out / v0 == pytest.approx(e, rel=1e-4)
    lost = 0.5 * mass * (v0**2 - v_out**2)
    assert lost == pytest.approx((1 - e**2) * 0.5 * mass * v0**2, rel=1e-4)
    assert abs(e - c_r0) < 0.1  # eq. 2 is "consistent with" c_r0, not equal (unloading-only damping)


def test_elastic_unloading_returns_all_energy() -> None:
    b = bumper(unloading="elastic")
    assert _impact(b, 43.3e3, 3.0) / 3.0 == pytest.approx(1.0, rel=1e-6)


def test_from_material_eq3() -> None:
    b = BumperParameters.from_material(gap=0.3, thickness=0.15, area=0.04, material_stiffness=40e6, rate_factor=1.2)
    assert b.stiffness == pytest.approx(1.2 * 40e6 * 0.04 * 0.15**-2.65, rel=1e-13)


def test_from_spacing() -> None:
    b = BumperParameters.from_spacing(spacing=0.45, gap=0.3, stiffness=K_R)
    assert b.thickness == pytest.approx(0.15)
    assert b.spacing == pytest.approx(0.45)


def test_gap_larger_than_spacing_raises() -> None:
    with pytest.raises(InvalidInputError, match=r"gap = 0\.5 is invalid; valid: < spacing l_c = 0\.45 m"):
        BumperParameters.from_spacing(spacing=0.45, gap=0.5, stiffness=K_R)
    with pytest.raises(InvalidInputError, match="gap"):
        BumperParameters.from_spacing(spacing=0.45, gap=0.45, stiffness=K_R)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"stiffness": -1.0}, "stiffness"),
        ({"gap": 0.0}, "gap"),
        ({"restitution": 1.2}, "restitution"),
        ({"restitution": 0.0}, "restitution"),
        ({"unloading": "viscous"}, "unloading"),
        ({"sides": "left"}, "sides"),
    ],
)
def test_invalid_bumper_parameters(kwargs: dict[str, object], field: str) -> None:
    with pytest.raises(InvalidInputError, match=field):
        bumper(**kwargs)


@settings(max_examples=100, deadline=None)
@given(
    steps=st.lists(st.floats(-0.01, 0.01), min_size=1, max_size=80),
    c_r0=st.floats(0.2, 0.95),
    v_imp=st.floats(0.05, 8.0),
    speed=st.floats(0.01, 10.0),
)
def test_bumper_never_injects_energy(steps: list[float], c_r0: float, v_imp: float, speed: float) -> None:
    """Along any indentation path, (F − k_r x^2.65) dx ≥ 0 step by step: loading (post-yield included) is at
    or above the elastic curve, unloading at or below it, so a closed cycle dissipates ∮F dx ≥ 0."""
    b = bumper(restitution=c_r0)
    x = 0.001
    for dx in steps:
        x_new = min(max(x + dx, 0.0), 0.9 * b.thickness)
        step = x_new - x
        mid = 0.5 * (x + x_new)
        f = float(rubber_force(mid, np.sign(step) * speed, v_imp, b))
        elastic = K_R * mid**2.65
        assert (f - elastic) * step >= -1e-9 * abs(elastic * step)
        x = x_new
