"""Shared fixtures: robots, random in-limit configurations, and the `cctk` binary that the
bit-for-bit tests compare against."""

import os
import pathlib
import shutil

import numpy as np
import pytest

import cc_toolkit as cc

REPO = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(params=["origami-arm", "origami-gen2", "wrap-arm"])
def robot(request):
    return cc.Robot.preset(request.param)


@pytest.fixture
def arm():
    return cc.Robot.preset("origami-arm")


@pytest.fixture(scope="session")
def cctk():
    """The `cctk` binary of this checkout: $CCTK, else target/{debug,release}/cctk, else PATH.
    The Rust build (`cargo test --workspace` or `cargo build`) makes it."""
    candidates = [os.environ.get("CCTK")]
    candidates += [str(REPO / "target" / p / "cctk") for p in ("debug", "release")]
    candidates.append(shutil.which("cctk"))
    for c in candidates:
        if c and os.access(c, os.X_OK):
            return c
    pytest.fail("no cctk binary: run `cargo build` first or set CCTK=/path/to/cctk")


def configs(robot, count, seed):
    return robot.sample(count, seed=seed)


@pytest.fixture
def rng():
    return np.random.default_rng(7)
