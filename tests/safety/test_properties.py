"""Property tests (hypothesis) of the readers and the CLI: valid values or a typed error, never another.

- AT2 texts: every generated file either reads into finite accelerations with NPTS samples (equal to
  the printed numbers, in g) or raises :class:`~vfcc.errors.RecordFormatError`;
- building files and sweep configurations: a valid model / plan, or a :class:`~vfcc.errors.VfccError`;
- the CLI: exit 0, 2 or 3 with a one-line error, never a traceback or another exception.
"""

from __future__ import annotations

import math
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
from hypothesis import HealthCheck, assume, example, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from vfcc.cli import app
from vfcc.config import load_model
from vfcc.errors import RecordFormatError, VfccError
from vfcc.hazards.records import DT_RANGE, read_at2
from vfcc.hazards.seismic import G
from vfcc.study.sweep import parse_sweep_config, plan_sweep

PROPS = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
runner = CliRunner()

# ----------------------------------------------------------------------------------------------- AT2
_PEER_NUMBER = st.floats(-2.0, 2.0, allow_nan=False).map(lambda x: f"{x:.7E}".replace("0.", ".", 1))
_JUNK = st.sampled_from(["1_234567E-03", "nan", "inf", "1.2.3", "--1", "0x10", "1e", "E5", "1,5", "½", "+-2"])
_TOKEN = st.one_of(_PEER_NUMBER, _PEER_NUMBER, _PEER_NUMBER, _JUNK)
_SERIES = st.sampled_from([
    "ACCELERATION TIME SERIES IN UNITS OF G", "ACCELERATION TIME HISTORY IN UNITS OF CM/S/S",
    "VELOCITY TIME SERIES (CM/S)", "DISPLACEMENT TIME SERIES IN UNITS OF CM", "ACCELERATION", "DATA",
    "ACCELERATION TIME SERIES IN UNITS OF FURLONGS", "ACCELERATION (M/S2)",
])  # fmt: skip
_DT = st.one_of(st.sampled_from(["0.0100", ".005", "1E-9", "1E-300", "0", "-0.01", "2.0", "nan", "1_0"]),
                st.floats(1e-6, 2.0).map(lambda x: f"{x:.5f}"))  # fmt: skip


@PROPS
@given(series=_SERIES, dt=_DT, npts_delta=st.integers(-2, 2), tokens=st.lists(_TOKEN, min_size=2, max_size=25),
       per_line=st.integers(1, 6), reversed_header=st.booleans())  # fmt: skip
@example(series="ACCELERATION TIME SERIES IN UNITS OF G", dt="1_0", npts_delta=0, tokens=[".0E+00", ".0E+00"],
         per_line=1, reversed_header=False)  # found by hypothesis: DT= 1_0 was read as 1 s  # fmt: skip
@example(series="ACCELERATION TIME SERIES IN UNITS OF G", dt="1_0", npts_delta=0, tokens=[".0E+00", ".0E+00"],
         per_line=1, reversed_header=True)  # fmt: skip
@example(series="ACCELERATION TIME SERIES IN UNITS OF G", dt="0.0100", npts_delta=1, tokens=[".0E+00", "1.2.3"],
         per_line=1, reversed_header=False)  # found by hypothesis: "1.2.3" was read as 1.2 and .3  # fmt: skip
def test_at2_texts_read_to_valid_values_or_a_record_format_error(
    series: str, dt: str, npts_delta: int, tokens: list[str], per_line: int, reversed_header: bool
) -> None:
    npts = max(len(tokens) + npts_delta, 0)
    header4 = f"DT= {dt} SEC, NPTS= {npts}" if reversed_header else f"NPTS= {npts:6d}, DT= {dt} SEC"
    lines = ["PEER NGA STRONG MOTION DATABASE RECORD", "generated", series, header4]
    lines += ["  ".join(tokens[i : i + per_line]) for i in range(0, len(tokens), per_line)]
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "gen.AT2"
        path.write_text("\n".join(lines) + "\n", encoding="utf-8")
        try:
            motion = read_at2(path)
        except RecordFormatError:
            return
    # it read: then everything about it was valid, and the values are the printed numbers in g
    assert series.startswith("ACCELERATION") and ("G" in series.split()[-1] or "/" in series)
    assert npts == len(tokens) and DT_RANGE[0] <= float(dt) <= DT_RANGE[1]
    assert np.all(np.isfinite(motion.acceleration)) and motion.npts == npts
    expected = np.array([float(t) for t in tokens])
    factor = G if series.endswith("OF G") else (0.01 if "CM" in series else 1.0)
    np.testing.assert_allclose(motion.acceleration, expected * factor, rtol=1e-15, atol=0)


# -------------------------------------------------------------------------------------- building files
def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        return "inf" if value == math.inf else "-inf" if value == -math.inf else repr(value)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    return "[" + ", ".join(_toml_value(v) for v in value) + "]"


def _toml(sections: dict[str, dict[str, Any]], top: dict[str, Any]) -> str:
    out = [f"{k} = {_toml_value(v)}" for k, v in top.items()]
    for name, items in sections.items():
        out.append(f"[{name}]")
        out += [f"{k} = {_toml_value(v)}" for k, v in items.items()]
    return "\n".join(out) + "\n"


_ANY_NUMBER = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True), st.integers(-10, 10**12), st.booleans(),
    st.sampled_from(["40", "x", ""]), st.sampled_from([0.0, -1.0, 1e-300, 1e300]),
)  # fmt: skip


def _numbers(n: int, good: st.SearchStrategy[float]) -> st.SearchStrategy[Any]:
    return st.one_of(st.lists(good, min_size=n, max_size=n), st.lists(_ANY_NUMBER, min_size=0, max_size=n + 2))


@PROPS
@given(
    n=st.integers(1, 4),
    data=st.data(),
)
def test_building_files_give_a_valid_model_or_a_typed_error(n: int, data: st.DataObject) -> None:
    building = {
        "floor_masses": data.draw(_numbers(n, st.floats(1e4, 1e7))),
        "story_heights": data.draw(_numbers(n, st.floats(2.5, 6.0))),
        "story_stiffnesses": data.draw(_numbers(n, st.floats(1e7, 1e10))),
    }
    if data.draw(st.booleans()):
        building["damping_ratio"] = data.draw(st.one_of(st.floats(0.0, 0.2), _ANY_NUMBER))
    cladding: dict[str, Any] = {"facade_length": data.draw(st.one_of(st.floats(5.0, 80.0), _ANY_NUMBER))}
    if data.draw(st.booleans()):
        cladding["areal_mass"] = data.draw(st.one_of(st.floats(50.0, 800.0), _ANY_NUMBER))
    connection: dict[str, Any] = {}
    choice = data.draw(st.sampled_from(["tuning", "stiffness", "none", "junk"]))
    if choice == "tuning":
        connection["tuning_ratio"] = data.draw(st.one_of(st.floats(0.5, 2.0), _ANY_NUMBER))
    elif choice == "stiffness":
        connection["stiffness"] = data.draw(st.one_of(st.floats(1e4, 1e7), _numbers(2 * n, st.floats(1e4, 1e7))))
    elif choice == "junk":
        connection["colour"] = "red"
    text = _toml({"building": building, "cladding": cladding, "connection": connection}, {"name": "gen"})
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "b.toml"
        path.write_text(text, encoding="utf-8")
        try:
            model = load_model(path)
        except VfccError:
            return
    assert model.n == n
    for matrix in (model.M, model.K, model.C):
        assert np.all(np.isfinite(matrix))
    assert np.all(np.diag(model.M) > 0) and np.all(np.linalg.eigvalsh(model.K) > 0)


# -------------------------------------------------------------------------------------- sweep configs
_VARIABLE = st.one_of(
    st.lists(st.floats(1e3, 5e4), min_size=1, max_size=3), st.floats(1e3, 5e4), _ANY_NUMBER,
    st.lists(_ANY_NUMBER, max_size=3),
    st.fixed_dictionaries({"start": st.floats(1e3, 2e4), "stop": st.floats(2e4, 5e4), "num": st.integers(1, 3)}),
    st.fixed_dictionaries({"distribution": st.sampled_from(["uniform", "log-uniform", "normal"]),
                           "low": _ANY_NUMBER, "high": _ANY_NUMBER}),
)  # fmt: skip


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    cases=st.lists(st.sampled_from(["un", "on", "off", "lqr", "xx"]), min_size=0, max_size=3),
    dt=st.one_of(st.floats(1e-3, 0.05), _ANY_NUMBER),
    seed=st.one_of(st.integers(0, 10**6), _ANY_NUMBER),
    count=st.one_of(st.integers(1, 2), _ANY_NUMBER),
    duration=st.one_of(st.floats(0.5, 3.0), _ANY_NUMBER),
    f_cp=_VARIABLE,
    samples=st.one_of(st.none(), st.integers(1, 2), _ANY_NUMBER),
    batch_size=st.one_of(st.integers(1, 4), _ANY_NUMBER),
)
def test_sweep_configs_plan_or_raise_a_typed_error(
    cases: list[str], dt: Any, seed: Any, count: Any, duration: Any, f_cp: Any, samples: Any, batch_size: Any
) -> None:
    design: dict[str, Any] = {"F_cp": f_cp}
    if samples is not None:
        design["samples"] = samples
    raw = {
        "building": "sac9", "cases": cases, "seed": seed, "dt": dt, "batch_size": batch_size,
        "hazards": {"synthetic": {"count": count, "duration": duration, "match_iterations": 0}}, "design": design,
    }  # fmt: skip
    try:
        plan = plan_sweep(parse_sweep_config(raw))
    except VfccError:
        return
    assume(plan.n_cases > 0)
    assert all(math.isfinite(c.hazard.dt) and c.hazard.dt > 0 for c in plan.cases)
    for c in plan.cases:
        if c.design.F_cp is not None:
            assert math.isfinite(c.design.F_cp) and c.design.F_cp > 0


# ------------------------------------------------------------------------------------------------ CLI
_CLI_NUMBER = st.sampled_from(["0", "-1", "nan", "inf", "1e308", "1e-300", "abc", "0.5", "2", "1e30"])


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    command=st.sampled_from(["simulate", "hazard blast", "model"]),
    options=st.lists(
        st.tuples(
            st.sampled_from(["--dt", "--scale", "--duration", "--capacity", "--gap", "--thickness", "--k-ce",
                             "--restitution", "--height", "--standoff", "--charge-mass", "--bumper-stiffness"]),
            _CLI_NUMBER,
        ),
        max_size=3,
    ),
    hazard=st.sampled_from(["blast:paper", "blast:nope", "wind:seed=x", "record:/nonexistent.AT2", "quake:1"]),
)
def test_the_cli_exits_0_2_or_3_with_one_line_and_no_traceback(
    command: str, options: list[tuple[str, str]], hazard: str
) -> None:
    args = command.split()
    if command == "simulate":
        args += ["sac9", "--hazard", hazard, "--duration", "0.05"]
    elif command == "model":
        args += [hazard.partition(":")[0]]
    for option, value in options:
        args += [option, value]
    res = runner.invoke(app, args)
    assert res.exit_code in (0, 2, 3), (args, res.output, res.exception)
    assert res.exception is None or isinstance(res.exception, SystemExit), (args, res.exception)
    assert "Traceback" not in res.output
    if res.exit_code == 3 or (res.exit_code == 2 and "Usage" not in res.output):
        assert res.output.strip().count("\n") == 0 and res.output.strip().startswith("error"), (args, res.output)
