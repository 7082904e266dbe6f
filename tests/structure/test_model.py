"""The 3n-DOF assembly against REFERENCE §2–3 values and an independent absolute-coordinate model."""

from __future__ import annotations

import numpy as np
import pytest

from vfcc.structure import Cladding, Connection, ShearBuilding, StructureModel, get_preset, preset_model

# REFERENCE §2 (RECONSTRUCTED from the paper's Table 2 and eqs. 8–10)
REFERENCE_MODAL = {
    "sac9": dict(gamma1=5.3275, gamma2=3.9652, gamma_m=1.2914, mu=0.01437, m_b=43.25e3, m_ce=65.07e3),
    "sac20": dict(gamma1=11.6457, gamma2=8.5952, gamma_m=1.3314, mu=0.01006, m_b=34.60e3, m_ce=50.88e3),
}
PAPER_TABLE2 = {"sac9": dict(m_se=4528e3, mu=0.0144), "sac20": dict(m_se=5057e3, mu=0.0101)}


@pytest.mark.parametrize("name", ["sac9", "sac20"])
def test_modal_quantities_match_reference(name: str) -> None:
    q = preset_model(name).modal_quantities()
    ref = REFERENCE_MODAL[name]
    for key, value in ref.items():
        assert getattr(q, key) == pytest.approx(value, rel=5e-3), key
    assert q.m_se == pytest.approx(PAPER_TABLE2[name]["m_se"], rel=5e-3)
    assert q.mu == pytest.approx(PAPER_TABLE2[name]["mu"], rel=5e-3)
    assert q.xi_s == pytest.approx(0.02, rel=1e-9)


def test_sac9_mode_shape_matches_reference() -> None:
    phi = preset_model("sac9").modal_quantities().phi
    ref = [0.1474, 0.2991, 0.4460, 0.5816, 0.7019, 0.8050, 0.8901, 0.9564, 1.0]
    np.testing.assert_allclose(phi, ref, atol=1e-4)


def _absolute_model(model: StructureModel) -> tuple[np.ndarray, np.ndarray]:
    """Independent assembly in absolute coordinates: floors and panel nodes as point masses joined by
    springs (stories between floors, connections between each node and its floor)."""
    b = model.building
    n = b.n_stories
    nn = 2 * n
    size = n + nn  # floors 0..n-1, then nodes
    mass = np.zeros(size)
    mass[:n] = b.floor_masses
    for i, m in enumerate(model.cladding.panel_masses):
        mass[n + 2 * i] += m / 2
        mass[n + 2 * i + 1] += m / 2
    k = np.zeros((size + 1, size + 1))  # last index = ground

    def spring(a: int, c: int, stiffness: float) -> None:
        k[a, a] += stiffness
        k[c, c] += stiffness
        k[a, c] -= stiffness
        k[c, a] -= stiffness

    ground = size
    for i, ks in enumerate(b.story_stiffnesses):
        spring(i, ground if i == 0 else i - 1, ks)
    for j, kc in enumerate(model.connection.stiffness):
        panel = j // 2
        floor = (panel - 1 if panel >= 1 else ground) if j % 2 == 0 else panel
        spring(n + j, floor, kc)
    return np.diag(mass), k[:size, :size]


@pytest.mark.parametrize("name", ["sac9", "sac20"])
def test_eigenvalues_equal_independent_absolute_coordinate_model(name: str) -> None:
    model = preset_model(name)
    m_abs, k_abs = _absolute_model(model)
    import scipy.linalg

    w_abs = scipy.linalg.eigvalsh(k_abs, m_abs)
    w_rel = scipy.linalg.eigvalsh(model.K, model.M)
    np.testing.assert_allclose(np.sort(w_rel), np.sort(w_abs), rtol=1e-9)


def test_rigid_bar_panel_mass_conserves_total_mass() -> None:
    p = get_preset("sac9")
    clad = Cladding.from_facade(p.building, facade_length=p.facade_length)
    conn = Connection.uniform(18, stiffness=4e5)
    for panel_mass in ("lumped", "rigid_bar"):
        model = StructureModel(building=p.building, cladding=clad, connection=conn, panel_mass=panel_mass)
        # rigid translation of everything: absolute displacement 1 → x_s = 1, x_c = 0 (node 0 moves with
        # the ground, so translate with the ground instead: E_g is the rigid-body vector)
        total = model.E_g @ model.M @ model.E_g
        assert total == pytest.approx(p.building.floor_masses.sum() + clad.panel_masses.sum(), rel=1e-12)


def test_location_matrices_transmit_total_load() -> None:
    """A unit load on every panel (wind) or node (blast) puts its resultant on the structure."""
    model = preset_model("sac9")
    n = model.n
    # rigid-body virtual displacement (everything moves 1 with the ground) picks up the total load
    assert model.E_g @ model.E_w @ np.ones(n) == pytest.approx(n)
    assert model.E_g @ model.E_b @ np.ones(2 * n) == pytest.approx(2 * n)
    # device forces are internal between a node and its floor: no resultant, except at node 0 whose
    # reaction goes into the ground
    forces = np.ones(2 * n)
    assert model.E_g @ model.E_f @ forces == pytest.approx(-1.0)
    forces[0] = 0.0
    assert model.E_g @ model.E_f @ forces == pytest.approx(0.0)


def test_node_geometry() -> None:
    model = preset_model("sac9")
    z = model.node_elevations
    assert z[0] == 0.0 and z[1] == pytest.approx(5.49) and z[2] == pytest.approx(5.49)
    assert z[-1] == pytest.approx(model.building.total_height)
    assert model.node_areas.sum() == pytest.approx(model.cladding.panel_areas.sum())


def test_custom_building_works_like_presets() -> None:
    b = ShearBuilding(
        floor_masses=[2e5, 2e5, 1.5e5], story_heights=[4, 3.5, 3.5], story_stiffnesses=[3e8, 2e8, 1e8]
    )
    clad = Cladding.from_facade(b, facade_length=20.0)
    model = StructureModel(building=b, cladding=clad, connection=Connection.uniform(6, stiffness=1e5))
    q = model.modal_quantities()
    assert q.mu == pytest.approx(clad.m_ce / q.m_se)
    assert model.state_space().A.shape == (18, 18)
