"""Where tasks execute: in this process, on threads of this process, or on worker processes.

Only *where* work runs is decided here; *what* runs is the caller's function. Tasks are scheduled
longest first (by the caller's cost estimate) and each worker reports progress labels through a queue.

- ``"threads"``: a pool of threads in this process. The compiled loops (numba ``nogil``), BLAS and the
  large numpy passes release the GIL, so two simulations run at once; nothing is pickled and no process
  imports numba, xarray and scipy again (≈ 0.45 GB and a few seconds of CPU each). BLAS is held to one
  thread per call while the pool runs (the pool is the parallelism), as are the compiled loops
  (``VFCC_THREADS``).
- ``"processes"``: a pool of single-threaded worker processes started with ``spawn`` (no fork of a
  process that may hold BLAS or numba threads); Python-level work also runs in parallel, at the cost of a
  process each.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from typing import Any, Literal, TypeVar

from vfcc._signals import children_ignore_sigint
from vfcc._validation import positive_float
from vfcc.errors import InvalidInputError

T = TypeVar("T")
R = TypeVar("R")

ProgressCallback = Callable[[str], None]

Executor = Literal["threads", "processes"]
#: Where the tasks of more than one worker run (see the module docstring).
EXECUTORS: tuple[str, ...] = ("threads", "processes")
#: The executor of ``vfcc reproduce`` (:func:`vfcc.study.runner.run_study`) by default: threads, one
#: process (see ``benchmarks/README.md``, section "``vfcc reproduce``", for the measurements).
STUDY_EXECUTOR: Executor = "threads"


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


@contextmanager
def _single_threaded_libraries() -> Iterator[None]:
    """BLAS/OpenMP pools of this process at one thread and ``VFCC_THREADS=1`` (unless set) meanwhile;
    large arrays returned to the system when freed unless the command line tuned the allocator
    (:func:`vfcc._allocator.release_large_arrays`)."""
    from threadpoolctl import threadpool_limits

    from vfcc._allocator import release_large_arrays

    release_large_arrays()

    added = "VFCC_THREADS" not in os.environ
    if added:
        os.environ["VFCC_THREADS"] = "1"
    try:
        with threadpool_limits(limits=1):
            yield
    finally:
        if added:
            os.environ.pop("VFCC_THREADS", None)


def check_executor(executor: str, *, field: str = "executor") -> Executor:
    """``executor`` if it is one of :data:`EXECUTORS`, else :class:`~vfcc.errors.InvalidInputError`."""
    if executor not in EXECUTORS:
        raise InvalidInputError(field, executor, " or ".join(repr(e) for e in EXECUTORS))
    return executor  # type: ignore[return-value]


def _drain(messages: Any, tick: ProgressCallback, pending: Callable[[], bool], timeout: float) -> None:
    """Pass every label of ``messages`` to ``tick`` while ``pending()``, then those left in the queue."""
    import queue as queue_module

    while pending():
        try:
            tick(messages.get(timeout=timeout))
        except queue_module.Empty:
            pass
    while True:
        try:
            tick(messages.get(timeout=0.05 if timeout else 0.0))
        except queue_module.Empty:
            break


def _run_threads(
    fn: Callable[[T, ProgressCallback], R], tasks: Sequence[T], order: list[int], n: int, tick: ProgressCallback,
    need: Sequence[float], budget: float | None, ready: Callable[[T], bool] | None = None,
) -> list[R]:  # fmt: skip
    """The tasks on ``n`` threads in ``order``; a task whose ``need`` [bytes] does not fit beside the running
    ones within ``budget``, or that is not ``ready``, waits for the next that does (and runs when none is
    running)."""
    import queue as queue_module
    from concurrent.futures import FIRST_COMPLETED, Future, ThreadPoolExecutor, wait

    messages: queue_module.Queue[str] = queue_module.Queue()  # tick runs in the calling thread only
    pending = list(order)
    running: dict[Future[R], int] = {}
    futures: dict[int, Future[R]] = {}
    with _single_threaded_libraries(), ThreadPoolExecutor(max_workers=n, thread_name_prefix="vfcc-task") as pool:
        try:
            while pending or running:
                used = sum(need[i] for i in running.values())
                while pending and len(running) < n:
                    fits = (i for i in pending if not running or ((budget is None or used + need[i] <= budget)
                                                                   and (ready is None or ready(tasks[i]))))
                    pick = next(fits, None)
                    if pick is None:
                        break
                    pending.remove(pick)
                    futures[pick] = future = pool.submit(fn, tasks[pick], messages.put)
                    running[future] = pick
                    used += need[pick]
                done, _ = wait(list(running), timeout=0.2, return_when=FIRST_COMPLETED)
                for future in done:
                    running.pop(future)
                _drain(messages, tick, lambda: False, 0.0)
        except BaseException:  # Ctrl-C: start nothing more (the running tasks finish their simulation)
            pool.shutdown(wait=False, cancel_futures=True)
            raise
    _drain(messages, tick, lambda: False, 0.0)
    return [futures[i].result() for i in range(len(tasks))]


def run_tasks(
    fn: Callable[[T, ProgressCallback], R],
    tasks: Sequence[T],
    *,
    workers: int = 1,
    cost: Callable[[T], float] | None = None,
    progress: ProgressCallback | None = None,
    executor: Executor = "processes",
    memory: Callable[[T], float] | None = None,
    memory_budget: float | None = None,
    ready: Callable[[T], bool] | None = None,
) -> list[R]:
    """``[fn(task, tick) for task in tasks]``, on ``workers`` threads or processes when more than one.

    Parameters
    ----------
    fn:
        A picklable module-level function ``fn(task, tick)``; ``tick(label)`` reports progress.
    tasks:
        Picklable task values.
    workers:
        Threads or processes (1: run here, in order).
    cost:
        Relative cost of a task, to start the longest first.
    progress:
        Called with each label a task reports (in the calling thread).
    executor:
        ``"processes"`` (default) or ``"threads"`` (:data:`EXECUTORS`; ``fn`` and the tasks must be
        picklable for processes).
    memory, memory_budget:
        Threads only: the memory a task holds while it runs [bytes] (an estimate) and the most the
        running tasks may hold together [bytes]; a task that does not fit waits while a smaller one
        runs (a task runs alone when nothing else does). None: no limit.
    ready:
        Threads only: False while a task would only wait for a running one (e.g. for an input that task is
        building); the next ready task in the order starts instead (polled; any task starts when nothing
        runs). None: every task is ready.

    Returns
    -------
    list
        The results in the order of ``tasks`` (a task's exception is raised here).
    """
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise InvalidInputError("workers", workers, "an integer >= 1 (threads or processes)")
    check_executor(executor)
    n = workers
    tick = progress or (lambda label: None)
    if n == 1 or len(tasks) <= 1:
        return [fn(t, tick) for t in tasks]
    order = sorted(range(len(tasks)), key=lambda i: -(cost(tasks[i]) if cost else 0.0))
    if executor == "threads":
        need = [memory(t) if memory is not None else 0.0 for t in tasks]
        budget = None if memory_budget is None else positive_float("memory_budget", memory_budget, unit="bytes")
        return _run_threads(fn, tasks, order, n, tick, need, budget, ready)
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor

    ctx = mp.get_context("spawn")
    messages = ctx.Queue()  # handed to each worker at its start (no manager process: ~0.2 GB less)
    with ProcessPoolExecutor(max_workers=n, mp_context=ctx, initializer=_init_worker,
                             initargs=(messages,)) as pool:  # fmt: skip
        with children_ignore_sigint(), _worker_environment():  # Ctrl-C: one line here, no worker tracebacks
            futures = {i: pool.submit(_call, fn, tasks[i]) for i in order}
        _drain(messages, tick, lambda: not all(f.done() for f in futures.values()), 0.2)
    _drain(messages, tick, lambda: False, 0.05)  # the workers have exited: every label they put is queued
    return [futures[i].result() for i in range(len(tasks))]
