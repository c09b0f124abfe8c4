"""Hybrid tasks (HybridTask, Secondary, JointLimits) and virtual links: API, agreement with the chapter's
formulas computed in numpy, error messages, pickling, and the sphere example of vs-core's tests/hybrid.rs."""

import pickle

import numpy as np
import pytest

import visual_servoing as vs

from conftest import project

R = 0.1


def sphere(centre):
    return vs.features.sphere(np.asarray(centre, dtype=float), R)


def test_sphere_projector_keeps_the_image():
    f = sphere([0, 0, 1])
    task = vs.HybridTask(0.5)
    v = task.step(f.error(f), f.L, vs.Secondary.velocity([0.1, 0, 0, 0, 0, 0]))
    assert v.shape == (6,) and task.rank == 3 and task.free_dofs == 3 and not task.w_is_interaction
    assert np.linalg.norm(f.L @ v) < 1e-12
    assert v[4] < 0  # turns round the sphere
    np.testing.assert_allclose(task.P, task.I_WpW)
    np.testing.assert_allclose(task.WpW + task.I_WpW, np.eye(6), atol=1e-14)
    assert task.projector == "classic" and task.gain.at_zero == 0.5 and task.lambda_ == 0.5


def test_task_function_matches_the_formulas():
    # e = W⁺e₁ + (I − W⁺W) e₂ [6.92], ∂ê/∂t [6.100], v = −λ e − ∂ê/∂t [6.97], as in tests/hybrid.rs.
    desired, current = sphere([0, 0, 0.6]), sphere([0.05, -0.03, 0.8])
    lam = 0.7
    e2 = np.array([0.2, 0.1, -0.1, 0.0, 0.3, 0.1])
    de2 = np.array([0.0, 0.1, 0.0, -0.2, 0.0, 0.1])
    de1 = np.array([0.01, -0.02, 0.001, 0.0, 0.002])
    task = vs.HybridTask(lam)
    e1 = current.error(desired)
    v = task.step(e1, current.L, vs.Secondary.task(e2, de2), de1_dt=de1)
    L = current.L
    Lp = np.linalg.pinv(L, rcond=1e-9)
    P = np.eye(6) - Lp @ L
    e = Lp @ e1 + P @ e2
    de = Lp @ de1 + P @ de2
    np.testing.assert_allclose(task.task_error, e, atol=1e-12)
    np.testing.assert_allclose(task.task_rate, de, atol=1e-12)
    np.testing.assert_allclose(v, -lam * e - de, atol=1e-12)
    np.testing.assert_allclose(task.I_WpW, P, atol=1e-12)
    np.testing.assert_allclose(task.w_pinv_e1, Lp @ e1, atol=1e-12)
    np.testing.assert_allclose(task.secondary(vs.Secondary.task(e2, de2)), -P @ (lam * e2 + de2), atol=1e-12)
    g = np.array([-1.0, 0.5, 0.3, 0.2, 0.1, -0.4])
    np.testing.assert_allclose(task.secondary(vs.Secondary.gradient(g, 0.3)), -lam * P @ (0.3 * g), atol=1e-12)
    np.testing.assert_allclose(task.secondary(vs.Secondary.none()), np.zeros(6))
    assert task.free_dofs == 3


def four_points(cMo, cdMo, P):
    cur, des = project(P, cMo), project(P, cdMo)
    L = np.vstack([vs.interaction.point(*p) for p in cur])
    e = (cur[:, :2] - des[:, :2]).ravel()
    return e, L


def test_large_projector(scenario):
    P, _, _ = scenario
    cdMo = vs.pose([0, 0, 0.5], [0, 0, 0])
    cMo = vs.pose([0.3, -0.2, 1.2], np.radians([20, -10, 60]))
    e, L = four_points(cMo, cdMo, P)
    sec = vs.Secondary.velocity([0.1, -0.05, 0.02, 0.3, -0.1, 0.2])
    classic = vs.HybridTask(0.5)
    v_c = classic.step(e, L, sec)
    assert classic.free_dofs == 0 and np.linalg.norm(classic.I_WpW) < 1e-9
    np.testing.assert_allclose(v_c, classic.primary_velocity, atol=1e-9)
    large = vs.HybridTask(0.5, "large")
    v_l = large.step(e, L, sec)
    assert large.projector == "large" and large.switch == 1.0 and large.error_norm > 0.7
    dv = v_l - large.primary_velocity
    assert np.linalg.norm(dv) > 1e-2
    assert abs(e @ L @ dv) < 1e-12 * np.linalg.norm(dv) * np.linalg.norm(L.T @ e)


def arm_jacobian(L):
    M = np.zeros((6, 7))
    M[:, :6] = np.eye(6)
    M[:, 6] = [0.5, 0.2, 0.0, 0.0, 0.0, 0.3]
    return L @ M


def test_joint_limit_avoidance_7_dof(scenario):
    P, _, _ = scenario
    cdMo = vs.pose([0, 0, 0.5], [0, 0, 0])
    e, L = four_points(cdMo, cdMo, P)
    J = arm_jacobian(L)
    ours = vs.JointLimits(-np.ones(7), np.ones(7))
    visp = vs.JointLimits(-np.ones(7), np.ones(7), return_gain=0.0)
    l1_min, l0_min, l0_max, l1_max = ours.thresholds(0)
    assert abs(l0_max - 0.8) < 1e-15 and abs(l1_max - 0.86) < 1e-12 and abs(l1_min + 0.86) < 1e-12
    task = vs.HybridTask(0.5, dof=7)
    q = np.zeros(7)
    q[0] = 0.95
    q_visp = q.copy()
    for _ in range(250):
        q1 = task.step(e, J)
        assert task.free_dofs == 1
        q2, zones, blocked = task.joint_limit_avoidance(ours, q)
        assert np.linalg.norm(J @ q2) < 1e-12 and not blocked[0]
        q = q + (q1 + q2) * 0.04
        q2v, _, _ = task.joint_limit_avoidance(visp, q_visp)
        q_visp = q_visp + (q1 + q2v) * 0.04
    assert q[0] < l1_max  # ours left the critical zone
    assert abs(q_visp[0] - 0.95) < 1e-12  # ViSP's scheme does nothing when q̇₁ = 0
    _, zones, _ = visp.velocity(q_visp, np.zeros(7), task.P)
    assert zones[0] == "critical" and zones[1] == "safe"
    # The primary task driving joint 0 towards its limit is reversed by λ_tune.
    qq, qd = np.zeros(7), np.zeros(7)
    qq[0], qd[0] = 0.9, 0.2
    q2, zones, _ = visp.velocity(qq, qd, task.P)
    assert abs((qd + q2)[0] + 0.7 * 0.2) < 1e-12 and zones[0] == "critical"
    # The cost of [MAR 96] and its gradient as a secondary task.
    g = ours.cost_gradient(qq)
    assert abs(g[0] - 0.05) < 1e-15 and np.all(g[1:] == 0) and abs(ours.cost(qq) - 0.0025) < 1e-15
    v = task.step(e, J, vs.Secondary.gradient(g, 5.0))
    assert np.linalg.norm(J @ v) < 1e-12 and v[0] < 0


def test_joint_limits_from_robot():
    lim = vs.JointLimits.from_robot(vs.Robot.panda_like())
    assert lim.dof == 7
    np.testing.assert_array_equal(lim.q_min, vs.Robot.panda_like().joint_limits[:, 0])


def test_errors():
    f = sphere([0, 0, 1])
    task = vs.HybridTask()
    with pytest.raises(vs.VisualServoingError, match="has not made a step"):
        task.rank
    with pytest.raises(vs.VisualServoingError, match=r"J: expected shape \(5, 6\)"):
        task.step(f.error(f), f.L[:4])
    with pytest.raises(vs.VisualServoingError, match=r"secondary velocity: expected 6 entries, got 5"):
        task.step(f.error(f), f.L, vs.Secondary.velocity(np.zeros(5)))
    with pytest.raises(vs.VisualServoingError, match="secondary cost weight"):
        task.step(f.error(f), f.L, vs.Secondary.gradient(np.zeros(6), -1.0))
    with pytest.raises(vs.NonFiniteError, match="secondary velocity"):
        task.step(f.error(f), f.L, vs.Secondary.velocity(np.full(6, np.inf)))
    with pytest.raises(TypeError, match="must be a visual_servoing.Secondary"):
        task.step(f.error(f), f.L, [0.1] * 6)
    with pytest.raises(vs.VisualServoingError, match="projector must be"):
        vs.HybridTask(0.5, "big")
    with pytest.raises(vs.VisualServoingError, match="large projector e1"):
        vs.HybridTask(0.5, "large", e0=0.5, e1=0.1)
    with pytest.raises(vs.VisualServoingError, match="hybrid task dof needs 17 entries but its capacity is 16"):
        vs.HybridTask(0.5, dof=17)
    with pytest.raises(vs.VisualServoingError, match="rank tolerance"):
        vs.HybridTask(0.5, rank_tolerance=-1)
    with pytest.raises(vs.VisualServoingError, match="hybrid task rows needs 65 entries but its capacity is 64"):
        vs.HybridTask().step(np.zeros(65), np.zeros((65, 6)))
    e = f.error(f)
    e[0] = np.nan
    with pytest.raises(vs.VisualServoingError, match="feature error"):
        task.step(e, f.L)
    with pytest.raises(vs.VisualServoingError, match="joint range"):
        vs.JointLimits(np.ones(6), np.ones(6))
    with pytest.raises(vs.VisualServoingError, match="ρ"):
        vs.JointLimits(-np.ones(6), np.ones(6), rho=0.6)
    with pytest.raises(vs.VisualServoingError, match="joint limits \\(joints\\) needs 17 entries"):
        vs.JointLimits(-np.ones(17), np.ones(17))
    with pytest.raises(vs.VisualServoingError, match=r"joint limits \(joints, as the task's dof\): expected 6 entries, got 7"):
        task.step(f.error(f), f.L)
        task.joint_limit_avoidance(vs.JointLimits(-np.ones(7), np.ones(7)), np.zeros(7))
    with pytest.raises(vs.VisualServoingError, match="expected shape \\(n, 6\\)"):
        vs.VirtualLink(np.zeros((3, 5)))


def test_virtual_links():
    link = vs.VirtualLink(sphere([0, 0, 1]).L)
    assert (link.class_, link.rank, link.name, link.translations, link.rotations) == (3, 3, "pivot ball", 0, 3)
    np.testing.assert_allclose(link.rotation_centre, [0, 0, 1], atol=1e-9)
    N = link.kernel
    assert N.shape == (6, 3)
    np.testing.assert_allclose(N.T @ N, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(sphere([0, 0, 1]).L @ N, 0, atol=1e-12)
    np.testing.assert_allclose(link.kernel_projector, N @ N.T, atol=1e-14)
    assert link.rotation_generators.shape == (6, 3) and len(link.screw_axes) == 3
    assert link.contains(N[:, 0]) and not link.contains([0, 0, 1, 0, 0, 0])
    # One point: class 4; four points: rigid.
    pt = vs.VirtualLink(vs.interaction.point(0.0, 0.0, 1.0))
    assert pt.class_ == 4 and pt.kernel.shape == (6, 4)
    L4 = np.vstack([vs.interaction.point(x, y, 1.0) for x, y in [(-0.1, -0.1), (0.1, -0.1), (0.1, 0.1), (-0.1, 0.1)]])
    rigid = vs.VirtualLink(L4)
    assert (rigid.class_, rigid.name, rigid.kernel.shape, rigid.rotation_centre) == (0, "rigid", (6, 0), None)
    assert vs.VirtualLink(np.zeros((2, 6))).name == "free"


def roundtrip(x):
    return pickle.loads(pickle.dumps(x))


def test_pickling():
    for s in (vs.Secondary.none(), vs.Secondary.velocity([1, 2, 3, 4, 5, 6]), vs.Secondary.gradient(np.ones(7), 2.0),
              vs.Secondary.task(np.ones(6), np.zeros(6))):
        s2 = roundtrip(s)
        assert s2.kind == s.kind and s2.weight == s.weight
        np.testing.assert_array_equal(s2.vector, s.vector)
        np.testing.assert_array_equal(s2.rate, s.rate)
    lim = roundtrip(vs.JointLimits(-np.ones(6), np.ones(6), rho=0.2, lambda_tune=0.5, return_gain=0.0))
    q = np.full(6, 0.75)
    assert lim.thresholds(0) == vs.JointLimits(-np.ones(6), np.ones(6), rho=0.2).thresholds(0)
    np.testing.assert_array_equal(lim.cost_gradient(q), vs.JointLimits(-np.ones(6), np.ones(6), rho=0.2).cost_gradient(q))
    link = roundtrip(vs.VirtualLink(sphere([0, 0, 1]).L))
    assert link.name == "pivot ball"
    # A task keeps its settings and its last step (so P and the secondary contribution come back).
    fresh = roundtrip(vs.HybridTask(vs.Gain(2.0, 0.2, 5.0), "large", e0=0.05, e1=0.5))
    assert fresh.projector == "large" and fresh.gain.at_zero == 2.0
    f, fd = sphere([0.05, -0.03, 0.8]), sphere([0, 0, 0.6])
    task = vs.HybridTask(0.7, "large", e0=0.0001, e1=0.5)
    sec = vs.Secondary.velocity([0.1, 0, 0, 0, 0, 0])
    task.step(f.error(fd), f.L, sec)
    t2 = roundtrip(task)
    np.testing.assert_array_equal(t2.P, task.P)
    np.testing.assert_array_equal(t2.task_error, task.task_error)
    np.testing.assert_array_equal(t2.secondary(sec), task.secondary(sec))
    assert t2.switch == task.switch > 0


def test_sphere_example_turns_round_the_sphere():
    # vs-core's tests/hybrid.rs `orbit`: 24 s, the image converges as without the secondary task, the camera
    # stays at 1 m from the centre and turns round it by more than 1.8 rad.
    still = vs.simulate_sphere_hybrid(secondary_velocity=np.zeros(6))
    run = vs.simulate_sphere_hybrid()
    assert len(run) == 600 and np.all(run.rank == 3)
    err, err_still = run.error_norm[-1], still.error_norm[-1]
    assert err < 5e-6 and abs(err / err_still - 1) < 0.1
    at = -(run.final_cMo[:3, :3].T @ run.final_cMo[:3, 3])
    at_still = -(still.final_cMo[:3, :3].T @ still.final_cMo[:3, 3])
    assert abs(np.linalg.norm(at) - 1.0) < 1e-5
    angle = np.arccos(at @ at_still / np.linalg.norm(at) / np.linalg.norm(at_still))
    assert angle > 1.8
    # The primary task's velocity is the same with and without the secondary task at the first step.
    np.testing.assert_allclose(run.primary[0], still.velocity[0], atol=1e-15)
    s = run.summary()
    assert s["law"] == "hybrid" and s["iterations_to_tol"] is not None
