"""Statics from Python: the Cosserat model against the small-deflection cantilever, the
reduced model's status and shapes, warm starts and bad input."""

import math

import numpy as np
import pytest

import cc_toolkit as cc


def test_cantilever_tip_deflection_is_f_l3_over_3ei():
    """The spring-steel rod (0.6 m, radius 0.8 mm, E = 200 GPa) with a 1 mN tip force across
    it: delta = F L^3 / (3 E I). The large-deflection correction is of relative order
    (F L^2 / EI)^2 ~ 3e-5 and shear ~ (r/L)^2 ~ 2e-6, so 1e-3 is a safe bound."""
    rod = cc.ElasticRobot.preset("spring-steel-rod")
    assert rod.length == pytest.approx(0.6, rel=1e-12)
    f, length, e, r = 1e-3, 0.6, 200e9, 0.8e-3
    ei = e * math.pi * r**4 / 4
    res = cc.statics(rod, {"wrenches": [{"location": {"at": "tip"}, "force": [f, 0.0, 0.0]}]})
    assert res.converged, res
    delta = res.tip[0, 3]
    assert delta == pytest.approx(f * length**3 / (3 * ei), rel=1e-3)
    c = res.compliance()
    assert c.shape == (6, 6)
    # dx/dFx of the linear cantilever: L^3 / (3 EI).
    assert c[0, 0] == pytest.approx(length**3 / (3 * ei), rel=1e-3)


def test_reduced_model_and_warm_start():
    robot = cc.ElasticRobot.preset("origami-gen2")
    loads = {"tensions": [5.0, 0.0, 0.0][: robot.tendon_count] + [0.0] * (robot.tendon_count - 3)}
    arc = cc.statics(robot, loads, model="arc")
    assert arc.converged and arc.model == "arc"
    assert arc.config.shape == (robot.section_count, 3)
    assert arc.backbone(10).shape == ((10 + 1) * robot.section_count, 3)
    again = cc.statics(robot, loads, model="arc", warm=arc)
    assert again.converged
    assert np.allclose(again.tip, arc.tip, rtol=0, atol=1e-9)
    with pytest.raises(cc.Error, match="warm"):
        cc.statics(robot, loads, model="cosserat", warm=arc)


def test_bad_loads_are_errors():
    robot = cc.ElasticRobot.preset("tdcr-benchmark")
    with pytest.raises(cc.Error):
        cc.statics(robot, {"tensions": [1.0]})
    with pytest.raises(cc.Error, match="finite"):
        cc.statics(robot, {"tensions": [float("nan")] * robot.tendon_count})
    with pytest.raises(cc.Error, match="is not a setting"):
        cc.statics(robot, {"tension": [0.0]})
    with pytest.raises(cc.Error, match="model"):
        cc.statics(robot, {"tensions": [0.0] * robot.tendon_count}, model="fem")
