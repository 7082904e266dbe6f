"""Where tasks execute: in this process, or on a pool of single-threaded worker processes.

Only *where* work runs is decided here; *what* runs is the caller's function. Tasks are scheduled
longest first (by the caller's cost estimate) and each worker reports progress labels through a queue.
Processes are started with ``spawn`` (no fork of a process that may hold BLAS or numba threads).
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from typing import Any, TypeVar

from vfcc._signals import children_ignore_sigint
from vfcc.errors import InvalidInputError

T = TypeVar("T")
R = TypeVar("R")

ProgressCallback = Callable[[str], None]


#: Thread counts of the numerical libraries in the workers (the pool is the parallelism: a BLAS thread
#: per core in every worker would oversubscribe the cores); a value the user set is kept.
WORKER_THREADS: dict[str, str] = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


@contextmanager
def _worker_environment() -> Iterator[None]:
    """:data:`WORKER_THREADS` in ``os.environ`` while the workers are spawned (they inherit it)."""
    added = {k: v for k, v in WORKER_THREADS.items() if k not in os.environ}
    os.environ.update(added)
    try:
        yield
    finally:
        for key in added:
            os.environ.pop(key, None)


#: The progress queue of this worker process (set by :func:`_init_worker`).
_QUEUE: Any = None


def _init_worker(queue: Any) -> None:
    global _QUEUE
    _QUEUE = queue


def _call(fn: Callable[[Any, ProgressCallback], Any], task: Any) -> Any:
    return fn(task, _QUEUE.put)


def run_tasks(
    fn: Callable[[T, ProgressCallback], R],
    tasks: Sequence[T],
    *,
    workers: int = 1,
    cost: Callable[[T], float] | None = None,
    progress: ProgressCallback | None = None,
) -> list[R]:
    """``[fn(task, tick) for task in tasks]``, on ``workers`` processes when more than one.

    Parameters
    ----------
    fn:
        A picklable module-level function ``fn(task, tick)``; ``tick(label)`` reports progress.
    tasks:
        Picklable task values.
    workers:
        Processes (1: run here, in order).
    cost:
        Relative cost of a task, to start the longest first.
    progress:
        Called with each label a task reports.

    Returns
    -------
    list
        The results in the order of ``tasks`` (a task's exception is raised here).
    """
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise InvalidInputError("workers", workers, "an integer >= 1 (processes)")
    n = workers
    tick = progress or (lambda label: None)
    if n == 1 or len(tasks) <= 1:
        return [fn(t, tick) for t in tasks]
    import multiprocessing as mp
    import queue as queue_module
    from concurrent.futures import ProcessPoolExecutor

    ctx = mp.get_context("spawn")
    order = sorted(range(len(tasks)), key=lambda i: -(cost(tasks[i]) if cost else 0.0))
    messages = ctx.Queue()  # handed to each worker at its start (no manager process: ~0.2 GB less)
    with ProcessPoolExecutor(max_workers=n, mp_context=ctx, initializer=_init_worker,
                             initargs=(messages,)) as pool:  # fmt: skip
        with children_ignore_sigint(), _worker_environment():  # Ctrl-C: one line here, no worker tracebacks
            futures = {i: pool.submit(_call, fn, tasks[i]) for i in order}
        while not all(f.done() for f in futures.values()):
            try:
                tick(messages.get(timeout=0.2))
            except queue_module.Empty:
                pass
    while True:  # the workers have exited, so every label they put is in the queue now
        try:
            tick(messages.get(timeout=0.05))
        except queue_module.Empty:
            break
    return [futures[i].result() for i in range(len(tasks))]
