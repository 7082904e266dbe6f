"""ShearBuilding, presets and cladding against the paper's numbers and closed forms."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg
from hypothesis import given, settings
from hypothesis import strategies as st

from vfcc.errors import InvalidInputError, NonFiniteInputError, ShapeMismatchError, UnknownPresetError
from vfcc.structure import (
    PAPER_AREAL_MASS,
    Cladding,
    Connection,
    PanelLayer,
    ShearBuilding,
    areal_mass,
    get_preset,
    preset_model,
)

PAPER_PERIODS = {"sac9": (2.27, 0.79, 0.49), "sac20": (3.78, 1.37, 0.83)}
PAPER_MSE = {"sac9": 4528e3, "sac20": 5057e3}  # Table 2 [kg]


@pytest.mark.parametrize("name", ["sac9", "sac20"])
def test_preset_periods_and_modal_mass_match_paper(name: str) -> None:
    modes = get_preset(name).building.modal()
    np.testing.assert_allclose(modes.periods[:3], PAPER_PERIODS[name], rtol=5e-3)
    assert modes.modal_masses[0] == pytest.approx(PAPER_MSE[name], rel=5e-3)


def test_two_story_closed_form() -> None:
    """Two equal stories and masses: ω² = (k/m)(3 ∓ √5)/2 and φ1 = [(√5 − 1)/2, 1]."""
    m, k = 2.0e5, 3.0e7
    b = ShearBuilding(floor_masses=[m, m], story_heights=[3.0, 3.0], story_stiffnesses=[k, k])
    modes = b.modal()
    expected = np.sqrt(k / m * (3.0 - np.sqrt(5.0)) / 2.0), np.sqrt(k / m * (3.0 + np.sqrt(5.0)) / 2.0)
    np.testing.assert_allclose(modes.omegas, expected, rtol=1e-12)
    np.testing.assert_allclose(modes.mode_shapes[:, 0], [(np.sqrt(5.0) - 1.0) / 2.0, 1.0], rtol=1e-12)


def test_stiffness_proportional_damping_gives_target_ratio_in_mode_1() -> None:
    b = get_preset("sac9").building
    modes = b.modal()
    assert modes.damping_ratios[0] == pytest.approx(0.02, rel=1e-10)
    # stiffness-proportional: ξ_j = ξ_1 ω_j/ω_1
    np.testing.assert_allclose(modes.damping_ratios, 0.02 * modes.omegas / modes.omegas[0], rtol=1e-9)


def test_general_rayleigh_gives_target_ratio_in_both_modes() -> None:
    p = get_preset("sac20").building
    b = ShearBuilding(
        floor_masses=p.floor_masses,
        story_heights=p.story_heights,
        story_stiffnesses=p.story_stiffnesses,
        damping_ratio=0.03,
        damping="rayleigh",
        rayleigh_modes=(1, 3),
    )
    ratios = b.modal().damping_ratios
    assert ratios[0] == pytest.approx(0.03, rel=1e-9)
    assert ratios[2] == pytest.approx(0.03, rel=1e-9)
    assert ratios[1] < 0.03  # between the anchor modes the Rayleigh curve dips


def test_matrices_symmetric_positive_definite() -> None:
    for name in ("sac9", "sac20"):
        model = preset_model(name)
        for mat in (model.M, model.K, model.C + model.K):
            np.testing.assert_allclose(mat, mat.T, atol=0)
            assert np.all(np.linalg.eigvalsh(mat) > 0)


@settings(max_examples=30, deadline=None)
@given(
    n=st.integers(1, 8),
    data=st.data(),
)
def test_modal_analysis_against_scipy_generalised_eigenproblem(n: int, data: st.DataObject) -> None:
    masses = data.draw(st.lists(st.floats(1e4, 1e6), min_size=n, max_size=n))
    stiff = data.draw(st.lists(st.floats(1e6, 1e9), min_size=n, max_size=n))
    heights = data.draw(st.lists(st.floats(2.5, 6.0), min_size=n, max_size=n))
    b = ShearBuilding(floor_masses=masses, story_heights=heights, story_stiffnesses=stiff)
    # independent: dense K assembled from the story springs' element matrices
    kk = np.zeros((n + 1, n + 1))
    for i, k in enumerate(stiff):
        kk[i : i + 2, i : i + 2] += k * np.array([[1.0, -1.0], [-1.0, 1.0]])
    w2 = scipy.linalg.eigvalsh(kk[1:, 1:], np.diag(masses))
    np.testing.assert_allclose(b.modal().omegas, np.sqrt(w2), rtol=1e-9)


def test_paper_areal_mass() -> None:
    assert PAPER_AREAL_MASS == pytest.approx(0.7 * 0.20 * 2400 + 0.3 * 0.01 * 2800)
    assert PAPER_AREAL_MASS == pytest.approx(344.4)


@pytest.mark.parametrize(
    ("name", "story1", "typical", "mean"),
    [("sac9", 86.50e3, 62.39e3, 65.07e3), ("sac20", 69.20e3, 49.92e3, 50.88e3)],
)
def test_panel_masses_reference(name: str, story1: float, typical: float, mean: float) -> None:
    p = get_preset(name)
    clad = Cladding.from_facade(p.building, facade_length=p.facade_length)
    assert clad.panel_masses[0] == pytest.approx(story1, rel=5e-4)
    assert clad.panel_masses[1] == pytest.approx(typical, rel=5e-4)
    assert clad.m_ce == pytest.approx(mean, rel=5e-4)
    assert clad.m_b == pytest.approx(story1 / 2, rel=5e-4)


def test_conventional_connectors() -> None:
    c = Connection.conventional(3, connectors_per_floor=10)
    np.testing.assert_allclose(c.stiffness[0::2], 5 * 2335e6)
    np.testing.assert_allclose(c.stiffness[1::2], 5 * 39e6)
    u = Connection.conventional(3, connectors_per_floor=10, split="uniform")
    np.testing.assert_allclose(u.stiffness, 5 * (2335e6 + 39e6))


# ---------------------------------------------------------------- typed errors
def test_non_positive_mass_is_a_typed_error() -> None:
    with pytest.raises(InvalidInputError, match=r"floor_masses\[1\] = -5\.0 is invalid; valid: > 0 kg"):
        ShearBuilding(floor_masses=[1e5, -5.0], story_heights=[3, 3], story_stiffnesses=[1e8, 1e8])


def test_non_positive_stiffness_and_height_are_typed_errors() -> None:
    with pytest.raises(InvalidInputError, match=r"story_stiffnesses\[0\] = 0\.0"):
        ShearBuilding(floor_masses=[1e5], story_heights=[3], story_stiffnesses=[0.0])
    with pytest.raises(InvalidInputError, match=r"story_heights\[0\] = -3\.0 .*> 0 m"):
        ShearBuilding(floor_masses=[1e5], story_heights=[-3], story_stiffnesses=[1e8])


def test_mismatched_lengths_are_typed_errors() -> None:
    with pytest.raises(ShapeMismatchError, match="same length as floor_masses"):
        ShearBuilding(floor_masses=[1e5, 1e5], story_heights=[3], story_stiffnesses=[1e8, 1e8])
    b = ShearBuilding(floor_masses=[1e5, 1e5], story_heights=[3, 3], story_stiffnesses=[1e8, 1e8])
    clad = Cladding(panel_masses=[1e3, 1e3, 1e3], panel_areas=[1, 1, 1])
    from vfcc.structure import StructureModel

    with pytest.raises(ShapeMismatchError, match="one panel per story"):
        StructureModel(building=b, cladding=clad, connection=Connection.uniform(4, stiffness=1e5))


def test_nan_and_inf_are_typed_errors() -> None:
    with pytest.raises(NonFiniteInputError, match=r"floor_masses\[0\] = nan"):
        ShearBuilding(floor_masses=[np.nan], story_heights=[3], story_stiffnesses=[1e8])
    with pytest.raises(NonFiniteInputError, match=r"story_stiffnesses\[1\] = inf"):
        ShearBuilding(floor_masses=[1, 1], story_heights=[3, 3], story_stiffnesses=[1e8, np.inf])
    with pytest.raises(NonFiniteInputError, match="damping_ratio"):
        ShearBuilding(floor_masses=[1], story_heights=[3], story_stiffnesses=[1e8], damping_ratio=np.nan)


def test_unknown_preset_is_a_typed_error() -> None:
    with pytest.raises(UnknownPresetError, match="unknown building preset 'sac3'; known: sac9, sac20"):
        get_preset("sac3")


def test_panel_layers_validated() -> None:
    with pytest.raises(InvalidInputError, match=r"sum"):
        areal_mass([PanelLayer(thickness=0.2, density=2400, area_fraction=0.5)])
    with pytest.raises(InvalidInputError, match=r"glass.area_fraction"):
        PanelLayer(thickness=0.01, density=2800, area_fraction=1.5, name="glass")
