"""Sweep configuration and plan: typed errors with clear messages, deterministic expansion and seeds."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from vfcc.errors import ConfigError
from vfcc.study.sweep import load_sweep_config, parse_sweep_config, plan_sweep

REPO = Path(__file__).resolve().parents[2]


def _error(cfg: dict[str, Any]) -> str:
    with pytest.raises(ConfigError) as info:
        plan_sweep(parse_sweep_config(cfg))
    return str(info.value)


def test_unknown_keys_are_named(small_config: Callable[..., dict[str, Any]]) -> None:
    assert "unknown key 'batchsize'" in _error(small_config(batchsize=3))
    cfg = small_config()
    cfg["design"] = {"Fcp": [1.0]}
    assert "unknown key 'design.Fcp'" in _error(cfg)
    cfg = small_config()
    cfg["hazards"]["wind"]["gust"] = 30.0
    assert "unknown key 'hazards.wind.gust'" in _error(cfg)
    cfg = small_config()
    cfg["design"] = {"F_cp": {"distribution": "uniform", "low": 1e4, "high": 2e4, "n": 3}, "samples": 2}
    assert "unknown key 'design.F_cp.n'" in _error(cfg)


def test_empty_grids_and_bad_ranges(small_config: Callable[..., dict[str, Any]]) -> None:
    cfg = small_config()
    cfg["design"] = {"f": []}
    assert "'design.f': empty grid f" in _error(cfg)
    assert "empty list of cases" in _error(small_config(cases=[]))
    cfg = small_config()
    cfg["design"] = {"F_cp": {"start": 4e4, "stop": 1e4, "num": 3}}
    assert "'design.F_cp': bad range: start = 40000 > stop = 10000" in _error(cfg)
    cfg = small_config()
    cfg["design"] = {"l_cr": {"distribution": "log-uniform", "low": 0.5, "high": 0.2}, "samples": 4}
    assert "'design.l_cr': bad range: low = 0.5 > high = 0.2" in _error(cfg)
    cfg = small_config()
    cfg["design"] = {"xi_c": {"distribution": "log-uniform", "low": 0.0, "high": 0.2}, "samples": 4}
    assert "log-uniform' needs low > 0" in _error(cfg)
    cfg = small_config()
    cfg["design"] = {"f": [1.2, -1.0]}
    assert "'design.f': f[1] = -1 is invalid; valid: > 0" in _error(cfg)
    cfg = small_config()
    cfg["hazards"]["blast"]["standoff"] = [-5.0]
    assert "'hazards.blast.standoff': standoff[0] = -5 is invalid" in _error(cfg)
    cfg = small_config()
    cfg["hazards"]["records"][0]["scale_factors"] = [0.0]
    assert "scale_factors[0] = 0 is invalid; valid: > 0" in _error(cfg)
    assert "'dt': Input should be greater than 0" in _error(small_config(dt=-0.01))
    cfg = small_config()
    cfg["design"] = {"F_cp": {"distribution": "uniform", "low": 1e4, "high": 2e4}}
    assert "a random range needs 'samples'" in _error(cfg)


def test_unknown_cases_and_inconsistent_choices(small_config: Callable[..., dict[str, Any]], tmp_path: Path) -> None:
    assert "unknown case 'cases[1]' = 'semi'; known: un, on, off, lqr" in _error(small_config(cases=["un", "semi"]))
    cfg = small_config()
    cfg["design"] = {"F_cp": [2e4], "xi_c": [0.3]}
    assert "either xi_c" in _error(cfg)
    cfg = small_config()
    cfg["hazards"]["blast"]["dt"] = 0.01
    msg = _error(cfg)
    assert "'hazards.blast.dt' = 0.01 s is too coarse" in msg and "t_p/10" in msg
    cfg = small_config()
    cfg["hazards"]["records"][0]["path"] = str(tmp_path / "nowhere")
    assert "'hazards.records[0].path'" in _error(cfg)
    assert "'building' = 'sac99' is neither a preset (sac9, sac20) nor a building TOML file" in _error(
        small_config(building="sac99")
    )
    assert "file not found" in _error(small_config(building=str(tmp_path / "missing.toml")))


def test_toml_file_errors_name_the_file(tmp_path: Path) -> None:
    path = tmp_path / "bad.toml"
    path.write_text(
        'building = "sac9"\ncases = ["un"]\nseed = 1\ndt = 0.01\ncolour = "red"\n'
        "[hazards.wind]\ncount = 1\nduration = 5.0\n"
    )
    with pytest.raises(ConfigError) as info:
        load_sweep_config(path)
    assert str(path) in str(info.value) and "unknown key 'colour'" in str(info.value)
    path.write_text("building = [")
    with pytest.raises(ConfigError, match="not valid TOML"):
        load_sweep_config(path)


def test_example_config_is_valid() -> None:
    cfg = load_sweep_config(REPO / "examples" / "sweep_small.toml")
    plan = plan_sweep(cfg, check=False)
    assert plan.n_cases > 0 and len(plan.batches) > 0


def test_plan_expansion_counts_and_dedup(small_config: Callable[..., dict[str, Any]]) -> None:
    cfg = small_config()
    cfg["design"] = {"F_cp": [2e4, 3e4], "rf_scale": [1.0, 10.0]}
    plan = plan_sweep(parse_sweep_config(cfg))
    n_h = 1 + 2 + 1 + 1
    by_case = {c: sum(1 for x in plan.cases if x.case == c) for c in ("un", "on", "lqr")}
    # UN does not depend on the design; ON ignores the controller weights; LQR sees the full factorial
    assert by_case == {"un": n_h, "on": 2 * n_h, "lqr": 4 * n_h}
    assert len({c.case_id for c in plan.cases}) == plan.n_cases
    assert all(len(b) <= 3 for b in plan.batches)
    assert sorted(c.index for b in plan.batches for c in b.cases) == list(range(plan.n_cases))
    for b in plan.batches:  # one time grid per batch
        assert len({(c.hazard.dt, c.hazard.n_steps) for c in b.cases}) == 1


def test_random_samples_and_seeds_derive_from_the_root_seed(small_config: Callable[..., dict[str, Any]]) -> None:
    cfg = small_config(cases=["on"])
    cfg["design"] = {"F_cp": {"distribution": "log-uniform", "low": 1e4, "high": 4e4}, "f": [1.1, 1.3], "samples": 5}
    a = plan_sweep(parse_sweep_config(cfg))
    b = plan_sweep(parse_sweep_config(cfg))
    assert [c.case_id for c in a.cases] == [c.case_id for c in b.cases]
    assert a.fingerprint == b.fingerprint
    values = sorted({c.design.F_cp for c in a.cases if c.design.F_cp is not None})
    assert len(values) == 5 and 1e4 <= values[0] and values[-1] <= 4e4
    # independent draw: stream 0 of SeedSequence(seed).spawn(4), log-uniform
    rng = np.random.default_rng(np.random.SeedSequence(cfg["seed"]).spawn(4)[0])
    expected = np.exp(rng.uniform(np.log(1e4), np.log(4e4), size=5))
    np.testing.assert_allclose(sorted(values), np.sort(expected), rtol=0, atol=0)
    keys = {c.hazard.hazard_id: c.hazard.spawn_key for c in a.cases}
    assert keys["syn:0:x1"] == (2, 0) and keys["syn:1:x1"] == (2, 1) and keys["wind:0"] == (3, 0)
    other = plan_sweep(parse_sweep_config({**cfg, "seed": 7}))
    assert other.fingerprint != a.fingerprint


BUILDING_TOML = """
name = "office-5"
[building]
floor_masses = [6.0e5, 6.0e5, 6.0e5, 6.0e5, 5.5e5]
story_heights = [4.5, 3.8, 3.8, 3.8, 3.8]
story_stiffnesses = [4e8, 3.6e8, 3.2e8, 2.6e8, 2.0e8]
[cladding]
facade_length = 40.0
[connection]
tuning_ratio = 1.3
"""


def test_building_file_needs_the_values_presets_take_from_table_2(tmp_path: Path) -> None:
    (tmp_path / "office.toml").write_text(BUILDING_TOML)
    base = {
        "building": "office.toml",
        "cases": ["on"],
        "seed": 1,
        "dt": 0.01,
        "hazards": {"synthetic": {"count": 1, "duration": 4.0}},
    }
    src = str(tmp_path / "sweep.toml")

    def error(cfg: dict[str, Any]) -> str:
        with pytest.raises(ConfigError) as info:
            plan_sweep(parse_sweep_config(cfg, source=src, base_dir=tmp_path), source=src)
        return str(info.value)

    assert "case 'on' on a building file needs 'design.F_cp' or 'design.xi_c'" in error(base)
    assert "bumpers on a building file need 'design.l_cr'" in error({**base, "design": {"F_cp": [1e4]}})
    assert "needs 'devices.conventional_connectors_per_floor'" in error({**base, "cases": ["un"]})
    lqr = {**base, "cases": ["lqr"], "design": {"F_cp": [1e4], "l_cr": [0.2]}}
    assert "'control.weights' = 'paper' exists only for presets" in error(lqr)
    ok = {**lqr, "control": {"weights": "uniform", "input_weight": 1e-12}}
    plan = plan_sweep(parse_sweep_config(ok, source=src, base_dir=tmp_path), source=src)
    assert plan.n_cases == 1 and plan.config.building == str(tmp_path / "office.toml")


def test_a_result_folder_belongs_to_one_sweep(small_config: Callable[..., dict[str, Any]], tmp_path: Path) -> None:
    from vfcc.study.sweep.shards import prepare_out_dir

    plan = plan_sweep(parse_sweep_config(small_config()))
    prepare_out_dir(tmp_path / "out", plan)
    prepare_out_dir(tmp_path / "out", plan)  # the same sweep: fine (resume)
    other = plan_sweep(parse_sweep_config(small_config(seed=5)))
    with pytest.raises(ConfigError, match="holds the results of a different sweep"):
        prepare_out_dir(tmp_path / "out", other)


def test_cli_dry_run_prints_the_plan_and_bad_configs_exit_cleanly(tmp_path: Path) -> None:
    from typer.testing import CliRunner

    from vfcc.cli import app

    runner = CliRunner()
    example = str(REPO / "examples" / "sweep_small.toml")
    res = runner.invoke(app, ["sweep", example, "--out", str(tmp_path), "--dry-run"])
    assert res.exit_code == 0, res.output
    plan = plan_sweep(load_sweep_config(REPO / "examples" / "sweep_small.toml"))
    assert f"{plan.n_cases} cases in {len(plan.batches)} batches (0 already in" in res.output
    bad = tmp_path / "bad.toml"
    text = 'building = "sac9"\ncases = ["un"]\nseed = 1\ndt = 0.01\n'
    bad.write_text(text + "[hazards.wind]\ncount = 0\nduration = 5.0\n")
    res = runner.invoke(app, ["sweep", str(bad), "--out", str(tmp_path / "o")])
    assert res.exit_code == 2
    assert "error:" in res.output and "'hazards.wind.count': Input should be greater than or equal to 1" in res.output
