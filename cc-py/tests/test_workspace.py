"""The sampled workspace from Python (cc_kinematics::workspace): equal to `cctk workspace`,
determined by the seed, independent of the thread count, and consistent with itself."""

import json
import subprocess

import numpy as np
import pytest

import cc_toolkit as cc


def _cctk(cctk, samples, seed, voxel, sampling, threads=1):
    out = subprocess.run(
        [cctk, "workspace", "--samples", str(samples), "--seed", str(seed), "--voxel", str(voxel),
         "--sampling", sampling, "--threads", str(threads)],
        capture_output=True, text=True, check=True,
    )
    return json.loads(out.stdout)


@pytest.mark.parametrize("sampling,samples", [("arc", 6000), ("grid", 600), ("tendon", 1500)])
def test_workspace_equals_cctk_bit_for_bit(arm, cctk, sampling, samples):
    settings = {"samples": samples, "seed": 5, "voxel": 0.02, "sampling": sampling}
    ws = cc.workspace(arm, settings)
    rust = _cctk(cctk, samples, 5, 0.02, sampling)
    assert rust["samples"] == len(ws)
    lo, hi = ws.bounds
    assert rust["bounds"]["min"] == lo.tolist() and rust["bounds"]["max"] == hi.tolist()
    assert rust["volume_m3"] == ws.volume
    v = ws.voxels
    assert [x["center"] for x in rust["voxels"]] == v["center"].tolist()
    assert [x["count"] for x in rust["voxels"]] == v["count"].tolist()
    assert [x["dexterity"] for x in rust["voxels"]] == v["dexterity"].tolist()
    assert rust["direction_bins"] == cc.DIRECTION_BINS
    assert ws.settings["sampling"] == sampling


def test_seed_determines_the_samples_and_threads_do_not():
    arm = cc.Robot.preset("origami-arm")
    settings = {"samples": 10_000, "seed": 11}
    one = cc.workspace(arm, settings, threads=1)
    two = cc.workspace(arm, settings, threads=2)
    again = cc.workspace(arm, settings)
    other = cc.workspace(arm, {"samples": 10_000, "seed": 12}, threads=1)
    for ws in (two, again):
        assert np.array_equal(ws.points, one.points)
        assert np.array_equal(ws.directions, one.directions)
        for k in ("index", "center", "count", "dexterity"):
            assert np.array_equal(ws.voxels[k], one.voxels[k])
        assert ws.volume == one.volume
    assert not np.array_equal(other.points, one.points)


def test_points_voxels_and_sections_are_consistent():
    arm = cc.Robot.preset("origami-arm")
    ws = cc.workspace(arm, {"samples": 8000, "seed": 2, "voxel": 0.015})
    p = ws.points
    lo, hi = ws.bounds
    assert p.shape == (8000, 3) and (p >= lo).all() and (p <= hi).all()
    assert np.array_equal(lo, p.min(axis=0)) and np.array_equal(hi, p.max(axis=0))
    v = ws.voxels
    h = ws.voxel_edge
    assert v["count"].sum() == 8000
    assert ws.volume == len(v["count"]) * (h * h * h)
    # Each voxel's centre is (index + 1/2) · edge, and every point lies in the voxel
    # voxel_at names, whose count covers it.
    assert np.array_equal(v["center"], (v["index"] + 0.5) * h)
    counted = {}
    for x in p[:200]:
        cell = ws.voxel_at(x)
        assert cell is not None and cell["index"] == np.floor(x / h).astype(int).tolist()
        counted[tuple(cell["index"])] = cell["count"]
    assert all(c >= 1 for c in counted.values())
    assert ws.voxel_at([10.0, 10.0, 10.0]) is None
    assert ((v["dexterity"] > 0) & (v["dexterity"] <= 1)).all()
    assert ws.directions.dtype == np.uint8 and (ws.directions < cc.DIRECTION_BINS).all()
    # The x-z section: the voxels whose cube meets y = 0, |centre_y| <= edge / 2, in (x, z).
    xz = ws.cross_section()
    keep = np.abs(v["center"][:, 1]) <= 0.5 * h
    assert np.array_equal(xz["center"], v["center"][keep])
    assert np.array_equal(xz["axes"], [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    assert np.array_equal(xz["coords"], xz["center"][:, [0, 2]])
    z = float(0.5 * (lo[2] + hi[2]))
    xy = ws.cross_section(point=[0.0, 0.0, z], normal=[0.0, 0.0, 2.0])
    assert len(xy["count"]) > 0
    assert (np.abs(xy["center"][:, 2] - z) <= 0.5 * h + 1e-15).all()


def test_bad_settings_are_refused_with_the_field_named(arm):
    with pytest.raises(cc.Error, match="samples"):
        cc.workspace(arm, {"samples": 0})
    with pytest.raises(cc.Error, match="voxel"):
        cc.workspace(arm, {"voxel": -0.01})
    with pytest.raises(cc.Error, match=r"settings\.voxel"):
        cc.workspace(arm, {"voxel": float("nan")})
    with pytest.raises(cc.Error, match=r"settings\.seeds"):
        cc.workspace(arm, {"seeds": 3})
    with pytest.raises(cc.Error, match=r"settings\.sampling"):
        cc.workspace(arm, {"sampling": "sobol"})
    with pytest.raises(cc.Error, match="threads"):
        cc.workspace(arm, {"samples": 10}, threads=100_000)
    ws = cc.workspace(arm, {"samples": 100})
    with pytest.raises(cc.Error, match="normal"):
        ws.cross_section(normal=[0.0, 0.0, 0.0])
    with pytest.raises(cc.Error, match="shape"):
        ws.cross_section(normal=[0.0, 1.0])
    with pytest.raises(cc.Error, match="finite"):
        ws.voxel_at([np.nan, 0.0, 0.0])
