"""A first IBVS in ten lines: the 4-point square of scenario A, servoed by a hand-written loop with the
current interaction matrix, then the same run by the Rust simulator."""

import numpy as np

import visual_servoing as vs

square = np.array([[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]])  # object points (m)
cMo = vs.pose([-0.1, -0.1, 1.0], np.radians([40, 10, 60]))  # the camera's start: object in camera frame
cdMo = vs.pose([0, 0, 0.5], [0, 0, 0])  # where the object should be seen from


def image(M):  # (x, y, Z) of every point seen from pose M
    X = square @ M[:3, :3].T + M[:3, 3]
    return np.column_stack([X[:, :2] / X[:, 2:], X[:, 2]])


servo, desired = vs.Servo(gain=0.5, interaction="current"), image(cdMo)
for k in range(400):
    v = servo.step_points(image(cMo), desired)  # v = −λ L⁺ (s − s*)
    cMo = np.linalg.inv(vs.exp_se3(v, 0.04)) @ cMo  # the camera moves with v for dt = 40 ms

run = vs.simulate_points(square, vs.pose([-0.1, -0.1, 1.0], np.radians([40, 10, 60])), cdMo, "ibvs")
print(f"hand-written loop: ‖e‖ = {servo.diagnostics.error_norm:.2e} after 400 iterations")
print(f"simulate_points:   {run.status}, ‖e‖ < 1e-3 at iteration {run.first_below(1e-3)}")
print(f"final poses agree to {np.abs(cMo - run.final_cMo).max():.1e}")
