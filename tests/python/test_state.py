"""Servo and HybridTask as (configuration, state): pickles continue bit for bit, tampered states are refused,
continuous sequencing (``mu``, ``t=``), the feed-forward law (``de_dt=``) and hybrid tasks of any dof."""

import json
import pickle

import numpy as np
import pytest

import visual_servoing as vs

from conftest import project


def roundtrip(x):
    return pickle.loads(pickle.dumps(x))


def run(servo, P, cMo, cdMo, steps, t0=0, sequenced=False, dt=0.04):
    """Steps `servo` on scenario A from cMo; returns the velocities and the last pose."""
    des = project(P, cdMo)
    vs_ = []
    for k in range(steps):
        kw = {"t": (t0 + k) * dt} if sequenced else {}
        v = servo.step_points(project(P, cMo), des, **kw)
        vs_.append(v)
        cMo = np.linalg.inv(vs.exp_se3(v, dt)) @ cMo
    return np.array(vs_), cMo


@pytest.mark.parametrize(
    "make, sequenced",
    [
        (lambda: vs.Servo(0.5, "desired"), False),
        (lambda: vs.Servo(vs.Gain.visp_default(), "mean"), False),
        (lambda: vs.Servo(0.5, "desired", mu=2.0), True),
        (lambda: vs.Servo(0.5, "current", "dls", 0.05, diagnostics="full"), False),
    ],
)
def test_pickled_servo_continues_bit_identically(scenario, make, sequenced):
    P, cMo, cdMo = scenario
    a = make()
    _, cMo = run(a, P, cMo, cdMo, 10, sequenced=sequenced)
    b = roundtrip(a)
    assert b.diagnostics.iteration == 10 and repr(b) == repr(a)
    va, _ = run(a, P, cMo, cdMo, 40, t0=10, sequenced=sequenced)
    vb, _ = run(b, P, cMo, cdMo, 40, t0=10, sequenced=sequenced)
    np.testing.assert_array_equal(va, vb)
    assert a.diagnostics.as_dict() == b.diagnostics.as_dict()
    # A fresh servo does not continue the same way (the state matters): desired L̂ / e1(0) differ.
    if sequenced:
        c = make()
        vc, _ = run(c, P, cMo, cdMo, 1, t0=10, sequenced=True)
        assert np.abs(vc[0] - va[0]).max() > 1e-6


def test_pickled_hybrid_task_continues_bit_identically():
    rng = np.random.default_rng(3)
    J, e = rng.normal(size=(4, 10)), rng.normal(size=4)
    sec = vs.Secondary.velocity(rng.normal(size=10))
    task = vs.HybridTask(0.5, "large", dof=10)
    task.step(e, J, sec)
    back = roundtrip(task)
    assert back.dof == 10 and back.projector == "large" and back.rank == task.rank
    np.testing.assert_array_equal(back.P, task.P)
    np.testing.assert_array_equal(back.secondary(sec), task.secondary(sec))
    np.testing.assert_array_equal(back.step(e, J, sec), task.step(e, J, sec))


def test_tampered_state_raises():
    P = np.eye(6)
    servo = vs.Servo(0.5, "desired")
    servo.step(np.ones(6), np.zeros(6), P, P)
    config, state = servo.to_parts()
    s = json.loads(state)
    (cap,) = s.keys()
    s[cap]["interaction_rows"] = 9
    with pytest.raises(vs.VisualServoingError, match="ServoState.interaction_rows needs 9 entries but its capacity is 8"):
        vs.Servo.from_parts(config, json.dumps(s))
    s = json.loads(state)
    s[cap]["diagnostics"]["rows"] = 64
    with pytest.raises(vs.VisualServoingError, match="ServoState.diagnostics.rows needs 64 entries but its capacity is 8"):
        vs.Servo.from_parts(config, json.dumps(s))
    s = json.loads(state)
    s[cap]["e1"][0] = "nan"  # JSON has no NaN: refused when read
    with pytest.raises(vs.VisualServoingError, match="expected f64"):
        vs.Servo.from_parts(config, json.dumps(s))
    c = json.loads(config)
    c["mu"] = -1.0
    with pytest.raises(vs.VisualServoingError, match="sequencing μ"):
        vs.Servo.from_parts(json.dumps(c), state)
    task = vs.HybridTask(dof=7)
    task.step(np.ones(2), np.ones((2, 7)))
    config, state = task.to_parts()
    s = json.loads(state)
    s["switch"] = 3.0
    with pytest.raises(vs.VisualServoingError, match="HybridState.switch is out of range"):
        vs.HybridTask.from_parts(config, json.dumps(s))
    s = json.loads(state)
    s["rank"] = 5
    with pytest.raises(vs.VisualServoingError, match="HybridState.rank"):
        vs.HybridTask.from_parts(config, json.dumps(s))


def test_mu_changes_the_velocity_as_visp_says(scenario):
    P, cMo, cdMo = scenario
    cur0, des = project(P, cMo), project(P, cdMo)
    moved = np.linalg.inv(vs.exp_se3(np.array([0.01, 0, 0.02, 0, 0.05, 0]), 1.0)) @ cMo
    cur1 = project(P, moved)
    outs = {}
    for mu in (4.0, 1.0):
        servo = vs.Servo(0.5, "current", mu=mu)
        assert servo.mu == mu
        v0 = servo.step_points(cur0, des, t=0.0)
        np.testing.assert_array_equal(v0, np.zeros(6))  # a sequenced task starts at rest
        e1_0 = servo.e1
        t = 0.3
        v = servo.step_points(cur1, des, t=t)
        want = -0.5 * servo.e1 + 0.5 * e1_0 * np.exp(-mu * t)
        np.testing.assert_allclose(v, want, rtol=0, atol=1e-15)
        # with ė(0): v = −λ e1 + (ė(0) + λ e1(0)) exp(−μ t)
        e_dot_0 = np.array([0.1, -0.2, 0.0, 0.05, 0.0, 0.01])
        v2 = servo.step_points(cur1, des, t=t, e_dot_0=e_dot_0)
        np.testing.assert_allclose(v2, want + e_dot_0 * np.exp(-mu * t), rtol=0, atol=1e-15)
        outs[mu] = v
        servo.reset_sequencing()  # e1(0) is taken again, now at cur1
        v3 = servo.step_points(cur1, des, t=t)
        np.testing.assert_allclose(v3, -0.5 * servo.e1 * (1 - np.exp(-mu * t)), rtol=0, atol=1e-15)
    assert np.abs(outs[4.0] - outs[1.0]).max() > 1e-4


def test_feed_forward(scenario):
    P, cMo, cdMo = scenario
    cur, des = project(P, cMo), project(P, cdMo)
    de_dt = np.array([0.01, 0.02, -0.03, 0.001, 0.0, 0.004])
    plain = vs.Servo(0.5).step_points(cur, des)
    # C L̂ = I for the pseudo-inverse: v = −λ e1 − ∂ê/∂t [6.64]
    np.testing.assert_array_equal(vs.Servo(0.5).step_points(cur, des, de_dt=de_dt), plain - de_dt)
    s, ss = cur[:, :2].ravel(), des[:, :2].ravel()
    L = np.vstack([vs.interaction.point(*p) for p in cur])
    np.testing.assert_allclose(vs.Servo(0.5).step(s, ss, L, de_dt=de_dt), plain - de_dt, atol=1e-15)
    with pytest.raises(vs.VisualServoingError, match="two different laws"):
        vs.Servo().step(s, ss, L, de_dt=de_dt, t=0.1)
    with pytest.raises(vs.VisualServoingError, match="feed-forward ∂e/∂t must be finite"):
        vs.Servo().step(s, ss, L, de_dt=np.full(6, np.nan))


def test_ten_dof_hybrid_task():
    rng = np.random.default_rng(7)
    J, e = rng.normal(size=(3, 10)), rng.normal(size=3)
    task = vs.HybridTask(0.5, dof=10)
    v1 = task.step(e, J)
    np.testing.assert_allclose(v1, -0.5 * np.linalg.pinv(J) @ e, atol=1e-14)
    assert (task.dof, task.rank, task.free_dofs) == (10, 3, 7)
    v2 = rng.normal(size=10)
    v = task.step(e, J, vs.Secondary.velocity(v2))
    np.testing.assert_allclose(J @ (v - v1), np.zeros(3), atol=1e-13)  # the primary task is not disturbed
    np.testing.assert_allclose(task.I_WpW, np.eye(10) - np.linalg.pinv(J) @ J, atol=1e-13)
    limits = vs.JointLimits(-np.ones(10), np.ones(10))
    q = np.zeros(10)
    q[2] = 0.97
    qdot2, zones, blocked = task.joint_limit_avoidance(limits, q)
    assert zones[2] == "critical" and zones[0] == "safe" and len(blocked) == 10 and qdot2[2] < 0


@pytest.mark.parametrize("kind", ["cdtc", "cto"])
def test_pbvs_steps_as_simulate_points(scenario, kind):
    P, cMo, cdMo = scenario
    r = vs.simulate_points(P, cMo, cdMo, law=f"pbvs_{kind}", iterations=3)
    law = vs.PBVS(kind, 0.5)
    v = law.step(cMo, cdMo)
    np.testing.assert_allclose(v, r.velocity[0], rtol=0, atol=1e-15)
    np.testing.assert_array_equal(v, -0.5 * law.e1)
    assert (law.kind, law.rotation, law.lambda_) == (kind, "cdRc", 0.5)
    back = roundtrip(law)
    assert back.kind == kind
    np.testing.assert_array_equal(back.e1, law.e1)
    cMo1 = np.linalg.inv(vs.exp_se3(v, 0.04)) @ cMo
    np.testing.assert_array_equal(back.step(cMo1, cdMo), law.step(cMo1, cdMo))


@pytest.mark.parametrize("cls, name", [(vs.TwoHalfD, "2.5d"), (vs.TwoHalfDSecond, "2.5d_second")])
def test_two_half_d_steps_as_simulate_points(scenario, cls, name):
    P, cMo, cdMo = scenario
    r = vs.simulate_points(P, cMo, cdMo, law=name, iterations=3)
    law = cls(0.5)
    v = law.step(cMo, cdMo)
    np.testing.assert_allclose(v, r.velocity[0], rtol=0, atol=1e-12)
    t = cMo[:3, 3]
    np.testing.assert_array_equal(law.step(cMo, cdMo, origin=[t[0] / t[2], t[1] / t[2], t[2]]), v)
    back = roundtrip(law)
    np.testing.assert_array_equal(back.error, law.error)
    config, state = law.to_parts()
    s = json.loads(state)
    s["lambda"] = -1.0
    with pytest.raises(vs.VisualServoingError, match="ClosedFormState.lambda"):
        cls.from_parts(config, json.dumps(s))


def test_pbvs_errors():
    with pytest.raises(vs.VisualServoingError, match="position-based kind must be one of"):
        vs.PBVS("ctc")
    with pytest.raises(vs.VisualServoingError, match="rotation kind must be one of"):
        vs.PBVS("cto", rotation="RR")
