"""Blast closed forms for one cladding connection node (paper eqs. 5, 11–19, sign-corrected).

The node is the SDOF of paper Figure 3(b) with the floor held fixed (eq. 5): mass m_b, connection
stiffness k_c, viscous damping c_c0, a passive-on Coulomb friction F_c0 opposing the motion, the
triangular pulse p(t) = p̂ (1 − t/t_p) (eq. 4), and, after the cladding closes the gap l_cr, a rubber
bumper linearised as k_eq (eqs. 5c, 6–7).

Corrections to the printed equations (REFERENCE §7, errata I-8, I-9):

- eqs. 11–17 print the equilibrium shift as +F_c/k_c, which treats friction as a driving force and
  contradicts eq. 5. The shift used here is x_eq = −F_c0 sgn(ẋ)/k_c (ẋ > 0 until the first peak);
  in the rubber phase x_r,eq = −(k_c l_cr + F_c0)/k_new, k_new = k_c + k_eq, x_r = x_c − l_cr.
- eq. 14 is garbled; the first peak is x_max = x_eq + e^(−xi w tau_1) R sqrt(1 − xi^2) with
  R = sqrt((x_p − x_eq)^2 w_d^2 + (ẋ_p + (x_p − x_eq) xi w)^2)/w_d, which is REFERENCE §7's form
  times sqrt(1 − xi^2) (identical for c_c0 = 0, the paper's case; the factor is what direct
  integration gives for xi > 0).
- eq. 15 uses atan2 so that tau_1 lies in the first half-cycle: tau_1 = atan2(ẋ_p sqrt(1 − xi^2),
  (x_p − x_eq) w + xi ẋ_p)/w_d.
- k_eq = k_r x̄_r^1.65/1.825 with x̄_r = l_r/2 (eqs. 6–7; the paper rounds 1/1.825 to 0.55).

Nondimensional results (eqs. 18–19): H_cb = x_c,max/(p̂/k_se), H_r1 = x_r,max/(p̂/k_se),
H_r2 = m_b ẋ_c(t_r)/(½ p̂ t_p) (the paper writes m_c; per node it is the nodal mass m_b = m_c/2).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from vfcc._validation import positive_float
from vfcc.errors import InvalidInputError, SimulationError

KEQ_DIVISOR = 1.825  # eqs. 6–7: k_eq = 2 k_r x̄^1.65 / 3.65


def rubber_equivalent_stiffness(*, k_r: float, l_r: float) -> float:
    """Linearised bumper stiffness k_eq = k_r x̄^1.65/1.825, x̄ = l_r/2 [N/m] (eqs. 6–7).

    Parameters
    ----------
    k_r: impact stiffness constant [N/m^2.65] (erratum I-6: Table 2 prints 10^6 N/m).
    l_r: rubber thickness [m].
    """
    k_r = positive_float("k_r", k_r, unit="N/m^2.65")
    l_r = positive_float("l_r", l_r, unit="m")
    return k_r * (0.5 * l_r) ** 1.65 / KEQ_DIVISOR


@dataclass(frozen=True)
class _Osc:
    """Underdamped oscillator m x'' + c x' + k x = a + b t with x' > 0 assumed (friction in a).

    The attributes may be floats or numpy arrays of one shape (a batch of nodes and designs): every
    formula below is elementwise.
    """

    m: Any
    c: Any
    k: Any

    @property
    def w(self) -> Any:
        return np.sqrt(self.k / self.m)

    @property
    def xi(self) -> Any:
        return self.c / (2.0 * np.sqrt(self.k * self.m))

    @property
    def wd(self) -> Any:
        return self.w * np.sqrt(1.0 - self.xi**2)

    def state(self, x0: Any, v0: Any, a: Any, b: Any, t: Any) -> tuple[Any, Any]:
        """Exact state at time t (eq. 11–13 family, sign-corrected)."""
        w, xi, wd, k = self.w, self.xi, self.wd, self.k
        # particular solution of the linear load: (a + b (t - 2 xi / w))/k
        xp0 = (a - b * 2.0 * xi / w) / k
        vp = b / k
        u0 = x0 - xp0
        du0 = v0 - vp
        e = np.exp(-xi * w * t)
        cs, sn = np.cos(wd * t), np.sin(wd * t)
        bcoef = (du0 + xi * w * u0) / wd
        u = e * (u0 * cs + bcoef * sn)
        du = e * (du0 * cs - (w * u0 + xi * du0) / np.sqrt(1.0 - xi**2) * sn)
        return u + xp0 + vp * t, du + vp

    def free_peak(self, x0: Any, v0: Any, x_eq: Any) -> tuple[Any, Any]:
        """First peak (time, value) of free vibration about x_eq starting with v0 > 0 (eqs. 14–15)."""
        w, xi, wd = self.w, self.xi, self.wd
        u0 = x0 - x_eq
        tau = np.arctan2(v0 * np.sqrt(1.0 - xi**2), u0 * w + xi * v0) / wd  # eq. 15 with atan2
        r = np.sqrt((u0 * wd) ** 2 + (v0 + u0 * xi * w) ** 2) / wd
        x_max = x_eq + np.exp(-xi * w * tau) * r * np.sqrt(1.0 - xi**2)  # eq. 14 corrected
        return tau, x_max


#: Absolute and relative tolerances of :func:`bracketed_root` on the root [s] (ASSUMED: a few ulps of the
#: times of a blast node, which are ~1e-3 … 1 s; as the ``brentq`` call they replace).
ROOT_XTOL, ROOT_RTOL = 1e-15, 1e-14
#: Iterations of :func:`bracketed_root` before it gives up (its bisection steps halve the bracket: 100 of
#: them reach any tolerance above 2^-100 of the starting bracket).
ROOT_ITERATIONS = 100


def bracketed_root(
    f: Callable[[float], float], lo: float, hi: float, *, xtol: float = ROOT_XTOL, rtol: float = ROOT_RTOL
) -> float:
    """A root of ``f`` in [lo, hi], where f(lo) and f(hi) differ in sign, within xtol + rtol |root| [units
    of lo]: Brent's method (Brent 1973, *Algorithms for Minimization without Derivatives*, ch. 4:
    inverse-quadratic or secant steps, bisection whenever they do not shrink the bracket fast enough).

    Here rather than ``scipy.optimize.brentq`` (the same method and tolerances): importing
    ``scipy.optimize`` costs ≈ 0.3–1 s of CPU (with ``scipy.special``, ``scipy.fft``, ``scipy.spatial``),
    which only the blast design of ``vfcc reproduce`` needed.
    """
    a, b = float(lo), float(hi)
    fa, fb = float(f(a)), float(f(b))
    if fa == 0.0:
        return a
    if fb == 0.0:
        return b
    if (fa > 0.0) == (fb > 0.0) or math.isnan(fa) or math.isnan(fb):
        raise InvalidInputError("bracket", (a, b), f"ends where f differs in sign (f = {fa:.6g}, {fb:.6g})")
    c, fc = a, fa
    step = prev_step = b - a
    for _ in range(ROOT_ITERATIONS):
        if (fb > 0.0) == (fc > 0.0):  # the root lies between a and b: c takes a's place
            c, fc = a, fa
            step = prev_step = b - a
        if abs(fc) < abs(fb):  # b is the best estimate so far
            a, b, c, fa, fb, fc = b, c, b, fb, fc, fb
        tol = 0.5 * (xtol + rtol * abs(b))
        half = 0.5 * (c - b)
        if abs(half) <= tol or fb == 0.0:
            return b
        if abs(prev_step) >= tol and abs(fa) > abs(fb):
            s = fb / fa
            if a == c:  # secant through a and b
                p, q = 2.0 * half * s, 1.0 - s
            else:  # inverse quadratic through a, b, c
                q, r = fa / fc, fb / fc
                p = s * (2.0 * half * q * (q - r) - (b - a) * (r - 1.0))
                q = (q - 1.0) * (r - 1.0) * (s - 1.0)
            q, p = (-q, p) if p > 0.0 else (q, -p)
            if 2.0 * p < min(3.0 * half * q - abs(tol * q), abs(prev_step * q)):
                prev_step, step = step, p / q
            else:  # bisect
                step = prev_step = half
        else:
            step = prev_step = half
        a, fa = b, fb
        b += step if abs(step) > tol else math.copysign(tol, half)
        fb = float(f(b))
    raise SimulationError(f"bracketed_root: no convergence in {ROOT_ITERATIONS} iterations on [{lo}, {hi}]")


def rubber_equilibrium(*, stiffness: Any, k_eq: Any, gap: Any, friction: Any) -> Any:
    """Equilibrium indentation of the rubber phase x_r,eq = −(k_c l_cr + F_c0)/(k_c + k_eq) [m] (eq. 16 corrected).

    Elementwise on floats or arrays: stiffness k_c [N/m], k_eq [N/m], gap l_cr [m], friction F_c0 [N].
    """
    return -(stiffness * gap + friction) / (stiffness + k_eq)


@dataclass(frozen=True)
class BlastNodeResponse:
    """Closed-form blast response of one connection node.

    Attributes
    ----------
    x_p, v_p: displacement [m] and velocity [m/s] at the end of the pulse t_p (eqs. 11–12).
    t_1: time of the first peak without bumper [s] (eq. 15); x_c_max: that peak [m] (eq. 14).
    collides: whether x_c_max exceeds the gap l_cr.
    t_r, v_r: impact time [s] and velocity [m/s] (NaN without collision).
    k_eq: linearised bumper stiffness [N/m] (eqs. 6–7).
    x_r_max: peak rubber indentation [m] (eq. 16, corrected; 0 without collision).
    t_2: time of the peak indentation [s] (eq. 17; NaN without collision).
    H_cb, H_r1, H_r2: eqs. 18–19 [-]; lam = (2 pi/t_p)/omega_s [-] (NaN when omega_s not given).
    slipping: False when p̂ <= F_c0 + 0 (the connection never slides; all responses 0).
    note: limitations hit (e.g. impact during the pulse).
    """

    x_p: float
    v_p: float
    t_1: float
    x_c_max: float
    collides: bool
    t_r: float
    v_r: float
    k_eq: float
    x_r_max: float
    t_2: float
    H_cb: float
    H_r1: float
    H_r2: float
    lam: float
    slipping: bool
    note: str = ""


def blast_node_response(
    *,
    mass: float,
    stiffness: float,
    friction: float,
    peak_force: float,
    duration: float,
    gap: float,
    k_r: float,
    l_r: float,
    damping: float = 0.0,
    k_se: float | None = None,
    omega_s: float | None = None,
) -> BlastNodeResponse:
    """Peak cladding displacement and bumper indentation of one node under a triangular pulse.

    Parameters
    ----------
    mass: nodal cladding mass m_b [kg] (= m_c/2).
    stiffness: connection stiffness per node k_c [N/m] (= k_ce/2).
    friction: passive-on friction force F_c0 [N] (>= 0).
    peak_force: pulse peak p̂_b [N] (eq. 4), >= 0.
    duration: pulse duration t_p [s].
    gap: cladding–rubber spacing l_cr [m].
    k_r: bumper impact stiffness [N/m^2.65]; l_r: bumper thickness [m].
    damping: viscous damping c_c0 [N s/m] (0 in the paper), must give xi < 1.
    k_se: structural modal stiffness [N/m] for H_cb, H_r1 (NaN if not given).
    omega_s: structural frequency [rad/s] for lam (NaN if not given).
    """
    m = positive_float("mass", mass, unit="kg")
    k = positive_float("stiffness", stiffness, unit="N/m")
    fc = positive_float("friction", friction, unit="N", allow_zero=True)
    p = positive_float("peak_force", peak_force, unit="N", allow_zero=True)
    tp = positive_float("duration", duration, unit="s")
    l_cr = positive_float("gap", gap, unit="m")
    c = positive_float("damping", damping, unit="N s/m", allow_zero=True)
    k_eq = rubber_equivalent_stiffness(k_r=k_r, l_r=l_r)
    kse = positive_float("k_se", k_se, unit="N/m") if k_se is not None else math.nan
    lam = (2.0 * math.pi / tp) / positive_float("omega_s", omega_s, unit="rad/s") if omega_s else math.nan
    osc = _Osc(m, c, k)
    if osc.xi >= 1.0:
        raise InvalidInputError("damping", c, f"< {2 * math.sqrt(k * m):.4g} N s/m (underdamped connection)")
    static = p / kse if p > 0 else math.inf
    nan = math.nan
    if p <= fc:  # friction is never overcome: the connection does not slide
        return BlastNodeResponse(0.0, 0.0, 0.0, 0.0, False, nan, nan, k_eq, 0.0, nan, 0.0, 0.0, 0.0, lam, False)
    notes: list[str] = []
    # phase 1 (eq. 5a, ẋ > 0): load p̂ − F_c0 − (p̂/t_p) t
    a1, b1 = p - fc, -p / tp
    x_p, v_p = osc.state(0.0, 0.0, a1, b1, tp)
    x_eq = -fc / k  # sign-corrected equilibrium shift
    stop1 = _first_velocity_zero(osc, 0.0, 0.0, a1, b1, tp)
    if stop1 is not None:
        notes.append("the cladding stopped during the pulse; first peak taken there")
        t_1 = stop1
        x_max = osc.state(0.0, 0.0, a1, b1, t_1)[0]
    else:
        tau1, x_max = osc.free_peak(x_p, v_p, x_eq)
        t_1 = tp + tau1
    collides = x_max > l_cr
    t_r = v_r = t_2 = nan
    x_r_max = 0.0
    if collides:
        if x_p >= l_cr or t_1 <= tp:  # impact during the pulse (paper: t_r >> t_p; not eqs. 16–17)
            upper = min(tp, t_1)
            t_r = bracketed_root(lambda t: osc.state(0.0, 0.0, a1, b1, t)[0] - l_cr, 0.0, upper)
            _, v_r = osc.state(0.0, 0.0, a1, b1, t_r)
            notes.append("impact during the pulse; rubber phase solved with the remaining pulse")
            rub = _Osc(m, c, k + k_eq)
            a2 = p * (1.0 - t_r / tp) - fc - k * l_cr
            xr_p, vr_p = rub.state(0.0, v_r, a2, b1, tp - t_r)
            stop2 = _first_velocity_zero(rub, 0.0, v_r, a2, b1, tp - t_r)
            if stop2 is not None:
                x_r_max = rub.state(0.0, v_r, a2, b1, stop2)[0]
                t_2 = t_r + stop2
            else:
                x_r_eq = rubber_equilibrium(stiffness=k, k_eq=k_eq, gap=l_cr, friction=fc)
                tau2, x_r_max = rub.free_peak(xr_p, vr_p, x_r_eq)
                t_2 = tp + tau2
        else:
            tau_r = bracketed_root(lambda s: osc.state(x_p, v_p, -fc, 0.0, s)[0] - l_cr, 0.0, t_1 - tp)
            t_r = tp + tau_r
            _, v_r = osc.state(x_p, v_p, -fc, 0.0, tau_r)
            rub = _Osc(m, c, k + k_eq)
            x_r_eq = rubber_equilibrium(stiffness=k, k_eq=k_eq, gap=l_cr, friction=fc)
            tau2, x_r_max = rub.free_peak(0.0, v_r, x_r_eq)  # eqs. 16–17 with x_r(t_r) = 0
            t_2 = t_r + tau2
    h_r2 = m * v_r / (0.5 * p * tp) if collides else 0.0  # eq. 19b (m_b per node)
    return BlastNodeResponse(
        x_p=x_p,
        v_p=v_p,
        t_1=t_1,
        x_c_max=x_max,
        collides=collides,
        t_r=t_r,
        v_r=v_r,
        k_eq=k_eq,
        x_r_max=x_r_max,
        t_2=t_2,
        H_cb=x_max / static,  # eq. 18
        H_r1=x_r_max / static,  # eq. 19a
        H_r2=h_r2,
        lam=lam,
        slipping=True,
        note="; ".join(notes),
    )


def _first_velocity_zero(osc: _Osc, x0: float, v0: float, a: float, b: float, length: float) -> float | None:
    """First time in (0, length] at which the velocity of a loaded segment falls to zero, or None."""
    n = max(16, int(64 * length * osc.wd / (2 * math.pi)) + 1)
    times = [length * i / n for i in range(n + 1)]
    prev = times[0]
    for t in times[1:]:
        if osc.state(x0, v0, a, b, t)[1] <= 0.0:
            if osc.state(x0, v0, a, b, prev)[1] <= 0.0:
                return prev
            return bracketed_root(lambda s: osc.state(x0, v0, a, b, s)[1], prev, t)
        prev = t
    return None
