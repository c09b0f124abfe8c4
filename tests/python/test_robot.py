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
    with pytest.raises(ValueError, match="q: the chain has 6 movable joints, got 5"):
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
