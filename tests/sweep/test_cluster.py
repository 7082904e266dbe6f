"""Sweeps on real dask clusters: a LocalCluster, a separately started scheduler and worker, a killed
worker, an interrupted client. Results are checked against the same cases run one by one through the
plain public path (hazard functions → ``simulate`` → ``vfcc.metrics``), not through the sweep runner.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pytest
import xarray as xr
from typer.testing import CliRunner

from vfcc.cli import app
from vfcc.control.lqr import lqr_gain, paper_weights
from vfcc.control.semiactive import Controller
from vfcc.devices.bumper import BumperParameters
from vfcc.devices.connectors import DeviceSet
from vfcc.devices.lugre import LuGreParameters
from vfcc.hazards.blast import BlastScenario, blast_node_loads
from vfcc.hazards.records import read_at2
from vfcc.hazards.seismic import DesignSpectrum, synthetic_ground_motion
from vfcc.hazards.wind import WindSite, wind_load_components
from vfcc.metrics import peak_responses
from vfcc.simulate.loads import Excitation
from vfcc.simulate.run import simulate
from vfcc.structure import get_preset, preset_model
from vfcc.study.sweep import parse_sweep_config, plan_sweep, run_sweep
from vfcc.study.sweep.shards import read_shards

pytestmark = pytest.mark.slow


# ------------------------------------------------------------------------ the independent serial path
_hazard_cache: dict[tuple[Any, ...], tuple[Excitation, np.ndarray | None]] = {}


def serial_case(cfg: dict[str, Any], row: pd.Series) -> tuple[float, float, float]:
    """Peak drift [-], peak absolute acceleration [m/s2], peak cladding displacement [m] of one case,
    built from the public functions alone (one simulate call per case)."""
    model = preset_model("sac9", connection="conventional" if row["case"] == "un" else "vfcc")
    key = (str(cfg), row["hazard_id"])
    if key not in _hazard_cache:
        _hazard_cache[key] = serial_hazard(cfg, row)
    exc, mean_wind = _hazard_cache[key]
    x0 = None
    if mean_wind is not None:  # start from the static equilibrium under the mean wind
        x_static = np.linalg.solve(model.K, model.E_w @ mean_wind)
        x0 = np.concatenate([x_static, np.zeros_like(x_static)])
    return serial_simulation(cfg, row, model, exc, x0)


def serial_hazard(cfg: dict[str, Any], row: pd.Series) -> tuple[Excitation, np.ndarray | None]:
    """The excitation of one hazard realisation (and the mean wind loads [N] for wind)."""
    paper = get_preset("sac9").paper
    model = preset_model("sac9")
    seed = cfg["seed"]
    kind = row["hazard_kind"]
    mean = None
    if kind == "record":
        gm = read_at2(next(Path(cfg["hazards"]["records"][0]["path"]).glob("*.AT2")))
        exc = Excitation(dt=gm.dt, ground_acceleration=gm.acceleration * row["scale_factor"]).resampled(cfg["dt"])
    elif kind == "synthetic":
        j = int(row["hazard_id"].split(":")[1])
        syn = cfg["hazards"]["synthetic"]
        gm = synthetic_ground_motion(
            DesignSpectrum(),
            duration=syn["duration"],
            dt=cfg["dt"],
            seed=np.random.SeedSequence(seed, spawn_key=(2, j)),
            match_iterations=syn["match_iterations"],
        )
        exc = Excitation(dt=cfg["dt"], ground_acceleration=gm.acceleration * row["scale_factor"])
    elif kind == "wind":
        j = int(row["hazard_id"].split(":")[1])
        loads = wind_load_components(
            WindSite(),
            model.building.floor_elevations,
            model.cladding.panel_areas,
            paper.drag_coefficient,
            duration=cfg["hazards"]["wind"]["duration"],
            dt=cfg["dt"],
            seed=np.random.SeedSequence(seed, spawn_key=(3, j)),
        )
        exc = Excitation(dt=cfg["dt"], floor_loads=loads.total)
        mean = loads.mean
    else:
        b = cfg["hazards"]["blast"]
        pulses = blast_node_loads(
            BlastScenario(charge_mass=row["charge_mass"], standoff=row["standoff"]),
            model.node_elevations,
            model.node_areas,
            dt=b["dt"],
            duration=b["duration"],
        )
        exc = Excitation(dt=b["dt"], node_loads=pulses)
    return exc, mean


def serial_simulation(
    cfg: dict[str, Any], row: pd.Series, model: Any, exc: Excitation, x0: np.ndarray | None
) -> tuple[float, float, float]:
    """One simulate call for one case (UN: linear; ON/LQR: LuGre + bumpers at Table 2 values)."""
    paper = get_preset("sac9").paper
    devices = controller = None
    if row["case"] != "un":
        friction = LuGreParameters.from_capacity(capacity=row["F_cp"], mass=model.cladding.m_b)
        bumper = BumperParameters(gap=paper.l_cr, thickness=paper.l_r, stiffness=paper.k_r)
        devices = DeviceSet.uniform(model.n_nodes, friction=friction, bumper=bumper)
        if row["case"] == "on":
            controller = Controller.passive_on()
        else:
            w = paper_weights("sac9")
            ss = model.state_space()
            gain = lqr_gain(A=ss.A, B=ss.B_f, state_weight=w.state, input_weight=w.input)
            controller = Controller.clipped_lqr(gain)
    ds = simulate(
        model,
        exc,
        duration=row["duration"],
        initial_state=x0,
        devices=devices,
        controller=controller,
        method=cfg.get("method", "auto"),
    )
    if ds.attrs["status"] != "ok":  # a run that is not valid gives no number (vfcc.simulate.validity)
        return (np.nan, np.nan, np.nan)
    peaks = peak_responses(ds)
    return (
        float(peaks["drift_max"].values[0]),
        float(peaks["accel_max"].values[0]),
        float(peaks["cladding_max"].values[0]),
    )


def assert_matches_serial(cfg: dict[str, Any], table: pd.DataFrame) -> None:
    assert len(table) > 0
    for _, row in table.iterrows():
        expected = serial_case(cfg, row)
        got = (row["drift_max"], row["accel_max"], row["cladding_max"])
        # the sweep runs its batches in lockstep groups (one matrix-matrix product per step), the
        # reference one record per call: the same arithmetic summed in another order (≈ 1e-12 apart)
        np.testing.assert_allclose(got, expected, rtol=1e-9, atol=0, err_msg=row["case_id"])


def _snapshot(out: Path) -> dict[str, tuple[int, int, int]]:
    return {
        p.name: (p.stat().st_ino, p.stat().st_mtime_ns, p.stat().st_size) for p in (out / "shards").glob("*.parquet")
    }


# ------------------------------------------------------------------------------------------- tests
def test_local_cluster_two_workers_equals_serial(small_config: Callable[..., dict[str, Any]], tmp_path: Path) -> None:
    cfg = small_config()
    states: list[Any] = []
    result = run_sweep(cfg, tmp_path / "out", workers=2, progress=states.append)
    plan = plan_sweep(parse_sweep_config(cfg))
    assert result.n_cases == plan.n_cases == 25
    assert len(result.computed_batches) == len(plan.batches) and not result.skipped_batches
    table = read_shards(tmp_path / "out")
    assert sorted(table["case_id"]) == sorted(c.case_id for c in plan.cases)
    assert table["worker"].nunique() == 2  # both worker processes did work
    assert_matches_serial(cfg, table)
    # seeds are stored with the results
    syn = table[table["hazard_kind"] == "synthetic"]
    assert set(syn["seed_spawn_key"]) == {"2/0", "2/1"} and set(syn["seed_root"]) == {cfg["seed"]}
    # progress: cases done/total, rate, ETA
    assert states[-1].done == states[-1].total == 25 and states[-1].rate > 0 and states[-1].eta == 0
    # summary from the shards: J1, J2 against the UN case of the same hazard realisation
    summary = pd.read_csv(result.summary_csv)
    on = summary[summary["case"] == "on"].set_index("case_id")
    un = table[table["case"] == "un"].set_index("hazard_id")
    for case_id, row in on.iterrows():
        d_un = un.loc[row["hazard_id"], "drift_max"]
        assert row["J1"] == pytest.approx((d_un - row["drift_max"]) / d_un, rel=1e-12), case_id
    assert {p.name for p in result.figures} == {"j1_vs_F_cp.png", "j2_vs_F_cp.png", "drift_by_case.png"}
    per_design = pd.read_csv(tmp_path / "out" / "by_design.csv")
    row = per_design[(per_design["case"] == "on") & (per_design["hazard_kind"] == "synthetic")].iloc[0]
    part = summary[(summary["case"] == "on") & (summary["hazard_kind"] == "synthetic")]
    part = part[part["F_cp"] == row["F_cp"]]
    assert row["cases"] == len(part) == 2 and row["failed"] == 0
    assert row["J1_mean"] == pytest.approx(part["J1"].mean(), rel=1e-12)


def test_external_scheduler_through_the_cli(
    small_config: Callable[..., dict[str, Any]], dask_scheduler: str, tmp_path: Path
) -> None:
    cfg = small_config(cases=["un", "on"])
    cfg["hazards"] = {"synthetic": {"count": 2, "duration": 5.0, "match_iterations": 0}}
    path = tmp_path / "sweep.toml"
    path.write_text(
        'name = "ext"\nbuilding = "sac9"\ncases = ["un", "on"]\nseed = 20261213\ndt = 0.004\nbatch_size = 2\n'
        "histories = true\n"
        "[hazards.synthetic]\ncount = 2\nduration = 5.0\nmatch_iterations = 0\n"
        "[design]\nF_cp = [2.0e4, 3.4e4]\n"
    )
    out = tmp_path / "out"
    runner = CliRunner()
    res = runner.invoke(app, ["sweep", str(path), "--out", str(out), "--scheduler", dask_scheduler, "--no-progress"])
    assert res.exit_code == 0, res.output
    assert "6 cases in 3 batches: 3 computed, 0 already on disk" in res.output
    table = read_shards(out)
    assert_matches_serial(cfg, table)
    # netCDF histories, one file per batch, consistent with the metric rows
    for nc in sorted((out / "histories").glob("batch-*.nc")):
        with xr.open_dataset(nc, decode_times=False) as ds:
            assert ds.attrs["Conventions"] == "CF-1.8" and ds["drift_ratio"].encoding["zlib"]
            peaks = abs(ds["drift_ratio"]).max(dim=("time", "story"))
            for case_id, value in zip(ds["case"].values, peaks.values, strict=True):
                assert table.set_index("case_id").loc[case_id, "drift_max"] == value
    assert len(list((out / "histories").glob("batch-*.nc"))) == 3
    res = runner.invoke(app, ["sweep", str(path), "--out", str(out), "--scheduler", dask_scheduler, "--no-progress"])
    assert res.exit_code == 0 and "0 computed, 3 already on disk" in res.output
    # a bad option is a clean error, not a traceback
    res = runner.invoke(app, ["sweep", str(path), "--out", str(out), "--scheduler", dask_scheduler, "--workers", "2"])
    assert res.exit_code == 2 and "give workers only without a scheduler address" in res.output


def _slow_config(small_config: Callable[..., dict[str, Any]], count: int) -> dict[str, Any]:
    """Batches of one case on the plain-numpy nonlinear twin (~0.25 s each): slow enough to interrupt."""
    cfg = small_config(cases=["on", "lqr"], method="numpy", batch_size=1, dt=0.01)
    cfg["hazards"] = {"synthetic": {"count": count, "duration": 20.0, "match_iterations": 0}}
    return cfg


def test_killed_worker_loses_no_shard_and_the_sweep_completes(
    small_config: Callable[..., dict[str, Any]], tmp_path: Path
) -> None:
    from distributed import Client

    from vfcc.study.sweep.execute import local_cluster

    cfg = _slow_config(small_config, 4)
    out = tmp_path / "out"
    killed: dict[str, Any] = {}
    with (
        local_cluster(2) as cluster,
        Client(cluster) as client,
    ):
        pids = list(client.run(os.getpid).values())

        def killer() -> None:
            deadline = time.monotonic() + 60
            while time.monotonic() < deadline:
                shards = _snapshot(out) if (out / "shards").is_dir() else {}
                if len(shards) >= 2:
                    killed["before"] = shards
                    os.kill(pids[0], signal.SIGKILL)
                    killed["pid"] = pids[0]
                    return
                time.sleep(0.01)

        thread = threading.Thread(target=killer)
        thread.start()
        result = run_sweep(cfg, out, scheduler=cluster.scheduler_address)
        thread.join()
    assert "pid" in killed, "the worker was not killed during the sweep"
    n_batches = len(plan_sweep(parse_sweep_config(cfg)).batches)
    assert len(killed["before"]) < n_batches  # killed mid-sweep
    after = _snapshot(out)
    assert len(after) == n_batches == result.n_batches == 16
    for name, stat in killed["before"].items():  # finished shards are untouched
        assert after[name] == stat, name
    table = read_shards(out)
    assert len(table) == result.n_cases and table["case_id"].is_unique
    assert_matches_serial(cfg, table.iloc[::3])


def test_interrupted_client_then_rerun_completes_only_missing_shards(
    small_config: Callable[..., dict[str, Any]], dask_scheduler: str, tmp_path: Path
) -> None:
    cfg = _slow_config(small_config, 4)
    path = tmp_path / "slow.toml"
    path.write_text(
        'building = "sac9"\ncases = ["on", "lqr"]\nseed = 20261213\ndt = 0.01\nbatch_size = 1\nmethod = "numpy"\n'
        "[hazards.synthetic]\ncount = 4\nduration = 20.0\nmatch_iterations = 0\n"
        "[design]\nF_cp = [2.0e4, 3.4e4]\n"
    )
    out = tmp_path / "out"
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    cmd = [sys.executable, "-m", "vfcc", "sweep", str(path), "--out", str(out), "--workers", "1", "--no-progress"]
    log = tmp_path / "interrupted.log"
    with log.open("wb") as sink:
        proc = subprocess.Popen(cmd, stdout=sink, stderr=subprocess.STDOUT, env=env)
    try:
        deadline = time.monotonic() + 60
        while len(_snapshot(out) if (out / "shards").is_dir() else {}) < 2:
            assert proc.poll() is None, log.read_text()
            assert time.monotonic() < deadline, "no shard appeared"
            time.sleep(0.02)
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode != 0  # interrupted, not finished
    time.sleep(0.5)
    before = _snapshot(out)
    n_batches = len(plan_sweep(parse_sweep_config(cfg)).batches)
    assert 2 <= len(before) < n_batches
    result = run_sweep(path, out, scheduler=dask_scheduler)
    assert len(result.skipped_batches) == len(before)
    assert len(result.computed_batches) == n_batches - len(before)  # only the missing shards
    after = _snapshot(out)
    assert len(after) == n_batches
    for name, stat in before.items():
        assert after[name] == stat, name
    table = read_shards(out)
    assert table["case_id"].is_unique and len(table) == result.n_cases
    assert_matches_serial(cfg, table.iloc[::4])


def test_local_cluster_workers_run_their_loops_on_one_thread() -> None:
    """The workers share the cores: each one's compiled loops use one thread (no 4 threads on 2 cores)."""
    from distributed import Client

    from vfcc.simulate._kernels import thread_count
    from vfcc.study.sweep.execute import local_cluster

    cluster = local_cluster(1)
    try:
        with Client(cluster) as client:
            assert client.submit(thread_count).result(timeout=120) == 1
    finally:
        cluster.close()
