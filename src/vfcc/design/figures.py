"""Figures 6 and 7 of the paper: predicted peak responses against the tuning ratio f.

(a) peak drift ratio Delta_max under wind and earthquake, (b) peak wind acceleration a_max,
(c) peak cladding displacement relative to the structure l_cr,max under wind and earthquake; each with
its objective (horizontal line) and the chosen f (vertical line), optionally the paper's f.

Matplotlib's object API only (``matplotlib.figure.Figure`` with the Agg canvas); nothing is shown.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from .procedure import MILLI_G, Design


def design_figure(design: Design, *, paper_f: float | None = None, title: str | None = None) -> Figure:
    """The three-panel figure (paper Figures 6 and 7) of a design's f sweep.

    Parameters
    ----------
    design: a :class:`~vfcc.design.procedure.Design` from the full procedure (with a sweep over f).
    paper_f: the paper's chosen f to mark as well (1.29 / 1.94), or None.
    title: figure title (default: the building name).
    """
    sw = design.sweep
    obj = design.objectives
    fig = Figure(figsize=(11.0, 3.6), layout="constrained")
    FigureCanvasAgg(fig)
    ax_d, ax_a, ax_c = fig.subplots(1, 3)
    order = np.argsort(sw.f)
    f = sw.f[order]

    ax_d.plot(f, 100 * sw.wind_drift[order], label="wind")
    ax_d.plot(f, 100 * sw.seismic_drift[order], label="seismic")
    ax_d.axhline(100 * obj.wind_drift, ls="--", lw=0.8, color="C0", label="wind objective")
    ax_d.axhline(100 * obj.seismic_drift, ls="--", lw=0.8, color="C1", label="seismic objective")
    ax_d.set_ylabel(r"$\Delta_{max}$ [%]")
    ax_d.set_title("(a) peak drift ratio")

    ax_a.plot(f, sw.wind_accel[order] / MILLI_G, color="C0", label="wind")
    ax_a.axhline(design.wind_accel_limit / MILLI_G, ls="--", lw=0.8, color="C0", label="$a_p$ (eq. 27)")
    ax_a.set_ylabel(r"$a_{max}$ [milli-g]")
    ax_a.set_title("(b) peak wind acceleration")

    ax_c.plot(f, sw.wind_cladding[order], label="wind")
    ax_c.plot(f, sw.seismic_cladding[order], label="seismic")
    ax_c.axhline(obj.l_cr * design.options.clearance_margin, ls="--", lw=0.8, color="k", label="$l_{cr}$")
    ax_c.set_ylabel(r"$l_{cr,max}$ [m]")
    ax_c.set_title("(c) peak cladding displacement")
    top = float(np.nanmax([3.0 * obj.l_cr, 1e-3]))
    ax_c.set_ylim(0.0, top)

    for ax in (ax_d, ax_a, ax_c):
        ax.axvline(design.f, color="k", lw=1.0, label=f"chosen f = {design.f:.2f}")
        if paper_f is not None:
            ax.axvline(paper_f, color="0.5", lw=1.0, ls=":", label=f"paper f = {paper_f:.2f}")
        ax.set_xlabel("tuning ratio f [-]")
        ax.grid(True, lw=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(title or f"{design.building}: predicted peak responses against f")
    return fig


def save_design_figure(design: Design, path: str | Path, *, paper_f: float | None = None, dpi: int = 150) -> Path:
    """Write :func:`design_figure` to ``path`` (format from the suffix, e.g. .png, .pdf); returns the path."""
    out = Path(path)
    design_figure(design, paper_f=paper_f).savefig(out, dpi=dpi)
    return out
