"""Planning and sensing from Python: results have the shapes and properties the library
promises, checked against independent statements (closed forms, limits, exact recall)."""

import json

import numpy as np
import pytest

import cc_toolkit as cc


def test_grow_follows_a_straight_then_bent_path():
    robot = cc.Robot.preset("origami-arm")
    path = np.array([[0.2, 0.0, 0.0], [0.25, 4.0, 0.0]])
    plan = cc.grow(robot, path, settings={"planner": "heuristic", "steps": 20})
    assert plan["config"].shape == (21, robot.section_count, 3)
    for q in plan["config"]:
        robot.check_limits(q)
    assert plan["max_path_error"] == plan["path_error"].max()
    with pytest.raises(cc.Error, match="planner"):
        cc.grow(robot, path, settings={"planner": "magic"})
    with pytest.raises(cc.Error, match="shape"):
        cc.grow(robot, np.zeros((2, 2)))


def test_serpentine_schedule_is_eq_5_1():
    robot = cc.Robot.preset("origami-gen2")
    beta, alpha, gamma = 0.7, 0.9, 3.0
    g = cc.gait(robot, "serpentine", {"bend": beta, "offset": alpha, "rate": gamma},
                modules=4, duration=1.0, rate_hz=20.0)
    t, q = g["t"], g["config"]
    assert q.shape == (len(t), 4, 3)
    # The bend angle theta = kappa s of module i follows beta sin(gamma t + i alpha), in a
    # fixed plane (canonical arcs flip phi by pi for negative bends).
    for i in range(4):
        theta = q[:, i, 0] * q[:, i, 1] * np.cos(q[:, i, 2])
        assert np.allclose(theta, beta * np.sin(gamma * t + i * alpha), rtol=0, atol=1e-12)
    with pytest.raises(cc.Error, match="kind"):
        cc.gait(robot, "crawl")


def test_wrap_and_classify_a_bottle():
    robot = cc.Robot.preset("wrap-arm")
    bottle = {"kind": "bottle", "diameter": 0.08, "height": 0.25}
    wraps = cc.wrap(robot, bottle)
    assert len(wraps) == 1
    assert wraps[0]["stop"] in ("wrapped", "no_feasible_motion", "step_limit")
    assert len(wraps[0]["steps"]) >= 2
    model = cc.ShapeClassifier.train(robot, counts=(3, 3, 2), seed=2)
    again = cc.ShapeClassifier.from_json(model.to_json())
    p = again.predict(robot, bottle)
    assert p["class"] in ("bottle", "box", "teapot")
    assert abs(sum(p["probabilities"].values()) - 1.0) < 1e-12
    with pytest.raises(cc.Error, match="object"):
        cc.wrap(robot, {"kind": "sphere"})
    with pytest.raises(cc.Error, match="wraps"):
        cc.wrap(robot, bottle, wraps=0)


def test_magnet_field_on_the_axis_is_the_closed_form():
    """On the axis of a cylinder magnet (radius a, half-height b, remanence Br),
    Bz = Br/2 [(z+b)/sqrt((z+b)^2+a^2) - (z-b)/sqrt((z-b)^2+a^2)]."""
    d, th, br = 0.011, 0.0016, 1.3
    a, b = d / 2, th / 2
    z = np.linspace(0.003, 0.05, 30)
    pts = np.stack([np.zeros_like(z), np.zeros_like(z), z], axis=1)
    field = cc.magnet_field(pts, magnet={"diameter": d, "thickness": th, "remanence": br})
    exact = br / 2 * ((z + b) / np.hypot(z + b, a) - (z - b) / np.hypot(z - b, a))
    assert np.allclose(field[:, :2], 0.0, atol=0)
    assert np.allclose(field[:, 2], exact, rtol=1e-12, atol=0)
    far = cc.magnet_field([0.0, 0.0, 1.0], dipole=True)
    assert far.shape == (3,)
    with pytest.raises(cc.Error, match="points"):
        cc.magnet_field(np.array([[0.0, 0.0, np.nan]] * 2))


def test_knn_recalls_its_training_set_and_mlp_reports(tmp_path):
    data = cc.generate_dataset({"seed": 3})
    n = len(data)
    assert n > 1000
    cols = data.columns()
    assert cols["enc"].shape == (n, 3) and cols["b_t"].shape == (n, 3)
    small = data.every_nth(20)
    knn = cc.ShapeModel.train_knn(small, "both", {"k": 1})
    # With k = 1 every training sample is its own nearest neighbour (distance 0), unless two
    # samples have identical readings: then either label is returned.
    # Compared as exponential coordinates (s, theta cos phi, theta sin phi): labels keep phi
    # in [0, 2 pi), estimates are canonical, phi in (-pi, pi].
    def exp(a):
        theta = a[:, 0] * a[:, 1]
        return np.stack([a[:, 0], theta * np.cos(a[:, 2]), theta * np.sin(a[:, 2])], axis=1)

    same = np.all(np.isclose(exp(knn.predict(small)), exp(small.labels()), rtol=0, atol=1e-12), axis=1)
    c = small.columns()
    x = np.concatenate([c["enc"], c["b_t"]], axis=1)
    _, inverse, counts = np.unique(x, axis=0, return_inverse=True, return_counts=True)
    unique = counts[inverse.ravel()] == 1
    assert unique.mean() > 0.5
    assert same[unique].all()
    assert cc.ShapeModel.from_json(knn.to_json()).kind == "knn"
    mlp = cc.ShapeModel.train_mlp(small, "magnet", {"hidden": [4], "epochs": 5})
    assert mlp.report["status"] in ("epoch_limit", "mu_limit", "small_gradient")
    rms = mlp.evaluate(small)
    assert rms["samples"] == len(small)
    path = tmp_path / "d.csv"
    small.save(str(path))
    assert len(cc.Dataset.load(str(path))) == len(small)
    with pytest.raises(cc.Error, match="features"):
        cc.ShapeModel.train_knn(small, "sonar")
    with pytest.raises(cc.Error, match="is not a setting"):
        cc.ShapeModel.train_knn(small, "both", {"kk": 3})


def test_locomotion_matches_cctk_bit_for_bit(cctk):
    import subprocess

    run = cc.locomote("serpentine", settings={"duration": 2.0, "rate_hz": 50.0})
    assert run["com"].shape == (len(run["t"]), 2)
    out = subprocess.run(
        [cctk, "locomote", "--gait", "serpentine", "--duration", "2", "--rate-hz", "50"],
        capture_output=True, text=True, check=True,
    )
    rust = json.loads(out.stdout)
    assert run["speed"] == rust["speed_m_s"]
    assert run["com"][:, 0].tolist() == [c[1] for c in rust["com"]]
    assert run["follow"]["limited_by_motors"] == rust["limited_by_motors"]
    with pytest.raises(cc.Error, match="duration"):
        cc.locomote(settings={"duration": -1.0})
    with pytest.raises(cc.Error, match="is not a setting"):
        cc.locomote(body={"wheels": 3})
