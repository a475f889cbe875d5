"""IK from Python: every method on random reachable targets, checked by forward kinematics;
batches equal single solves; settings and targets are validated."""

import numpy as np
import pytest

import cc_toolkit as cc
from conftest import configs

METHODS = ["dls", "pose-error", "min-curvature", "min-step"]


def _pose_errors(robot, config, target):
    tip = robot.forward(config)
    dp = np.linalg.norm(tip[:3, 3] - target[:3, 3])
    r = tip[:3, :3].T @ target[:3, :3]
    w = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]]) / 2.0
    angle = np.arctan2(np.linalg.norm(w), (np.trace(r) - 1) / 2)
    return dp, angle


@pytest.mark.parametrize("method", METHODS)
def test_random_reachable_targets_are_solved(arm, method):
    targets = arm.forward(configs(arm, 40, seed=21))
    batch = cc.ik(arm, targets, method=method)
    assert len(batch) == 40
    assert all(batch.converged), batch.status
    tol = {"position": 1e-7, "orientation": 1e-6}
    for i in range(40):
        dp, angle = _pose_errors(arm, batch.config[i], targets[i])
        # Converged means within the default tolerances; recomputed here by an independent
        # evaluation (numpy's norm and atan2 differ from the solver's by a few ulps).
        assert dp <= tol["position"] * (1 + 1e-9)
        assert angle <= tol["orientation"] * (1 + 1e-9)
        arm.check_limits(batch.config[i])


def test_batch_equals_single_solves(arm):
    targets = arm.forward(configs(arm, 5, seed=4))
    batch = cc.ik(arm, targets)
    for i in range(5):
        one = cc.ik(arm, targets[i])
        assert one.status == batch.status[i]
        assert np.array_equal(one.config, batch.config[i])
        assert np.array_equal(one.tendon_lengths, batch.tendon_lengths[i])
        assert one.iterations == batch.iterations[i]


def test_threads_give_the_same_results(arm):
    targets = arm.forward(configs(arm, 30, seed=6))
    one = cc.ik(arm, targets, threads=1)
    for n in (0, 2, 3):
        other = cc.ik(arm, targets, threads=n)
        assert np.array_equal(other.config, one.config)
        assert other.iterations == one.iterations
    with pytest.raises(cc.Error, match="threads"):
        cc.ik(arm, targets, threads=10**6)


def test_position_only_and_arc_space(arm):
    target = arm.forward(configs(arm, 1, seed=8)[0])[:3, 3]
    r = cc.ik(arm, target, space="arc")
    assert r.converged
    assert np.linalg.norm(arm.forward(r.config)[:3, 3] - target) <= 1e-7 * (1 + 1e-9)
    assert r.orientation_error == 0.0


def test_unreachable_target_is_a_status_not_an_exception(arm):
    target = np.eye(4)
    target[:3, 3] = [0.0, 0.0, 5.0]
    r = cc.ik(arm, target)
    assert not r.converged
    assert r.status in ("infeasible", "iteration_limit", "stalled")
    arm.check_limits(r.config)
    assert r.position_error > 4.0


def test_trajectory_warm_starts(arm):
    q = configs(arm, 1, seed=12)[0]
    steps = np.linspace(0, 1, 6)[:, None, None] * (q - arm.straight()) + arm.straight()
    traj = cc.ik_trajectory(arm, arm.forward(steps))
    assert all(traj.converged)
    assert traj.jerkiness > 0


def test_bad_settings_and_targets(arm):
    t = arm.forward(arm.straight())
    with pytest.raises(cc.Error, match="damping_max"):
        cc.ik(arm, t, settings={"damping_max": float("nan")})
    with pytest.raises(cc.Error, match="trust_length"):
        cc.ik(arm, t, method="min-step", settings={"trust_length": -1.0})
    with pytest.raises(cc.Error, match="is not a setting"):
        cc.ik(arm, t, settings={"dampin_max": 0.1})
    with pytest.raises(cc.Error, match="method"):
        cc.ik(arm, t, method="newton")
    with pytest.raises(cc.Error, match="cost"):
        cc.ik(arm, t, method="min-step", settings={"cost": "pose-error"})
    bad = t.copy()
    bad[0, 3] = np.inf
    with pytest.raises(cc.Error):
        cc.ik(arm, bad)
    skew = t.copy()
    skew[0, 0] = 2.0
    with pytest.raises(cc.Error, match="rotation"):
        cc.ik(arm, skew)
    with pytest.raises(cc.Error, match="shape"):
        cc.ik(arm, np.zeros(5))
    with pytest.raises(cc.Error, match="initial"):
        cc.ik(arm, t, initial=np.full((3, 3), 10.0))
