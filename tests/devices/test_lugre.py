"""LuGre friction: compiled kernel vs numpy twin, steady sliding, loop area, pre-sliding, passivity."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from vfcc.devices import _kernels as K
from vfcc.devices.coulomb import coulomb_force
from vfcc.devices.lugre import (
    LuGreParameters,
    actuator_update,
    lugre_force,
    lugre_response,
    lugre_step_dissipation,
    lugre_update,
    stribeck_curve,
)
from vfcc.errors import InvalidInputError

F_CP = 27.2e3  # paper Table 2, 9-story [N]
M_B = 43.3e3  # paper Table 2 (I-1) [kg]


def params(**kw: object) -> LuGreParameters:
    return LuGreParameters.from_capacity(capacity=F_CP, mass=M_B, **kw)  # type: ignore[arg-type]


def test_kernel_matches_numpy_twin() -> None:
    rng = np.random.default_rng(1)
    for p in (params(), params(damping_decay_velocity=None, level_scaling=False, sigma2=100.0)):
        row = p.as_row()
        for _ in range(300):
            z = rng.normal(scale=1.5e-3)
            v = rng.normal(scale=0.05) * rng.choice([1e-3, 1.0, 20.0])
            level = rng.uniform(-1.2, 1.2) * F_CP
            dt = rng.choice([1e-4, 2e-3, 5e-3])
            f_k, z_k = K.lugre_step(z, v, level, row, dt)
            f_n, _ = lugre_force(z, v, level, p)
            z_n = lugre_update(z, v, level, p, dt=dt)
            assert f_k == pytest.approx(float(f_n), rel=1e-12, abs=1e-9)
            assert z_k == pytest.approx(float(z_n), rel=1e-12, abs=1e-15)


def test_response_kernel_matches_numpy_twin() -> None:
    p = params()
    dt = 1e-3
    t = np.arange(3000) * dt
    v = 0.04 * np.cos(2 * np.pi * 1.0 * t)
    level = F_CP * (0.5 + 0.5 * np.sin(3 * t))
    f_n, z_n = lugre_response(velocity=v, dt=dt, level=level, parameters=p)
    f_k, z_k = K.lugre_response_kernel(v, level, dt, p.as_row(), 0.0)
    np.testing.assert_allclose(f_k, f_n, rtol=1e-11, atol=1e-8)
    np.testing.assert_allclose(z_k, z_n, rtol=1e-11, atol=1e-14)


@pytest.mark.parametrize("level_ratio", [0.1, 0.5, 1.0])
def test_steady_sliding_equals_coulomb_level(level_ratio: float) -> None:
    p = params()
    level = level_ratio * F_CP
    v = 0.08  # >> v_s = 5 mm/s
    f, _ = lugre_response(velocity=np.full(2000, v), dt=1e-3, level=level, parameters=p)
    assert f[-1] == pytest.approx(float(coulomb_force(v, level=level)), rel=1e-9)
    f_neg, _ = lugre_response(velocity=np.full(2000, -v), dt=1e-3, level=level, parameters=p)
    assert f_neg[-1] == pytest.approx(-level, rel=1e-9)


def test_steady_sliding_follows_stribeck_curve() -> None:
    p = params(static_ratio=1.5)
    for v in (0.5 * p.stribeck_velocity, p.stribeck_velocity, 2 * p.stribeck_velocity):
        f, _ = lugre_response(velocity=np.full(20000, v), dt=1e-3, level=F_CP, parameters=p)
        expected = F_CP * (1 + 0.5 * math.exp(-((v / p.stribeck_velocity) ** 2)))  # closed form g(v)
        assert f[-1] == pytest.approx(expected, rel=1e-8)
        assert float(stribeck_curve(v, F_CP, p)) == pytest.approx(expected, rel=1e-14)


def _loop_area_closed_form(f_c: float, sigma0: float, amplitude: float) -> float:
    """Exact loop area of LuGre with σ1 = σ2 = 0, F_s = F_c under a periodic ±x̂ motion.

    Along a half cycle F = F_c + (F0 − F_c) exp(−σ0 s/F_c), s = distance since reversal; symmetry gives
    F0 = −F_c tanh(S/2), S = 2 σ0 x̂ / F_c; area = 4 F_c x̂ − 2 (F_c²/σ0)(1 + tanh(S/2))(1 − e^{−S}).
    """
    s = 2 * sigma0 * amplitude / f_c
    return 4 * f_c * amplitude - 2 * f_c**2 / sigma0 * (1 + math.tanh(s / 2)) * (1 - math.exp(-s))


def test_loop_area_approaches_coulomb_as_sigma0_grows() -> None:
    amplitude, freq, dt = 0.013, 0.5, 2e-4
    t = np.arange(int(3 / freq / dt) + 1) * dt
    x = amplitude * np.sin(2 * np.pi * freq * t)
    v = np.diff(x) / dt
    errors = []
    for d in (2e-3, 2e-4, 2e-5):
        p = LuGreParameters(capacity=F_CP, sigma0=F_CP / d, sigma1=0.0, static_ratio=1.0)
        z = 0.0
        work = []
        for k in range(v.size):  # exact work per step with v held
            w, _ = lugre_step_dissipation(z, v[k], F_CP, p, dt=dt)
            work.append(float(w))
            z = float(lugre_update(z, v[k], F_CP, p, dt=dt))
        per = round(1 / freq / dt)
        area = sum(work[-per:])  # last full cycle (periodic)
        assert area == pytest.approx(_loop_area_closed_form(F_CP, p.sigma0, amplitude), rel=2e-3)
        errors.append(abs(area - 4 * F_CP * amplitude) / (4 * F_CP * amplitude))
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 3e-3


@pytest.mark.parametrize(("level_ratio", "scaling"), [(1.0, True), (0.5, True), (0.5, False)])
def test_presliding_stiffness_is_sigma0(level_ratio: float, scaling: bool) -> None:
    p = params(level_scaling=scaling)
    dt = 1e-3
    x_final = 1e-3 * 1e-3  # 1 µm << 1 mm pre-sliding displacement
    n = 1000
    v = np.full(n, x_final / (n * dt))  # 1 µm/s: σ1 ż is negligible
    level = level_ratio * F_CP
    _, z = lugre_response(velocity=v, dt=dt, level=level, parameters=p)
    force_end, _ = lugre_force(z[-1], 0.0, level, p)
    expected = p.sigma0 * (level_ratio if scaling else 1.0)
    assert float(force_end) / x_final == pytest.approx(expected, rel=2e-3)


motion = st.lists(
    st.tuples(
        st.floats(-3.0, 3.0),  # velocity [m/s]
        st.floats(0.0, 1.3),  # level / F_cp
        st.sampled_from([1e-4, 5e-4, 2e-3, 5e-3]),
    ),
    min_size=1,
    max_size=60,
)


@settings(max_examples=150, deadline=None)
@given(steps=motion, z0=st.floats(-1.0, 1.0), decay=st.booleans())
def test_friction_never_injects_energy(steps: list[tuple[float, float, float]], z0: float, decay: bool) -> None:
    """Per step, work done on the device minus the change of bristle energy is ≥ 0 (power ≤ 0)."""
    p = params() if decay else params(bristle_damping_ratio=0.0)
    z = z0 * p.capacity / p.sigma0
    for v, lr, dt in steps:
        work, dissipated = lugre_step_dissipation(z, v, lr * F_CP, p, dt=dt)
        assert float(dissipated) >= -1e-9 * (abs(float(work)) + 1.0)
        z = float(lugre_update(z, v, lr * F_CP, p, dt=dt))


def test_actuator_lag_first_order_closed_form() -> None:
    p = params(actuator_time_constant=0.02)
    dt = 1e-3
    level = p.min_level
    for k in range(1, 101):
        level = float(actuator_update(level, F_CP, p, dt=dt))
        expected = F_CP + (p.min_level - F_CP) * math.exp(-k * dt / 0.02)
        assert level == pytest.approx(expected, rel=1e-12)


def test_level_kept_above_minimum() -> None:
    p = params()
    f, zdot = lugre_force(0.0, 0.1, 0.0, p)
    assert float(f) == pytest.approx(0.0, abs=1e-6)  # z = 0 and σ1(v) has decayed at v = 0.1 m/s
    assert np.isfinite(zdot)
    z = lugre_update(0.0, 0.1, 0.0, p, dt=1.0)
    assert float(z) == pytest.approx(p.min_level / (p.sigma0 * p.min_level / p.capacity), rel=1e-12)


def test_from_capacity_rules() -> None:
    p = params()
    assert p.sigma0 == pytest.approx(F_CP / 1e-3)
    assert p.sigma1 == pytest.approx(2 * 0.1 * math.sqrt(F_CP / 1e-3 * M_B))


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"capacity": -1.0}, "capacity"),
        ({"sigma0": 0.0}, "sigma0"),
        ({"static_ratio": 0.9}, "static_ratio"),
        ({"stribeck_velocity": -1e-3}, "stribeck_velocity"),
        ({"min_level_ratio": 1.5}, "min_level_ratio"),
        ({"actuator_time_constant": -0.1}, "actuator_time_constant"),
    ],
)
def test_invalid_parameters_raise(kwargs: dict[str, float], field: str) -> None:
    base = {"capacity": F_CP, "sigma0": 2.7e7, "sigma1": 1e5}
    base.update(kwargs)
    with pytest.raises(InvalidInputError, match=field) as info:
        LuGreParameters(**base)  # type: ignore[arg-type]
    assert info.value.field == field


def test_static_below_kinetic_message() -> None:
    with pytest.raises(InvalidInputError, match="F_s must not be below the kinetic level F_c"):
        LuGreParameters(capacity=F_CP, sigma0=2.7e7, sigma1=1e5, static_ratio=0.8)


def test_negative_capacity_message() -> None:
    with pytest.raises(InvalidInputError, match=r"capacity = -5\.0 is invalid; valid: > 0 N"):
        LuGreParameters.from_capacity(capacity=-5.0, mass=M_B)


def test_kernel_column_indices_match_parameter_tables() -> None:
    from vfcc.devices import bumper, lugre

    assert (K._CAP, K._S0, K._S1, K._S2, K._RATIO, K._VS, K._VD, K._MIN, K._TAU, K._SCALE) == (
        lugre.P_CAPACITY, lugre.P_SIGMA0, lugre.P_SIGMA1, lugre.P_SIGMA2, lugre.P_STATIC_RATIO,
        lugre.P_STRIBECK, lugre.P_DECAY, lugre.P_MIN_LEVEL, lugre.P_TAU, lugre.P_SCALING,
    )  # fmt: skip
    assert (K._GAP, K._KR, K._EXP, K._XU, K._KRY, K._CR0, K._DAMPED, K._POS, K._NEG) == (
        bumper.B_GAP, bumper.B_STIFFNESS, bumper.B_EXPONENT, bumper.B_ULTIMATE, bumper.B_POST_YIELD,
        bumper.B_RESTITUTION, bumper.B_DAMPED, bumper.B_POSITIVE, bumper.B_NEGATIVE,
    )  # fmt: skip
