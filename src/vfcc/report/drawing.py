"""Figures drawn to image bytes with matplotlib's Agg canvas: the helper processes' side of
:mod:`vfcc.report.render` (``python -m vfcc.report.render`` serves requests with :func:`serve`).

A canvas that caches font line metrics and writes opaque figures as RGB, a small PNG writer (one row
filter, libdeflate), :func:`figure_bytes` (a figure's encoded files) and the helper's loop. This module
imports matplotlib and the standard library only (numpy and the ``deflate`` package inside the PNG
writer): a helper imports nothing else of vfcc.
"""

from __future__ import annotations

import io
import pickle
import traceback
from collections.abc import Sequence
from typing import IO, Any

from matplotlib.backends.backend_agg import FigureCanvasAgg, RendererAgg
from matplotlib.figure import Figure
from matplotlib.font_manager import FontProperties, fontManager, get_font

from vfcc.errors import InvalidInputError

from ._pipes import receive, send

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
    """Helper side of :class:`vfcc.report.render.FigureRenderer`: render each ``(pickled figure, formats,
    dpi)`` request.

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
