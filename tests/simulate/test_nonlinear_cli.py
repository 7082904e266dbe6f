"""``vfcc simulate``: hazards, cases, JSON output and netCDF histories."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import xarray as xr
from typer.testing import CliRunner

from vfcc.cli import app

runner = CliRunner()


def _json(args: list[str]) -> dict[str, object]:
    result = runner.invoke(app, ["simulate", *args, "--json"])
    assert result.exit_code == 0, result.output
    return json.loads(result.stdout)


def test_blast_on_hits_the_bumper_and_saves_histories(tmp_path: Path) -> None:
    out = tmp_path / "blast.nc"
    data = _json(["sac9", "--hazard", "blast:paper", "--case", "on", "--duration", "1.0", "--out", str(out)])
    assert data["hazard_kind"] == "blast" and data["dt"] == pytest.approx(5e-4)
    # cladding travels across the gap l_cr = 0.3 m into the rubber (paper Table 3: l_c,max = 0.37 m)
    assert 0.3 < float(data["cladding_max"]) < 0.45  # type: ignore[arg-type]
    assert float(data["bumper_indentation_max"]) > 0.0  # type: ignore[arg-type]
    assert float(data["energy_balance_error"]) < 0.01  # type: ignore[arg-type]
    with xr.open_dataset(out) as ds:
        assert {"device_force", "command", "bumper_indentation", "dissipated_energy"} <= set(ds.data_vars)
        assert ds.device_force.attrs["units"] == "N"


def test_record_lqr(ground_motion_dir: Path) -> None:
    record = ground_motion_dir / "CHY093-N.AT2"
    data = _json(["sac9", "--hazard", f"record:{record}", "--scale", "1.67", "--case", "lqr", "--duration", "5"])
    assert data["case"] == "lqr" and data["dt"] == pytest.approx(0.002)
    for key in ("drift_max", "accel_max", "cladding_max"):
        assert float(data[key]) >= 0.0  # type: ignore[arg-type]


def test_wind_un_and_overrides() -> None:
    data = _json(["sac9", "--hazard", "wind:seed=1,duration=20", "--case", "un"])
    assert data["hazard_kind"] == "wind" and float(data["cladding_max"]) < 1e-3  # type: ignore[arg-type]
    on = _json(["sac9", "--hazard", "wind:seed=1,duration=20", "--case", "on", "--capacity", "1000"])
    assert "F_cp = 1.0 kN" in str(on["description"])


def test_unknown_case_and_hazard_are_clean_errors() -> None:
    result = runner.invoke(app, ["simulate", "sac9", "--hazard", "blast:paper", "--case", "pid"])
    assert result.exit_code == 2
    assert "unknown control case 'pid'" in result.output
    result = runner.invoke(app, ["simulate", "sac9", "--hazard", "tornado:1"])
    assert result.exit_code == 2
    assert "record:FILE.AT2" in result.output
    result = runner.invoke(app, ["simulate", "sac9", "--hazard", "wind:seed=x"])
    assert result.exit_code == 2
    assert "wind:seed=INT" in result.output
    result = runner.invoke(app, ["simulate", "sac9", "--hazard", "record:missing.AT2"])
    assert result.exit_code == 2
    assert "missing.AT2" in result.output
    result = runner.invoke(app, ["simulate", "sac9", "--hazard", "blast:paper", "--scale", "nan"])
    assert result.exit_code == 2
    assert "--scale = nan" in result.output
