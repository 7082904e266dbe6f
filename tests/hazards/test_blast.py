"""Blast parameters against published tables and the paper's ground-node values (REFERENCE §7)."""

from __future__ import annotations

import numpy as np
import pytest

from vfcc.errors import InvalidInputError, NonFiniteInputError, OutOfRangeError, UnknownPresetError
from vfcc.hazards.blast import (
    BLAST_PRESETS,
    KB_RANGES,
    BlastScenario,
    blast_node_loads,
    blast_preset,
    blast_wave,
    kb_incident_impulse,
    kb_incident_pressure,
    kb_positive_duration,
    kb_reflected_impulse,
    kb_reflected_pressure,
    kingery_bulmash,
    kinney_graham,
    kinney_graham_duration,
    mills,
    newmark,
    nodal_blast_pulses,
    normal_reflection,
    triangular_pulse,
)

# Published Kingery–Bulmash table (hemispherical surface burst, metric), as tabulated in the test suite of
# the independent `kingery-bulmash` package (fcento100/kingery-bulmash, tests/test_kingery_bulmash.py,
# after Swisdak 1994 / UFC 3-340-02 Figure 2-15): Z [m/kg^(1/3)], P_so [kPa], P_r [kPa],
# t_d [ms/kg^(1/3)], i_s [kPa ms/kg^(1/3)], i_r [kPa ms/kg^(1/3)].
KB_TABLE = [
    (0.3, 10180, 97546, 0.222, 215.7, 5285),
    (0.5, 4888, 39422, 0.281, 166.2, 2371),
    (0.8, 2129, 14390, 0.818, 201.5, 1201),
    (1.0, 1354, 8152, 1.72, 236.3, 884.7),
    (1.5, 551.4, 2511, 2.148, 177.4, 520.7),
    (2.0, 283.7, 1058, 2.053, 134.6, 363.8),
    (2.5, 171.3, 547.3, 2.305, 107.5, 278),
    (3.0, 115.7, 330.7, 2.819, 92.7, 224.3),
    (4.0, 64.89, 162.6, 3.436, 72.42, 161.2),
    (4.5, 52.14, 125.5, 3.634, 65.22, 141.2),
    (6.0, 31.81, 71.37, 4.048, 50.19, 102.7),
    (8.0, 20.42, 44.05, 4.445, 38.35, 75.25),
    (10.0, 14.89, 31.54, 4.779, 31.04, 59.33),
    (15.0, 8.758, 18.11, 5.452, 21.02, 38.72),
    (20.0, 6.102, 12.44, 5.94, 15.89, 28.67),
    (26.0, 4.353, 8.815, 6.367, 12.28, 21.8),
    (30.0, 3.559, 7.261, 6.601, 10.65, 18.76),
    (39.0, None, 4.96, 7.10, 8.10, 14.2),
    (60.0, 1.342, None, None, 5.126, None),
    (100.0, 0.654, None, None, 2.98, None),
]
# the Z = 39 row is interpolated between the published Z = 38 and 40 rows (log-log) and only used within 2 %
KB_TABLE = [r for r in KB_TABLE if r[0] != 39.0]


@pytest.mark.parametrize(("z", "p_so", "p_r", "t_d", "i_s", "i_r"), KB_TABLE)
def test_kingery_bulmash_against_published_table(
    z: float, p_so: float | None, p_r: float | None, t_d: float | None, i_s: float | None, i_r: float | None
) -> None:
    w = 1000.0  # W^(1/3) = 10 kg^(1/3)
    r = z * 10.0
    checks = [
        (kb_incident_pressure, p_so, 1e3),
        (kb_reflected_pressure, p_r, 1e3),
        (kb_positive_duration, t_d, 1e-3 * 10.0),
        (kb_incident_impulse, i_s, 10.0),
        (kb_reflected_impulse, i_r, 10.0),
    ]
    for fn, ref, unit in checks:
        if ref is None:
            with pytest.raises(OutOfRangeError):
                fn(w, r)
        else:
            assert fn(w, r) == pytest.approx(ref * unit, rel=0.02), fn.__name__


def test_readme_example_of_independent_package() -> None:
    # kingery-bulmash README: 10,000 kg at 500 m → P_so 5.055 kPa, P_r 10.24 kPa, t_d 133.2 ms. (Its i_r,
    # 1063 kPa ms, uses +0.01123 for the 4th reflected-impulse coefficient and is twice the published
    # table's value at Z = 23–24; the table above, which that package's own tests list, pins −0.01123.)
    wave = kingery_bulmash(10_000.0, 500.0)
    assert wave.P_so == pytest.approx(5.0549e3, rel=0.02)
    assert wave.P_r == pytest.approx(10.2446e3, rel=0.02)
    assert wave.t_d == pytest.approx(0.13323, rel=0.02)
    assert wave.i_r / 10_000 ** (1 / 3) == pytest.approx(
        np.exp(np.interp(np.log(23.21), np.log([22, 24]), np.log([25.95, 23.7]))), rel=0.02
    )


def test_paper_ground_node_values() -> None:
    # REFERENCE §7: W = 200 kg at R = 25 m, Z = 4.275
    kb = kingery_bulmash(200.0, 25.0)
    assert kb.scaled_distance == pytest.approx(4.275, abs=5e-4)
    assert kb.P_r == pytest.approx(140.2e3, rel=0.002)
    assert kb.t_d == pytest.approx(20.8e-3, rel=0.005)
    assert normal_reflection(mills(200.0, 25.0)) == pytest.approx(97.3e3, rel=0.002)
    assert normal_reflection(newmark(200.0, 25.0)) == pytest.approx(98.0e3, rel=0.002)
    assert normal_reflection(kinney_graham(200.0, 25.0)) == pytest.approx(91.0e3, rel=0.002)
    assert kinney_graham_duration(200.0, 25.0) == pytest.approx(13.0e-3, rel=0.005)


def test_closed_forms_of_mills_and_newmark() -> None:
    z = 25.0 / 200.0 ** (1 / 3)
    assert mills(200.0, 25.0) == pytest.approx(1e3 * (1772 / z**3 - 114 / z**2 + 108 / z))
    x = 0.2 / 25.0**3
    assert newmark(200.0, 25.0) == pytest.approx(1e5 * (6784 * x + 93 * x**0.5))


def test_normal_reflection_limits() -> None:
    # weak shock: P_r → 2 P_so; strong shock: P_r/P_so → 8
    assert normal_reflection(1.0) == pytest.approx(2.0, rel=1e-5)
    assert normal_reflection(1e12) / 1e12 == pytest.approx(8.0, rel=1e-4)
    np.testing.assert_allclose(normal_reflection([0.0, 1.0]), [0.0, 2.0], rtol=1e-5)


def test_blast_wave_models_and_duration_choices() -> None:
    tri = blast_wave(200.0, 25.0, duration_model="triangle")
    assert tri.t_d == pytest.approx(2 * tri.i_r / tri.P_r)
    kg = blast_wave(200.0, 25.0, model="kinney-graham", duration_model="kinney-graham")
    assert kg.P_r == pytest.approx(91.0e3, rel=0.002) and kg.t_d == pytest.approx(13.0e-3, rel=0.005)
    assert kg.i_r == pytest.approx(0.5 * kg.P_r * kg.t_d)


def test_out_of_range_is_a_typed_error_with_range_in_message() -> None:
    with pytest.raises(
        OutOfRangeError, match=r"scaled_distance = 0\.05.*\[0\.06, 40\.0\].*reflected pressure"
    ):
        kb_reflected_pressure(1000.0, 0.5)
    with pytest.raises(OutOfRangeError, match="never extrapolated"):
        kingery_bulmash(1.0, 45.0)  # Z = 45 > 40
    with pytest.raises(OutOfRangeError, match="incident overpressure"):
        kingery_bulmash(1000.0, 1.5)  # Z = 0.15 < 0.2 (P_so)
    assert KB_RANGES["P_r"] == (0.06, 40.0)


def test_bad_blast_inputs() -> None:
    with pytest.raises(InvalidInputError, match=r"charge_mass = -200\.0.*> 0 kg TNT"):
        kingery_bulmash(-200.0, 25.0)
    with pytest.raises(NonFiniteInputError, match="charge_mass"):
        BlastScenario(charge_mass=float("nan"))
    with pytest.raises(InvalidInputError, match=r"distance\[0\]"):
        mills(200.0, 0.0)
    with pytest.raises(InvalidInputError, match="model"):
        blast_wave(200.0, 25.0, model="tnt-magic")  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match="standoff"):
        BlastScenario(standoff=-1.0)
    with pytest.raises(InvalidInputError, match="height_variation"):
        BlastScenario(height_variation="random")  # type: ignore[arg-type]
    with pytest.raises(UnknownPresetError, match="unknown blast preset 'cao2018'; known: standard, paper"):
        blast_preset("cao2018")


def test_presets() -> None:
    assert set(BLAST_PRESETS) == {"paper", "standard"}
    paper = blast_preset("paper").reference_wave()
    assert paper.P_r == 98.6e3 and paper.t_d == 0.015
    std = blast_preset("standard").reference_wave()
    assert std.P_r == pytest.approx(140.2e3, rel=0.002)


def _nodes() -> tuple[np.ndarray, np.ndarray]:
    # 3-story example: panel i spans floors i-1, i; node area = half the panel (L h_i / 2)
    h = np.array([5.49, 3.96, 3.96])
    elev = np.concatenate([[0.0], np.cumsum(h)])
    z = np.array([elev[0], elev[1], elev[1], elev[2], elev[2], elev[3]])
    a = 45.75 * np.repeat(h, 2) / 2
    return z, a


def test_paper_preset_reproduces_design_node_force() -> None:
    z, a = _nodes()
    peaks, t_p = nodal_blast_pulses(blast_preset("paper"), z, a)
    # REFERENCE §7: p̂ = 98.6 kPa on half the story-1 panel area (45.75 × 5.49 / 2 m²), t_p = 15 ms
    assert peaks[0] == pytest.approx(98.6e3 * 45.75 * 5.49 / 2)
    assert t_p[0] == pytest.approx(0.015)
    # higher nodes: the ground-node pair scaled by the Newmark + normal-reflection pressure ratio at the
    # slant distance (closed form written here: P_so = 6784 W/R^3 + 93 sqrt(W/R^3) bar, W in t)
    def newmark_reflected(r: np.ndarray) -> np.ndarray:
        w = 0.2
        p_so = (6784 * w / r**3 + 93 * np.sqrt(w / r**3)) * 1e5
        p0 = 101.325e3
        return 2 * p_so * (7 * p0 + 4 * p_so) / (7 * p0 + p_so)

    r = np.hypot(25.0, z)
    expected = 98.6e3 * newmark_reflected(r) / newmark_reflected(np.array([25.0]))
    np.testing.assert_allclose(peaks / a, expected, rtol=2e-3)
    assert np.all(np.diff(peaks / a) <= 0)  # the first floor is the most loaded
    uniform = nodal_blast_pulses(blast_preset("paper").with_(height_variation="uniform"), z, a)
    np.testing.assert_allclose(uniform[0] / a, 98.6e3)
    np.testing.assert_allclose(uniform[1], 0.015)


def test_standard_preset_uses_slant_distance() -> None:
    z, a = _nodes()
    peaks, t_p = nodal_blast_pulses(blast_preset("standard"), z, a)
    d = np.hypot(25.0, z)
    np.testing.assert_allclose(peaks / a, [kb_reflected_pressure(200.0, x) for x in d])
    np.testing.assert_allclose(t_p, [kb_positive_duration(200.0, x) for x in d])
    assert np.all(np.diff(peaks[::2] / a[::2]) < 0)  # farther nodes see less pressure
    slant_paper = blast_preset("paper").with_(height_variation="slant")
    pk, _ = nodal_blast_pulses(slant_paper, z, a)
    assert pk[0] / a[0] == pytest.approx(98.6e3)
    ratio = newmark(200.0, d[-1]) / newmark(200.0, 25.0)
    assert pk[-1] / a[-1] == pytest.approx(
        98.6e3 * normal_reflection(ratio * newmark(200.0, 25.0)) / normal_reflection(newmark(200.0, 25.0))
    )


def test_node_loads_sampling_and_impulse() -> None:
    z, a = _nodes()
    dt = 5e-4
    on_grid = blast_preset("paper").with_(height_variation="uniform")  # t_p = 15 ms at every node
    loads = blast_node_loads(on_grid, z, a, dt=dt, duration=0.05)
    assert loads.shape == (101, 6)
    peaks, t_p = nodal_blast_pulses(on_grid, z, a)
    np.testing.assert_allclose(loads[0], peaks)  # full peak at t = 0
    assert np.all(loads[30:] == 0.0)  # t_p = 15 ms = 30 dt
    # first-order-hold impulse equals the exact triangle impulse p̂ t_p / 2 (t_p on the grid)
    np.testing.assert_allclose(np.trapezoid(loads, dx=dt, axis=0), peaks * t_p / 2, rtol=1e-12)
    # off-grid duration: impulse error below p̂ dt^2 / (2 t_p)
    std = blast_node_loads(blast_preset("standard"), z, a, dt=dt, duration=0.05)
    pk, td = nodal_blast_pulses(blast_preset("standard"), z, a)
    err = np.abs(np.trapezoid(std, dx=dt, axis=0) - pk * td / 2)
    assert np.all(err <= pk * dt**2 / (2 * td) * 1.0001)


def test_triangular_pulse_eq4() -> None:
    t = np.array([0.0, 0.005, 0.01, 0.015, 0.02])
    np.testing.assert_allclose(triangular_pulse(t, 3.0, 0.01), [3.0, 1.5, 0.0, 0.0, 0.0])


def test_node_load_errors() -> None:
    z, a = _nodes()
    with pytest.raises(InvalidInputError, match="dt"):
        blast_node_loads(blast_preset("paper"), z, a, dt=0.0, duration=0.05)
    with pytest.raises(InvalidInputError, match=r"dt = 0\.01.*10 samples per pulse"):
        blast_node_loads(blast_preset("paper"), z, a, dt=0.01, duration=0.05)
    with pytest.raises(InvalidInputError, match="node_areas"):
        nodal_blast_pulses(blast_preset("paper"), z, a[:-1])
    with pytest.raises(NonFiniteInputError, match=r"node_elevations\[2\]"):
        nodal_blast_pulses(blast_preset("paper"), [0.0, 1.0, float("nan")], [1.0, 1.0, 1.0])
    with pytest.raises(InvalidInputError, match="node_elevations"):
        nodal_blast_pulses(blast_preset("paper"), [-1.0, 1.0], [1.0, 1.0])
