"""Progress of a sweep: cases done / total, rate [cases/s] and estimated time left [s]."""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass


@dataclass(frozen=True)
class ProgressState:
    """A snapshot of a running sweep.

    ``rate`` counts the cases computed in this run per second of wall time [1/s]; ``eta`` is the time
    left at that rate [s] (None before the first batch finishes).
    """

    done: int
    total: int
    skipped: int
    batches_done: int
    batches_total: int
    elapsed: float
    rate: float | None
    eta: float | None

    def line(self) -> str:
        """One line of text, e.g. ``"120/1000 cases (8 skipped), 35.2 cases/s, ETA 25 s"``."""
        rate = f"{self.rate:.1f} cases/s" if self.rate else "-- cases/s"
        eta = f"ETA {self.eta:.0f} s" if self.eta is not None else "ETA --"
        skipped = f" ({self.skipped} already on disk)" if self.skipped else ""
        return f"{self.done}/{self.total} cases{skipped}, {rate}, {eta}"


ProgressCallback = Callable[[ProgressState], None]


class ProgressTracker:
    """Counts finished batches and turns them into :class:`ProgressState` snapshots."""

    def __init__(self, *, total_cases: int, total_batches: int, skipped_cases: int, skipped_batches: int) -> None:
        self.total = total_cases
        self.batches_total = total_batches
        self.skipped = skipped_cases
        self.done = skipped_cases
        self.batches_done = skipped_batches
        self._start = time.perf_counter()

    def restart_clock(self) -> None:
        """Measure the rate from now on (call when the first batch is submitted)."""
        self._start = time.perf_counter()

    def add(self, cases: int) -> ProgressState:
        """Record one finished batch of ``cases`` cases."""
        self.done += cases
        self.batches_done += 1
        return self.state()

    def state(self) -> ProgressState:
        """The current snapshot."""
        elapsed = time.perf_counter() - self._start
        computed = self.done - self.skipped
        rate = computed / elapsed if computed > 0 and elapsed > 0 else None
        eta = (self.total - self.done) / rate if rate else None
        return ProgressState(
            done=self.done,
            total=self.total,
            skipped=self.skipped,
            batches_done=self.batches_done,
            batches_total=self.batches_total,
            elapsed=elapsed,
            rate=rate,
            eta=eta,
        )


@contextmanager
def rich_progress(description: str = "sweep") -> Iterator[ProgressCallback]:
    """A rich progress bar (cases done/total, rate, ETA) as a progress callback."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    bar = Progress(
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("cases"),
        TextColumn("{task.fields[rate]}"),
        TextColumn("{task.fields[eta]}"),
        TimeElapsedColumn(),
        transient=False,
    )
    task = None

    def update(state: ProgressState) -> None:
        nonlocal task
        rate = f"{state.rate:.1f}/s" if state.rate else "--/s"
        eta = f"ETA {state.eta:.0f} s" if state.eta is not None else "ETA --"
        if task is None:
            task = bar.add_task(description, total=state.total, completed=state.done, rate=rate, eta=eta)
        else:
            bar.update(task, completed=state.done, rate=rate, eta=eta)

    with bar:
        yield update
