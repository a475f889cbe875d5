"""cc_toolkit quickstart: a robot, its forward kinematics and Jacobian, IK back to a pose,
a batch of IK solves, and a picture of the arm if matplotlib is installed.

Run after `pip install ./cc-py`:  python cc-py/examples/quickstart.py [out.png]
"""

import sys

import numpy as np

import cc_toolkit as cc

robot = cc.Robot.preset("origami-arm")
print(f"{robot}: {robot.section_count} sections, {robot.dof} DOF")

# A configuration: one (s [m], kappa [1/m], phi [rad]) row per section.
q = np.array([[0.14, 6.0, 0.0], [0.16, 0.0, 0.0], [0.12, 7.5, 3.14]])
robot.check_limits(q)
tip = robot.forward(q)
print("tip position [m]:", np.round(tip[:3, 3], 4))
print("tendon lengths [m]:\n", np.round(robot.tendon_lengths(q), 5))
j = robot.jacobian(q, wrt="tendon")
print("tendon-space Jacobian", j.shape, "rank", np.linalg.matrix_rank(j))

# Inverse kinematics back to that pose, from the straight start.
result = cc.ik(robot, tip, method="min-step")
print(result)
print("recovered tip error [m]:", np.linalg.norm(robot.forward(result.config)[:3, 3] - tip[:3, 3]))

# A batch: 100 random reachable poses, solved without the GIL in one call.
targets = robot.forward(robot.sample(100, seed=1))
batch = cc.ik(robot, targets)
print(f"batch: {sum(batch.converged)}/{len(batch)} converged, "
      f"median {np.median(batch.solve_time_us):.1f} us per target")

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib is not installed: no picture")
    sys.exit(0)

fig = plt.figure(figsize=(5, 6))
ax = fig.add_subplot(projection="3d")
points = []
for config, style, label in [
    (robot.straight(), "k--", "straight"),
    (q, "b-", "q"),
    (result.config, "r:", "IK solution (same tip pose)"),
]:
    p = robot.backbone(config, per_section=30)
    points.append(p)
    ax.plot(p[:, 0], p[:, 1], p[:, 2], style, label=label)
# Equal scales on the three axes, so that the arcs keep their shapes.
allp = np.concatenate(points)
centre, half = allp.mean(axis=0), (allp.max(axis=0) - allp.min(axis=0)).max() / 2
for set_lim, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), centre):
    set_lim(c - half, c + half)
ax.legend(loc="upper left")
ax.set_xlabel("x [m]")
ax.set_ylabel("y [m]")
ax.set_zlabel("z [m]")
ax.set_title("origami-arm backbones")
out = sys.argv[1] if len(sys.argv) > 1 else "quickstart.png"
fig.savefig(out, dpi=100)
print("wrote", out)
