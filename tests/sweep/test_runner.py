"""The in-process batch runner: a diverging case is recorded, not fatal; batching equals single runs."""

from __future__ import annotations

import numpy as np

from vfcc.metrics import peak_responses
from vfcc.simulate.run import simulate
from vfcc.study.sweep import parse_sweep_config, plan_sweep, run_cases
from vfcc.study.sweep.runner import case_inputs, excitation_for


def test_a_diverging_case_gets_an_error_row_and_the_batch_survives() -> None:
    # a very stiff bumper with a coarse step: the contact diverges under strong shaking only
    cfg = parse_sweep_config(
        {
            "building": "sac9",
            "cases": ["on"],
            "seed": 1,
            "dt": 0.02,
            "hazards": {
                "synthetic": {"count": 1, "duration": 10.0, "match_iterations": 0, "scale_factors": [0.01, 30.0]}
            },
            "design": {"l_cr": [0.05]},
            "devices": {"rubber_stiffness": 1e14},
        }
    )
    plan = plan_sweep(cfg)
    table, histories = run_cases(cfg, plan.cases, histories=True)
    ok, bad = table.iloc[0], table.iloc[1]
    assert ok["error"] == "" and bad["hazard_id"] == "syn:0:x30"
    assert "diverged" in bad["error"] and np.isnan(bad["drift_max"])
    assert histories is not None and list(histories["case"].values) == [ok["case_id"]]
    # the surviving case equals its own single simulate call
    model, devices, controller = case_inputs(cfg, "on", plan.cases[0].design)
    exc, _ = excitation_for(cfg, plan.cases[0].hazard)
    ds = simulate(model, exc, duration=10.0, devices=devices, controller=controller)
    assert ok["drift_max"] == float(peak_responses(ds)["drift_max"].values[0])
    np.testing.assert_array_equal(histories["drift_ratio"].values[0], ds["drift_ratio"].values[0])
