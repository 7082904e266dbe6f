"""Figures rendered to image bytes in helper processes beside the caller: the caller's side.

Rendering (layout, drawing, PNG encoding) holds the GIL and a report's figures are independent, so
:class:`FigureRenderer` draws them in a few helper processes while the calling process builds the next
figure and writes the tables. A figure is pickled to its helper (its artists and data only, no canvas)
and the helper sends back the encoded files' bytes; only the calling process writes files, so an
interrupted run leaves nothing behind that a helper writes later.

The helpers are started with ``spawn`` (no fork of a process that may hold BLAS or numba threads) and
ignore Ctrl-C (the caller handles it); each runs ``python -m vfcc.report.render`` and draws with
:mod:`vfcc.report.drawing` (matplotlib). This module imports the standard library only, as do the
constants every figure's caller reads (:data:`FIGURE_DPI`, :data:`FIGURE_FORMATS` and
:func:`check_formats`, :data:`STUDY_FIGURE_PROCESSES`): a command can start its helpers *before* it
imports matplotlib and the study, and the helpers' imports (≈ 1.5–2 s of CPU each) overlap its own.
The drawing side's names (:func:`~vfcc.report.drawing.figure_bytes`, :func:`~vfcc.report.drawing.png_file`,
:class:`~vfcc.report.drawing.OpaqueAggCanvas`, ...) are importable from here too, loaded on first use.
"""

from __future__ import annotations

import importlib
import os
import pickle
import queue
import subprocess
import sys
import threading
from collections.abc import Iterable, Iterator, Sequence
from concurrent.futures import Future
from pathlib import Path
from types import TracebackType
from typing import TYPE_CHECKING, Any

from vfcc.errors import HelperProcessError, InvalidInputError

from ._pipes import close, receive, send, stopped

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from .drawing import (
        PNG_COMPRESS_LEVEL,
        PNG_DEFLATE_LEVEL,
        PNG_ROW_FILTER,
        CachingRendererAgg,
        OpaqueAggCanvas,
        figure_bytes,
        png_file,
        serve,
        warm_up,
    )

__all__ = [
    "FIGURE_DPI", "FIGURE_FORMATS", "FIGURE_PROCESSES", "MAX_FIGURE_PROCESSES", "PNG_COMPRESS_LEVEL",
    "PNG_DEFLATE_LEVEL", "PNG_ROW_FILTER", "STUDY_FIGURE_PROCESSES", "CachingRendererAgg", "FigureRenderer",
    "OpaqueAggCanvas", "check_formats", "check_processes", "figure_bytes", "png_file", "serve",
    "warm_up",
]  # fmt: skip

#: Resolution of every PNG figure vfcc writes [dots per inch] (publication grade).
FIGURE_DPI = 300
#: Formats ``--figure-format`` accepts (PNG is always written: the HTML report embeds it).
FIGURE_FORMATS: tuple[str, ...] = ("png", "pdf", "svg")

#: Helper processes that draw a report's figures by default (ASSUMED: the two cores of the machine the
#: study targets; each costs ≈ 70 MB and ≈ 2 s of CPU to start, see ``benchmarks/README.md``, "Figures").
FIGURE_PROCESSES = 2
#: Most helper processes accepted (a report has about ten figures).
MAX_FIGURE_PROCESSES = 8
#: Helper processes that draw the report's figures beside the study (``vfcc reproduce``,
#: :func:`vfcc.study.report.study_figures`; ASSUMED: one, since the study's threads use both cores and the
#: calling process draws too once the study is done; each helper holds ≈ 80–180 MB, see
#: ``benchmarks/README.md``, "Figures").
STUDY_FIGURE_PROCESSES = 1

#: Names of :mod:`vfcc.report.drawing` (matplotlib) that this module gives on first use (:func:`__getattr__`).
_DRAWING = frozenset({"CachingRendererAgg", "OpaqueAggCanvas", "PNG_COMPRESS_LEVEL", "PNG_DEFLATE_LEVEL",
                      "PNG_ROW_FILTER", "figure_bytes", "png_file", "serve", "warm_up"})  # fmt: skip


def __getattr__(name: str) -> Any:
    """The drawing side's names (:data:`_DRAWING`), imported from :mod:`vfcc.report.drawing` when first read."""
    if name in _DRAWING:
        return getattr(importlib.import_module(".drawing", __package__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def check_formats(formats: Iterable[str]) -> tuple[str, ...]:
    """Validated, de-duplicated formats with ``png`` first (:data:`FIGURE_FORMATS`), else InvalidInputError."""
    out = ["png"]
    for f in formats:
        name = str(f).lower().lstrip(".")
        if name not in FIGURE_FORMATS:
            raise InvalidInputError("figure_format", f, " | ".join(FIGURE_FORMATS))
        if name not in out:
            out.append(name)
    return tuple(out)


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
    not drawn yet. Entering starts the helpers, which then import matplotlib and
    :func:`~vfcc.report.drawing.warm_up` (≈ 1.5–2 s of CPU each): entering early, e.g. before a study whose
    report follows (or before importing it), overlaps that with the study.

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
        self._queue: queue.Queue[tuple[str, bytes, Future[dict[str, bytes]]] | None] = queue.Queue()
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
            name, blob, future = job
            if not future.set_running_or_notify_cancel():
                continue
            try:
                send(helper.stdin, (blob, self.formats, self.dpi))
                status, value = receive(helper.stdout)
            except (OSError, EOFError):  # it ended (killed, out of memory, crashed)
                future.set_exception(stopped(helper, f"drawing figure {name!r}"))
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

    def check_helpers(self) -> None:
        """HelperProcessError when a helper has ended before leaving the context (killed, out of memory):
        e.g. to stop a long computation whose figures it was to draw, rather than finish it in vain."""
        for helper in self._helpers:
            if helper.poll() is not None:
                raise HelperProcessError("drawing figures", helper.pid, helper.returncode)

    def submit(self, name: str, fig: Figure) -> None:
        """Queue ``fig`` under ``name`` (rendered at once when there are no helper processes)."""
        if not self._helpers:
            from .drawing import figure_bytes

            self._jobs.append((name, figure_bytes(fig, self.formats, self.dpi)))
            return
        future: Future[dict[str, bytes]] = Future()
        self._queue.put((name, pickle.dumps(fig, protocol=pickle.HIGHEST_PROTOCOL), future))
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
        HelperProcessError
            The helper drawing a figure stopped before it sent it back (killed, out of memory, crashed).
        RuntimeError
            A figure failed in its helper or here (the error, with the helper's traceback, is the cause).
        """
        for name, job in self._jobs:
            if isinstance(job, dict):
                yield name, job
                continue
            while draw_here and not job.done() and self._draw_one_here():
                pass
            try:
                yield name, job.result()
            except HelperProcessError:
                raise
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
        _, blob, future = job
        if future.set_running_or_notify_cancel():
            from .drawing import figure_bytes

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
    from vfcc.report.drawing import serve as _serve

    _replies = os.fdopen(os.dup(sys.stdout.fileno()), "wb")
    os.dup2(sys.stderr.fileno(), sys.stdout.fileno())
    _serve(sys.stdin.buffer, _replies, warm_up_dpi=float(sys.argv[1]) if len(sys.argv) > 1 else None)
