"""simulate_robot: eye-in-hand and eye-to-hand (one and two cameras) on the shipped arms, Rust/Python
agreement of the first step with the law written in numpy, and error messages."""

import numpy as np
import pytest

import visual_servoing as vs

SQUARE = vs.scenario.square()
Q_STAR = np.array([0.0, -1.2, 1.4, -1.77, -1.57, 0.3])


def image(P, cMo):
    X = P @ cMo[:3, :3].T + cMo[:3, 3]
    return X[:, :2] / X[:, 2:], X[:, 2]


def setup_eye_in_hand():
    robot = vs.Robot.ur5e_like()
    robot.set_camera(eMc=np.eye(4))
    fMo = robot.camera_pose(Q_STAR) @ vs.pose([0, 0, 0.4], [0, 0, 0])
    q0 = Q_STAR + np.radians([8, -6, 5, 10, -8, 15])
    return robot, fMo, q0


def test_eye_in_hand_converges_and_matches_the_law():
    robot, fMo, q0 = setup_eye_in_hand()
    r = vs.simulate_robot(robot, SQUARE, q0, Q_STAR, fMo=fMo, gain=0.8, iterations=300)
    n = len(r)
    assert n == 300 and r.q.shape == (n, 6) and r.qdot.shape == (n, 6) and r.error.shape == (n, 8)
    assert r.cMo.shape == (n, 1, 4, 4) and r.visible.shape == (n, 1, 4) and r.rank.shape == (n,)
    assert r.setup == "eye_in_hand" and r.status == "completed" and r.limits_kept and r.completed
    assert r.error_norm[-1] < 1e-4 and np.abs(r.final_q - Q_STAR).max() < 1e-3
    # Row 0 against the law in numpy: q̇ = −λ J⁺ e, J = L cVe eJe (here eMc = I, J = camera_jacobian).
    cMo = np.linalg.inv(robot.camera_pose(q0)) @ fMo
    np.testing.assert_allclose(r.cMo[0, 0], cMo, atol=1e-12)
    xy, Z = image(SQUARE, cMo)
    xy_star, _ = image(SQUARE, np.linalg.inv(robot.camera_pose(Q_STAR)) @ fMo)
    np.testing.assert_allclose(r.features[0], xy.ravel(), atol=1e-12)
    np.testing.assert_allclose(r.desired, xy_star.ravel(), atol=1e-12)
    L = np.vstack([vs.interaction.point(x, y, z) for (x, y), z in zip(xy, Z)])
    J = L @ robot.camera_jacobian(q0)
    qdot = -0.8 * np.linalg.pinv(J) @ (xy - xy_star).ravel()
    np.testing.assert_allclose(r.qdot[0], qdot, atol=1e-10)
    # The robot's mount is the default eMc; stop_error stops the run.
    r2 = vs.simulate_robot(robot, SQUARE, q0, Q_STAR, fMo=fMo, gain=0.8, iterations=300, stop_error=1e-3)
    assert r2.status_kind == "converged" and len(r2) == r2.stop_iteration + 1 < 300
    np.testing.assert_array_equal(r2.q, r.q[: len(r2)])


def test_eye_to_hand_one_and_two_cameras():
    robot = vs.Robot.ur5e_like()
    eMo = vs.pose([0, 0, 0.05], [np.pi, 0, 0])  # the target on the flange, facing back along the tool axis
    fe = robot.fkine(Q_STAR)
    target = fe @ eMo
    # Cameras 0.6 m in front of the target, looking at it.
    fMc1 = target @ vs.pose([0, 0, 0.6], [0, np.pi, 0])
    fMc2 = target @ vs.pose([0.1, 0, 0.6], [0, np.pi, 0]) @ vs.pose([0, 0, 0], [0, -0.15, 0])
    q0 = Q_STAR + np.radians([4, -3, 3, 5, -4, 6])
    one = vs.simulate_robot(robot, SQUARE, q0, Q_STAR, fMc=fMc1, eMo=eMo, gain=0.8, iterations=300)
    two = vs.simulate_robot(robot, SQUARE, q0, Q_STAR, fMc=np.stack([fMc1, fMc2]), eMo=eMo, gain=0.8,
                            iterations=300)
    assert one.setup == two.setup == "eye_to_hand" and (one.cameras, two.cameras) == (1, 2)
    assert one.error.shape[1] == 8 and two.error.shape[1] == 16 and two.cMo.shape[1:] == (2, 4, 4)
    for r in (one, two):
        assert r.status == "completed" and r.error_norm[-1] < 1e-4 and np.abs(r.final_q - Q_STAR).max() < 1e-3
    np.testing.assert_allclose(two.cMo[0, 1], np.linalg.inv(fMc2) @ robot.fkine(q0) @ eMo, atol=1e-12)
    # A list of poses works as a stack.
    three = vs.simulate_robot(robot, SQUARE, q0, Q_STAR, fMc=[fMc1, fMc2], eMo=eMo, gain=0.8, iterations=5)
    np.testing.assert_array_equal(three.q, two.q[:5])


def test_errors():
    robot, fMo, q0 = setup_eye_in_hand()
    bare = vs.Robot.ur5e_like()
    with pytest.raises(vs.VisualServoingError, match="mount a camera"):
        vs.simulate_robot(bare, SQUARE, q0, Q_STAR, fMo=fMo)
    with pytest.raises(vs.VisualServoingError, match="not both"):
        vs.simulate_robot(robot, SQUARE, q0, Q_STAR, eMc=np.eye(4), fMc=np.eye(4), fMo=fMo)
    with pytest.raises(vs.VisualServoingError, match="eye-in-hand needs fMo"):
        vs.simulate_robot(robot, SQUARE, q0, Q_STAR)
    with pytest.raises(vs.VisualServoingError, match="give fMo \\(not eMo\\)"):
        vs.simulate_robot(robot, SQUARE, q0, Q_STAR, fMo=fMo, eMo=np.eye(4))
    with pytest.raises(vs.VisualServoingError, match="eye-to-hand needs eMo"):
        vs.simulate_robot(robot, SQUARE, q0, Q_STAR, fMc=np.eye(4))
    with pytest.raises(vs.VisualServoingError, match=r"q0: expected shape \(6,\)"):
        vs.simulate_robot(robot, SQUARE, q0[:5], Q_STAR, fMo=fMo)
    with pytest.raises(vs.VisualServoingError, match="q0"):
        vs.simulate_robot(robot, SQUARE, q0 + 100, Q_STAR, fMo=fMo)
    with pytest.raises(vs.VisualServoingError, match="dt"):
        vs.simulate_robot(robot, SQUARE, q0, Q_STAR, fMo=fMo, dt=0)
    with pytest.raises(vs.VisualServoingError, match="q_star"):
        vs.simulate_robot(robot, SQUARE, q0, Q_STAR, fMo=fMo @ vs.pose([0, 0, -1.0], [0, 0, 0]))
    with pytest.raises(vs.VisualServoingError, match="fMc"):
        vs.simulate_robot(robot, SQUARE, q0, Q_STAR, fMc=np.zeros((2, 4, 4)), eMo=np.eye(4))


def test_the_robot_can_change_while_another_thread_runs_with_it():
    # The run releases the GIL; set_camera from this thread meanwhile used to raise "Already borrowed". Now
    # the run works on the model it started with, and the change applies to the next run.
    import threading

    robot, fMo, q0 = setup_eye_in_hand()
    kwargs = dict(fMo=fMo, gain=0.8, iterations=20000)
    reference = vs.simulate_robot(robot, SQUARE, q0, Q_STAR, **kwargs)
    out, errors = {}, []

    def run():
        try:
            out["run"] = vs.simulate_robot(robot, SQUARE, q0, Q_STAR, **kwargs)
        except Exception as e:  # noqa: BLE001 - reported below
            errors.append(e)

    other = vs.pose([0.0, 0.02, 0.05], [0.0, 0.0, 0.3])
    thread = threading.Thread(target=run)
    thread.start()
    changes = 0
    while thread.is_alive():
        robot.set_camera(eMc=other if changes % 2 == 0 else np.eye(4))
        changes += 1
    thread.join()
    assert not errors, errors
    assert changes > 0
    np.testing.assert_array_equal(out["run"].q, reference.q)
    robot.set_camera(eMc=other)
    assert robot.camera[0] == "eye_in_hand"
    np.testing.assert_array_equal(robot.camera[1], other)
