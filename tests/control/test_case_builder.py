"""CaseBuilder on presets and on any StructureModel."""

from __future__ import annotations

import numpy as np
import pytest

from vfcc.control.cases import CaseBuilder, CaseOptions, ConnectionParameters, paper_case
from vfcc.control.lqr import paper_weights
from vfcc.errors import InvalidInputError
from vfcc.structure import preset_model


def test_a_model_given_directly_builds_the_same_cases_as_its_preset() -> None:
    model = preset_model("sac9")  # Table 2 connection
    conn = ConnectionParameters.from_paper("sac9")
    custom = CaseBuilder(model, conn, weights=paper_weights("sac9"), connectors_per_floor=10)
    for case in ("un", "on", "lqr"):
        a, b = custom.setup(case), paper_case("sac9", case)
        np.testing.assert_allclose(a.model.K, b.model.K)
        np.testing.assert_allclose(a.devices.capacities, b.devices.capacities)
        assert a.controller.kind == b.controller.kind
    np.testing.assert_allclose(custom.lqr_gain(), CaseBuilder("sac9").lqr_gain(), rtol=1e-12)


def test_custom_building_needs_what_the_paper_cannot_supply() -> None:
    model = preset_model("sac9")
    with pytest.raises(InvalidInputError, match="connection"):
        CaseBuilder(model)
    no_bumper = ConnectionParameters(k_ce=8e5, capacity=2e4)
    builder = CaseBuilder(model, no_bumper)
    with pytest.raises(InvalidInputError, match="connectors_per_floor"):
        builder.setup("un")
    with pytest.raises(InvalidInputError, match=r"gap \(l_cr\), thickness \(l_r\) and bumper_stiffness"):
        builder.setup("on")
    bare = CaseBuilder(model, no_bumper, CaseOptions(bumper=False))
    on = bare.setup("on")
    assert not on.devices.has_bumper.any() and on.devices.has_friction.all()
    with pytest.raises(InvalidInputError, match="weights"):
        bare.setup("lqr")
