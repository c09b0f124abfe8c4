"""Eye-in-hand IBVS on the shipped UR5e-like arm: a camera on the tool flange servos on the 4-point square.

The camera twist of the law is turned into joint velocities with the camera Jacobian (``q̇ = J⁺ v``,
``J = cVe eJe``) and integrated within the joints' position and velocity limits.
"""

import numpy as np

import visual_servoing as vs

robot = vs.Robot.ur5e_like()
robot.set_camera(eMc=np.eye(4))  # the camera frame is the tool frame: it looks along the tool's z
q = np.array([0.0, -1.2, 1.4, -1.77, -1.57, 0.3])

square = np.array([[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]])
bMc = robot.camera_pose(q)
bMo = bMc @ vs.pose([0.05, -0.04, 0.6], np.radians([10, -15, 30]))  # the target, somewhere in view
cdMo = vs.pose([0, 0, 0.4], [0, 0, 0])  # the view we want: 40 cm in front of it, facing it


def image(cMo):
    X = square @ cMo[:3, :3].T + cMo[:3, 3]
    return np.column_stack([X[:, :2] / X[:, 2:], X[:, 2]])


servo, desired, dt = vs.Servo(gain=0.8), image(cdMo), 0.04
errors = []
for k in range(300):
    cMo = np.linalg.inv(robot.camera_pose(q)) @ bMo
    v = servo.step_points(image(cMo), desired)  # the camera twist in the camera frame
    qdot = np.linalg.pinv(robot.camera_jacobian(q)) @ v  # joint velocities that give it
    q, scale = robot.integrate(q, qdot, dt)  # limits respected (scale < 1 when saturated)
    errors.append(servo.diagnostics.error_norm)

cMo = np.linalg.inv(robot.camera_pose(q)) @ bMo
print(f"joints: {np.round(q, 3)}")
print(f"‖e‖: {errors[0]:.3f} → {errors[-1]:.1e}; camera-to-target pose error {np.abs(cMo - cdMo).max():.1e}")
