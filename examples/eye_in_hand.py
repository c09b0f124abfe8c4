"""Eye-in-hand IBVS on the shipped UR5e-like arm: a camera on the tool flange servos on the 4-point square.

``vs.simulate_robot`` runs the joint-space law ``q̇ = −λ J⁺ (s − s*)`` with ``J = L_s cVe eJe`` in Rust,
within the joints' position and velocity limits. The desired image is what the camera sees at ``q_star``.
"""

import numpy as np

import visual_servoing as vs

robot = vs.Robot.ur5e_like()
robot.set_camera(eMc=np.eye(4))  # the camera frame is the tool frame: it looks along the tool's z
q_star = np.array([0.0, -1.2, 1.4, -1.77, -1.57, 0.3])  # the arm where the view is the one we want
fMo = robot.camera_pose(q_star) @ vs.pose([0, 0, 0.4], [0, 0, 0])  # the target 40 cm in front of it there
q0 = q_star + np.radians([8, -6, 5, 10, -8, 15])  # start elsewhere

r = vs.simulate_robot(robot, vs.scenario.square(), q0, q_star, fMo=fMo, gain=0.8, iterations=300)

print(f"joints: {np.round(r.final_q, 3)} ({r.status}, limits kept: {r.limits_kept})")
print(f"‖e‖: {r.error_norm[0]:.3f} → {r.error_norm[-1]:.1e}; joint error {np.abs(r.final_q - q_star).max():.1e} rad")
