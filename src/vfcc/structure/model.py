"""The 3n-DOF structure–cladding model (paper eq. 31) and its first-order state space (eq. 32).

Coordinates (paper eq. 31): ``x = [x_s; x_c]`` with x_s the n floor displacements relative to the
ground and x_c the 2n cladding-node displacements, each relative to the floor it is connected to.
The assembly below follows from Lagrange's equations (RECONSTRUCTED, REFERENCE §3):

- node 2i (0-based) is the bottom of panel i, tied to floor i-1 (the ground for i = 0); node 2i+1 is
  its top, tied to floor i. ``T_s`` (2n × n) maps floor displacements to the base of each node;
- panel mass in node coordinates: lumped ``diag(m/2, m/2)`` (default, consistent with m_b = m_c/2) or
  rigid bar ``m [[1/3, 1/6], [1/6, 1/3]]``;
- ``M = [[M_s + T_sᵀ M_c T_s, T_sᵀ M_c], [M_c T_s, M_c]]``, ``K = blkdiag(K_s, k_c)``,
  ``C = blkdiag(C_s, c_c0)``;
- loads: ground ``-M E_g a_g`` with ``E_g = [1_n; e]`` (e = 1 at node 0 only), wind
  ``E_w = [T_sᵀ W; W]`` (half of p_w,i to each node of panel i), blast ``E_b = [T_sᵀ; I]``, device
  forces ``E_f = [0; -I]`` (a positive device force opposes positive relative motion).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np
import scipy.linalg

from vfcc._validation import FloatArray
from vfcc.errors import InvalidInputError, ShapeMismatchError

from .building import ShearBuilding
from .cladding import Cladding, Connection

PanelMassModel = Literal["lumped", "rigid_bar"]


@dataclass(frozen=True, eq=False)
class StateSpace:
    """First-order form Ẋ = A X + B_g a_g + B_w p_w + B_b p_b + B_f F (eq. 32).

    State ``X = [x_s, x_c, ẋ_s, ẋ_c]`` (6n). ``B_g`` has shape (6n, 1) and includes the minus sign of
    eq. 31, so that ``B_g a_g`` is the ground-motion term.
    """

    A: FloatArray
    B_g: FloatArray
    B_w: FloatArray
    B_b: FloatArray
    B_f: FloatArray
    _cache: dict[object, object] = field(default_factory=dict, repr=False, compare=False)

    @property
    def n_states(self) -> int:
        """Number of states (6n)."""
        return int(self.A.shape[0])


@dataclass(frozen=True, eq=False)
class ModalQuantities:
    """First-mode quantities of the reduced structure–cladding model (paper eqs. 8–10, 21–25).

    Attributes
    ----------
    phi:
        First mode shape of the bare structure, 1 at the roof [-] (n,).
    alpha:
        Nodal participation of each panel, α_1 = φ_1/2, α_i = (φ_{i-1} + φ_i)/2 [-] (n,).
    gamma1, gamma2, gamma_m:
        Γ1 = Σ α_i, Γ2 = Σ α_i², Γm = Σ φ_i m_si / m_se [-].
    m_se, k_se, c_se:
        Structural modal mass [kg], stiffness [N/m] and damping [N s/m] (eq. 10).
    omega_s, xi_s:
        Structural first circular frequency [rad/s] and damping ratio [-].
    m_ce:
        Cladding modal mass = mean panel mass [kg] (REFERENCE I-2).
    mu:
        Mass ratio m_ce/m_se [-] (eq. 25).
    m_b:
        Blast design mass per node = story-1 panel / 2 [kg].
    """

    phi: FloatArray
    alpha: FloatArray
    gamma1: float
    gamma2: float
    gamma_m: float
    m_se: float
    k_se: float
    c_se: float
    omega_s: float
    xi_s: float
    m_ce: float
    mu: float
    m_b: float


@dataclass(frozen=True, eq=False)
class StructureModel:
    """Shear building + cladding panels + connections, assembled as a 3n-DOF linear model.

    Parameters
    ----------
    building:
        The primary structure.
    cladding:
        One panel per story.
    connection:
        Linear spring k_c [N/m] and dashpot c_c0 [N s/m] at each of the 2n nodes. Friction and bumper
        forces are not part of this linear model; they enter through ``E_f``.
    panel_mass:
        ``"lumped"`` (default) or ``"rigid_bar"`` panel mass matrix in node coordinates.
    """

    building: ShearBuilding
    cladding: Cladding
    connection: Connection
    panel_mass: PanelMassModel = "lumped"
    _cache: dict[str, object] = field(default_factory=dict, init=False, repr=False)

    def __post_init__(self) -> None:
        n = self.building.n_stories
        if self.cladding.n_panels != n:
            raise ShapeMismatchError(
                "cladding.panel_masses", f"{self.cladding.n_panels} panels", f"one panel per story ({n})"
            )
        if self.connection.n_nodes != 2 * n:
            raise ShapeMismatchError(
                "connection.stiffness", f"{self.connection.n_nodes} nodes", f"two nodes per panel ({2 * n})"
            )
        if self.panel_mass not in ("lumped", "rigid_bar"):
            raise InvalidInputError("panel_mass", self.panel_mass, "'lumped' or 'rigid_bar'")

    # ------------------------------------------------------------------ sizes
    @property
    def n(self) -> int:
        """Number of stories."""
        return self.building.n_stories

    @property
    def n_nodes(self) -> int:
        """Number of cladding connection nodes (2n)."""
        return 2 * self.n

    @property
    def n_dof(self) -> int:
        """Degrees of freedom (3n)."""
        return 3 * self.n

    # ------------------------------------------------------------------ geometry
    @property
    def node_elevations(self) -> FloatArray:
        """Height above ground of each node's floor [m] (2n,)."""
        floors = np.concatenate([[0.0], self.building.floor_elevations])
        z = np.empty(self.n_nodes)
        z[0::2] = floors[:-1]
        z[1::2] = floors[1:]
        return z

    @property
    def node_areas(self) -> FloatArray:
        """Tributary facade area of each node: half its panel [m2] (2n,)."""
        return self.cladding.node_areas

    # ------------------------------------------------------------------ assembly
    def _get(self, key: str) -> FloatArray:
        if key not in self._cache:
            self._assemble()
        return self._cache[key]  # type: ignore[return-value]

    def _assemble(self) -> None:
        n, nn = self.n, self.n_nodes
        t_s = np.zeros((nn, n))
        for i in range(n):
            if i >= 1:
                t_s[2 * i, i - 1] = 1.0
            t_s[2 * i + 1, i] = 1.0
        m_c = np.zeros((nn, nn))
        for i, mass in enumerate(self.cladding.panel_masses):
            block = (
                np.diag([mass / 2.0, mass / 2.0])
                if self.panel_mass == "lumped"
                else mass * np.array([[1.0 / 3.0, 1.0 / 6.0], [1.0 / 6.0, 1.0 / 3.0]])
            )
            m_c[2 * i : 2 * i + 2, 2 * i : 2 * i + 2] = block
        m_s = self.building.mass_matrix()
        mass = np.block([[m_s + t_s.T @ m_c @ t_s, t_s.T @ m_c], [m_c @ t_s, m_c]])
        k_c, c_c = np.diag(self.connection.stiffness), np.diag(self.connection.damping)
        stiffness = scipy.linalg.block_diag(self.building.stiffness_matrix(), k_c)
        damping = scipy.linalg.block_diag(self.building.damping_matrix(), c_c)
        e_g = np.zeros(3 * n)
        e_g[:n] = 1.0
        e_g[n] = 1.0  # node 0 sits on the ground
        w = np.zeros((nn, n))
        for i in range(n):
            w[2 * i, i] = w[2 * i + 1, i] = 0.5
        e_w = np.vstack([t_s.T @ w, w])
        e_b = np.vstack([t_s.T, np.eye(nn)])
        e_f = np.vstack([np.zeros((n, nn)), -np.eye(nn)])
        for name, value in {
            "T_s": t_s, "M_c": m_c, "M": mass, "K": stiffness, "C": damping,
            "E_g": e_g, "E_w": e_w, "E_b": e_b, "E_f": e_f,
        }.items():  # fmt: skip
            value.setflags(write=False)
            self._cache[name] = value

    @property
    def T_s(self) -> FloatArray:
        """Floor-to-node incidence (2n × n)."""
        return self._get("T_s")

    @property
    def M(self) -> FloatArray:
        """Mass matrix (3n × 3n) [kg]."""
        return self._get("M")

    @property
    def K(self) -> FloatArray:
        """Stiffness matrix (3n × 3n) [N/m]."""
        return self._get("K")

    @property
    def C(self) -> FloatArray:
        """Damping matrix (3n × 3n) [N s/m]."""
        return self._get("C")

    @property
    def E_g(self) -> FloatArray:
        """Ground-acceleration influence vector (3n,); the load is −M E_g a_g."""
        return self._get("E_g")

    @property
    def E_w(self) -> FloatArray:
        """Wind (per-floor panel load) location matrix (3n × n)."""
        return self._get("E_w")

    @property
    def E_b(self) -> FloatArray:
        """Blast (nodal load) location matrix (3n × 2n)."""
        return self._get("E_b")

    @property
    def E_f(self) -> FloatArray:
        """Device-force location matrix (3n × 2n); a positive force opposes positive x_c."""
        return self._get("E_f")

    def state_space(self) -> StateSpace:
        """The first-order model of eq. 32."""
        if "ss" not in self._cache:
            n3 = self.n_dof
            m_inv_k = np.linalg.solve(self.M, self.K)
            m_inv_c = np.linalg.solve(self.M, self.C)
            a = np.block([[np.zeros((n3, n3)), np.eye(n3)], [-m_inv_k, -m_inv_c]])

            def lift(e: FloatArray) -> FloatArray:
                return np.vstack([np.zeros_like(e), np.linalg.solve(self.M, e)])

            b_g = np.concatenate([np.zeros(n3), -self.E_g])[:, None]  # −M⁻¹ M E_g = −E_g
            self._cache["ss"] = StateSpace(
                A=a, B_g=b_g, B_w=lift(self.E_w), B_b=lift(self.E_b), B_f=lift(self.E_f)
            )
        return self._cache["ss"]  # type: ignore[return-value]

    # ------------------------------------------------------------------ modal reduction
    def modal_quantities(self) -> ModalQuantities:
        """First-mode structure and cladding quantities used by the design equations."""
        modes = self.building.modal()
        phi = modes.mode_shapes[:, 0].copy()
        alpha = 0.5 * (np.concatenate([[0.0], phi[:-1]]) + phi)  # α_1 = φ_1/2; α_i = (φ_{i-1}+φ_i)/2
        m_se = float(modes.modal_masses[0])
        k_se = float(modes.modal_stiffnesses[0])
        c_se = float(modes.modal_dampings[0])
        omega_s = float(np.sqrt(k_se / m_se))
        m_ce = self.cladding.m_ce
        return ModalQuantities(
            phi=phi,
            alpha=alpha,
            gamma1=float(np.sum(alpha)),
            gamma2=float(np.sum(alpha**2)),
            gamma_m=float(phi @ self.building.floor_masses / m_se),
            m_se=m_se,
            k_se=k_se,
            c_se=c_se,
            omega_s=omega_s,
            xi_s=c_se / (2.0 * m_se * omega_s),
            m_ce=m_ce,
            mu=m_ce / m_se,
            m_b=self.cladding.m_b,
        )

    # ------------------------------------------------------------------ outputs
    def energy(self, states: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Kinetic and strain energy [J] of relative-coordinate states (…, 6n).

        Kinetic energy uses velocities relative to the ground (the energy of the relative-motion
        equations); strain energy is ½ xᵀ K x.
        """
        x = states[..., : self.n_dof]
        v = states[..., self.n_dof :]
        kinetic = 0.5 * np.einsum("...i,ij,...j->...", v, self.M, v)
        strain = 0.5 * np.einsum("...i,ij,...j->...", x, self.K, x)
        return kinetic, strain
