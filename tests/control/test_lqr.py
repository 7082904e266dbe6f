"""LQR gain (eqs. 34–35) against python-control, the paper's weights and their size checks."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg

import control
from vfcc.control.lqr import block_diagonal_weights, check_weight_sizes, lqr_gain, paper_weights
from vfcc.errors import InvalidInputError, ShapeMismatchError, UnknownPresetError


def _random_system(rng: np.random.Generator, n: int, m: int) -> tuple[np.ndarray, ...]:
    a = rng.normal(size=(n, n))
    b = rng.normal(size=(n, m))
    q = np.diag(rng.uniform(0.1, 10.0, size=n))
    r = np.diag(rng.uniform(0.1, 10.0, size=m))
    return a, b, q, r


@pytest.mark.parametrize("seed", range(6))
def test_gain_equals_python_control_random_systems(seed: int) -> None:
    rng = np.random.default_rng(seed)
    a, b, q, r = _random_system(rng, int(rng.integers(2, 12)), int(rng.integers(1, 4)))
    g = lqr_gain(A=a, B=b, state_weight=q, input_weight=r)
    k_ref, _, _ = control.lqr(a, b, q, r)
    np.testing.assert_allclose(g, np.asarray(k_ref), rtol=1e-6, atol=1e-9 * np.abs(k_ref).max())
    # the closed loop is stable
    assert np.linalg.eigvals(a - b @ g).real.max() < 0


def _paper_lqr_system(name: str) -> tuple[np.ndarray, np.ndarray]:
    from vfcc.structure.cladding import Cladding, Connection
    from vfcc.structure.model import StructureModel
    from vfcc.structure.presets import get_preset

    preset = get_preset(name)
    cladding = Cladding.from_facade(preset.building, facade_length=preset.facade_length)
    connection = Connection.from_modal(2 * preset.building.n_stories, k_ce=preset.paper.k_ce)
    ss = StructureModel(building=preset.building, cladding=cladding, connection=connection).state_space()
    return ss.A, ss.B_f


def _hamiltonian_gain(a: np.ndarray, b: np.ndarray, q: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Independent CARE solution: stable invariant subspace of the Hamiltonian (ordered real Schur)."""
    n = a.shape[0]
    h = np.block([[a, -b @ np.linalg.solve(r, b.T)], [-q, -a.T]])
    _, z, sdim = scipy.linalg.schur(h, output="real", sort="lhp")
    assert sdim == n
    p = np.linalg.solve(z[:n, :n].T, z[n:, :n].T).T
    return np.linalg.solve(r, b.T @ (p + p.T) / 2)


@pytest.mark.parametrize(("name", "n"), [("sac9", 9), ("sac20", 20)])
def test_gain_paper_systems_against_hamiltonian_method(name: str, n: int) -> None:
    """python-control's lqr calls the same scipy solver when slycot is absent, so also check the gain
    against a second method (Hamiltonian Schur vectors): agreement ~2e-10 on the paper's systems."""
    a, b = _paper_lqr_system(name)
    w = paper_weights(name, n_stories=n)
    g = lqr_gain(A=a, B=b, state_weight=w.state, input_weight=w.input)
    g_ref = _hamiltonian_gain(a, b, w.state, w.input)
    assert np.abs(g - g_ref).max() / np.abs(g_ref).max() < 1e-6


def test_gain_equals_python_control_sac9_paper_weights() -> None:
    a, b = _paper_lqr_system("sac9")
    w = paper_weights("sac9", n_stories=9)
    g = lqr_gain(A=a, B=b, state_weight=w.state, input_weight=w.input)
    k_ref, _, _ = control.lqr(a, b, w.state, w.input)
    k_ref = np.asarray(k_ref)
    rel = np.abs(g - k_ref).max() / np.abs(k_ref).max()
    assert rel < 1e-6
    assert np.linalg.eigvals(a - b @ g).real.max() < 0


def test_block_diagonal_weights() -> None:
    w = block_diagonal_weights([(2, 1.0), (3, 5.0)], scale=2.0)
    np.testing.assert_array_equal(w, np.diag([2.0, 2.0, 10.0, 10.0, 10.0]))


def test_paper_weights_as_printed() -> None:
    w9 = paper_weights("sac9", n_stories=9)
    d = np.diag(w9.state)
    assert d.size == 54
    assert (d[:20] == 1).all() and (d[20:27] == 5).all() and (d[27:30] == 100).all()
    assert (d[30:36] == 10).all() and (d[36:] == 1).all()
    f = np.diag(w9.input)
    assert f.size == 18 and np.allclose(f[:6], 1e-13) and np.allclose(f[6:], 1e-12)
    w20 = paper_weights("sac20", n_stories=20)
    d = np.diag(w20.state)
    assert d.size == 120
    assert d[19] == 1 and d[20] == 10 and d[33] == 20 and d[50] == 40 and d[60] == 250
    assert d[65] == 400 and d[75] == 100 and d[80] == 1
    f = np.diag(w20.input)
    assert f.size == 40 and np.allclose(f[:10], 5e-12) and np.allclose(f[10:20], 5e-11)
    assert np.allclose(f[20:], 2.5e-10)


def test_wrong_sizes_raise() -> None:
    with pytest.raises(ShapeMismatchError, match=r"state_weight \(R_x\).*\(120, 120\)"):
        paper_weights("sac9", n_stories=20)
    rng = np.random.default_rng(0)
    a, b, q, _r = _random_system(rng, 4, 2)
    with pytest.raises(ShapeMismatchError, match=r"input_weight \(R_f\).*\(2, 2\)"):
        lqr_gain(A=a, B=b, state_weight=q, input_weight=np.eye(3))
    with pytest.raises(ShapeMismatchError, match="state_weight"):
        check_weight_sizes(np.eye(5), np.eye(2), n_states=4, n_inputs=2)


def test_bad_weights_raise() -> None:
    with pytest.raises(InvalidInputError, match=r"blocks\[1\]\.weight"):
        block_diagonal_weights([(2, 1.0), (3, -5.0)])
    with pytest.raises(InvalidInputError, match=r"blocks\[0\]\.size"):
        block_diagonal_weights([(0, 1.0)])
    rng = np.random.default_rng(0)
    a, b, q, _ = _random_system(rng, 4, 2)
    with pytest.raises(InvalidInputError, match="positive definite"):
        lqr_gain(A=a, B=b, state_weight=q, input_weight=np.diag([1.0, -1.0]))
    with pytest.raises(UnknownPresetError, match="unknown LQR weight preset 'sac3'"):
        paper_weights("sac3")
