"""Paper Figure 2 (loops of the friction device at several actuation levels)."""

from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest

from vfcc.devices.figures import figure_2, harmonic_loops
from vfcc.devices.lugre import LuGreParameters

P = LuGreParameters.from_capacity(capacity=27.2e3, mass=43.3e3)


def test_loops_scale_with_level_and_dissipate() -> None:
    loops = harmonic_loops(parameters=P, levels=(0.25, 1.0), steps_per_cycle=4000)
    areas = []
    for loop in loops:
        # the loop is traversed clockwise in (x, F): positive area ∮ F dx = energy dissipated per cycle
        area = float(np.sum(0.5 * (loop.force[1:] + loop.force[:-1]) * np.diff(loop.displacement)))
        areas.append(area)
        # sliding plateau: the force reaches the kinetic level away from the reversals (Coulomb)
        assert np.max(np.abs(loop.force)) == pytest.approx(loop.level, rel=0.35)
        assert area == pytest.approx(4 * loop.level * 0.013, rel=0.1)
    assert areas[1] / areas[0] == pytest.approx(4.0, rel=1e-6)  # σ0, σ1 scale with the level


def test_figure_2_draws_two_panels(tmp_path: object) -> None:
    fig = figure_2(parameters=P, levels=(0.5, 1.0))
    axes = fig.get_axes()
    assert len(axes) == 2
    assert len(axes[0].get_lines()) == 2
    x = axes[0].get_lines()[1].get_xdata()
    assert float(np.max(x)) == pytest.approx(13.0, rel=1e-3)  # mm
    v = axes[1].get_lines()[1].get_xdata()
    assert float(np.max(v)) == pytest.approx(13.0 * 2 * math.pi * 0.05, rel=1e-3)  # mm/s
