"""Blast closed forms (sign-corrected eqs. 11–17) against direct integration of eq. 5."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from vfcc.design.blast import blast_node_response, rubber_equivalent_stiffness
from vfcc.errors import InvalidInputError

PAPER9 = {"mass": 43.25e3, "stiffness": 411.4e3, "friction": 27.2e3, "peak_force": 98.6e3 * 45.75 * 5.49 / 2,
          "duration": 0.015, "gap": 0.30, "k_r": 4114e6, "l_r": 0.15}  # fmt: skip


def _integrate(*, mass, stiffness, friction, peak_force, duration, gap, k_r, l_r, damping=0.0):
    """Eq. 5 integrated with solve_ivp: (5a)/(5b) until x = gap or ẋ = 0, then (5c) until ẋ = 0."""
    k_eq = k_r * (l_r / 2) ** 1.65 * 2 / 3.65  # eqs. 6–7 written out independently

    def load(t):
        return peak_force * (1 - t / duration) if t < duration else 0.0

    def rhs(t, y, k_extra):
        x, v = y
        fric = friction * np.sign(v)  # Coulomb, opposing motion (eq. 5)
        rub = k_extra * (x - gap) if k_extra else 0.0
        return [v, (load(t) - damping * v - stiffness * x - fric - rub) / mass]

    opts = {"rtol": 1e-11, "atol": 1e-13, "method": "DOP853", "max_step": duration / 20}

    def hit(t, y, _k):
        return y[0] - gap

    hit.terminal, hit.direction = True, 1

    def stop(t, y, _k):
        return y[1]

    stop.terminal, stop.direction = True, -1
    # start with a tiny positive velocity so that sgn(v) = +1 from t = 0 (the load exceeds F_c0)
    y0 = [0.0, 1e-12]
    s1 = solve_ivp(rhs, (0, duration), y0, args=(0.0,), events=(hit, stop), **opts)
    if s1.status == 0:
        s2 = solve_ivp(rhs, (duration, 10.0), s1.y[:, -1], args=(0.0,), events=(hit, stop), **opts)
    else:
        s2 = s1
    no_bumper = solve_ivp(
        rhs, (duration, 10.0), solve_ivp(rhs, (0, duration), y0, args=(0.0,), **opts).y[:, -1],
        args=(0.0,), events=(stop,), **opts,
    )  # fmt: skip
    x_c_max = float(no_bumper.y[0, -1])
    if len(s2.t_events[0]):  # impact
        t_r, (x_r0, v_r) = s2.t_events[0][0], s2.y_events[0][0]
        s3 = solve_ivp(rhs, (t_r, 10.0), [x_r0, v_r], args=(k_eq,), events=(stop,), **opts)
        x_r_max = float(s3.y[0, -1] - gap)
        return x_c_max, t_r, v_r, x_r_max
    return x_c_max, math.nan, math.nan, 0.0


@pytest.mark.parametrize(
    "case",
    [
        PAPER9,
        {**PAPER9, "mass": 34.6e3, "stiffness": 264.5e3, "friction": 34.3e3,
         "peak_force": 98.6e3 * 36.6 * 5.49 / 2, "gap": 0.40, "k_r": 2645e6},
        {**PAPER9, "damping": 2 * 0.05 * math.sqrt(411.4e3 * 43.25e3)},
        {**PAPER9, "gap": 1.0},  # no collision
        {**PAPER9, "duration": 0.4, "peak_force": 2.0e5, "gap": 0.05, "damping": 2e4},  # impact in pulse
    ],
)  # fmt: skip
def test_closed_form_matches_direct_integration(case: dict[str, float]) -> None:
    closed = blast_node_response(**case)
    x_c_max, t_r, v_r, x_r_max = _integrate(**case)
    assert closed.x_c_max == pytest.approx(x_c_max, rel=1e-2)
    assert closed.collides == (not math.isnan(t_r))
    if closed.collides:
        assert closed.t_r == pytest.approx(t_r, rel=1e-2)
        assert closed.v_r == pytest.approx(v_r, rel=1e-2)
        assert closed.x_r_max == pytest.approx(x_r_max, rel=1e-2)
    else:
        assert closed.x_r_max == 0.0


def test_closed_form_is_tight_for_the_paper_case() -> None:
    # the closed forms are exact for a linear-in-time load; agreement is far better than 1 %
    closed = blast_node_response(**PAPER9)
    x_c_max, _, v_r, x_r_max = _integrate(**PAPER9)
    assert closed.x_c_max == pytest.approx(x_c_max, rel=1e-6)
    assert closed.x_r_max == pytest.approx(x_r_max, rel=1e-6)
    assert closed.v_r == pytest.approx(v_r, rel=1e-6)


def test_paper_blast_numbers_9_and_20_story() -> None:
    """§5.2.3 / REFERENCE §7: x_c,max 0.63 m, H_r2 0.85, x_r,max 0.065 m (9-story); 0.66, 0.75, 0.062 m."""
    r9 = blast_node_response(**PAPER9, k_se=34408e3)
    assert r9.x_c_max == pytest.approx(0.63, rel=0.10)
    assert r9.H_r2 == pytest.approx(0.85, rel=0.10)
    assert r9.x_r_max == pytest.approx(0.065, rel=0.10)
    assert r9.H_cb == pytest.approx(1.75, rel=0.10)
    assert r9.H_r1 == pytest.approx(0.1833, rel=0.10)
    case20 = {**PAPER9, "mass": 34.6e3, "stiffness": 264.5e3, "friction": 34.3e3,
              "peak_force": 98.6e3 * 36.6 * 5.49 / 2, "gap": 0.40, "k_r": 2645e6}  # fmt: skip
    r20 = blast_node_response(**case20, k_se=13971e3)
    assert r20.x_c_max == pytest.approx(0.66, rel=0.10)
    assert r20.H_r2 == pytest.approx(0.75, rel=0.10)
    assert r20.x_r_max == pytest.approx(0.062, rel=0.10)
    # erratum I-8: the text's 0.095 and 0.0084 are ~10x too small
    assert r20.H_cb == pytest.approx(0.95, rel=0.10)
    assert r20.H_r1 == pytest.approx(0.084, rel=0.15)


def test_no_slip_below_friction() -> None:
    r = blast_node_response(**{**PAPER9, "peak_force": 1.0e4})
    assert not r.slipping and r.x_c_max == 0.0 and not r.collides


def test_keq_linearisation() -> None:
    # eq. 6 = eq. 7: ½ k_eq x̄² = k_r x̄^3.65/3.65 at x̄ = l_r/2
    k_eq = rubber_equivalent_stiffness(k_r=4114e6, l_r=0.15)
    assert 0.5 * k_eq * 0.075**2 == pytest.approx(4114e6 * 0.075**3.65 / 3.65, rel=1e-12)
    assert k_eq / (4114e6 * 0.075**1.65) == pytest.approx(0.55, abs=0.003)  # the paper's rounded factor


@pytest.mark.parametrize(
    ("field", "value", "fragment"),
    [("mass", -1.0, "> 0 kg"), ("gap", 0.0, "> 0 m"), ("friction", -5.0, ">= 0 N"), ("k_r", 0.0, "N/m^2.65"),
     ("damping", 1e9, "underdamped")],
)  # fmt: skip
def test_bad_blast_inputs(field: str, value: float, fragment: str) -> None:
    with pytest.raises(InvalidInputError) as info:
        blast_node_response(**{**PAPER9, field: value})
    assert info.value.field == field
    assert fragment in str(info.value)


@pytest.mark.parametrize(
    ("f", "lo", "hi", "root"),
    [
        (lambda t: math.cos(t) - t, 0.0, 1.0, 0.7390851332151607),  # the Dottie number (published to 16 digits)
        (lambda t: t**3 - 2.0, 0.0, 2.0, 2.0 ** (1.0 / 3.0)),
        (lambda t: math.exp(-40.0 * t) - 1e-6, 0.0, 1.0, math.log(1e6) / 40.0),  # flat tail: many bisections
        (lambda t: t**5 - t - 1.0, 1.0, 2.0, 1.1673039782614187),  # the real root of x^5 - x - 1 (no radicals)
        (lambda t: math.sin(t), 3.0, 4.0, math.pi),
    ],
)
def test_bracketed_root_finds_known_roots_within_its_tolerance(f, lo, hi, root) -> None:
    from scipy.optimize import brentq

    from vfcc.design.blast import ROOT_RTOL, ROOT_XTOL, bracketed_root

    got = bracketed_root(f, lo, hi)
    assert abs(got - root) <= ROOT_XTOL + ROOT_RTOL * abs(root) + 4 * math.ulp(root)
    assert abs(got - brentq(f, lo, hi, xtol=ROOT_XTOL, rtol=ROOT_RTOL)) <= 2 * (ROOT_XTOL + ROOT_RTOL * abs(root))


def test_bracketed_root_returns_an_end_that_is_a_root_and_rejects_a_bracket_without_a_sign_change() -> None:
    from vfcc.design.blast import bracketed_root

    assert bracketed_root(lambda t: t - 1.0, 1.0, 2.0) == 1.0
    assert bracketed_root(lambda t: t - 2.0, 1.0, 2.0) == 2.0
    with pytest.raises(InvalidInputError, match="bracket"):
        bracketed_root(lambda t: t * t + 1.0, -1.0, 1.0)
    with pytest.raises(InvalidInputError, match="bracket"):
        bracketed_root(lambda t: math.nan, 0.0, 1.0)
