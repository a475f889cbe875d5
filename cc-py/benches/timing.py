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
