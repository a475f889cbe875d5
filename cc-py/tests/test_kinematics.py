"""Robot descriptions, forward kinematics, tendon maps and Jacobians from Python, checked
against the `cctk` binary (bit for bit), against their own inverses and against finite
differences."""

import json
import subprocess

import numpy as np
import pytest

import cc_toolkit as cc
from conftest import configs

EPS = np.finfo(float).eps


def test_presets_round_trip_through_json_and_toml():
    for name in cc.Robot.preset_names():
        r = cc.Robot.preset(name)
        assert cc.Robot.from_json(r.to_json()) == r
        assert cc.Robot.from_toml(r.to_toml()) == r
        assert r.dof == 3 * r.section_count


def test_forward_matches_cctk_bit_for_bit(robot, cctk):
    q = configs(robot, 25, seed=3)
    request = [
        [{"s": float(s), "kappa": float(k), "phi": float(p)} for s, k, p in c] for c in q
    ]
    out = subprocess.run(
        [cctk, "--robot", _robot_file(robot), "fk"],
        input=json.dumps(request),
        capture_output=True,
        text=True,
        check=True,
    )
    rust = json.loads(out.stdout)
    tips = robot.forward(q)
    lengths = robot.tendon_lengths(q)
    for i, r in enumerate(rust):
        tip = tips[i]
        assert tip[:3, 3].tolist() == r["tip"]["translation"]
        assert tip[:3, :3].tolist() == r["tip"]["rotation"]
        assert lengths[i].tolist() == r["tendon_lengths"]


_files = {}


def _robot_file(robot):
    """A description file of `robot` for `cctk --robot FILE` (kept for the session)."""
    import tempfile

    key = robot.to_json()
    if key not in _files:
        f = tempfile.NamedTemporaryFile("w", suffix=".json", delete=False)
        f.write(key)
        f.close()
        _files[key] = f.name
    return _files[key]


def test_batch_equals_single_calls(robot):
    q = configs(robot, 10, seed=5)
    tips = robot.forward(q)
    jac = robot.jacobian(q, wrt="exponential")
    assert tips.shape == (10, 4, 4)
    assert jac.shape == (10, 6, robot.dof)
    for i in range(10):
        assert np.array_equal(tips[i], robot.forward(q[i]))
        assert np.array_equal(jac[i], robot.jacobian(q[i], wrt="exponential"))


def test_tendon_map_round_trip(robot):
    q = configs(robot, 200, seed=11)
    lengths = robot.tendon_lengths(q)
    back = robot.arcs_from_tendons(lengths)
    # The inverse returns canonical arcs; compare the shapes through the tendon lengths they
    # give and through the tip pose. The closed forms lose a few ulps of the 0.1 m scale per
    # operation (a few dozen operations).
    assert np.allclose(robot.tendon_lengths(back), lengths, rtol=0, atol=1e3 * EPS)
    assert np.allclose(robot.forward(back), robot.forward(q), rtol=0, atol=1e3 * EPS)


def _rotation_log(r):
    """Axis-angle vector of a rotation matrix (angles below pi): atan2 of the skew part's
    norm (sin) and the trace (cos) keeps full precision at small angles, where arccos of the
    trace alone would lose sqrt(eps)."""
    w = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]]) / 2.0
    s = np.linalg.norm(w)
    angle = np.arctan2(s, (np.trace(r) - 1.0) / 2.0)
    return w if s == 0 else w * (angle / s)


@pytest.mark.parametrize("wrt", ["arc", "exponential"])
def test_jacobian_against_central_differences(robot, wrt):
    """Central differences with step h have error h^2/6 |f'''| + eps |f| / h: with h = 1e-6
    and |f| ~ 1 m that is about 1e-10; 1e-7 leaves a factor of 1000."""
    h = 1e-6
    q = configs(robot, 20, seed=2)
    for c in q:
        # Keep clear of the straight configuration, where phi has no effect (arc coords).
        c = c.copy()
        c[:, 1] = np.where(np.abs(c[:, 1]) < 0.5, 0.5 + np.abs(c[:, 1]), c[:, 1])
        j = robot.jacobian(c, wrt=wrt)
        x = _to(wrt, c)
        for col in range(robot.dof):
            plus, minus = x.copy(), x.copy()
            plus.flat[col] += h
            minus.flat[col] -= h
            tp = robot.forward(_from(wrt, plus))
            tm = robot.forward(_from(wrt, minus))
            dp = (tp[:3, 3] - tm[:3, 3]) / (2 * h)
            dw = _rotation_log(tp[:3, :3] @ tm[:3, :3].T) / (2 * h)
            assert np.allclose(j[:3, col], dp, rtol=0, atol=1e-7), (wrt, col)
            assert np.allclose(j[3:, col], dw, rtol=0, atol=1e-7), (wrt, col)


def _to(wrt, c):
    if wrt == "arc":
        return c.copy()
    s, k, p = c[:, 0], c[:, 1], c[:, 2]
    return np.stack([s, k * s * np.cos(p), k * s * np.sin(p)], axis=1)


def _from(wrt, x):
    if wrt == "arc":
        return x
    s, u, v = x[:, 0], x[:, 1], x[:, 2]
    theta = np.hypot(u, v)
    return np.stack([s, theta / s, np.arctan2(v, u)], axis=1)


def test_tendon_jacobian_is_the_inverse_map_derivative(arm):
    """d(tip)/d(tendon lengths) by differences of the inverse map, h = 1e-7 m on 0.1 m
    tendons: truncation ~h^2, roundoff ~eps/h = 2e-9 relative; 1e-6 leaves a factor 500."""
    h = 1e-7
    for c in configs(arm, 10, seed=9):
        j = arm.jacobian(c, wrt="tendon")
        lengths = arm.tendon_lengths(c)
        for col in range(arm.dof):
            lp, lm = lengths.copy(), lengths.copy()
            lp.flat[col] += h
            lm.flat[col] -= h
            tp = arm.forward(arm.arcs_from_tendons(lp, check_limits=False))
            tm = arm.forward(arm.arcs_from_tendons(lm, check_limits=False))
            dp = (tp[:3, 3] - tm[:3, 3]) / (2 * h)
            assert np.allclose(j[:3, col], dp, rtol=0, atol=1e-6)


def test_inputs_of_other_dtypes_and_layouts_are_converted(arm):
    q = configs(arm, 1, seed=1)[0]
    ref = arm.forward(q)
    assert np.array_equal(arm.forward(q.tolist()), ref)
    assert np.array_equal(arm.forward(np.asfortranarray(q)), ref)
    wide = np.zeros((3, 6))
    wide[:, ::2] = q
    assert np.array_equal(arm.forward(wide[:, ::2]), ref)
    assert np.array_equal(arm.forward(q.astype(">f8")), ref)
    ints = np.array([[0, 0, 0]] * 3)
    assert arm.tendon_lengths(ints).shape == (3, 3)


def test_bad_input_is_a_clear_error(arm):
    q = arm.straight()
    with pytest.raises(TypeError, match="real numbers"):
        arm.forward(q.astype(complex))
    with pytest.raises(TypeError, match="real numbers"):
        arm.forward(np.array([["a", "b", "c"]] * 3))
    with pytest.raises(cc.Error, match=r"shape \(3, 3\) or \(N, 3, 3\)"):
        arm.forward(q[:2])
    with pytest.raises(ValueError):
        arm.forward(np.zeros((3, 4)))
    bad = q.copy()
    bad[1, 0] = np.nan
    with pytest.raises(cc.Error, match="section 1"):
        arm.forward(bad)
    neg = q.copy()
    neg[0, 0] = -0.1
    with pytest.raises(cc.Error):
        arm.tendon_lengths(neg)
    batch = np.stack([q, bad])
    with pytest.raises(cc.Error, match=r"config\[1\]"):
        arm.forward(batch)
    far = q.copy()
    far[2, 1] = 100.0
    with pytest.raises(cc.Error):
        arm.check_limits(far)
    with pytest.raises(cc.Error, match="wrt"):
        arm.jacobian(q, wrt="joint")
    with pytest.raises(cc.Error):
        cc.Robot.preset("no-such-robot")
    with pytest.raises(cc.Error):
        cc.Robot.from_json('{"sections": [{"length_min": -1}]}')
    with pytest.raises(cc.Error):
        arm.arcs_from_tendons(np.full((3, 3), -1.0))


def test_urdf_export(arm):
    text = arm.export_urdf(links_per_section=4)
    assert "<robot" in text
    values = arm.urdf_joint_values(arm.straight(), links_per_section=4)
    for name in values:
        assert f'<joint name="{name}"' in text
