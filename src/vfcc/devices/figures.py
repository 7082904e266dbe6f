"""Paper Figure 2: dynamics of the friction device under a harmonic motion at several actuation levels.

Force–displacement (a) and force–velocity (b) loops of the LuGre model under x(t) = x̂ sin(2π f t),
x̂ = 13 mm, f = 0.05 Hz (PAPER, Figure 2 caption). The prototype's identified parameters (Gong 2018) are
not available, so the loops use :class:`~vfcc.devices.lugre.LuGreParameters` (ASSUMED defaults); the
figure is the qualitative target of REFERENCE §8.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from matplotlib.figure import Figure

from vfcc._validation import FloatArray, positive_float

from ._kernels import lugre_response_kernel
from .lugre import LuGreParameters

#: PAPER Figure 2: amplitude [m] and frequency [Hz] of the harmonic motion.
FIGURE2_AMPLITUDE = 0.013
FIGURE2_FREQUENCY = 0.05
#: Actuation levels as fractions of the capacity (ASSUMED; the paper does not list them).
FIGURE2_LEVELS = (0.25, 0.5, 0.75, 1.0)


@dataclass(frozen=True, eq=False)
class HarmonicLoops:
    """Loops of one actuation level: time [s], displacement [m], velocity [m/s], force [N]."""

    level: float
    time: FloatArray
    displacement: FloatArray
    velocity: FloatArray
    force: FloatArray


def harmonic_loops(
    *,
    parameters: LuGreParameters,
    levels: Sequence[float] = FIGURE2_LEVELS,
    amplitude: float = FIGURE2_AMPLITUDE,
    frequency: float = FIGURE2_FREQUENCY,
    cycles: int = 2,
    steps_per_cycle: int = 20000,
) -> list[HarmonicLoops]:
    """Steady loops (last cycle) of the friction device for each level (fraction of the capacity).

    Parameters
    ----------
    parameters:
        The LuGre connection.
    levels:
        Actuation levels as fractions of ``parameters.capacity`` [-].
    amplitude:
        x̂ [m] (PAPER 13 mm).
    frequency:
        f [Hz] (PAPER 0.05 Hz).
    cycles:
        Cycles simulated; the last one is returned.
    steps_per_cycle:
        Time steps per cycle [-].
    """
    x_hat = positive_float("amplitude", amplitude, unit="m")
    f = positive_float("frequency", frequency, unit="Hz")
    dt = 1.0 / f / int(steps_per_cycle)
    nt = int(cycles) * int(steps_per_cycle)
    t = np.arange(nt + 1, dtype=np.float64) * dt
    x = x_hat * np.sin(2 * np.pi * f * t)
    v_step = np.diff(x) / dt  # exact mean velocity of each step, held over the step
    row = parameters.as_row()
    out = []
    for ratio in levels:
        level = positive_float("levels[i]", ratio) * parameters.capacity
        force, _ = lugre_response_kernel(v_step, np.full(nt, level), dt, row, 0.0)
        last = slice(nt - int(steps_per_cycle), nt)
        out.append(
            HarmonicLoops(
                level=level,
                time=t[last],
                displacement=x[last],
                velocity=x_hat * 2 * np.pi * f * np.cos(2 * np.pi * f * t[last]),
                force=force[last],
            )
        )
    return out


def figure_2(
    *,
    parameters: LuGreParameters,
    levels: Sequence[float] = FIGURE2_LEVELS,
    amplitude: float = FIGURE2_AMPLITUDE,
    frequency: float = FIGURE2_FREQUENCY,
) -> Figure:
    """Paper Figure 2: (a) force–displacement and (b) force–velocity loops [kN, mm, mm/s].

    Uses matplotlib's object API (no pyplot state); save with ``fig.savefig(path)``.
    """
    loops = harmonic_loops(parameters=parameters, levels=levels, amplitude=amplitude, frequency=frequency)
    fig = Figure(figsize=(9.0, 3.8), layout="constrained")
    ax_x, ax_v = fig.subplots(1, 2)
    for loop in loops:
        label = f"F_c = {loop.level / 1e3:.3g} kN"
        ax_x.plot(1e3 * loop.displacement, loop.force / 1e3, label=label)
        ax_v.plot(1e3 * loop.velocity, loop.force / 1e3, label=label)
    ax_x.set_xlabel("displacement x [mm]")
    ax_x.set_ylabel("friction force F_f [kN]")
    ax_x.set_title("(a) force–displacement")
    ax_v.set_xlabel("velocity ẋ [mm/s]")
    ax_v.set_ylabel("friction force F_f [kN]")
    ax_v.set_title("(b) force–velocity")
    for ax in (ax_x, ax_v):
        ax.grid(True, alpha=0.3)
    ax_x.legend(fontsize="small", loc="best")  # (given: matplotlib warns when "best" by default takes > 1 s)
    fig.suptitle(f"LuGre VFCC under {amplitude * 1e3:g} mm, {frequency:g} Hz harmonic motion (ASSUMED parameters)")
    return fig
