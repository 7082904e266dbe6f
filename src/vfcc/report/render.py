"""Figures rendered to image bytes, here or in helper processes beside the caller.

Rendering (layout, drawing, PNG encoding) holds the GIL and a report's figures are independent, so
:class:`FigureRenderer` draws them in a few helper processes while the calling process builds the next
figure and writes the tables. A figure is pickled to its helper (its artists and data only, no canvas)
and the helper sends back the encoded files' bytes; only the calling process writes files, so an
interrupted run leaves nothing behind that a helper writes later.

The helpers are started with ``spawn`` (no fork of a process that may hold BLAS or numba threads) and
ignore Ctrl-C (the caller handles it). This module imports matplotlib and the standard library only: a
helper imports nothing else of vfcc (≈ 70 MB and ≈ 2 s of CPU each to start).
"""

from __future__ import annotations

import io
import pickle
from collections.abc import Iterator, Sequence
from concurrent.futures import Future, ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from types import TracebackType
from typing import Any

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from vfcc.errors import InvalidInputError

#: Helper processes that draw a report's figures by default (ASSUMED: the two cores of the machine the
#: study targets; each costs ≈ 70 MB and ≈ 2 s of CPU to start, see ``benchmarks/README.md``, "Figures").
FIGURE_PROCESSES = 2
#: Most helper processes accepted (a report has about ten figures).
MAX_FIGURE_PROCESSES = 8


class OpaqueAggCanvas(FigureCanvasAgg):
    """The Agg canvas, except that a PNG whose pixels are all opaque is written as RGB (no alpha channel).

    The pixels are the same; matplotlib's own PNG is always RGBA, and dropping the constant alpha makes
    the file ≈ 10 % smaller and its encoding ≈ 25 % faster (measured on the study's figures at 300 dpi).
    A figure with transparent pixels is written as RGBA, as by matplotlib.
    """

    def print_png(
        self, filename_or_obj: Any, *, metadata: dict[str, str] | None = None, pil_kwargs: dict[str, Any] | None = None,
        **applied: Any,
    ) -> None:  # fmt: skip
        """Draw and write the PNG (``metadata`` and ``pil_kwargs`` as in matplotlib's ``print_png``).

        ``applied``: what ``savefig`` passes to every print method (``dpi``, ``facecolor``, ``orientation``,
        ...); it has set them on the figure already, and the Agg canvas ignores them as well.
        """
        import matplotlib
        import numpy as np
        from PIL import Image, PngImagePlugin

        FigureCanvasAgg.draw(self)
        rgba = np.asarray(self.buffer_rgba())
        info = PngImagePlugin.PngInfo()
        for key, value in {"Software": f"Matplotlib version{matplotlib.__version__}, https://matplotlib.org/",
                           **(metadata or {})}.items():  # fmt: skip
            if value is not None:
                info.add_text(key, value)
        opaque = bool((rgba[..., 3] == 255).all())
        image = Image.fromarray(np.ascontiguousarray(rgba[..., :3]) if opaque else rgba)  # RGB or RGBA
        dpi = self.figure.dpi
        image.save(filename_or_obj, **{"format": "png", "dpi": (dpi, dpi), "pnginfo": info, **(pil_kwargs or {})})


def figure_bytes(fig: Figure, formats: Sequence[str], dpi: float) -> dict[str, bytes]:
    """The encoded file of ``fig`` in each format (``"png"``, ``"pdf"``, ``"svg"``), cropped to its content.

    Parameters
    ----------
    fig:
        The figure (given an :class:`OpaqueAggCanvas`).
    formats:
        File formats, in order.
    dpi:
        Resolution of raster output [1/inch].
    """
    if type(fig.canvas) is not OpaqueAggCanvas:
        OpaqueAggCanvas(fig)
    out = {}
    for fmt in formats:
        buf = io.BytesIO()
        fig.savefig(buf, format=fmt, dpi=dpi, bbox_inches="tight")
        out[fmt] = buf.getvalue()
    return out


def _render_pickled(blob: bytes, formats: Sequence[str], dpi: float) -> dict[str, bytes]:
    """Helper side of :class:`FigureRenderer`: unpickle a figure and render it."""
    return figure_bytes(pickle.loads(blob), formats, dpi)


def _started() -> None:
    """Nothing: makes the pool start a helper while SIGINT is ignored."""


def check_processes(processes: object, *, field: str = "figure_processes") -> int:
    """``processes`` as an int in 0 … :data:`MAX_FIGURE_PROCESSES`, else :class:`InvalidInputError`."""
    if isinstance(processes, bool) or not isinstance(processes, int) or not 0 <= processes <= MAX_FIGURE_PROCESSES:
        raise InvalidInputError(field, processes, f"an integer 0 (draw in this process) … {MAX_FIGURE_PROCESSES}")
    return processes


class FigureRenderer:
    """Renders figures to bytes in ``processes`` helper processes (0: in this process, at submit).

    Use as a context manager: :meth:`submit` each figure (it may be closed or dropped afterwards), then
    :meth:`results` yields ``(name, {format: bytes})`` in submission order. Leaving the context stops the
    helpers, after their current figure, and drops what is not drawn yet (an exception or Ctrl-C).

    Parameters
    ----------
    processes:
        Helper processes, 0 … :data:`MAX_FIGURE_PROCESSES`.
    formats:
        File formats of every figure (``"png"``, ``"pdf"``, ``"svg"``).
    dpi:
        Resolution of raster output [1/inch].
    """

    def __init__(self, processes: int, formats: Sequence[str], dpi: float) -> None:
        self.processes = check_processes(processes)
        self.formats = tuple(formats)
        self.dpi = dpi
        self._pool: ProcessPoolExecutor | None = None
        self._jobs: list[tuple[str, Future[dict[str, bytes]] | dict[str, bytes]]] = []

    def __enter__(self) -> FigureRenderer:
        if self.processes:
            import multiprocessing

            from vfcc._signals import children_ignore_sigint

            with children_ignore_sigint():  # the helpers inherit an ignored SIGINT (spawn starts them here)
                self._pool = ProcessPoolExecutor(self.processes, mp_context=multiprocessing.get_context("spawn"))
                for _ in range(self.processes):
                    self._pool.submit(_started)
        return self

    def __exit__(
        self, kind: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None

    def submit(self, name: str, fig: Figure) -> None:
        """Queue ``fig`` under ``name`` (rendered at once when there are no helper processes)."""
        if self._pool is None:
            self._jobs.append((name, figure_bytes(fig, self.formats, self.dpi)))
            return
        blob = pickle.dumps(fig, protocol=pickle.HIGHEST_PROTOCOL)
        self._jobs.append((name, self._pool.submit(_render_pickled, blob, self.formats, self.dpi)))

    def results(self) -> Iterator[tuple[str, dict[str, bytes]]]:
        """``(name, {format: bytes})`` of every submitted figure, in submission order.

        Raises
        ------
        RuntimeError
            A figure failed in its helper (the helper's error is the cause) or a helper stopped.
        """
        for name, job in self._jobs:
            if isinstance(job, dict):
                yield name, job
                continue
            try:
                yield name, job.result()
            except BrokenProcessPool as exc:
                why = f"the helper process drawing figure {name!r} stopped (killed, out of memory?)"
                raise RuntimeError(why) from exc
            except Exception as exc:
                raise RuntimeError(f"figure {name!r} could not be drawn in its helper process: {exc}") from exc
