"""Saving figures the same way everywhere: 300-dpi PNG, plus PDF or SVG on request; shared axis helpers.

Units used by every vfcc figure (one per quantity, stated on each axis): acceleration in g, drift ratio
in %, displacements in m (mm for the device loops of Figure 2), forces in kN, time in s, period in s.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from .drawing import figure_bytes
from .render import FIGURE_DPI, FIGURE_FORMATS, check_formats

__all__ = ["FIGURE_FORMATS", "check_formats", "integer_ticks", "save_figure", "write_figure_files"]


def save_figure(fig: Figure, stem: str | Path, formats: Sequence[str] = ("png",)) -> list[Path]:
    """Write ``fig`` as ``stem.png`` (300 dpi) and each other format in ``formats``; returns the paths."""
    return write_figure_files(figure_bytes(fig, check_formats(formats), FIGURE_DPI), stem)


def write_figure_files(images: Mapping[str, bytes], stem: str | Path) -> list[Path]:
    """Write each ``{format: bytes}`` of :func:`vfcc.report.drawing.figure_bytes` as ``stem.<format>``."""
    base = Path(stem)
    paths = []
    for fmt, data in images.items():
        path = base.with_name(f"{base.name}.{fmt}")
        path.write_bytes(data)
        paths.append(path)
    return paths


def integer_ticks(ax: Axes, axis: str = "y") -> None:
    """Only integer ticks on ``axis`` (floor and story numbers)."""
    target = ax.yaxis if axis == "y" else ax.xaxis
    target.set_major_locator(MaxNLocator(integer=True))
