"""A first IBVS in ten lines: the 4-point square of scenario A, servoed by a hand-written loop with the
current interaction matrix, then the same run by the Rust simulator."""

import numpy as np

import visual_servoing as vs

task = vs.scenario  # the canonical task, the same values as Rust's vs_sim::scenario
square = task.square()  # object points (m): (∓0.1, ∓0.1, 0)
cMo, cdMo = task.poses_a()  # the camera's start (object in camera frame) and where it should be seen from
start = cMo


def image(M):  # (x, y, Z) of every point seen from pose M
    X = square @ M[:3, :3].T + M[:3, 3]
    return np.column_stack([X[:, :2] / X[:, 2:], X[:, 2]])


servo, desired = vs.Servo(gain=task.GAIN, interaction="current"), image(cdMo)  # λ = 0.5
for k in range(task.ITERATIONS):  # 400
    v = servo.step_points(image(cMo), desired)  # v = −λ L⁺ (s − s*)
    cMo = np.linalg.inv(vs.exp_se3(v, task.DT)) @ cMo  # the camera moves with v for dt = 40 ms

run = vs.simulate_points(square, start, cdMo, "ibvs", gain=task.GAIN, dt=task.DT, iterations=task.ITERATIONS)
print(f"hand-written loop: ‖e‖ = {servo.diagnostics.error_norm:.2e} after {task.ITERATIONS} iterations")
print(f"simulate_points:   {run.status}, ‖e‖ < 1e-3 at iteration {run.first_below(1e-3)}")
print(f"final poses agree to {np.abs(cMo - run.final_cMo).max():.1e}")
