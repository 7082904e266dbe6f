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
import os
import pickle
import queue
import subprocess
import sys
import threading
import traceback
from collections.abc import Iterator, Sequence
from concurrent.futures import Future
from pathlib import Path
from types import TracebackType
from typing import IO, Any

from matplotlib.backends.backend_agg import FigureCanvasAgg, RendererAgg
from matplotlib.figure import Figure
from matplotlib.font_manager import FontProperties, fontManager, get_font

from vfcc.errors import InvalidInputError

from ._pipes import close, receive, send

#: Helper processes that draw a report's figures by default (ASSUMED: the two cores of the machine the
#: study targets; each costs ≈ 70 MB and ≈ 2 s of CPU to start, see ``benchmarks/README.md``, "Figures").
FIGURE_PROCESSES = 2
#: Most helper processes accepted (a report has about ten figures).
MAX_FIGURE_PROCESSES = 8


#: zlib level of the PNG files (PIL's default is 6): the same pixels, ≈ 17 % less encoding CPU for
#: ≈ 1 % larger files (ASSUMED trade-off; level 3 saves ≈ 5 % more CPU for 18 % larger files; measured
#: on the study's 7 figures at 300 dpi, ``benchmarks/README.md``, "Figures").
#: ``pil_kwargs={"compress_level": ...}`` overrides it.
PNG_COMPRESS_LEVEL = 4
#: PNG row filter of every row (ASSUMED: 2, "Up", the difference to the row above; PIL tries all five per
#: row and keeps the smallest, which takes ≈ 2/3 of its encoding CPU): the same pixels, ≈ 3× less
#: encoding CPU, files of the study's figures within ≈ 2 % (``benchmarks/README.md``, "Figures").
PNG_ROW_FILTER = 2
#: libdeflate level (the ``deflate`` package, 1–12) of the zlib stream of the PNGs :func:`png_file` writes
#: (ASSUMED: 6, libdeflate's default): the same pixels, ≈ half the CPU of zlib at :data:`PNG_COMPRESS_LEVEL`
#: and ≈ 4 % smaller files (the study's 7 figures: 0.65 → 0.36 s CPU, 2.05 → 1.96 MB; ``benchmarks/README.md``,
#: "Figures"). :data:`PNG_COMPRESS_LEVEL` stays the zlib level of the PIL path (``pil_kwargs``, non-Latin-1 text).
PNG_DEFLATE_LEVEL = 6


class CachingRendererAgg(RendererAgg):
    """The Agg renderer, remembering each font's line height metrics and resized in place.

    Matplotlib lays out every text by reading its font's OS/2 (or hhea) and head tables (≈ 0.15 ms a
    text, several thousand layouts per report figure); this renderer computes them once per font
    properties, by matplotlib's own formula, through the renderer hook ``_get_font_height_metrics``
    that matplotlib calls when a renderer has it (3.11 does; a version that does not changes nothing).
    :meth:`resize` keeps the object, so matplotlib's own text-size cache (one per renderer object)
    serves the second draw of ``savefig(bbox_inches="tight")`` as well.
    """

    def __init__(self, width: float, height: float, dpi: float) -> None:
        super().__init__(width, height, dpi)
        self._height_metrics: dict[tuple[object, float], tuple[float | None, float | None, float | None]] = {}

    def resize(self, width: float, height: float, dpi: float) -> None:
        """A new, cleared canvas of ``width`` × ``height`` pixels at ``dpi``; the caches stay."""
        cache = self._height_metrics
        self.__init__(width, height, dpi)  # type: ignore[misc]
        self._height_metrics = cache

    def _get_font_height_metrics(self, prop: FontProperties) -> tuple[float | None, float | None, float | None]:
        """``(ascent, descent, line gap)`` [px] of the font of ``prop`` at this renderer's dpi.

        The computation of ``matplotlib.text.Text._get_layout`` (the font's typographic metrics
        scaled by size and dpi), cached; ``(None, None, None)``: the font has no such tables and
        matplotlib measures a sample text instead, as it would without this hook.
        """
        key = (prop.copy(), self.dpi)
        if key not in self._height_metrics:
            self._height_metrics[key] = _font_height_metrics(prop, self.dpi)
        return self._height_metrics[key]


def _font_height_metrics(prop: FontProperties, dpi: float) -> tuple[float | None, float | None, float | None]:
    """matplotlib's line metrics of ``prop``'s font [px]: ascent, descent, line gap (see the caller)."""
    font = get_font(fontManager._find_fonts_by_props(prop))
    get_table: Any = font.get_sfnt_table  # (typed per table name in matplotlib's stubs)
    for table_name, gap_key, ascent_key, descent_key in (("OS/2", "sTypoLineGap", "sTypoAscender", "sTypoDescender"),
                                                         ("hhea", "lineGap", "ascent", "descent")):  # fmt: skip
        table = get_table(table_name)
        if table is None:
            continue
        scale = 1 / get_table("head")["unitsPerEm"] * prop.get_size_in_points() * dpi / 72
        return table[ascent_key] * scale, -table[descent_key] * scale, table[gap_key] * scale
    return None, None, None


class OpaqueAggCanvas(FigureCanvasAgg):
    """The Agg canvas, except that a PNG whose pixels are all opaque is written as RGB (no alpha channel).

    The pixels are the same; matplotlib's own PNG is always RGBA, and dropping the constant alpha makes
    the file ≈ 10 % smaller and its encoding ≈ 25 % faster (measured on the study's figures at 300 dpi).
    A figure with transparent pixels is written as RGBA, as by matplotlib. It draws with one
    :class:`CachingRendererAgg`, resized for each new size, and writes PNGs at zlib level
    :data:`PNG_COMPRESS_LEVEL`.
    """

    def get_renderer(self) -> RendererAgg:
        """The canvas' renderer, at the figure's current pixel size and dpi (the same object throughout)."""
        w, h = self.get_width_height(physical=True)
        key = (w, h, self.figure.dpi)
        if self._lastKey != key:
            renderer = getattr(self, "renderer", None)
            if isinstance(renderer, CachingRendererAgg):
                renderer.resize(w, h, self.figure.dpi)
            else:
                self.renderer = CachingRendererAgg(w, h, self.figure.dpi)
            self._lastKey = key
        return self.renderer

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
        from matplotlib import cbook

        FigureCanvasAgg.draw(self)
        rgba = np.asarray(self.buffer_rgba())
        text = {key: value for key, value in {"Software": f"Matplotlib version{matplotlib.__version__}, "
                                                          "https://matplotlib.org/", **(metadata or {})}.items()
                if value is not None}  # fmt: skip
        opaque = rgba[..., 3].min() == 255
        dpi = self.figure.dpi
        if not pil_kwargs and all(_latin1(k) and _latin1(v) for k, v in text.items()):  # the common case
            with cbook.open_file_cm(filename_or_obj, "wb") as file:
                file.write(png_file(rgba, dpi, text, channels=3 if opaque else 4))
            return
        from PIL import Image, PngImagePlugin

        info = PngImagePlugin.PngInfo()
        for key, value in text.items():
            info.add_text(key, value)
        image = Image.frombuffer("RGBA", (rgba.shape[1], rgba.shape[0]), rgba, "raw", "RGBA", 0, 1)
        if opaque:  # opaque: RGB
            image = image.convert("RGB")
        image.save(filename_or_obj, **{"format": "png", "dpi": (dpi, dpi), "pnginfo": info,
                                       "compress_level": PNG_COMPRESS_LEVEL, **(pil_kwargs or {})})  # fmt: skip


def _latin1(text: str) -> bool:
    """``text`` fits a PNG tEXt chunk (Latin-1)."""
    try:
        text.encode("latin-1")
    except UnicodeEncodeError:
        return False
    return True


def png_file(pixels: Any, dpi: float, text: dict[str, str], *, channels: int | None = None) -> bytes:
    """A PNG file of ``pixels`` (height × width × 3 RGB or 4 RGBA, uint8) at ``dpi`` with Latin-1 ``text``.

    Every row is filtered with :data:`PNG_ROW_FILTER` ("Up": the bytes minus those of the row above,
    modulo 256; the first row is as is) and deflated in one zlib stream by libdeflate at
    :data:`PNG_DEFLATE_LEVEL`; chunks IHDR, pHYs (``dpi`` as pixels per metre, rounded as PIL does), tEXt,
    IDAT, IEND (PNG specification, 2nd edition, §§ 5, 9, 11). Any PNG reader gives back the pixels exactly.
    ``channels``: write only the first 3 (RGB) or 4 (RGBA) channels of ``pixels`` (default: all of them),
    e.g. the RGB of an opaque RGBA canvas (its rows are differenced whole, which is cheaper than a
    strided RGB view's).
    """
    import struct
    import zlib

    import deflate
    import numpy as np

    height, width = pixels.shape[:2]
    channels = pixels.shape[2] if channels is None else channels
    if channels not in (3, 4) or channels > pixels.shape[2]:
        raise InvalidInputError("channels", channels, f"3 (RGB) or 4 (RGBA), at most the {pixels.shape[2]} of pixels")
    rows = np.empty((height, width * channels + 1), np.uint8)
    rows[:, 0] = PNG_ROW_FILTER
    filtered = rows[:, 1:].reshape(height, width, channels)  # (a view of the rows after their filter byte)
    if channels == pixels.shape[2]:
        filtered[0] = pixels[0]
        np.subtract(pixels[1:], pixels[:-1], out=filtered[1:])  # uint8: modulo 256
    else:  # byte-wise differences: those of the kept channels are the same, taken from every channel
        up = np.empty_like(pixels)
        up[0] = pixels[0]
        np.subtract(pixels[1:], pixels[:-1], out=up[1:])
        filtered[...] = up[..., :channels]

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    data = bytes(deflate.zlib_compress(rows.data, PNG_DEFLATE_LEVEL))
    per_metre = int(dpi / 0.0254 + 0.5)
    header = struct.pack(">IIBBBBB", width, height, 8, 2 if channels == 3 else 6, 0, 0, 0)  # 8 bit, RGB/RGBA
    return b"".join([b"\x89PNG\r\n\x1a\n", chunk(b"IHDR", header),
                     chunk(b"pHYs", struct.pack(">IIB", per_metre, per_metre, 1)),
                     *(chunk(b"tEXt", k.encode("latin-1") + b"\0" + v.encode("latin-1")) for k, v in text.items()),
                     chunk(b"IDAT", data), chunk(b"IEND", b"")])  # fmt: skip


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


class HelperStopped(RuntimeError):
    """A helper process ended before it sent a figure back (killed, out of memory)."""


def warm_up(dpi: float) -> None:
    """Draw (and drop) a small figure like the report's at ``dpi``: fonts, mathtext and matplotlib's caches
    are loaded before the first real figure, e.g. while the caller still runs its study."""
    fig = Figure(figsize=(2.0, 1.5), layout="constrained")
    ax = fig.add_subplot()
    ax.plot([0.0, 1.0], [0.0, 1.0], label="a")
    ax.set_xlabel(r"$\Delta_{max}$ [%]")
    ax.set_title("b", fontsize=10)
    ax.annotate("c", (0.5, 0.5), fontsize=8, bbox={"boxstyle": "round,pad=0.2", "fc": "white"})
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="best")
    fig.suptitle("d")
    figure_bytes(fig, ("png",), dpi)


def serve(requests: IO[bytes], replies: IO[bytes], *, warm_up_dpi: float | None = None) -> None:
    """Helper side of :class:`FigureRenderer`: render each ``(pickled figure, formats, dpi)`` request.

    Each reply is ``("ok", {format: bytes})`` or ``("error", exception)``, the exception carrying the
    helper's traceback as a note; returns when ``requests`` ends. ``warm_up_dpi``: first run
    :func:`warm_up` at that dpi (a failure there is printed to stderr; the figures still come).
    """
    if warm_up_dpi is not None:
        try:
            warm_up(warm_up_dpi)
        except Exception:
            traceback.print_exc()
    while True:
        try:
            blob, formats, dpi = receive(requests)
        except EOFError:
            return
        try:
            reply: tuple[str, object] = ("ok", figure_bytes(pickle.loads(blob), formats, dpi))
        except Exception as exc:
            exc.add_note(f"in the helper process:\n{traceback.format_exc()}")
            try:
                pickle.dumps(exc)
            except Exception:
                exc = RuntimeError(f"{type(exc).__name__}: {exc}\n{traceback.format_exc()}")
            reply = ("error", exc)
        send(replies, reply)


def check_processes(processes: object, *, field: str = "figure_processes") -> int:
    """``processes`` as an int in 0 … :data:`MAX_FIGURE_PROCESSES`, else :class:`InvalidInputError`."""
    if isinstance(processes, bool) or not isinstance(processes, int) or not 0 <= processes <= MAX_FIGURE_PROCESSES:
        raise InvalidInputError(field, processes, f"an integer 0 (draw in this process) … {MAX_FIGURE_PROCESSES}")
    return processes


class FigureRenderer:
    """Renders figures to bytes in ``processes`` helper processes (0: in this process, at submit).

    Use as a context manager: :meth:`submit` each figure (it may be closed or dropped afterwards), then
    :meth:`results` yields ``(name, {format: bytes})`` in submission order. Leaving the context normally
    waits for the helpers to end; leaving it on an error or Ctrl-C stops them at once and drops what is
    not drawn yet. Entering starts the helpers, which then import matplotlib and :func:`warm_up` (≈ 1.5–2 s
    of CPU each): entering early, e.g. before a study whose report follows, overlaps that with the study.

    The helpers are ``python -m vfcc.report.render`` subprocesses (not ``multiprocessing``: a script that
    calls :func:`vfcc.study.report.write_report` needs no ``if __name__ == "__main__"`` guard); each is
    fed by one thread of this process, in turn from one queue of figures.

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
        self._helpers: list[subprocess.Popen[bytes]] = []
        self._threads: list[threading.Thread] = []
        self._queue: queue.Queue[tuple[bytes, Future[dict[str, bytes]]] | None] = queue.Queue()
        self._jobs: list[tuple[str, Future[dict[str, bytes]] | dict[str, bytes]]] = []
        self._drawn_here: set[int] = set()  # ids of the futures that results(draw_here=True) drew here

    @property
    def submitted(self) -> int:
        """Figures submitted so far."""
        return len(self._jobs)

    def __enter__(self) -> FigureRenderer:
        from vfcc._signals import children_ignore_sigint

        if not self.processes:
            return self
        env = dict(os.environ, PYTHONPATH=os.pathsep.join([_PACKAGE_ROOT, os.environ.get("PYTHONPATH", "")]))
        env.update({k: v for k, v in _HELPER_THREADS.items() if k not in os.environ})
        with children_ignore_sigint():  # the helpers inherit an ignored SIGINT: Ctrl-C is the caller's
            for _ in range(self.processes):
                helper = subprocess.Popen([sys.executable, "-m", "vfcc.report.render", repr(float(self.dpi))],
                                          stdin=subprocess.PIPE, stdout=subprocess.PIPE, env=env)  # fmt: skip
                self._helpers.append(helper)
                thread = threading.Thread(target=self._feed, args=(helper,), daemon=True, name="vfcc-figures")
                thread.start()
                self._threads.append(thread)
        return self

    def _feed(self, helper: subprocess.Popen[bytes]) -> None:
        """Thread: send the queued figures to ``helper`` one at a time and set their futures."""
        assert helper.stdin is not None and helper.stdout is not None
        while (job := self._queue.get()) is not None:
            blob, future = job
            if not future.set_running_or_notify_cancel():
                continue
            try:
                send(helper.stdin, (blob, self.formats, self.dpi))
                status, value = receive(helper.stdout)
            except (OSError, EOFError) as exc:
                future.set_exception(HelperStopped(f"helper process {helper.pid} stopped: {exc}"))
                continue
            if status == "ok":
                future.set_result(value)
            else:
                future.set_exception(value)

    def __exit__(
        self, kind: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        if not self._helpers:
            return
        if kind is not None:  # drop what is not drawn yet and stop the helpers now
            for _, job in self._jobs:
                if isinstance(job, Future):
                    job.cancel()
            for helper in self._helpers:
                helper.kill()
        for _ in self._threads:
            self._queue.put(None)
        for thread in self._threads:
            thread.join()
        for helper in self._helpers:
            close(helper)
        self._helpers, self._threads = [], []

    def submit(self, name: str, fig: Figure) -> None:
        """Queue ``fig`` under ``name`` (rendered at once when there are no helper processes)."""
        if not self._helpers:
            self._jobs.append((name, figure_bytes(fig, self.formats, self.dpi)))
            return
        future: Future[dict[str, bytes]] = Future()
        self._queue.put((pickle.dumps(fig, protocol=pickle.HIGHEST_PROTOCOL), future))
        self._jobs.append((name, future))

    def results(self, *, draw_here: bool = False) -> Iterator[tuple[str, dict[str, bytes]]]:
        """``(name, {format: bytes})`` of every submitted figure, in submission order.

        Parameters
        ----------
        draw_here:
            While a figure is not back yet, draw figures that no helper has taken yet in this process
            (the same bytes: each is drawn from its pickled copy, as in a helper).

        Raises
        ------
        RuntimeError
            A figure failed in its helper or here (the error, with the helper's traceback, is the cause)
            or a helper stopped.
        """
        for name, job in self._jobs:
            if isinstance(job, dict):
                yield name, job
                continue
            while draw_here and not job.done() and self._draw_one_here():
                pass
            try:
                yield name, job.result()
            except HelperStopped as exc:
                why = f"the helper process drawing figure {name!r} stopped (killed, out of memory?)"
                raise RuntimeError(why) from exc
            except Exception as exc:
                where = "in this process" if id(job) in self._drawn_here else "in its helper process"
                raise RuntimeError(f"figure {name!r} could not be drawn {where}: {exc}") from exc

    def _draw_one_here(self) -> bool:
        """Draw the next queued figure here (False: the queue is empty)."""
        try:
            job = self._queue.get_nowait()
        except queue.Empty:
            return False
        if job is None:  # (only queued when leaving the context) leave it for a helper's thread
            self._queue.put(None)
            return False
        blob, future = job
        if future.set_running_or_notify_cancel():
            self._drawn_here.add(id(future))
            try:
                future.set_result(figure_bytes(pickle.loads(blob), self.formats, self.dpi))
            except Exception as exc:
                future.set_exception(exc)
        return True


#: Folder holding the ``vfcc`` package: first on the helpers' ``PYTHONPATH`` (they run this same code).
_PACKAGE_ROOT = str(Path(__file__).resolve().parents[2])
#: Thread pools of the numerical libraries in a helper (it draws; a BLAS pool per core only costs memory).
_HELPER_THREADS = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


if __name__ == "__main__":  # a helper: requests on stdin, replies on the original stdout (prints go to stderr)
    _replies = os.fdopen(os.dup(sys.stdout.fileno()), "wb")
    os.dup2(sys.stderr.fileno(), sys.stdout.fileno())
    serve(sys.stdin.buffer, _replies, warm_up_dpi=float(sys.argv[1]) if len(sys.argv) > 1 else None)
