"""θu, rotations, poses, twist transforms and the SE(3) exponential from Python."""

import numpy as np
import pytest

import visual_servoing as vs


def test_version_matches_the_crate():
    import tomllib
    from pathlib import Path

    cargo = tomllib.loads((Path(__file__).parents[2] / "Cargo.toml").read_text())
    assert vs.__version__ == cargo["workspace"]["package"]["version"]


def test_theta_u_round_trip_any_dtype_and_layout():
    tu = np.array([0.3, -1.2, 2.0])
    R = vs.rotation(tu)
    assert R.shape == (3, 3) and R.dtype == np.float64
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-15)
    np.testing.assert_allclose(vs.theta_u(R), tu, atol=1e-14)
    np.testing.assert_allclose(vs.theta_u(np.asfortranarray(R)), tu, atol=1e-14)
    np.testing.assert_allclose(vs.theta_u(R.astype(np.float32)), tu, atol=1e-5)
    np.testing.assert_allclose(vs.theta_u(R.tolist()), tu, atol=1e-14)


def test_pose_and_twist_transform():
    T = vs.pose([0.1, 0.2, 0.3], [0.0, 0.0, np.pi / 2])
    assert T.shape == (4, 4)
    np.testing.assert_allclose(T[:3, 3], [0.1, 0.2, 0.3])
    V = vs.twist_transform(T)
    R, t = T[:3, :3], T[:3, 3]
    np.testing.assert_allclose(V[:3, :3], R)
    np.testing.assert_allclose(V[:3, 3:], vs.skew(t) @ R)
    np.testing.assert_allclose(V[3:, :3], 0)


def test_exp_and_log():
    v = np.array([0.1, -0.2, 0.3, 0.4, 0.5, -0.6])
    M = vs.exp_se3(v, 0.5)
    np.testing.assert_allclose(vs.log_se3(M, 0.5), v, atol=1e-14)
    np.testing.assert_allclose(vs.exp_se3(np.zeros(6), 1.0), np.eye(4))


def test_errors_are_value_errors_with_the_core_message():
    with pytest.raises(ValueError, match="not a rotation matrix"):
        vs.theta_u(np.diag([1.0, 1.0, -1.0]))
    with pytest.raises(vs.VisualServoingError, match=r"expected shape \(3, 3\)"):
        vs.theta_u(np.eye(4))
    bad = np.eye(4)
    bad[3, 0] = 0.5
    with pytest.raises(ValueError, match=r"last row must be \[0, 0, 0, 1\]"):
        vs.twist_transform(bad)
    with pytest.raises(ValueError, match="must be finite"):
        vs.exp_se3([np.nan, 0, 0, 0, 0, 0], 1.0)


def test_huge_or_non_finite_rotations_and_twists_are_errors_not_nan():
    for tu in ([1e300, 0, 0], [0, 2e15, 0]):
        with pytest.raises(vs.VisualServoingError, match="‖θu‖ is out of range: must be ≤ 1e15 rad"):
            vs.rotation(tu)
        with pytest.raises(vs.VisualServoingError, match="‖θu‖ is out of range"):
            vs.pose([0, 0, 0], tu)
    with pytest.raises(vs.NonFiniteError, match="θu must be finite"):
        vs.rotation([np.nan, 0, 0])
    with pytest.raises(vs.NonFiniteError, match=r"twist v \(ω dt overflows\) must be finite"):
        vs.exp_se3([1e308, 0, 0, 0, 0, 1e308], 10.0)
    with pytest.raises(vs.VisualServoingError, match="dt is out of range: must be finite and > 0"):
        vs.log_se3(np.eye(4), -1.0)
    R = vs.rotation([0, 0, 1e14])  # large but finite: still a rotation
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
