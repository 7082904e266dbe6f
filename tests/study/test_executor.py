"""Where the study's tasks run: serial, threads (the default of ``vfcc reproduce``) or processes.

Independent references: the tasks' results are known in closed form (n², a 3 × 3 solve); the library
thread counts are read back from the loaded BLAS itself (threadpoolctl).
"""

from __future__ import annotations

import os

import numpy as np
import pytest
from threadpoolctl import threadpool_info
from typer.testing import CliRunner

from vfcc.cli import app
from vfcc.errors import InvalidInputError
from vfcc.study.executor import EXECUTORS, STUDY_EXECUTOR, run_tasks


def _square(n: int, tick):  # type: ignore[no-untyped-def]
    tick(f"task {n}")
    a = np.array([[4.0, 1.0, 0.0], [1.0, 3.0, 1.0], [0.0, 1.0, 2.0]])
    x = np.linalg.solve(a, a @ np.array([n, 1.0, -n]))  # BLAS/LAPACK in the task
    return n * n, x


def _threads_seen(_: int, tick):  # type: ignore[no-untyped-def]
    blas = {i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"}
    return os.environ.get("VFCC_THREADS"), sorted(blas)


def _fails(n: int, tick):  # type: ignore[no-untyped-def]
    if n == 2:
        raise ValueError("task 2 failed (test)")
    return n


def test_results_come_back_in_task_order_with_every_progress_label() -> None:
    tasks = list(range(7))
    labels: list[str] = []
    out = run_tasks(_square, tasks, workers=2, cost=lambda n: float(n), progress=labels.append, executor="threads")
    assert [r[0] for r in out] == [n * n for n in tasks]
    for n, (_, x) in zip(tasks, out, strict=True):
        np.testing.assert_allclose(x, [n, 1.0, -n], rtol=1e-12, atol=1e-12)
    assert sorted(labels) == sorted(f"task {n}" for n in tasks)


def test_threads_hold_blas_and_the_compiled_loops_at_one_thread_meanwhile() -> None:
    before = os.environ.get("VFCC_THREADS")
    seen = run_tasks(_threads_seen, [0, 1], workers=2, executor="threads")
    assert seen == [("1", [1]), ("1", [1])] or before is not None
    assert os.environ.get("VFCC_THREADS") == before  # restored after the pool


def test_a_failing_task_raises_in_the_caller() -> None:
    with pytest.raises(ValueError, match="task 2 failed"):
        run_tasks(_fails, [1, 2, 3], workers=2, executor="threads")


def test_study_on_processes_equals_the_study_on_threads() -> None:
    """The same small study on each executor (the processes are spawned: a test module's functions are
    not importable there, so the study's own tasks are used)."""
    from vfcc.study.runner import StudyConfig, run_study

    cfg = StudyConfig(buildings=("sac9",), hazards=("Blast", "EQ5"), blast_duration=0.3, record_duration=1.0,
                      synthetic_duration=2.0, save_histories=False, sensitivity=True, run_design=False)  # fmt: skip
    runs = {}
    for executor in EXECUTORS:
        labels: list[str] = []
        runs[executor] = run_study(cfg, workers=2, progress=labels.append, executor=executor)  # type: ignore[arg-type]
        assert len(labels) == 2 + 2 + 3  # blast UN, ON and its 2 re-runs; EQ5 UN, ON, LQR
    a, b = runs["threads"], runs["processes"]
    for x, y in zip(a.runs, b.runs, strict=True):
        assert (x.building, x.hazard, x.peaks) == (y.building, y.hazard, y.peaks)
    assert a.sensitivity == b.sensitivity


def test_bad_executor_is_a_typed_error_before_any_work() -> None:
    assert STUDY_EXECUTOR == "threads"
    with pytest.raises(InvalidInputError, match="executor"):
        run_tasks(_square, [1, 2], workers=2, executor="fibers")  # type: ignore[arg-type]
    result = CliRunner().invoke(app, ["reproduce", "--executor", "fibers", "--building", "sac9"])
    assert result.exit_code == 2 and "--executor" in result.output and "threads" in result.output


def _write_histories(item: tuple[str, int], tick):  # type: ignore[no-untyped-def]
    import xarray as xr

    from vfcc.report.netcdf import read_history, write_history

    folder, i = item
    values = np.arange(2000 * 30, dtype=np.float32).reshape(1, 2000, 30) * (i + 1)
    for j in range(15):
        ds = xr.Dataset({"drift_ratio": (("record", "time", "story"), values)},
                        coords={"record": ["r"], "time": np.arange(2000) * 0.02, "story": np.arange(1, 31)},
                        attrs={"dt": 0.02, "building": "b"})  # fmt: skip
        write_history(ds, f"{folder}/h{i}_{j}.nc")
    return float(read_history(f"{folder}/h{i}_14.nc")["drift_ratio"].values.max())


def test_histories_written_from_two_task_threads_at_once(tmp_path) -> None:  # type: ignore[no-untyped-def]
    """HDF5 is not thread-safe: without the module's lock two writers crash the process."""
    out = run_tasks(_write_histories, [(str(tmp_path), 0), (str(tmp_path), 1)], workers=2, executor="threads")
    assert out == [2000 * 30 - 1.0, 2.0 * (2000 * 30 - 1)]
    assert len(list(tmp_path.glob("*.nc"))) == 30


def _timed(item: tuple[str, float], tick):  # type: ignore[no-untyped-def]
    import time

    start = time.perf_counter()
    time.sleep(item[1])
    return item[0], start, time.perf_counter()


def test_tasks_that_do_not_fit_the_memory_budget_together_never_overlap() -> None:
    """Two 'big' tasks (0.4 of a budget of 0.5 each) run one after the other, a small one (0.05) beside
    each; with no budget the two big ones overlap (checked on the measured start and end times)."""
    tasks = [("big1", 0.3), ("big2", 0.3), ("small1", 0.05), ("small2", 0.05)]
    size = {"big1": 0.4, "big2": 0.4, "small1": 0.05, "small2": 0.05}
    runs = {}
    for budget in (0.5, None):
        out = run_tasks(_timed, tasks, workers=2, executor="threads", cost=lambda t: t[1],
                        memory=lambda t: size[t[0]], memory_budget=budget)  # fmt: skip
        runs[budget] = {name: (t0, t1) for name, t0, t1 in out}
    (a0, a1), (b0, b1) = runs[0.5]["big1"], runs[0.5]["big2"]
    assert a1 <= b0 or b1 <= a0  # one after the other
    (a0, a1), (b0, b1) = runs[None]["big1"], runs[None]["big2"]
    assert a0 < b1 and b0 < a1  # side by side
    with pytest.raises(InvalidInputError, match="memory_budget"):
        run_tasks(_timed, tasks, workers=2, executor="threads", memory=lambda t: 1.0, memory_budget=-1.0)



def test_a_task_that_is_not_ready_lets_the_next_one_start() -> None:
    """'b' (second longest) is not ready until 'a' has built its input: the free thread starts 'c'
    meanwhile instead of waiting, and 'b' starts once the input is built (checked on the start times)."""
    import threading
    import time

    built = threading.Event()
    starts: dict[str, float] = {}

    def work(task: tuple[str, float], tick) -> str:  # type: ignore[no-untyped-def]
        name, seconds = task
        starts[name] = time.perf_counter()
        if name == "a":
            time.sleep(0.3)
            built.set()
        elif name == "b":
            assert built.is_set()  # it would have waited for 'a' here
        time.sleep(seconds)
        return name

    tasks = [("a", 0.6), ("b", 0.5), ("c", 0.1)]
    out = run_tasks(work, tasks, workers=2, executor="threads", cost=lambda t: t[1],
                    ready=lambda t: t[0] != "b" or built.is_set())  # fmt: skip
    assert out == ["a", "b", "c"]
    assert starts["a"] < starts["c"] < starts["b"]
