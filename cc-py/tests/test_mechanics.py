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


@pytest.mark.parametrize("model", ["cosserat", "arc"])
def test_inverse_statics_reaches_a_reachable_target(model):
    # The target is the tip of known tensions under a tip force; the tensions found, solved
    # forward again, reach it. Cosserat solves use a fixed grid so that the tip is a smooth
    # function of the tensions (the adaptive grid moves it by up to 4 um, more than the
    # 1 um asked; see cc_mechanics::inverse).
    robot = cc.ElasticRobot.preset("tdcr-benchmark")
    force = {"location": {"at": "tip"}, "force": [0.1, 0.05, -0.1], "moment": [0, 0, 0]}
    grid = {"fixed_steps": 64} if model == "cosserat" else {}
    truth = cc.statics(
        robot, {"tensions": [2.0, 0, 1.0, 0, 1.5, 0.5], "wrenches": [force]}, model, grid
    )
    settings = {"cosserat": grid} if model == "cosserat" else None
    res = cc.statics_inverse(robot, truth.tip, {"wrenches": [force]}, model, settings)
    assert res.status == "converged", res
    assert res.converged and res.position_error <= 1e-6 and res.orientation_error <= 1e-5
    assert all(t >= 0 for t in res.tensions)
    back = cc.statics(robot, {"tensions": res.tensions, "wrenches": [force]}, model, grid)
    assert np.linalg.norm(back.tip[:3, 3] - truth.tip[:3, 3]) <= 1e-6 + 1e-9
    assert res.config.shape == (2, 3)
    assert len(res.tendon_lengths) == 6


def test_inverse_statics_position_target_and_errors():
    robot = cc.ElasticRobot.preset("tdcr-benchmark")
    res = cc.statics_inverse(robot, [0.3, 0.0, -0.3], model="arc", settings={"max_iterations": 10})
    assert res.status != "converged" and res.position_error > 0.1
    with pytest.raises(cc.Error, match="target"):
        cc.statics_inverse(robot, np.zeros((2, 2)))
    with pytest.raises(cc.Error, match="target"):
        cc.statics_inverse(robot, [math.nan, 0.0, 0.3])
    with pytest.raises(cc.Error, match="max_iterations"):
        cc.statics_inverse(robot, [0.0, 0.0, 0.3], settings={"max_iterations": 0})
    with pytest.raises(cc.Error, match="nope"):
        cc.statics_inverse(robot, [0.0, 0.0, 0.3], settings={"nope": 1})
