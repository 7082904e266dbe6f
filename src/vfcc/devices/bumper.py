"""Rubber impact bumper of the cladding connection (paper eqs. 1–3; Polycarpou et al. 2013).

The bumper of thickness l_r sits at the end of the structure–cladding spacing l_c, so the cladding
closes a gap l_cr = l_c − l_r before it indents the rubber. With x_r the indentation and ẋ_r its rate::

    F_r = k_r x_r^2.65                                   loading,  x_r ≤ x_r,u        (eq. 1)
    F_r = k_r x_r,u^2.65 + k_r,y (x_r − x_r,u)          loading,  x_r > x_r,u
    F_r = k_r x_r^2.65 (1 + c_r ẋ_r)                    unloading (ẋ_r < 0)
    c_r = 3 (1 − c_r0²) / (2 c_r0 ẋ_imp)                                             (eq. 2)
    k_r = U_r K_r A_r l_r^−2.65                                                      (eq. 3)

with x_r,u = 0.8 l_r (PAPER) and ẋ_imp the velocity at the start of the current impact (remembered from
contact to separation). k_r is in N/m^2.65 (REFERENCE I-6). The unloading force is kept ≥ 0 (the rubber
cannot pull). Unloading from beyond x_r,u returns to the k_r x^2.65 curve (the paper gives no
post-yield unloading branch).

Choices that the paper leaves open (documented):

- ``sides="both"`` (default, REFERENCE §8: engages when |x_c| exceeds l_cr). The paper's Figure 3(b)
  draws one bumper on the structure side; ``sides="positive"`` models only that one (positive x_c,
  the direction of the blast load).
- ``unloading="damped"`` uses eq. 2; ``unloading="elastic"`` sets c_r = 0, so that the sensitivity of
  the results to the unloading damping can be shown (REFERENCE §12).
- ASSUMED defaults: c_r0 = 0.6 (REFERENCE range 0.5–0.7); k_r,y = 10 × the tangent stiffness of the
  loading curve at x_r,u; U_r = 1.3 and K_r = 45 MPa for :meth:`BumperParameters.from_material`.
- Because eq. 1 damps only the unloading phase, the effective restitution of an impact is not c_r0;
  :func:`effective_restitution` gives the exact value (e.g. 0.553 for c_r0 = 0.6), and
  :func:`calibrated_restitution` the c_r0 that gives a wanted restitution.

Other contact laws (``contact``; same backbone k_r x_r^n with the post-yield branch, e = c_r0):

- ``"polycarpou"`` (default): eq. 1, damping on unloading only (PAPER);
- ``"hertzdamp"``: F = F_e (1 + 3(1 − e²)/4 · ẋ_r/ẋ_imp) on loading and unloading (Hertz-damp model of
  Muthukumar & DesRoches 2006, damping of Lankarani & Nikravesh 1990; accurate for e near 1);
- ``"jankowski"``: F = F_e + c ẋ_r while closing and F_e while opening, c = 2ξ sqrt(k_r x_r^(n−1) m),
  ξ = 9√5(1 − e²)/(2e(e(9π − 16) + 16)) (Jankowski 2005; ξ was derived for n = 3/2, used here with
  n = 2.65, ASSUMED); needs the impacting mass m (the cladding node mass m_b, the floor being far heavier);
- ``"flores"``: F = F_e (1 + 8(1 − e)/(5e) · ẋ_r/ẋ_imp) (Flores et al. 2011), calibrated so that the
  impact's restitution is e over the whole range of e.

:func:`impact_restitution` integrates one impact of a mass on any of them (the energy each law removes).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from vfcc._validation import FloatArray, float_in_range, positive_float
from vfcc.errors import InvalidInputError

#: PUBLISHED (Polycarpou et al. 2013) exponent of the loading law [-].
RUBBER_EXPONENT = 2.65
#: PAPER: ultimate compression capacity x_r,u = 0.8 l_r [-].
ULTIMATE_RATIO = 0.8
#: ASSUMED coefficient of restitution c_r0 [-].
DEFAULT_RESTITUTION = 0.6
#: ASSUMED post-yield stiffness factor: k_r,y = factor × tangent stiffness at x_r,u [-].
DEFAULT_POST_YIELD_FACTOR = 10.0
#: ASSUMED strain-rate factor U_r of eq. 3 [-].
DEFAULT_RATE_FACTOR = 1.3
#: ASSUMED rubber material stiffness K_r of eq. 3 [Pa].
DEFAULT_MATERIAL_STIFFNESS = 45e6
#: Smallest impact velocity used in eq. 2 (avoids division by zero for grazing contacts) [m/s].
MIN_IMPACT_VELOCITY = 1e-6

BumperSides = Literal["both", "positive", "negative"]
Unloading = Literal["damped", "elastic"]
ContactModel = Literal["polycarpou", "hertzdamp", "jankowski", "flores"]
#: The contact laws, in the kernels' code order (column ``B_MODEL``).
CONTACT_MODELS: tuple[str, ...] = ("polycarpou", "hertzdamp", "jankowski", "flores")

# Column order of the per-node parameter table used by the kernels.
B_GAP = 0
B_STIFFNESS = 1
B_EXPONENT = 2
B_ULTIMATE = 3  # x_r,u [m]
B_POST_YIELD = 4  # k_r,y [N/m]
B_RESTITUTION = 5
B_DAMPED = 6  # 1.0 damped unloading (eq. 2), 0.0 elastic
B_POSITIVE = 7  # 1.0 if the positive side has a bumper
B_NEGATIVE = 8  # 1.0 if the negative side has a bumper
B_MODEL = 9  # index of ``contact`` in CONTACT_MODELS
B_MASS = 10  # impacting mass [kg] (Jankowski's law)
N_BUMPER_PARAMS = 11


@dataclass(frozen=True, kw_only=True)
class BumperParameters:
    """One rubber bumper (eqs. 1–3).

    Parameters
    ----------
    gap:
        Cladding–rubber distance l_cr [m] (paper Table 2: 0.3 m and 0.4 m).
    thickness:
        Rubber thickness l_r [m] (paper: 0.15 m).
    stiffness:
        Impact stiffness k_r [N/m^2.65] (paper: k_r = 10^4 k_c numerically, REFERENCE I-6).
    restitution:
        Coefficient of restitution c_r0 in (0, 1] [-] (ASSUMED 0.6).
    post_yield_stiffness:
        k_r,y beyond x_r,u [N/m]; ``None`` → 10 × tangent stiffness at x_r,u (ASSUMED).
    exponent:
        Exponent of the loading law [-] (PUBLISHED 2.65).
    unloading:
        ``"damped"`` (eq. 2) or ``"elastic"`` (c_r = 0).
    sides:
        ``"both"`` (default), ``"positive"`` or ``"negative"``: where bumpers are.
    contact:
        Contact law, one of :data:`CONTACT_MODELS` (default ``"polycarpou"``, eq. 1); ``unloading`` only
        applies to eq. 1.
    mass:
        Impacting mass [kg] (needed by ``contact="jankowski"``: the cladding node mass m_b).
    """

    gap: float
    thickness: float
    stiffness: float
    restitution: float = DEFAULT_RESTITUTION
    post_yield_stiffness: float | None = None
    exponent: float = RUBBER_EXPONENT
    unloading: Unloading = "damped"
    sides: BumperSides = "both"
    contact: ContactModel = "polycarpou"
    mass: float | None = None

    def __post_init__(self) -> None:
        positive_float("gap", self.gap, unit="m (cladding–rubber distance l_cr)")
        positive_float("thickness", self.thickness, unit="m (rubber thickness l_r)")
        positive_float("stiffness", self.stiffness, unit="N/m^2.65 (impact stiffness k_r)")
        float_in_range("restitution", self.restitution, 0.0, 1.0, low_inclusive=False)
        if self.post_yield_stiffness is not None:
            positive_float("post_yield_stiffness", self.post_yield_stiffness, unit="N/m")
        positive_float("exponent", self.exponent)
        if self.unloading not in ("damped", "elastic"):
            raise InvalidInputError("unloading", self.unloading, "'damped' or 'elastic'")
        if self.sides not in ("both", "positive", "negative"):
            raise InvalidInputError("sides", self.sides, "'both', 'positive' or 'negative'")
        if self.contact not in CONTACT_MODELS:
            raise InvalidInputError("contact", self.contact, " | ".join(f"'{c}'" for c in CONTACT_MODELS))
        if self.mass is not None:
            positive_float("mass", self.mass, unit="kg (impacting mass)")
        elif self.contact == "jankowski":
            raise InvalidInputError("mass", None, "> 0 kg (the impacting mass m_b) for contact='jankowski'")

    @classmethod
    def from_spacing(cls, *, spacing: float, gap: float, stiffness: float, **options: object) -> BumperParameters:
        """Bumper from the structure–cladding spacing l_c and the gap l_cr; l_r = l_c − l_cr [m]."""
        l_c = positive_float("spacing", spacing, unit="m (structure–cladding spacing l_c)")
        l_cr = positive_float("gap", gap, unit="m (cladding–rubber distance l_cr)")
        if l_cr >= l_c:
            raise InvalidInputError(
                "gap",
                l_cr,
                f"< spacing l_c = {l_c} m",
                hint="the gap l_cr = l_c − l_r must leave room for the rubber (l_r > 0)",
            )
        return cls(gap=l_cr, thickness=l_c - l_cr, stiffness=stiffness, **options)  # type: ignore[arg-type]

    @classmethod
    def from_material(
        cls,
        *,
        gap: float,
        thickness: float,
        area: float,
        material_stiffness: float = DEFAULT_MATERIAL_STIFFNESS,
        rate_factor: float = DEFAULT_RATE_FACTOR,
        **options: object,
    ) -> BumperParameters:
        """Bumper with k_r = U_r K_r A_r l_r^−2.65 (eq. 3).

        Parameters
        ----------
        gap, thickness:
            l_cr and l_r [m].
        area:
            Contact area A_r [m2].
        material_stiffness:
            K_r [Pa] (ASSUMED 45 MPa).
        rate_factor:
            U_r > 1 [-] (ASSUMED 1.3).
        """
        l_r = positive_float("thickness", thickness, unit="m")
        a_r = positive_float("area", area, unit="m2")
        k_mat = positive_float("material_stiffness", material_stiffness, unit="Pa")
        u_r = positive_float("rate_factor", rate_factor)
        if u_r < 1.0:
            raise InvalidInputError("rate_factor", u_r, ">= 1 (strain-rate factor U_r of eq. 3)")
        exponent = float(options.get("exponent", RUBBER_EXPONENT))  # type: ignore[arg-type]
        k_r = u_r * k_mat * a_r * l_r ** (-exponent)  # eq. 3
        return cls(gap=gap, thickness=l_r, stiffness=k_r, **options)  # type: ignore[arg-type]

    @property
    def spacing(self) -> float:
        """Structure–cladding spacing l_c = l_cr + l_r [m]."""
        return self.gap + self.thickness

    @property
    def ultimate_indentation(self) -> float:
        """x_r,u = 0.8 l_r [m]."""
        return ULTIMATE_RATIO * self.thickness

    @property
    def yield_stiffness(self) -> float:
        """k_r,y [N/m] (given, or 10 × the tangent stiffness n k_r x_r,u^(n−1))."""
        if self.post_yield_stiffness is not None:
            return self.post_yield_stiffness
        x_u = self.ultimate_indentation
        return DEFAULT_POST_YIELD_FACTOR * self.exponent * self.stiffness * x_u ** (self.exponent - 1.0)

    def as_row(self) -> FloatArray:
        """The parameters as one row of the kernels' table (columns ``B_*``)."""
        row = np.zeros(N_BUMPER_PARAMS)
        row[B_GAP] = self.gap
        row[B_STIFFNESS] = self.stiffness
        row[B_EXPONENT] = self.exponent
        row[B_ULTIMATE] = self.ultimate_indentation
        row[B_POST_YIELD] = self.yield_stiffness
        row[B_RESTITUTION] = self.restitution
        row[B_DAMPED] = 1.0 if self.unloading == "damped" else 0.0
        row[B_POSITIVE] = 1.0 if self.sides in ("both", "positive") else 0.0
        row[B_NEGATIVE] = 1.0 if self.sides in ("both", "negative") else 0.0
        row[B_MODEL] = float(CONTACT_MODELS.index(self.contact))
        row[B_MASS] = 0.0 if self.mass is None else self.mass
        return row


def impact_damping(impact_velocity: ArrayLike, restitution: float) -> FloatArray:
    """c_r = 3 (1 − c_r0²) / (2 c_r0 ẋ_imp) [s/m] (eq. 2)."""
    v = np.maximum(np.abs(np.asarray(impact_velocity, dtype=float)), MIN_IMPACT_VELOCITY)
    return 3.0 * (1.0 - restitution**2) / (2.0 * restitution * v)


def indentation(
    relative_displacement: ArrayLike, relative_velocity: ArrayLike, parameters: BumperParameters
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Indentation x_r ≥ 0 [m], its rate ẋ_r [m/s] and the side (+1, −1, 0 when free) of each node."""
    x = np.asarray(relative_displacement, dtype=float)
    v = np.asarray(relative_velocity, dtype=float)
    row = parameters.as_row()
    pos = (x > parameters.gap) & (row[B_POSITIVE] > 0)
    neg = (x < -parameters.gap) & (row[B_NEGATIVE] > 0)
    side = np.where(pos, 1.0, np.where(neg, -1.0, 0.0))
    x_r = np.where(side != 0, side * x - parameters.gap, 0.0)
    return x_r, side * v, side


def rubber_force(
    x_r: ArrayLike, xdot_r: ArrayLike, impact_velocity: ArrayLike, parameters: BumperParameters
) -> FloatArray:
    """Bumper force F_r ≥ 0 [N] for indentation x_r [m], rate ẋ_r [m/s] and impact velocity [m/s] (eq. 1)."""
    if parameters.contact != "polycarpou":
        return contact_force(x_r, xdot_r, impact_velocity, parameters)
    x = np.maximum(np.asarray(x_r, dtype=float), 0.0)
    xd = np.asarray(xdot_r, dtype=float)
    n = parameters.exponent
    k = parameters.stiffness
    x_u = parameters.ultimate_indentation
    elastic = k * x**n
    post = k * x_u**n + parameters.yield_stiffness * (x - x_u)
    loading = np.where(x > x_u, post, elastic)
    if parameters.unloading == "damped":
        c_r = impact_damping(impact_velocity, parameters.restitution)
        unloading = elastic * np.maximum(1.0 + c_r * xd, 0.0)
    else:
        unloading = elastic
    force = np.where(xd < 0.0, unloading, loading)
    return np.where(x > 0.0, force, 0.0)


def _backbone(x: FloatArray, parameters: BumperParameters) -> FloatArray:
    """k_r x^n, linear k_r,y beyond x_r,u [N] (the loading curve of eq. 1)."""
    n, k, x_u = parameters.exponent, parameters.stiffness, parameters.ultimate_indentation
    return np.asarray(np.where(x > x_u, k * x_u**n + parameters.yield_stiffness * (x - x_u), k * x**n), dtype=float)


def jankowski_damping_ratio(restitution: float) -> float:
    """ξ = 9√5 (1 − e²) / (2e (e (9π − 16) + 16)) [-] (Jankowski 2005)."""
    e = float_in_range("restitution", restitution, 0.0, 1.0, low_inclusive=False)
    return 9.0 * math.sqrt(5.0) * (1.0 - e * e) / (2.0 * e * (e * (9.0 * math.pi - 16.0) + 16.0))


def contact_force(
    x_r: ArrayLike, xdot_r: ArrayLike, impact_velocity: ArrayLike, parameters: BumperParameters
) -> FloatArray:
    """Force F ≥ 0 [N] of the bumper's ``contact`` law (module notes) at indentation x_r [m], rate ẋ_r [m/s].

    Numpy twin of :func:`vfcc.devices._contact.contact_force`; for ``"polycarpou"`` it is :func:`rubber_force`.
    """
    if parameters.contact == "polycarpou":
        return rubber_force(x_r, xdot_r, impact_velocity, parameters)
    x = np.maximum(np.asarray(x_r, dtype=float), 0.0)
    xd = np.asarray(xdot_r, dtype=float)
    v = np.maximum(np.abs(np.asarray(impact_velocity, dtype=float)), MIN_IMPACT_VELOCITY)
    e = parameters.restitution
    f_e = _backbone(x, parameters)
    if parameters.contact == "hertzdamp":
        f = f_e * (1.0 + 0.75 * (1.0 - e * e) * xd / v)
    elif parameters.contact == "flores":
        f = f_e * (1.0 + 1.6 * (1.0 - e) / e * xd / v)
    else:
        m = float(parameters.mass)  # type: ignore[arg-type]
        c = 2.0 * jankowski_damping_ratio(e) * np.sqrt(parameters.stiffness * x ** (parameters.exponent - 1.0) * m)
        f = f_e + np.where(xd > 0.0, c * xd, 0.0)
    return np.asarray(np.where(x > 0.0, np.maximum(f, 0.0), 0.0), dtype=float)


def impact_restitution(parameters: BumperParameters, *, mass: float, velocity: float) -> float:
    """Restitution ẋ_out/ẋ_in [-] of a mass [kg] hitting the bumper at ``velocity`` [m/s] (numerical).

    Integrates m ẍ_r = −F(x_r, ẋ_r) from x_r = 0, ẋ_r = velocity until the contact opens (scipy
    ``solve_ivp``, rtol 1e-10): the energy each contact law removes in one impact, independently of the
    kernels.
    """
    import scipy.integrate

    m = positive_float("mass", mass, unit="kg")
    v0 = positive_float("velocity", velocity, unit="m/s")

    def rhs(t: float, y: FloatArray) -> list[float]:
        return [y[1], -float(contact_force([max(y[0], 0.0)], [y[1]], v0, parameters)[0]) / m]

    def opened(t: float, y: FloatArray) -> float:
        return float(y[0]) if t > 0 else 1.0

    opened.terminal = True  # type: ignore[attr-defined]
    opened.direction = -1  # type: ignore[attr-defined]
    x_max = (v0 * v0 * m * (parameters.exponent + 1) / (2 * parameters.stiffness)) ** (1 / (parameters.exponent + 1))
    t_end = 50.0 * x_max / v0
    sol = scipy.integrate.solve_ivp(rhs, (0.0, t_end), [0.0, v0], events=opened, rtol=1e-10, atol=1e-14 * x_max)
    if not sol.t_events[0].size:
        return 0.0  # the mass is held (no rebound within the window)
    return float(-sol.y_events[0][0][1] / v0)


def calibrated_restitution(target: float) -> float:
    """The c_r0 of eq. 2 for which one impact under eq. 1 has restitution ``target`` [-] (inverts
    :func:`effective_restitution`)."""
    import scipy.optimize  # here: ≈ 1 s of import that a simulation does not need

    e = float_in_range("target", target, 0.0, 1.0, low_inclusive=False)
    if e == 1.0:
        return 1.0
    return float(scipy.optimize.brentq(lambda c: effective_restitution(c) - e, 1e-6, 1.0, xtol=1e-14))


def effective_restitution(restitution: float) -> float:
    """Exact restitution of one impact under eq. 1 with eq. 2 (damping on unloading only) [-].

    Loading is elastic, so the maximum indentation stores E = ½ m ẋ_imp². Unloading obeys
    m u du/dx = −k x^n (1 + c u); separating variables, with y = c u_out ∈ (−1, 0),
    y − ln(1 + y) = ½ c² ẋ_imp², and the exit speed is |y|/c. With eq. 2, c ẋ_imp = 3(1 − e²)/(2e) does not
    depend on the mass, the stiffness or the impact velocity, and neither does the result.
    The closed form holds while the impact stays below x_r,u.
    """
    e = float_in_range("restitution", restitution, 0.0, 1.0, low_inclusive=False)
    if e == 1.0:
        return 1.0
    cv = 3.0 * (1.0 - e**2) / (2.0 * e)
    target = 0.5 * cv**2

    # With 1 + y = exp(−w), w > 0: w − 1 + exp(−w) = target, bracketed by (0, target + 1].
    def residual(w: float) -> float:
        return w + math.expm1(-w) - target

    import scipy.optimize

    w = scipy.optimize.brentq(residual, 0.0, target + 1.0, xtol=1e-15, rtol=1e-14)
    return -math.expm1(-w) / cv
