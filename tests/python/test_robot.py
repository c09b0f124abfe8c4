"""Robot: URDF chains from Python — fixed names, Jacobians against finite differences of fkine, errors."""

import numpy as np
import pytest

import visual_servoing as vs

Q_UR = np.array([0.0, -1.2, 1.4, -1.7, -1.57, 0.3])


@pytest.fixture
def urdf_path(tmp_path):
    p = tmp_path / "ur5e_like.urdf"
    p.write_text(vs.Robot.ur5e_like().urdf)
    return p


def test_from_urdf_fixed_names(urdf_path):
    r = vs.Robot.from_urdf(str(urdf_path), "base_link", "tool0")
    assert r.dof == 6 and len(r.joint_names) == 6
    T = r.fkine(Q_UR)
    assert T.shape == (4, 4)
    np.testing.assert_allclose(T[3], [0, 0, 0, 1])
    for frame in ("base", "tip"):
        J = r.jacobian(Q_UR, frame)
        assert J.shape == (6, 6) and J.flags.c_contiguous
    assert vs.Robot.from_urdf(urdf_path, "base_link", "tool0").dof == 6  # a Path works too


def _twist_fd(robot, q, k, h=1e-7):
    """The tip's twist per unit q̇_k, in base axes at the tip origin, by a finite difference of fkine."""
    dq = np.zeros_like(q)
    dq[k] = h
    T0, T1 = robot.fkine(q), robot.fkine(q + dq)
    v = (T1[:3, 3] - T0[:3, 3]) / h
    dR = (T1[:3, :3] - T0[:3, :3]) @ T0[:3, :3].T / h
    w = np.array([dR[2, 1], dR[0, 2], dR[1, 0]])
    return np.concatenate([v, w])


@pytest.mark.parametrize("robot,q", [(vs.Robot.ur5e_like(), Q_UR), (vs.Robot.panda_like(), np.array([0.1, -0.4, 0.2, -2.0, 0.1, 1.6, 0.7]))])
def test_jacobians_match_finite_differences(robot, q):
    J0 = robot.jacobian(q, "base")
    Jt = robot.jacobian(q, "tip")
    R = robot.fkine(q)[:3, :3]
    for k in range(robot.dof):
        np.testing.assert_allclose(J0[:, k], _twist_fd(robot, q, k), atol=1e-6)
    np.testing.assert_allclose(J0[:3], R @ Jt[:3], atol=1e-12)  # linear first, then angular
    np.testing.assert_allclose(J0[3:], R @ Jt[3:], atol=1e-12)


def test_camera_mount_and_camera_jacobian():
    r = vs.Robot.ur5e_like()
    eMc = vs.pose([0.0, 0.05, 0.1], [0.0, 0.0, np.pi / 2])
    r.set_camera(eMc=eMc)
    assert r.camera[0] == "eye_in_hand"
    np.testing.assert_allclose(r.camera_pose(Q_UR), r.fkine(Q_UR) @ eMc, atol=1e-15)
    Jc = r.camera_jacobian(Q_UR)
    cVe = vs.twist_transform(np.linalg.inv(eMc))
    np.testing.assert_allclose(Jc, cVe @ r.jacobian(Q_UR, "tip"), atol=1e-12)
    with pytest.raises(ValueError, match="not both"):
        r.set_camera(eMc=eMc, fMc=eMc)
    r.set_camera()
    with pytest.raises(ValueError, match="no camera is mounted"):
        r.camera_pose(Q_UR)


def test_limits_and_integration():
    r = vs.Robot.ur5e_like()
    lim = r.joint_limits
    assert lim.shape == (6, 2) and np.all(lim[:, 0] < lim[:, 1])
    assert r.within_limits(Q_UR)
    q, s = r.integrate(Q_UR, np.full(6, 1e3), 0.01)
    assert 0 < s < 1 and r.within_limits(q)
    np.testing.assert_allclose(r.clamp(lim[:, 1] + 1), lim[:, 1])


def test_robot_errors(tmp_path):
    r = vs.Robot.ur5e_like()
    with pytest.raises(ValueError, match="q: the chain has 6 degrees of freedom, got 5"):
        r.fkine(np.zeros(5))
    with pytest.raises(ValueError, match="must be finite|NaN|not finite"):
        r.jacobian([0, 0, np.nan, 0, 0, 0])
    with pytest.raises(ValueError, match='Jacobian frame must be one of "base", "tip", "spatial"'):
        r.jacobian(Q_UR, "world")
    with pytest.raises(ValueError, match="tip"):
        vs.Robot.from_urdf_string(r.urdf, "base_link", "no_such_link")
    with pytest.raises(ValueError, match="missing.urdf"):
        vs.Robot.from_urdf(str(tmp_path / "missing.urdf"), "base_link", "tool0")
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'/>")
    with pytest.raises(ValueError):
        vs.Robot.from_urdf(str(bad), "a", "a")


CHAIN = """<robot name="r">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="tip"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.3"/>
    <axis xyz="0 0 1"/>{limit}</joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0.2 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="1"/>{mimic}</joint>
  <joint name="t" type="fixed"><parent link="l2"/><child link="tip"/><origin xyz="0 0 0.1"/></joint>
</robot>"""
LIMIT = '<limit lower="-2" upper="2" velocity="1"/>'


def test_bad_urdf_is_a_urdf_error_not_a_crash():
    with pytest.raises(vs.UrdfError, match=r"revolute joint `j1` has no <limit> \(required by the URDF spec"):
        vs.Robot(CHAIN.format(limit="", mimic=""), "base", "tip")
    deep = CHAIN.format(limit=LIMIT, mimic="").replace("</robot>", "<a>" * 20000 + "</a>" * 20000 + "</robot>")
    with pytest.raises(vs.UrdfError, match="elements nest 65 levels deep; the limit is 64"):
        vs.Robot(deep, "base", "tip")
    laughs = '<?xml version="1.0"?><!DOCTYPE r [<!ENTITY a "aaaa"><!ENTITY b "&a;&a;&a;&a;">]>' + CHAIN.format(
        limit=LIMIT, mimic="").replace('name="r"', 'name="&b;"')
    with pytest.raises(vs.UrdfError, match="ENTITY"):
        vs.Robot(laughs, "base", "tip")


def test_mimic_joints_follow_their_driver():
    r = vs.Robot(CHAIN.format(limit=LIMIT, mimic='<mimic joint="j1" multiplier="-0.5" offset="0.2"/>'), "base", "tip")
    assert r.dof == 1 and r.joint_names == ["j1"]
    assert r.mimic_joints == [("j2", "j1", -0.5, 0.2)]
    free = vs.Robot(CHAIN.format(limit=LIMIT, mimic=""), "base", "tip")
    q = np.array([0.7])
    np.testing.assert_allclose(r.fkine(q), free.fkine([0.7, -0.5 * 0.7 + 0.2]), atol=1e-15)
    J = free.jacobian([0.7, -0.15])
    np.testing.assert_allclose(r.jacobian(q), J[:, :1] - 0.5 * J[:, 1:], atol=1e-15)
    np.testing.assert_allclose(r.jacobian(q)[:, 0], _twist_fd(r, q, 0), atol=1e-6)


def test_a_chain_without_degrees_of_freedom():
    # Only fixed joints: a constant pose, (6, 0) Jacobians; the robot loop refuses it with a typed error.
    r = vs.Robot(CHAIN.format(limit=LIMIT, mimic=""), "l2", "tip")
    assert r.dof == 0
    np.testing.assert_allclose(r.fkine([])[:3, 3], [0, 0, 0.1])
    assert r.jacobian([]).shape == (6, 0) and r.jacobian(np.zeros(0), "tip").shape == (6, 0)
    r.set_camera(eMc=np.eye(4))
    assert r.camera_jacobian([]).shape == (6, 0)
    with pytest.raises(vs.ShapeError, match="q: the chain has 0 degrees of freedom, got 1"):
        r.jacobian([0.0])
    with pytest.raises(vs.VisualServoingError, match="robot joints"):
        vs.simulate_robot(r, vs.scenario.square(), [], [], fMo=vs.pose([0, 0, 1.0], [0, 0, 0]))


def test_integration_overflow_is_an_error():
    # A continuous joint has no position limit to clamp an overflowing step to.
    r = vs.Robot(CHAIN.format(limit="", mimic="").replace('"revolute"', '"continuous"', 1), "base", "tip")
    with pytest.raises(vs.NonFiniteError, match=r"q \+ s·qdot·dt\[0\] must be finite, got inf"):
        r.integrate([0.0, 0.0], [1e308, 0.0], 1e300)
    q, s = r.integrate([0.0, 0.0], [1.0, 1.0], 0.5)
    np.testing.assert_allclose(q, [0.5, 0.5])
    assert s == 1.0


Q_PANDA = np.array([0.1, -0.4, 0.2, -2.0, 0.1, 1.7, 0.6])


def _camera_panda():
    r = vs.Robot.panda_like()
    r.set_camera(eMc=vs.pose([0.0, 0.05, 0.1], [0.0, 0.0, np.pi / 2]))
    return r


@pytest.mark.parametrize("frame", ["base", "tip", "spatial"])
def test_jacobian_into_out_is_the_same_jacobian_in_the_same_array(frame):
    r = vs.Robot.panda_like()
    out = np.full((6, 7), np.nan)  # every entry must be written
    for got in (r.jacobian(Q_PANDA, frame, out=out), r.jacobian(Q_PANDA, frame, out)):
        assert got is out
        np.testing.assert_array_equal(out, r.jacobian(Q_PANDA, frame))
    out[:] = np.nan
    np.testing.assert_array_equal(r.jacobian(Q_PANDA, out=out), r.jacobian(Q_PANDA, "base"))


def test_camera_jacobian_into_out():
    r = _camera_panda()
    out = np.full((6, 7), np.nan)
    assert r.camera_jacobian(Q_PANDA, out=out) is out
    np.testing.assert_array_equal(out, r.camera_jacobian(Q_PANDA))
    out[:] = np.nan
    assert r.camera_jacobian(Q_PANDA, out) is out
    np.testing.assert_array_equal(out, r.camera_jacobian(Q_PANDA))


def test_out_of_a_mimic_chain_is_overwritten_not_added_to():
    r = vs.Robot(CHAIN.format(limit=LIMIT, mimic='<mimic joint="j1" multiplier="-0.5" offset="0.2"/>'), "base", "tip")
    out = np.full((6, 1), 3.0)
    np.testing.assert_array_equal(r.jacobian([0.7], "tip", out=out), r.jacobian([0.7], "tip"))
    zero = vs.Robot(CHAIN.format(limit=LIMIT, mimic=""), "l2", "tip")
    empty = np.zeros((6, 0))
    assert zero.jacobian([], out=empty) is empty


def _readonly(shape):
    a = np.zeros(shape)
    a.flags.writeable = False
    return a


@pytest.mark.parametrize("bad,message", [
    (np.zeros((6, 7), np.float32), r"out: expected a float64 array of shape \(6, 7\), got an array of shape \(6, 7\) and dtype float32"),
    (np.zeros((6, 7), np.int64), r"out: expected a float64 array of shape \(6, 7\), got .*dtype int64"),
    (np.zeros((6, 7), complex), r"out: expected a float64 array of shape \(6, 7\), got .*dtype complex128"),
    ([[0.0] * 7] * 6, r"out: expected a float64 array of shape \(6, 7\), got a list"),
    (np.zeros(42), r"out: expected a float64 array of shape \(6, 7\), got an array of shape \(42,\)"),
    (np.zeros((6, 6)), r"out: expected shape \(6, 7\), got \(6, 6\)"),
    (np.zeros((7, 6)), r"out: expected shape \(6, 7\), got \(7, 6\)"),
    (np.zeros((7, 6)).T, r"out: expected a C-contiguous array"),
    (np.zeros((6, 14))[:, ::2], r"out: expected a C-contiguous array"),
    (_readonly((6, 7)), r"out: expected a writeable array, got a read-only one"),
])
def test_a_bad_out_is_a_shape_error_naming_out(bad, message):
    r, c = vs.Robot.panda_like(), _camera_panda()
    before = np.array(bad, dtype=complex, copy=True)
    for call in (lambda: r.jacobian(Q_PANDA, "tip", out=bad), lambda: r.jacobian(Q_PANDA, "tip", bad),
                 lambda: c.camera_jacobian(Q_PANDA, out=bad)):
        with pytest.raises(vs.ShapeError, match=message):
            call()
    np.testing.assert_array_equal(np.asarray(bad), before)  # nothing written


def test_a_bad_q_with_out_raises_what_it_raises_without():
    r = vs.Robot.panda_like()
    out = np.full((6, 7), 5.0)
    for q, error, message in [(np.zeros(6), vs.ShapeError, "q: the chain has 7 degrees of freedom, got 6"),
                              (np.zeros(17), vs.ShapeError, "q: the chain has 7 degrees of freedom, got 17"),
                              (np.zeros(7, complex), vs.ShapeError, "q: expected an array of real numbers, got dtype complex128"),
                              ([0, 0, np.nan, 0, 0, 0, 0], vs.NonFiniteError, "q"),
                              ("abc", vs.ShapeError, "q: expected a 1-D array of numbers")]:
        for kw in ({}, {"out": out}):
            with pytest.raises(error, match=message):
                r.jacobian(q, "tip", **kw)
    np.testing.assert_array_equal(out, 5.0)


@pytest.mark.parametrize("q", [
    list(Q_PANDA), tuple(Q_PANDA), Q_PANDA.astype(np.float32), np.round(Q_PANDA * 10).astype(np.int64),
    np.repeat(Q_PANDA, 2)[::2], Q_PANDA.astype(">f8"), Q_PANDA[np.newaxis, :][0], np.asfortranarray(Q_PANDA),
])
def test_q_of_any_layout_and_dtype_gives_the_jacobian_of_its_float64_values(q):
    r, c = vs.Robot.panda_like(), _camera_panda()
    q64 = np.array(q, dtype=np.float64)
    assert q64.flags.c_contiguous and q64.dtype == np.float64
    for frame in ("base", "tip"):
        np.testing.assert_array_equal(r.jacobian(q, frame), r.jacobian(q64, frame))
        np.testing.assert_array_equal(r.jacobian(q, frame, out=np.zeros((6, 7))), r.jacobian(q64, frame))
    np.testing.assert_array_equal(c.camera_jacobian(q), c.camera_jacobian(q64))


def test_q_that_is_a_row_of_out_is_read_before_out_is_written():
    r = vs.Robot.panda_like()
    out = np.zeros((6, 7))
    out[0] = Q_PANDA
    want = r.jacobian(Q_PANDA, "tip")
    np.testing.assert_array_equal(r.jacobian(out[0], "tip", out=out), want)


def test_frame_names_built_at_run_time_and_bad_frames():
    r = vs.Robot.panda_like()
    name = "".join(["t", "i", "p"])  # not the interned literal
    np.testing.assert_array_equal(r.jacobian(Q_PANDA, name), r.jacobian(Q_PANDA, "tip"))
    np.testing.assert_array_equal(r.jacobian(Q_PANDA, frame="spatial"), r.jacobian(Q_PANDA, "spatial"))
    with pytest.raises(vs.VisualServoingError, match='Jacobian frame must be one of "base", "tip", "spatial"'):
        r.jacobian(Q_PANDA, "TIP")
    with pytest.raises(TypeError):
        r.jacobian(Q_PANDA, 1)
