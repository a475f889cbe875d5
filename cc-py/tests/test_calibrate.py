"""Calibration from Python (cc_sensing::calibrate): recordings from files and arrays, the fit
on a subset of the real ftdcr recordings compared bit for bit with `cctk calibrate`, the
calibrated robot used by `cc.ik` and checked by a forward evaluation written here in NumPy,
motor commands for a tip, and bad input."""

import json
import math
import subprocess

import numpy as np
import pytest

import cc_toolkit as cc
from conftest import REPO

FIXTURES = REPO / "fixtures" / "ftdcr_v4"
# The ftdcr robot as its data's README states it (cc_toolkit::reproduce::calibrate).
LENGTHS = [0.060, 0.0625, 0.064]
TENDON_DISTANCE = 0.0045
MARKER = 0.008
# Every 6th training sample (270 of 1620, the pulls and the one- and two-section patterns):
# a fit of a few seconds in the dev profile. Every 8th validation sample.
TRAIN_STEP = 6
VAL_STEP = 8


@pytest.fixture(scope="module")
def data(tmp_path_factory):
    """The subsets, saved as generic CSV for `cctk`, the nominal robot, the model with the
    wiring from the pulls, and the fit."""
    tmp = tmp_path_factory.mktemp("calibrate")
    full = cc.Recording.read(FIXTURES / "train.csv")
    val_full = cc.Recording.read(FIXTURES / "val.csv", format="ftdcr")
    pulls = cc.Recording.read(FIXTURES / "tendon_pull.csv")
    train = full.select(range(0, len(full), TRAIN_STEP))
    val = val_full.select(range(0, len(val_full), VAL_STEP))
    files = {"train": tmp / "train.csv", "val": tmp / "val.csv", "nominal": tmp / "nominal.json"}
    train.save(files["train"])
    val.save(files["val"])
    nominal = cc.nominal_robot(LENGTHS, TENDON_DISTANCE, MARKER)
    files["nominal"].write_text(nominal.to_json())
    model = cc.CalibrationModel(nominal, pulls=pulls)
    fit = cc.calibrate(model, train, validation=val)
    return dict(tmp=tmp, full=full, train=train, val=val, pulls=pulls, nominal=nominal,
                model=model, fit=fit, files=files)


def test_recordings_from_files_and_arrays_agree(data, tmp_path):
    train = data["train"]
    assert len(data["full"]) == 1620 and len(train) == 270
    assert train.commands.shape == (270, 9) and train.tips.shape == (270, 3)
    # ftdcr is in mm: the tip of the straight robot is about 0.19 m above the tracker's origin.
    assert 0.15 < train.tips[0, 2] < 0.25
    # The generic CSV reads back exactly (shortest round-trip printing).
    back = cc.Recording.read(data["files"]["train"], format="generic")
    assert np.array_equal(back.commands, train.commands)
    assert np.array_equal(back.tips, train.tips)
    assert np.array_equal(back.timestamps, train.timestamps)
    assert back.labels == train.labels
    # The same samples as arrays predict the same tips (channels named as in the file).
    arrays = cc.Recording(train.commands, train.tips, labels=train.labels,
                          timestamps=train.timestamps, channels=train.channels)
    assert np.array_equal(data["model"].predict(arrays), data["model"].predict(train))
    pulls = data["full"].filter(lambda label: "_pull" in label)
    assert len(pulls) == len(data["pulls"]) == 134


def test_fit_converges_and_reports_its_uncertainty(data):
    fit = data["fit"]
    assert fit.status == "converged"
    assert 0 < fit.iterations <= 100 and fit.evaluations > fit.iterations
    # The goal of the calibration issue (validation RMSE after alignment within 6 mm, which
    # the full recording meets in RESULTS.md) holds for a sixth of the training samples too,
    # and the fit improves on the nominal model (the pulls' hole angles, base at the first
    # sample) on both recordings. The fit is deterministic: these do not flake.
    start = data["model"].with_base_at(data["train"].tips[0])
    assert fit.validation_rmse_aligned_m <= 0.006
    assert fit.validation_rmse_aligned_m < start.evaluate(data["val"])["rmse_aligned_m"]
    assert fit.train_rmse_aligned_m < start.evaluate(data["train"])["rmse_aligned_m"]
    assert fit.train_rmse_aligned_m <= fit.train_rmse_m
    per = fit.per_pattern
    assert sum(p["samples"] for p in per.values()) == len(data["train"])
    assert all(p["max_aligned_m"] >= p["rmse_aligned_m"] for p in per.values())
    free = [p for p in fit.parameters if not p["fixed"]]
    fixed = [p for p in fit.parameters if p["fixed"]]
    assert {p["group"] for p in fixed} >= {"marker", "gain"}
    assert all(p["sd_gauss_newton"] == 0.0 and p["sd_cluster"] == 0.0 for p in fixed)
    assert all(p["sd_gauss_newton"] > 0.0 and math.isfinite(p["sd_cluster"]) for p in free)
    c = [abs(k["value"]) for k in fit.correlations]
    assert len(c) == 10 and c == sorted(c, reverse=True) and all(v <= 1.0 + 1e-12 for v in c)
    assert math.isfinite(fit.condition_number) and fit.condition_number > 1.0
    # The calibrated model's evaluation is the result's.
    assert fit.model.evaluate(data["train"]) == fit.train
    assert fit.model.evaluate(data["val"]) == fit.validation


def test_fit_equals_cctk_calibrate_bit_for_bit(data, cctk):
    f = data["files"]
    out = data["tmp"] / "calibrated.json"
    run = subprocess.run(
        [cctk, "--robot", str(f["nominal"]), "calibrate", "--data", str(f["train"]),
         "--pulls", str(FIXTURES / "tendon_pull.csv"), "-o", str(out)],
        capture_output=True, text=True, check=True,
    )
    rust = json.loads(run.stdout)
    fit = data["fit"]
    assert rust["status"] == fit.status
    assert rust["iterations"] == fit.iterations
    assert rust["evaluations"] == fit.evaluations
    assert rust["samples"] == len(data["train"])
    assert rust["train_rmse_m"] == fit.train_rmse_m
    assert rust["train_rmse_aligned_m"] == fit.train_rmse_aligned_m
    assert rust["train_max_m"] == fit.train["max_m"]
    assert rust["parameters"] == {p["name"]: p["value"] for p in fit.parameters}
    assert rust["uncertainty"] == {
        p["name"]: {"sd_gauss_newton": p["sd_gauss_newton"], "sd_cluster": p["sd_cluster"]}
        for p in fit.parameters if not p["fixed"]
    }
    assert rust["correlations"] == fit.correlations
    assert rust["condition_number"] == fit.condition_number
    assert rust["per_pattern"] == fit.per_pattern
    assert rust["fixed"] == fit.settings["fixed"]
    assert rust["wiring"] == data["model"].wiring
    # The description written is the result's robot, number for number.
    assert json.loads(out.read_text()) == json.loads(fit.robot.to_json())
    # `cctk calibrate eval` of the written description on the validation subset.
    pred = data["tmp"] / "pred.csv"
    run = subprocess.run(
        [cctk, "--robot", str(out), "calibrate", "eval", "--data", str(f["val"]),
         "--predictions", str(pred)],
        capture_output=True, text=True, check=True,
    )
    rust = json.loads(run.stdout)
    from_file = cc.CalibrationModel(cc.Robot.from_file(out))
    ours = from_file.evaluate(data["val"])
    for k in ("rmse_m", "rmse_aligned_m", "max_m", "max_aligned_m", "mean_offset_m",
              "samples", "per_pattern", "per_family"):
        assert rust[k] == ours[k], k
    rows = np.loadtxt(pred, delimiter=",", skiprows=1, usecols=(2, 3, 4))
    assert np.array_equal(rows, from_file.predict(data["val"]))


def test_the_description_reads_back_into_the_same_model(data):
    fit = data["fit"]
    back = cc.CalibrationModel(cc.Robot.from_json(fit.robot.to_json()))
    # JSON keeps every f64 (shortest round-trip printing); the model rebuilt from the
    # description recomputes its rotation matrices, a few ulps of the 0.2 m tip each.
    d = np.abs(back.predict(data["val"]) - fit.model.predict(data["val"])).max()
    assert d < 1e-12


def _rz(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _ry(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _pose(p):
    """A 4 × 4 matrix from the description's `{"translation": [...], "rotation": [[...]]}`."""
    t = np.eye(4)
    t[:3, :3] = np.array(p["rotation"])
    t[:3, 3] = p["translation"]
    return t


def _forward(description, q):
    """Tip pose of a configuration written out here: base · Π (Rz(φ) [Ry(θ) | p] Rz(−φ)) ·
    connector, with the textbook trigonometric arc (p = (1 − cos θ)/κ (cos φ, sin φ), sin θ/κ)."""
    t = _pose(description["base"])
    for sec, (s, k, phi) in zip(description["sections"], q):
        theta = k * s
        arc = np.eye(4)
        arc[:3, :3] = _rz(phi) @ _ry(theta) @ _rz(-phi)
        if abs(theta) > 1e-6:
            r = (1.0 - math.cos(theta)) / k
            arc[:3, 3] = [r * math.cos(phi), r * math.sin(phi), math.sin(theta) / k]
        else:
            arc[:3, 3] = [s * theta / 2 * math.cos(phi), s * theta / 2 * math.sin(phi), s]
        t = t @ arc @ _pose(sec["connector"])
    return t


def test_calibrated_robot_solves_ik_checked_by_an_independent_forward_model(data):
    robot = data["fit"].robot
    description = json.loads(robot.to_json())
    assert description["actuation"]["statics"] is not None
    q = robot.sample(20, seed=4)
    # The library's forward kinematics against the one written here: both are a few ulps of
    # the 0.2 m scale per product (a dozen 4 × 4 products): 1e-12 m, 1e-12 rad is a bound.
    for c in q[:5]:
        assert np.abs(robot.forward(c) - _forward(description, c)).max() < 1e-12
    targets = robot.forward(q)
    result = cc.ik(robot, targets)
    assert sum(result.converged) == 20
    for i, c in enumerate(result.config):
        reached = _forward(description, c)
        # Converged means within the dls tolerances (1e-7 m, 1e-6 rad) in the library's model;
        # the model written here differs by < 1e-12 (above). A rotation error of angle α moves
        # matrix entries by at most ‖ΔR‖_F = 2√2 sin(α/2) ≤ √2 α.
        assert np.linalg.norm(reached[:3, 3] - targets[i, :3, 3]) <= 1e-7 + 1e-12
        assert np.abs(reached[:3, :3] - targets[i, :3, :3]).max() <= math.sqrt(2) * 1e-6 + 1e-12


def test_motor_commands_for_a_tip_reach_it_and_equal_cctk(data, cctk, tmp_path):
    model = data["fit"].model
    offsets = np.array([model.parameter("offset", k) for k in range(9)])
    rng = np.random.default_rng(3)
    # Every tendon pulled 1-4 mm past its offset: all taut, a pose the model reaches.
    commands = offsets + rng.uniform(0.001, 0.004, size=(5, 9))
    rec = cc.Recording(commands, np.zeros((5, 3)), channels=model.channels)
    tips = model.predict(rec)
    _, tensions = model.shapes(rec)
    assert (tensions > 0).all()
    robot_file = tmp_path / "calibrated.json"
    robot_file.write_text(data["fit"].robot.to_json())
    for tip in tips[[0, 4]]:
        # Each sample alone: no play in a one-sample recording.
        sol = model.solve_commands(tip)
        assert sol["status"] == "converged" and sol["position_error"] < 1e-9
        assert (sol["tensions"] > 0).all()
        back = cc.Recording(sol["commands"][None, :], tip[None, :], channels=sol["channels"])
        assert np.linalg.norm(model.predict(back)[0] - tip) < 1e-9
        # `cctk ik` solves the model it reads from the description file: the same solve
        # as the model built here from that file.
        from_file = cc.CalibrationModel(cc.Robot.from_file(robot_file)).solve_commands(tip)
        request = {"targets": [{"translation": tip.tolist()}], "position_only": True}
        run = subprocess.run([cctk, "--robot", str(robot_file), "ik"], input=json.dumps(request),
                             capture_output=True, text=True, check=True)
        motor = json.loads(run.stdout)[0]["motor_commands"]
        assert motor["model"] == "statics"
        assert motor["commands"] == from_file["commands"].tolist()
        assert motor["position_error"] == from_file["position_error"]
        assert motor["channels"] == from_file["channels"]
    far = model.solve_commands([1.0, 0.0, 0.0])
    assert far["status"] != "converged" and math.isfinite(far["position_error"])


def test_settings_merge_over_the_defaults(data):
    train = data["train"].select(range(0, 60))
    fit = cc.calibrate(data["model"], train, {"max_iterations": 2,
                                              "loss": {"kind": "cauchy", "scale": 0.003}})
    assert fit.iterations <= 2
    assert fit.settings["loss"] == {"kind": "cauchy", "scale": 0.003}
    assert fit.settings["fixed"] == ["marker", "gain"] and fit.settings["shared_backlash"]
    fit = cc.calibrate(data["model"], train, {"max_iterations": 1, "fixed": ["gain", "offset"]})
    assert not any(p["group"] == "offset" and not p["fixed"] for p in fit.parameters)


def test_bad_input_is_refused_with_the_field_named(data):
    model = data["model"]
    train = data["train"]
    c, t = train.commands, train.tips
    bad = c.copy()
    bad[3, 2] = np.nan
    with pytest.raises(cc.Error, match=r"commands\[3, 2\]"):
        cc.Recording(bad, t)
    bad = t.copy()
    bad[1, 0] = np.inf
    with pytest.raises(cc.Error, match=r"tips\[1, 0\]"):
        cc.Recording(c, bad)
    with pytest.raises(cc.Error, match="shape"):
        cc.Recording(c, t[:, :2])
    with pytest.raises(cc.Error, match="rows"):
        cc.Recording(c, t[:-1])
    with pytest.raises(cc.Error, match="labels"):
        cc.Recording(c, t, labels=["a"])
    with pytest.raises(cc.Error, match="channels"):
        cc.Recording(c, t, channels=["a"])
    with pytest.raises(cc.Error, match="empty"):
        cc.Recording(np.zeros((0, 9)), np.zeros((0, 3)))
    with pytest.raises(cc.Error, match="timestamps"):
        cc.Recording(c[:3], t[:3], timestamps=[0.0, 2.0, 1.0])
    with pytest.raises(TypeError):
        cc.Recording(c.astype(complex), t)
    with pytest.raises(cc.Error, match="out of range"):
        train.select([0, 10_000])
    with pytest.raises(cc.Error, match=r"settings\.max_iter\b"):
        cc.calibrate(model, train, {"max_iter": 3})
    with pytest.raises(cc.Error, match=r"settings\.loss\.scale"):
        cc.calibrate(model, train, {"loss": {"kind": "linear", "scale": 1.0}})
    with pytest.raises(cc.Error, match=r"settings\.fixed"):
        cc.calibrate(model, train, {"fixed": ["radious"]})
    with pytest.raises(cc.Error, match="max_iterations"):
        cc.calibrate(model, train, {"max_iterations": 0})
    with pytest.raises(cc.Error, match="loss.scale"):
        cc.calibrate(model, train, {"loss": {"kind": "cauchy", "scale": -1.0}})
    with pytest.raises(cc.Error, match="redundant"):
        cc.calibrate(model, train, {"fixed": []})
    with pytest.raises(cc.Error, match=r"settings\.tolerance"):
        cc.calibrate(model, train, {"tolerance": float("nan")})
    # A model without wiring reads columns in actuator order: 9 needed.
    plain = cc.CalibrationModel(data["nominal"])
    with pytest.raises(cc.Error, match="actuator columns"):
        plain.predict(cc.Recording(c[:, :4], t))
    with pytest.raises(cc.Error, match="no column for actuator channel"):
        model.predict(cc.Recording(c, t))
    with pytest.raises(cc.Error, match="target"):
        model.solve_commands([np.nan, 0.0, 0.2])
    with pytest.raises(cc.Error, match="pretension"):
        model.solve_commands([0.0, 0.0, 0.2], pretension=-1e-3)
    with pytest.raises(cc.Error, match="group"):
        model.parameter("radious")
    with pytest.raises(cc.Error, match="out of range"):
        model.parameter("radius", 3)
    with pytest.raises(cc.Error, match="routing"):
        cc.CalibrationModel(cc.Robot.preset("origami-arm"))
    with pytest.raises(cc.Error, match="pulls"):
        cc.CalibrationModel(data["nominal"], pulls=train.filter(lambda l: "pull" not in l))
    with pytest.raises(cc.Error, match="finite"):
        cc.nominal_robot([0.06, float("nan")], 0.0045)
    with pytest.raises(cc.Error):
        cc.Recording.read(FIXTURES / "missing.csv")


def test_the_fit_releases_the_gil(data):
    """A Python thread keeps running while another fits: with the GIL held for the whole fit,
    the longest pause of the loop below would be the fit's duration."""
    import threading
    import time

    out = {}
    # The whole training recording: a fit long enough (a few tenths of a second) that the
    # scheduler's pauses of the loop (milliseconds) stay far below half of it.
    worker = threading.Thread(
        target=lambda: out.setdefault("fit", cc.calibrate(data["model"], data["full"])))
    stamps = [time.perf_counter()]
    worker.start()
    while worker.is_alive():
        stamps.append(time.perf_counter())
    worker.join()
    fit_time = out["fit"].fit_time_s
    assert out["fit"].status == "converged"
    assert max(np.diff(stamps)) < 0.5 * fit_time, (max(np.diff(stamps)), fit_time)


def test_a_fit_from_arrays_recovers_the_model_that_made_them(data):
    """NumPy arrays in actuator order and a model without wiring (the nominal robot): tips
    predicted by a known model (holes turned, a radius, an offset and a stiffness changed, the
    base moved) and fitted from other hole angles."""
    nominal = data["nominal"]
    train = data["train"]
    # The pulls' wiring says which recorded column drives each tendon: actuator order.
    commands = train.commands[:, data["model"].wiring["channel_of_tendon"]]
    truth = cc.CalibrationModel(nominal)
    assert truth.channels == []
    for group, index, value in [("hole_angle", 0, 0.3), ("hole_angle", 1, -0.2),
                                ("hole_angle", 2, 1.0), ("radius", 1, 0.0047),
                                ("offset", 2, 1e-3), ("bending", 1, 1.4)]:
        truth = truth.with_parameter(group, index, value)
    truth = truth.with_base_at([0.001, -0.002, 0.19])
    tips = truth.predict(cc.Recording(commands, np.zeros((len(train), 3))))
    rec = cc.Recording(commands, tips, labels=train.labels)
    start = cc.CalibrationModel(nominal)
    for index, value in enumerate([0.25, -0.15, 0.95]):
        start = start.with_parameter("hole_angle", index, value)
    fit = cc.calibrate(start, rec)
    assert fit.status == "converged"
    # Noise-free data from the model itself: the truth is a minimum of zero residual, and the
    # fit ends at the rounding of 0.2 m tips (~1e-17 m). The parameters then agree to a few
    # ulps times the conditioning; 1e-9 of each value's scale is a loose bound that still sits
    # far below any real-data spread (micrometres, millidegrees).
    assert fit.train_rmse_m < 1e-12
    estimate = {p["name"]: p["value"] for p in fit.parameters}
    for name, value in truth.parameters:
        # One play band shared by every tendon (the default) is reported as `backlash`.
        got = estimate.get(name, estimate.get(name.split("[")[0]))
        assert abs(got - value) <= 1e-9 * max(abs(value), 1e-3), name
