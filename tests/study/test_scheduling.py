"""How ``vfcc reproduce`` schedules its work: every case of a hazard is a task of its own, the cases of a
hazard share its loading on threads, and the tasks are started longest first.

Independent references: the hazard's own run through :func:`vfcc.study.pipeline.run_hazard` with every
case in one call (the pipeline's path, no splitting); the number of loadings built is counted at the
factory itself.
"""

from __future__ import annotations

import threading
import time
from dataclasses import replace

import numpy as np
import pytest

import vfcc.study.runner as runner
from vfcc.study.pipeline import run_hazard

SMALL = dict(buildings=("sac9",), hazards=("EQ5", "Blast"), record_duration=1.0, synthetic_duration=2.0,
             blast_duration=0.3, save_histories=True, sensitivity=False, run_design=False)  # fmt: skip


@pytest.mark.parametrize("workers", [1, 2])
def test_runs_joined_from_case_tasks_equal_the_whole_hazard_run(workers: int) -> None:
    cfg = runner.StudyConfig(**SMALL)  # type: ignore[arg-type]
    labels: list[str] = []
    result = runner.run_study(cfg, workers=workers, progress=labels.append)
    assert sorted(labels) == sorted(["sac9 EQ5 UN", "sac9 EQ5 ON", "sac9 EQ5 LQR", "sac9 Blast UN", "sac9 Blast ON"])
    _, _, tasks, _ = runner._prepare_building(("sac9", cfg), lambda label: None)
    for task in tasks:
        whole = runner._as_hazard_run("sac9", run_hazard(task, lambda label: None))
        run = result.run("sac9", task.hazard.name)
        assert list(run.peaks) == list(whole.peaks) == [c.upper() for c in task.cases]  # the cases' order
        for case, peaks in whole.peaks.items():  # equal up to the summation order of threaded BLAS here
            assert run.peaks[case] == pytest.approx(peaks, rel=1e-12, abs=0)
            for name, values in whole.profiles[case].items():
                np.testing.assert_allclose(run.profiles[case][name], values, rtol=1e-12, atol=0)
        assert list(run.responses) == list(whole.responses)
        for case, ds in whole.responses.items():
            drift = ds["drift_ratio"].values
            peak = float(np.max(np.abs(drift)))
            np.testing.assert_allclose(run.responses[case]["drift_ratio"].values, drift, rtol=0, atol=1e-6 * peak)
        assert (run.excitation_name, run.source, run.note) == (whole.excitation_name, whole.source, whole.note)


def test_shared_loading_is_built_once_for_its_takers_and_then_dropped(monkeypatch: pytest.MonkeyPatch) -> None:
    built: list[object] = []

    def loading(task: object) -> object:
        time.sleep(0.05)  # the other takers arrive while it is built
        built.append(task)
        return ("loading of", task)

    monkeypatch.setattr(runner, "task_loading", loading)
    shared = runner._SharedLoadings()
    task = object()
    got: list[object] = []
    threads = [threading.Thread(target=lambda: got.append(shared.take(task, 3))) for _ in range(3)]  # type: ignore[arg-type]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert built == [task] and got == [("loading of", task)] * 3
    assert not shared._entries  # the last taker dropped it
    shared.take(task, 1)  # a task with one taker builds its own and keeps nothing
    assert len(built) == 2 and not shared._entries


def test_longest_cases_start_first() -> None:
    cfg = runner.StudyConfig(buildings=("sac20",), hazards=("Wind", "EQ1"))
    _, _, tasks, _ = runner._prepare_building(("sac20", cfg), lambda label: None)
    wind, quake = (runner._StudyTask("sac20", cfg, t) for t in tasks)
    cost = {(t.hazard.hazard.name, c): runner._cost(replace(t, case=c))
            for t in (wind, quake) for c in t.hazard.cases}  # fmt: skip
    assert cost["Wind", "lqr"] > cost["Wind", "on"] > cost["Wind", "un"] > cost["EQ1", "lqr"]
    assert runner._cost(runner._StudyTask("sac20", cfg)) < cost["Wind", "un"]  # a design: ≈ 2 s


def test_task_steps_are_the_steps_its_loading_simulates() -> None:
    """The cost and memory estimates take a motion's own length (the loading built from it is the reference):
    a synthetic motion, a motion truncated by ``record_duration``, a wind and a blast."""
    from vfcc.study.pipeline import task_loading, task_steps

    for duration in (None, 1.5):
        cfg = runner.StudyConfig(buildings=("sac9",), hazards=("Wind", "Blast", "EQ1"), synthetic_duration=3.0,
                                 record_duration=duration, wind_duration=2.0, blast_duration=0.5)  # fmt: skip
        _, _, tasks, _ = runner._prepare_building(("sac9", cfg), lambda label: None)
        for task in tasks:
            samples = task_loading(task).excitation.n_samples
            assert task_steps(task) == pytest.approx(samples - 1, abs=1.0), task.hazard.name


def test_a_long_record_is_costed_by_its_own_length() -> None:
    """A 150-s motion (as sac20's EQ5 record) costs 2.5 times a 60-s one of the same case, and holds more."""
    from vfcc.hazards.excitations import SeismicHazard
    from vfcc.hazards.records import GroundMotion

    cfg = runner.StudyConfig(buildings=("sac20",), hazards=("EQ1",))
    _, _, (task,), _ = runner._prepare_building(("sac20", cfg), lambda label: None)
    motion = GroundMotion(np.zeros(15_001), dt=0.01)  # 150 s
    hazards = {length: SeismicHazard(name="EQ5", motion=motion, scaling="none", duration=length)
               for length in (None, 60.0)}  # fmt: skip
    tasks = {k: runner._StudyTask("sac20", cfg, replace(task, hazard=h), case="lqr") for k, h in hazards.items()}
    assert runner._cost(tasks[None]) == pytest.approx(2.5 * runner._cost(tasks[60.0]))
    assert runner._memory(tasks[None]) > runner._memory(tasks[60.0])


def test_a_buildings_earthquakes_under_a_nonlinear_case_are_one_task_equal_to_their_own_runs() -> None:
    """The earthquake records of a building under ON and LQR run as one task (one batched call, each record for
    its own length: here 1.0, 0.6 and 0.8 s); each hazard's run equals its own run through the pipeline
    (:func:`vfcc.study.pipeline.run_hazard`, one record per call) within the round-off of the lockstep
    products, with the same histories' length; the UN runs stay one task per hazard."""
    cfg = runner.StudyConfig(buildings=("sac9",), hazards=("EQ1", "EQ2", "EQ3"), synthetic_duration=1.0,
                             sensitivity=False, run_design=False)  # fmt: skip
    _, _, tasks, _ = runner._prepare_building(("sac9", cfg), lambda label: None)
    lengths = {"EQ1": None, "EQ2": 0.6, "EQ3": 0.8}
    tasks = [replace(t, hazard=replace(t.hazard, duration=lengths[t.hazard.name])) for t in tasks]
    hazards = [runner._StudyTask("sac9", cfg, t) for t in tasks]
    case_tasks = runner._case_tasks(hazards, None)
    kinds = sorted((str(t.case), len(t.suite)) for t in case_tasks)
    assert kinds == [("lqr", 3), ("on", 3), ("un", 0), ("un", 0), ("un", 0)]
    for suite_task in (t for t in case_tasks if t.suite):
        assert runner._cost(suite_task) < sum(runner._cost(replace(t, case=suite_task.case)) for t in hazards)
        labels: list[str] = []
        runs = runner._run_study_task(suite_task, labels.append)
        assert labels == [f"sac9 {h} {str(suite_task.case).upper()}" for h in ("EQ1", "EQ2", "EQ3")]
        for task, run in zip(tasks, runs, strict=True):
            whole = runner._as_hazard_run("sac9", run_hazard(task, lambda label: None, cases=(suite_task.case,)))
            case = str(suite_task.case).upper()
            assert run.hazard == task.hazard.name and list(run.peaks) == [case]
            assert run.peaks[case] == pytest.approx(whole.peaks[case], rel=1e-6, abs=0)
            for name, values in whole.profiles[case].items():
                np.testing.assert_allclose(run.profiles[case][name], values, rtol=1e-6, atol=0)
            mine, ref = run.responses[case], whole.responses[case]
            assert dict(mine.sizes) == dict(ref.sizes)  # its own length: no free vibration after its end
            drift = ref["drift_ratio"].values
            peak = float(np.abs(drift).max())
            np.testing.assert_allclose(mine["drift_ratio"].values, drift, rtol=0, atol=1e-6 * peak)
            assert (run.excitation_name, run.source, run.note) == (whole.excitation_name, whole.source, whole.note)
