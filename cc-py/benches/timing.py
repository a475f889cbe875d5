"""Python-side timings of cc_toolkit: median of many calls after warm-up, measured with
time.perf_counter_ns on the calling thread (pin it to one core with `taskset -c 0`).

    taskset -c 0 python cc-py/benches/timing.py

Prints one line per measurement; the figures in the notes come from this script.
"""

import statistics
import time

import numpy as np

import cc_toolkit as cc


def median_ns(f, repeats, warmup=50):
    for _ in range(warmup):
        f()
    samples = []
    for _ in range(repeats):
        t0 = time.perf_counter_ns()
        f()
        samples.append(time.perf_counter_ns() - t0)
    return statistics.median(samples)


robot = cc.Robot.preset("origami-arm")
q1 = robot.sample(1, seed=1)[0]
qs = robot.sample(10_000, seed=2)
targets = robot.forward(robot.sample(1000, seed=3))

fk = median_ns(lambda: robot.forward(q1), 20_000)
print(f"single FK call:            {fk / 1e3:8.2f} us")
batch = median_ns(lambda: robot.forward(qs), 50, warmup=5)
print(f"batch FK, 10 000 configs:  {batch / 1e6:8.3f} ms = {batch / 1e4 / 1e3:.3f} us per configuration")
jac = median_ns(lambda: robot.jacobian(q1, wrt="tendon"), 20_000)
print(f"single Jacobian (tendon):  {jac / 1e3:8.2f} us")

it = iter(range(10**9))


def one_ik():
    i = next(it) % len(targets)
    cc.ik(robot, targets[i])


ik1 = median_ns(one_ik, 3000)
print(f"single cold IK (dls):      {ik1 / 1e3:8.2f} us (median over 1000 targets, call included)")
ikb = median_ns(lambda: cc.ik(robot, targets), 5, warmup=1)
print(f"batch IK, 1000 targets:    {ikb / 1e6:8.2f} ms = {ikb / 1e3 / 1e3:.2f} us per target")
r = cc.ik(robot, targets)
print(f"  converged {sum(r.converged)}/1000; in-Rust solve time median "
      f"{np.median(r.solve_time_us):.2f} us, mean {np.mean(r.solve_time_us):.2f} us")

# ---- calibration (fixtures/ftdcr_v4: the real robot of opencr-mujoco) ----------------------
import pathlib  # noqa: E402

fixtures = pathlib.Path(__file__).resolve().parents[2] / "fixtures" / "ftdcr_v4"
train = cc.Recording.read(fixtures / "train.csv")
val = cc.Recording.read(fixtures / "val.csv")
pulls = cc.Recording.read(fixtures / "tendon_pull.csv")
nominal = cc.nominal_robot([0.060, 0.0625, 0.064], 0.0045, 0.008)
model = cc.CalibrationModel(nominal, pulls=pulls)
fit_ns = median_ns(lambda: cc.calibrate(model, train), 5, warmup=1)
fit = cc.calibrate(model, train, validation=val)
print(f"calibrate, 1620 samples:   {fit_ns / 1e6:8.1f} ms ({fit.iterations} iterations, "
      f"in-Rust fit time {fit.fit_time_s * 1e3:.1f} ms; validation RMSE "
      f"{fit.validation_rmse_aligned_m * 1e3:.2f} mm aligned)")
calibrated = fit.model
pred = median_ns(lambda: calibrated.predict(val), 50, warmup=5)
print(f"predict, 443 samples:      {pred / 1e3:8.1f} us = {pred / 443 / 1e3:.2f} us per sample")
tips = calibrated.predict(val)
it2 = iter(range(10**9))


def one_command():
    calibrated.solve_commands(tips[next(it2) % len(tips)])


cmd = median_ns(one_command, 200, warmup=5)
print(f"solve_commands, one tip:   {cmd / 1e3:8.1f} us (median over the validation tips)")

# ---- workspace ---------------------------------------------------------------------------
ws_ns = median_ns(lambda: cc.workspace(robot, {"samples": 100_000}, threads=1), 7, warmup=1)
ws = cc.workspace(robot, {"samples": 100_000}, threads=1)
print(f"workspace, 100 000 samples: {ws_ns / 1e6:7.1f} ms on one thread = "
      f"{ws_ns / 1e5 / 1e3:.2f} us per sample ({len(ws.voxels['count'])} voxels of 1 cm, "
      f"{ws.volume * 1e3:.2f} litres)")
pts = median_ns(lambda: ws.points, 50, warmup=5)
print(f"  points as numpy:         {pts / 1e3:8.1f} us")
sec = median_ns(lambda: ws.cross_section(), 50, warmup=5)
print(f"  x-z cross-section:       {sec / 1e3:8.1f} us")
