"""Every closed loop runs in Rust: simulate_lines and the sphere hybrid give the numbers of the Python loops
they replaced (recorded in data/python_loops_before.npz before those were deleted), the robot loop is the
chapter's law q̇ = −λ (L_s cVe eJe)⁺ e recomputed in numpy from its records, a failing solve is a failed
status, and the generic simulate_task runs features and Python callables."""

import inspect
import pathlib

import numpy as np
import pytest

import visual_servoing as vs
from visual_servoing.simulation import scenario_a, square

DATA = np.load(pathlib.Path(__file__).parent / "data" / "python_loops_before.npz")
SQUARE = square()
Q_STAR = np.array([0.0, -1.2, 1.4, -1.77, -1.57, 0.3])


def assert_same(new, name, fields, atol=1e-12):
    for f in fields:
        np.testing.assert_allclose(getattr(new, f), DATA[f"{name}_{f}"], rtol=0, atol=atol, err_msg=f"{name}.{f}")


def test_simulate_lines_gives_the_python_loops_numbers():
    cMo, cdMo = scenario_a()
    fields = ("velocity", "features", "error", "desired", "cMo", "final_cMo", "visible")
    assert_same(vs.simulate_lines(SQUARE, cMo, cdMo, "desired"), "lines", fields)
    adaptive = vs.simulate_lines(SQUARE, cMo, cdMo, "current", gain=vs.Gain.adaptive(4, 0.4, 30), iterations=150)
    assert_same(adaptive, "lines_adaptive", fields)


def test_the_sphere_hybrid_gives_the_python_loops_numbers():
    fields = ("features", "desired", "error", "velocity", "primary", "cMo", "final_cMo", "rank")
    assert_same(vs.simulate_sphere_hybrid(), "sphere", fields)
    assert_same(vs.simulate_sphere_hybrid(projector="large", iterations=100), "sphere_large", fields)


@pytest.mark.parametrize("fn", [vs.simulate_points, vs.simulate_lines, vs.simulate_sphere_hybrid, vs.simulate_robot,
                                vs.simulate_task])
def test_no_simulate_function_loops_in_python(fn):
    body = inspect.getsource(fn)
    assert "for " not in body and "while " not in body


EMC = vs.pose([0.01, -0.02, 0.05], [0.0, 0.0, 0.1])


def eye_in_hand():
    robot = vs.Robot.ur5e_like()
    robot.set_camera(eMc=EMC)
    fMo = robot.camera_pose(Q_STAR) @ vs.pose([0, 0, 0.4], [0, 0, 0])
    q0 = Q_STAR + np.radians([8, -6, 5, 10, -8, 15])
    return robot, fMo, q0


def chapter_law(robot, run, eMc, lam):
    """q̇_k = −λ (L_s cVe eJe)⁺ e_k, from the run's records, in numpy; returns the relative differences per row."""
    cVe = vs.twist_transform(np.linalg.inv(eMc))
    diffs = []
    for k in range(len(run)):
        X = SQUARE @ run.cMo[k, 0, :3, :3].T + run.cMo[k, 0, :3, 3]
        xy = X[:, :2] / X[:, 2:]
        np.testing.assert_allclose(run.features[k], xy.ravel(), rtol=0, atol=1e-14)
        L = np.vstack([vs.interaction.point(x, y, z) for (x, y), z in zip(xy, X[:, 2])])
        J = L @ cVe @ robot.jacobian(run.q[k], "tip")
        e1 = np.linalg.pinv(J) @ run.error[k]
        qdot = -lam(np.abs(e1).max()) * e1
        diffs.append(np.abs(qdot - run.qdot[k]).max() / np.abs(qdot).max())
    return np.array(diffs)


@pytest.mark.parametrize("gain", ["constant", "adaptive"])
def test_the_robot_loop_is_the_chapters_law(gain):
    robot, fMo, q0 = eye_in_hand()
    if gain == "constant":
        g, lam = 0.8, (lambda x: 0.8)
    else:
        g = vs.Gain.adaptive(4, 0.4, 30)
        lam = lambda x: 3.6 * np.exp(-30 / 3.6 * x) + 0.4  # noqa: E731 — λ at ‖J⁺e‖∞, as ViSP and Servo
    run = vs.simulate_robot(robot, SQUARE, q0, Q_STAR, fMo=fMo, gain=g, iterations=300)
    assert run.status == "completed" and run.error_norm[-1] < 1e-4
    assert np.all(np.abs(run.qdot) < robot.velocity_limits)  # the limits never scaled q̇
    diffs = chapter_law(robot, run, EMC, lam)
    print(f"{gain}: largest relative difference {diffs.max():.2e} over {len(diffs)} rows")
    assert diffs.max() <= 1e-10


def test_a_failing_solve_is_a_failed_status_not_a_zero_velocity():
    robot = vs.Robot.ur5e_like()
    robot.set_camera(eMc=np.eye(4))
    q0 = np.array([0.0, -1.2, 1.4, -1.7, 0.0, 0.3])  # q5 = 0: the wrist is singular, cVe eJe has rank 5
    fMo = robot.camera_pose(q0) @ vs.pose([0.02, 0, 0.5], [0, 0, 0])
    r = vs.simulate_robot(robot, SQUARE, q0, fMo=fMo, cdMo=vs.pose([0, 0, 0.5], [0, 0, 0]), configuration="camera")
    assert r.status_kind == "failed" and r.stop_iteration == 0 and len(r) == 0 and "rank" in r.status


def test_robot_options():
    robot, fMo, q0 = eye_in_hand()
    base = dict(fMo=fMo, gain=0.8, iterations=300)
    for kw in (dict(interaction="desired"), dict(interaction="mean"), dict(inversion="dls", damping=1e-3),
               dict(configuration="camera"), dict(cdMo=vs.pose([0, 0, 0.4], [0, 0, 0]))):
        q_star = None if "cdMo" in kw else Q_STAR
        r = vs.simulate_robot(robot, SQUARE, q0, q_star, **base, **kw)
        assert r.status == "completed" and r.error_norm[-1] < 1e-4, kw
    cam = vs.simulate_robot(robot, SQUARE, q0, Q_STAR, **base, configuration="camera")
    assert cam.configuration == "camera" and cam.camera_velocity.shape == (300, 6)
    a = vs.simulate_robot(robot, SQUARE, q0, Q_STAR, **base, noise=0.5, seed=4)
    b = vs.simulate_robot(robot, SQUARE, q0, Q_STAR, **base, noise=0.5, seed=4)
    np.testing.assert_array_equal(a.qdot, b.qdot)
    assert not np.array_equal(a.qdot, vs.simulate_robot(robot, SQUARE, q0, Q_STAR, **base).qdot)
    scene = vs.Scene()
    scene.add_obstacle("ball", ("ball", 0.15), robot.camera_pose(Q_STAR) @ vs.pose([0, 0, 0.2], [0, 0, 0]))
    hidden = vs.simulate_robot(robot, SQUARE, q0, Q_STAR, **base, scene=scene)
    assert hidden.status_kind == "point_occluded" and hidden.stop_iteration == 0
    for kw, match in ((dict(noise=-1.0), "noise"), (dict(stop_error=-1.0), "stop_error"),
                      (dict(inversion="dls"), "damping"), (dict(configuration="eye_to_hand"), "configuration"),
                      (dict(dt=0.0), "dt")):
        with pytest.raises(vs.VisualServoingError, match=match):
            vs.simulate_robot(robot, SQUARE, q0, Q_STAR, **base, **kw)


def test_simulate_task_runs_features_and_callables():
    cMo, cdMo = scenario_a()
    points = vs.simulate_points(SQUARE, cMo, cdMo, "ibvs", "current", iterations=100)

    def image_points(M):
        X = SQUARE @ M[:3, :3].T + M[:3, 3]
        xy = X[:, :2] / X[:, 2:]
        return xy.ravel(), np.vstack([vs.interaction.point(x, y, z) for (x, y), z in zip(xy, X[:, 2])])

    for features in ([("points", SQUARE)], [image_points]):
        r = vs.simulate_task(features, cMo, cdMo, iterations=100)
        np.testing.assert_allclose(r.velocity, points.velocity, rtol=0, atol=1e-12)
    trapezoid = np.array([[-0.1, -0.1, 0], [0.12, -0.08, 0], [0.1, 0.1, 0], [-0.06, 0.1, 0]])
    mixed = vs.simulate_task([("lines", SQUARE), ("sphere", [0, 0, 0], 0.05), ("circle", [0, 0, 0], [0, 0, 1], 0.05),
                              ("moments", trapezoid)], cMo, cdMo, "desired")
    assert mixed.features.shape[1] == 8 + 5 + 5 + 4 and mixed.error_norm[-1] < 1e-2 * mixed.error_norm[0]
    with pytest.raises(vs.VisualServoingError, match="kind"):
        vs.simulate_task([("cubes", SQUARE)], cMo, cdMo)
    with pytest.raises(vs.VisualServoingError, match="shape"):
        vs.simulate_task([lambda M: (np.zeros(2), np.zeros((3, 6)))], cMo, cdMo)
