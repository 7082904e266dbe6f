"""Figures rendered in helper processes: the same pixels as matplotlib's own ``savefig`` here, errors named."""

from __future__ import annotations

import io
import os
from pathlib import Path

import numpy as np
import pytest
from matplotlib.figure import Figure
from PIL import Image

from vfcc.errors import InvalidInputError
from vfcc.report.figures import save_figure
from vfcc.report.render import FigureRenderer, OpaqueAggCanvas, figure_bytes, png_file


def _spectra_like() -> Figure:
    """Constrained layout, a legend outside the axes, an annotation in a box, mathtext: what the report uses."""
    fig = Figure(figsize=(6.4, 5.6), layout="constrained")
    ax = fig.add_subplot()
    t = np.geomspace(0.05, 6.0, 120)
    for k in range(4):
        ax.plot(t, np.exp(-t) * (k + 1), lw=0.9, label=f"motion {k} [record, SF {k + 1:.2f}] and a long label")
    ax.axvline(1.2, color="0.4", lw=0.8, ls=":")
    ax.annotate(" T1 = 1.20 s", (1.2, 0.5), xycoords=("data", "axes fraction"), fontsize=8,
                bbox={"boxstyle": "round,pad=0.2", "fc": "white", "ec": "0.6", "lw": 0.5})  # fmt: skip
    ax.set_ylabel(r"$\Delta_{max}$ [%]")
    fig.legend(*ax.get_legend_handles_labels(), loc="outside lower center", ncol=2, fontsize=7, frameon=False)
    return fig


def _loops() -> Figure:
    """Two panels of closed loops with a legend placed where it hides the least ("best"), as Figure 2."""
    fig = Figure(figsize=(9.0, 3.8), layout="constrained")
    phase = np.linspace(0.0, 2 * np.pi, 2000)
    for ax in fig.subplots(1, 2):
        for k in range(1, 4):
            ax.plot(13 * np.sin(phase), k * np.tanh(5 * np.cos(phase)), label=f"F_c = {k:g} kN")
        ax.set_xlabel("displacement x [mm]")
        ax.legend(fontsize="small")
    fig.suptitle("loops")
    return fig


def _figures() -> dict[str, Figure]:
    return {"loops": _loops(), "spectra": _spectra_like()}


def _helpers_alive() -> list[int]:
    """Process ids of this process' children running ``vfcc.report.render`` (Linux /proc; [] elsewhere)."""
    alive = []
    for entry in Path("/proc").glob("[0-9]*"):
        try:
            parent = int((entry / "stat").read_text().rsplit(")", 1)[1].split()[1])
            command = (entry / "cmdline").read_bytes()
        except (OSError, IndexError, ValueError):
            continue
        if parent == os.getpid() and b"vfcc.report.render" in command:
            alive.append(int(entry.name))
    return alive


def _pixels(png: bytes) -> np.ndarray:
    with Image.open(io.BytesIO(png)) as img:
        return np.asarray(img.convert("RGBA"))


def test_helpers_give_the_pixels_of_savefig_in_this_process(tmp_path: Path) -> None:
    direct = {}
    for name, fig in _figures().items():  # matplotlib's own call, as the report made it before the helpers
        fig.savefig(tmp_path / f"{name}.png", dpi=120, bbox_inches="tight")
        direct[name] = _pixels((tmp_path / f"{name}.png").read_bytes())
    for processes, formats in ((0, ("png",)), (2, ("png", "svg"))):
        with FigureRenderer(processes, formats, 120) as renderer:
            for name, fig in _figures().items():
                renderer.submit(name, fig)
            got = dict(renderer.results())
        assert list(got) == ["loops", "spectra"]
        for name, images in got.items():
            assert tuple(images) == formats
            pixels = _pixels(images["png"])
            assert pixels.shape == direct[name].shape and pixels.shape[0] > 400
            assert np.array_equal(pixels, direct[name]), (processes, name)
    assert images["svg"].lstrip().startswith(b"<?xml")
    assert not _helpers_alive()  # the helpers ended with the context


def test_save_figure_writes_each_format_at_300_dpi(tmp_path: Path) -> None:
    paths = save_figure(Figure(figsize=(2, 1.5)), tmp_path / "fig", ("png", "pdf"))
    assert [p.name for p in paths] == ["fig.png", "fig.pdf"]
    with Image.open(paths[0]) as img:
        assert round(img.info["dpi"][0]) == 300
    assert paths[1].read_bytes().startswith(b"%PDF")
    assert paths[0].read_bytes() == figure_bytes(Figure(figsize=(2, 1.5)), ("png",), 300)["png"]


def _broken() -> Figure:
    fig = Figure()
    fig.add_subplot().set_title(r"$\notacommand{x}$")  # mathtext fails when drawn, not when set
    return fig


def test_a_figure_failing_in_a_helper_is_a_clear_error_naming_it() -> None:
    with FigureRenderer(1, ("png",), 100) as renderer:
        renderer.submit("good", Figure(figsize=(2, 1.5)))
        renderer.submit("figure_x", _broken())
        results = renderer.results()
        assert next(results)[0] == "good"
        assert _helpers_alive()
        with pytest.raises(RuntimeError, match="figure 'figure_x' could not be drawn in its helper") as info:
            next(results)
    assert isinstance(info.value.__cause__, ValueError)  # matplotlib's own error, with the helper's traceback
    assert "in the helper process" in "".join(getattr(info.value.__cause__, "__notes__", []))
    assert not _helpers_alive()
    with FigureRenderer(0, ("png",), 100) as renderer, pytest.raises(ValueError):
        renderer.submit("figure_x", _broken())  # drawn here: matplotlib's own error, at once


@pytest.mark.parametrize("bad", [-1, 9, 1.5, "2", True])
def test_bad_process_counts_are_rejected_before_any_work(bad: object) -> None:
    with pytest.raises(InvalidInputError, match="figure_processes"):
        FigureRenderer(bad, ("png",), 300)  # type: ignore[arg-type]


def test_opaque_figures_are_written_as_rgb_and_transparent_ones_keep_their_alpha() -> None:
    opaque, clear = Figure(figsize=(2, 1.5)), Figure(figsize=(2, 1.5), facecolor="none")
    for fig in (opaque, clear):
        fig.add_subplot().plot([0, 1], [1, 0])
    with Image.open(io.BytesIO(figure_bytes(opaque, ("png",), 100)["png"])) as img:
        assert img.mode == "RGB" and img.info["Software"].startswith("Matplotlib")
    with Image.open(io.BytesIO(figure_bytes(clear, ("png",), 100)["png"])) as img:
        assert img.mode == "RGBA" and np.asarray(img)[..., 3].min() == 0


def test_a_killed_helper_is_a_clear_error() -> None:
    with FigureRenderer(1, ("png",), 100) as renderer:
        (pid,) = _helpers_alive()
        os.kill(pid, 9)
        renderer.submit("figure_y", Figure(figsize=(2, 1.5)))
        with pytest.raises(RuntimeError, match="helper process drawing figure 'figure_y' stopped"):
            list(renderer.results())
    assert not _helpers_alive()


def test_a_helper_killed_while_drawing_is_a_typed_error_naming_the_figure_and_the_signal() -> None:
    from vfcc.errors import HelperProcessError

    with FigureRenderer(1, ("png",), 100) as renderer:
        renderer.check_helpers()  # alive
        (pid,) = _helpers_alive()
        os.kill(pid, 9)
        renderer.submit("figure_z", Figure(figsize=(2, 1.5)))
        with pytest.raises(HelperProcessError) as stopped:
            list(renderer.results())
        with pytest.raises(HelperProcessError, match=f"drawing figures stopped \\(process {pid}, signal 9"):
            renderer.check_helpers()
    assert (stopped.value.task, stopped.value.pid, stopped.value.returncode) == ("drawing figure 'figure_z'", pid, -9)
    assert str(stopped.value) == (f"the helper process drawing figure 'figure_z' stopped (process {pid}, signal 9, "
                                  "SIGKILL: killed, e.g. by the system when it ran short of memory)")  # fmt: skip
    assert not _helpers_alive()


def test_cached_font_metrics_lay_out_text_as_matplotlib_does() -> None:
    """The renderer's cached line metrics give matplotlib's own text layout (its renderer has no such cache)."""
    from matplotlib.backends.backend_agg import RendererAgg
    from matplotlib.text import Text

    from vfcc.report.render import CachingRendererAgg

    fig = Figure(figsize=(3, 2), dpi=300)
    texts = [Text(0.1, 0.2, "one line", fontsize=7), Text(0, 0, "two\nlines", fontsize=11, linespacing=1.6),
             Text(0, 0, r"$\Delta_{max}$ [%]", fontsize=9, fontfamily="serif"),
             Text(0, 0, "bold\nthree\nlines", fontweight="bold", fontsize=13, rotation=30)]  # fmt: skip
    plain, cached = RendererAgg(900, 600, 300), CachingRendererAgg(900, 600, 300)
    for text in texts:
        text.set_figure(fig)
        assert repr(text._get_layout(cached)) == repr(text._get_layout(plain))
        assert repr(text._get_layout(cached)) == repr(text._get_layout(plain))  # from the cache
    assert cached._height_metrics  # the hook was used
    cached.resize(300, 200, 300)
    assert cached.get_canvas_width_height() == (300, 200) and cached._height_metrics


def test_figures_drawn_here_while_waiting_are_the_helpers_pixels(tmp_path: Path) -> None:
    """``results(draw_here=True)``: this process draws queued figures too; every image is savefig's."""
    figures = {f"{name}{k}": fig for k in range(3) for name, fig in _figures().items()}
    direct = {}
    for name, fig in figures.items():
        fig.savefig(tmp_path / f"{name}.png", dpi=120, bbox_inches="tight")
        direct[name] = _pixels((tmp_path / f"{name}.png").read_bytes())
    with FigureRenderer(1, ("png",), 120) as renderer:
        for name, fig in figures.items():
            renderer.submit(name, fig)
        got = dict(renderer.results(draw_here=True))
        drawn_here = len(renderer._drawn_here)
    assert list(got) == list(figures)
    assert 1 <= drawn_here < len(figures)  # the helper (still starting) took at least the first one
    for name, images in got.items():
        assert np.array_equal(_pixels(images["png"]), direct[name]), name
    assert not _helpers_alive()


def test_a_figure_failing_here_while_waiting_is_a_clear_error_naming_it() -> None:
    with FigureRenderer(1, ("png",), 100) as renderer:
        renderer.submit("slow", _loops())  # the helper takes it (and starts first)
        renderer.submit("figure_z", _broken())
        with pytest.raises(RuntimeError, match=r"figure 'figure_z' could not be drawn (in this process|in its helper)"):
            list(renderer.results(draw_here=True))
    assert not _helpers_alive()


def test_helpers_warm_up_before_the_first_figure() -> None:
    """A helper draws its warm-up figure at start (so a renderer entered early is ready); the API is unchanged."""
    from vfcc.report.render import warm_up

    warm_up(72)  # (drawn in this process here: it must not fail)
    with FigureRenderer(1, ("png",), 100) as renderer:
        renderer.submit("good", Figure(figsize=(2, 1.5)))
        assert [name for name, _ in renderer.results()] == ["good"]


@pytest.mark.parametrize("channels", [3, 4])
def test_png_file_gives_back_the_pixels_dpi_and_text(channels: int) -> None:
    """Written by :func:`png_file`, read by PIL: the same bytes of every pixel (row differences wrap modulo 256)."""
    pixels = np.random.default_rng(1).integers(0, 256, (41, 29, channels), dtype=np.uint8)
    pixels[7:12] = 255  # runs of equal rows too
    with Image.open(io.BytesIO(png_file(pixels, 300.0, {"Software": "vfcc", "Title": "é"}))) as img:
        img.load()
        assert img.mode == ("RGB" if channels == 3 else "RGBA") and np.array_equal(np.asarray(img), pixels)
        assert img.info["Software"] == "vfcc" and img.info["Title"] == "é" and round(img.info["dpi"][0]) == 300


def test_png_file_of_the_rgb_of_rgba_pixels_and_bad_channels() -> None:
    """``channels=3`` of RGBA pixels (an opaque canvas): PIL reads back their RGB; other counts are refused."""
    from vfcc.errors import InvalidInputError

    rgba = np.random.default_rng(2).integers(0, 256, (23, 31, 4), dtype=np.uint8)
    with Image.open(io.BytesIO(png_file(rgba, 72.0, {}, channels=3))) as img:
        assert img.mode == "RGB" and np.array_equal(np.asarray(img), rgba[..., :3])
    for pixels, channels in ((rgba, 2), (rgba[..., :3], 4)):
        with pytest.raises(InvalidInputError, match="channels"):
            png_file(pixels, 72.0, {}, channels=channels)


def test_pil_options_and_non_latin1_text_still_go_through_pil() -> None:
    fig = Figure(figsize=(1.0, 1.0))
    fig.add_subplot().plot([0, 1])
    OpaqueAggCanvas(fig)
    for kwargs in ({"pil_kwargs": {"compress_level": 1}}, {"metadata": {"Title": "Δ drift"}}):
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=50, **kwargs)  # type: ignore[arg-type]
        with Image.open(buf) as img:
            assert img.size == (50, 50) and img.mode == "RGB"
            if "metadata" in kwargs:
                assert img.info["Title"] == "Δ drift"
