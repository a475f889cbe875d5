"""cc_toolkit: kinematics, inverse kinematics, planning and sensing for tendon-driven
continuum robots, built from the cc-toolkit Rust crates.

Units are SI everywhere (metres, radians, seconds, tesla). A configuration is an array of
arc parameters ``(s, kappa, phi)`` per section in (m, 1/m, rad), shape ``(n, 3)``; a batch
is ``(N, n, 3)``. Poses are 4 x 4 homogeneous matrices in the world frame. Bad input raises
:class:`Error` (a ``ValueError``) with a message naming the field; solver outcomes are result
objects with a ``status``.

>>> import cc_toolkit as cc
>>> robot = cc.Robot.preset("origami-arm")
>>> tip = robot.forward(robot.straight())
>>> result = cc.ik(robot, tip)
>>> result.status
'converged'
"""

from ._native import (
    Error,
    IkBatchResult,
    IkResult,
    Robot,
    __version__,
    ik,
    ik_trajectory,
)
from ._native import *  # noqa: F401,F403  (planning and sensing functions)

__all__ = [name for name in dir() if not name.startswith("_")]
