"""Objects pickle (so Ray or Dask can ship them to workers) and come back equal in behaviour."""

import pickle

import numpy as np

import visual_servoing as vs

from conftest import project


def roundtrip(x):
    return pickle.loads(pickle.dumps(x))


def test_moments_and_features():
    m = vs.moments.polygon([[0.1, 0.0], [0.3, 0.02], [0.25, 0.15]])
    m2 = roundtrip(m)
    assert m2.kind == "polygon" and m2.area == m.area and m2.mu(2, 1) == m.mu(2, 1)
    p = roundtrip(vs.moments.points([[0, 0], [1, 0], [0, 1]]))
    assert p.kind == "points"
    f = vs.features.line(0.1, 0.3, 0, 0, 2)
    g = roundtrip(f)
    assert g.name == "line" and g.angles == [1]
    np.testing.assert_array_equal(g.L, f.L)


def test_robot_keeps_its_urdf_links_and_camera():
    r = vs.Robot.panda_like()
    eMc = vs.pose([0, 0, 0.1], [0, 0, 0.3])
    r.set_camera(eMc=eMc)
    r2 = roundtrip(r)
    q = np.array([0.1, -0.4, 0.2, -2.0, 0.1, 1.6, 0.7])
    assert r2.tip_link == "panda_hand" and r2.dof == 7
    np.testing.assert_array_equal(r2.jacobian(q), r.jacobian(q))
    np.testing.assert_array_equal(r2.camera_pose(q), r.camera_pose(q))


def test_servo_gain_camera(scenario):
    P, cMo, cdMo = scenario
    s = vs.Servo(vs.Gain.adaptive(2.0, 0.2, 5.0, input="error"), "mean", "dls", 0.01, rank_tolerance=1e-5)
    s2 = roundtrip(s)
    assert (s2.interaction, s2.inversion, s2.damping) == ("mean", "dls", 0.01)
    assert s2.gain.input == "error" and s2.gain.at_zero == 2.0
    cur, des = project(P, cMo), project(P, cdMo)
    np.testing.assert_array_equal(s.step_points(cur, des), s2.step_points(cur, des))
    u = vs.Servo(0.5, "user")
    u.set_interaction(np.eye(6))
    np.testing.assert_array_equal(roundtrip(u).step(np.ones(6), np.zeros(6), np.eye(6)), -0.5 * np.ones(6))
    c = roundtrip(vs.Camera(700, 710, 300, 250, 600, 500, 0.01, -0.01))
    assert c.intrinsics == (700, 710, 300, 250) and (c.width, c.height) == (600, 500) and c.distortion == (0.01, -0.01)


def test_result(scenario):
    P, cMo, cdMo = scenario
    r = vs.simulate_points(P, cMo, cdMo, "2.5d", iterations=30)
    r2 = roundtrip(r)
    np.testing.assert_array_equal(r2.velocity, r.velocity)
    np.testing.assert_array_equal(r2.cMo, r.cMo)
    assert r2.status == r.status and r2.summary() == r.summary()
