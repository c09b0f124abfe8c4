"""Interaction matrices from Python agree with the closed forms of the chapter."""

import numpy as np
import pytest

import visual_servoing as vs


def test_point_6_16():
    x, y, Z = 0.1, -0.2, 0.5
    L = vs.interaction.point(x, y, Z)
    want = [[-1 / Z, 0, x / Z, x * y, -(1 + x * x), y], [0, -1 / Z, y / Z, 1 + y * y, -x * y, -x]]
    assert L.shape == (2, 6) and L.flags.c_contiguous
    np.testing.assert_allclose(L, want, atol=1e-15)


def test_point_behind_the_camera_raises():
    with pytest.raises(ValueError, match=r"depth Z must be finite and > 0, got -1"):
        vs.interaction.point(0.0, 0.0, -1.0)


def test_theta_u_kinds():
    tu = np.array([0.1, 0.2, -0.3])
    a = vs.interaction.theta_u(tu, "cdRc")
    b = vs.interaction.theta_u(tu, "cRcd")
    assert a.shape == b.shape == (3, 6)
    np.testing.assert_allclose(a[:, :3], 0)
    np.testing.assert_allclose(a[:, 3:] @ tu, tu, atol=1e-15)  # θu is an eigenvector of L_ω
    np.testing.assert_allclose(b[:, 3:] @ tu, -tu, atol=1e-15)
    with pytest.raises(ValueError, match="kind must be"):
        vs.interaction.theta_u(tu, "nope")


def test_point_3d_6_51():
    X = np.array([0.1, 0.2, 1.0])
    L = vs.interaction.point_3d(X)
    np.testing.assert_allclose(L[:, :3], -np.eye(3))
    np.testing.assert_allclose(L[:, 3:], vs.skew(X))
