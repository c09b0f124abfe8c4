"""Servo, Gain, Diagnostics and Task: the laws agree with numpy's pseudo-inverse, Python features stack with
built-in ones, and bad inputs raise ValueError with a clear message."""

import numpy as np
import pytest

import visual_servoing as vs

from conftest import project


def stacked(cur, des):
    s, ss = cur[:, :2].ravel(), des[:, :2].ravel()
    L = np.vstack([vs.interaction.point(*p) for p in cur])
    Ls = np.vstack([vs.interaction.point(*p) for p in des])
    return s, ss, L, Ls


def test_step_points_is_minus_lambda_pinv_L_e(scenario):
    P, cMo, cdMo = scenario
    cur, des = project(P, cMo), project(P, cdMo)
    s, ss, L, Ls = stacked(cur, des)
    for interaction, Lhat in (("current", L), ("desired", Ls), ("mean", 0.5 * (L + Ls))):
        servo = vs.Servo(0.5, interaction)
        v = servo.step_points(cur, des)
        want = -0.5 * np.linalg.pinv(Lhat) @ (s - ss)
        np.testing.assert_allclose(v, want, atol=1e-12, err_msg=interaction)
        np.testing.assert_allclose(vs.Servo(0.5, interaction).step(s, ss, L, Ls), v, atol=1e-14)
        d = servo.diagnostics
        assert d.rows == 8 and d.rank == 6 and d.iteration == 1
        assert abs(d.error_norm - np.linalg.norm(s - ss)) < 1e-14
        assert d.as_dict()["rank"] == 6
    np.testing.assert_allclose(servo.e1, -v / 0.5, atol=1e-14)


def test_inversions_and_gains(scenario):
    P, cMo, cdMo = scenario
    s, ss, L, Ls = stacked(project(P, cMo), project(P, cdMo))
    e = s - ss
    v = vs.Servo(0.5, inversion="transpose").step(s, ss, L)
    np.testing.assert_allclose(v, -0.5 * L.T @ e, atol=1e-14)
    mu = 0.1
    v = vs.Servo(0.5, inversion="dls", damping=mu).step(s, ss, L)
    np.testing.assert_allclose(v, -0.5 * np.linalg.solve(L.T @ L + mu**2 * np.eye(6), L.T @ e), atol=1e-12)
    g = vs.Gain.adaptive(4.0, 0.4, 30.0)
    assert abs(g(0.0) - 4.0) < 1e-15 and abs(g.value(1e9) - 0.4) < 1e-15 and not g.is_constant
    servo = vs.Servo(g)
    v = servo.step(s, ss, L)
    x = np.abs(np.linalg.pinv(L) @ e).max()
    np.testing.assert_allclose(v, -g(x) * np.linalg.pinv(L) @ e, atol=1e-12)
    assert abs(servo.diagnostics.gain - g(x)) < 1e-15
    servo.gain = 1.0
    assert servo.gain.is_constant and servo.gain.at_zero == 1.0
    assert vs.Gain.visp_default().at_zero == 1.666


def test_user_interaction_and_combination(scenario):
    P, cMo, cdMo = scenario
    s, ss, L, Ls = stacked(project(P, cMo), project(P, cdMo))
    servo = vs.Servo(0.5, "user")
    servo.set_interaction(Ls)
    np.testing.assert_allclose(servo.step(s, ss, L), -0.5 * np.linalg.pinv(Ls) @ (s - ss), atol=1e-12)
    C = np.linalg.pinv(Ls)
    servo = vs.Servo(0.5, "current", "user")
    servo.set_combination(C)
    want = -0.5 * np.linalg.pinv(C @ L) @ C @ (s - ss)
    np.testing.assert_allclose(servo.step(s, ss, L), want, atol=1e-12)


def test_positivity(scenario):
    P, cMo, cdMo = scenario
    cur, des = project(P, cMo), project(P, cdMo)
    s, ss, L, Ls = stacked(cur, des)
    servo = vs.Servo(0.5, "desired")
    servo.step(s, ss, L, Ls)
    ev, min_real = servo.positivity(L)
    want = np.linalg.eigvals(np.linalg.pinv(Ls) @ L)
    np.testing.assert_allclose(np.sort_complex(ev), np.sort_complex(want), atol=1e-9)
    assert abs(min_real - want.real.min()) < 1e-9


def test_angles_are_wrapped():
    L = np.eye(6)[:1]
    v = vs.Servo(1.0, inversion="transpose").step([3.1], [-3.1], L, angles=[0])
    np.testing.assert_allclose(v[0], -(6.2 - 2 * np.pi), atol=1e-12)


def test_servo_errors_name_the_problem():
    with pytest.raises(ValueError, match="interaction must be"):
        vs.Servo(0.5, "sideways")
    with pytest.raises(ValueError, match="needs damping"):
        vs.Servo(0.5, inversion="dls")
    with pytest.raises(ValueError, match="gain λ is out of range"):
        vs.Servo(-1.0)
    with pytest.raises(TypeError, match="gain must be a number"):
        vs.Servo("fast")
    servo = vs.Servo(0.5, "desired")
    with pytest.raises(ValueError, match="needs L_star"):
        servo.step(np.zeros(2), np.zeros(2), np.zeros((2, 6)))
    with pytest.raises(ValueError, match=r"L: expected shape \(2, 6\), got \(2, 5\)"):
        vs.Servo().step(np.zeros(2), np.zeros(2), np.zeros((2, 5)))
    with pytest.raises(ValueError, match="depth Z must be finite and > 0"):
        vs.Servo().step_points([[0, 0, -1.0]], [[0, 0, 1.0]])
    with pytest.raises(ValueError, match="feature error s − s\\* must be finite|must be finite"):
        vs.Servo().step([np.nan, 0], [0, 0], np.ones((2, 6)))
    with pytest.raises(ValueError, match="Servo feature rows needs 65 entries but its capacity is 64"):
        vs.Servo().step(np.zeros(65), np.zeros(65), np.zeros((65, 6)))
    with pytest.raises(ValueError, match="empty"):
        vs.Servo().step(np.zeros(0), np.zeros(0), np.zeros((0, 6)))


def test_a_task_mixing_python_and_builtin_features_equals_the_builtin_task(scenario, xyz):
    P, cMo, cdMo = scenario
    cur, des = xyz(P, cMo), xyz(P, cdMo)

    def py_point(i):  # the same point feature, written in Python: (s, L) from the chapter's [6.16]
        def f(pts):
            x, y, Z = pts[i]
            return np.array([x, y]), np.array(
                [[-1 / Z, 0, x / Z, x * y, -(1 + x * x), y], [0, -1 / Z, y / Z, 1 + y * y, -x * y, -x]]
            )

        f.__name__ = f"python point {i}"
        return f

    builtin = vs.Task(gain=0.5)
    mixed = vs.Task(vs.Servo(0.5))
    for i in range(4):
        builtin.add(lambda pts, i=i: vs.features.point(*pts[i]), vs.features.point(*des[i]))
        if i % 2:
            mixed.add(py_point(i), des[i, :2])
        else:
            mixed.add(lambda pts, i=i: vs.features.point(*pts[i]), vs.features.point(*des[i]))
    v1, v2 = builtin.step(cur), mixed.step(cur)
    np.testing.assert_allclose(v1, v2, atol=1e-15)
    np.testing.assert_allclose(v1, vs.Servo(0.5).step_points(cur, des), atol=1e-15)
    assert builtin.L.shape == (8, 6) and builtin.error.shape == (8,)
    assert mixed.diagnostics.rows == 8


def test_a_task_with_a_python_depth_feature_and_selection():
    task = vs.Task(gain=1.0)
    task.add(lambda: vs.features.point(0.1, 0.2, 0.8), vs.features.point(0.0, 0.0, 0.5), select=[0])
    task.add(lambda: (np.log(0.8 / 0.5), [0, 0, -1 / 0.8, -0.2, 0.1, 0]))  # log Z/Z*, one row, L as (6,)
    v = task.step()
    assert task.s.shape == (2,) and task.L.shape == (2, 6)
    np.testing.assert_allclose(v, -np.linalg.pinv(task.L) @ task.error, atol=1e-14)


def test_task_bad_returns_raise_clear_value_errors():
    def wrong_shape():
        return np.zeros(2), np.zeros((2, 5))

    def with_nan():
        return np.array([np.nan]), np.zeros((1, 6))

    def not_a_pair():
        return 3

    for f, msg in (
        (wrong_shape, r"wrong_shape\): L must have shape \(2, 6\) for s of shape \(2,\), got \(2, 5\)"),
        (with_nan, r"with_nan\): s must be finite"),
    ):
        with pytest.raises(ValueError, match=msg):
            vs.Task().add(f).step()
    with pytest.raises(TypeError, match=r"expected a visual_servoing.Feature or a pair \(s, L\), got int"):
        vs.Task().add(not_a_pair).step()
    with pytest.raises(ValueError, match="current has 2 components but desired has 3"):
        vs.Task().add(lambda: vs.features.point(0, 0, 1), np.zeros(3)).step()
    with pytest.raises(ValueError, match="does not match desired feature `line`"):
        vs.Task().add(vs.features.point(0, 0, 1), vs.features.line(0, 0, 0, 0, 1)).step()
    with pytest.raises(ValueError, match="needs L at the desired feature"):
        vs.Task(interaction="desired").add(vs.features.point(0, 0, 1), np.zeros(2)).step()
    with pytest.raises(ValueError, match="selection names component 5"):
        vs.Task().add(vs.features.point(0, 0, 1), select=[5]).step()
    with pytest.raises(ValueError, match="the task is empty"):
        vs.Task().step()
    with pytest.raises(TypeError, match="must be a Feature or a callable"):
        vs.Task().add(42)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"feature `mine`: L: expected shape \(1, 6\), got \(2, 6\)"):
        vs.Feature("mine", [1.0], np.zeros((2, 6)))
