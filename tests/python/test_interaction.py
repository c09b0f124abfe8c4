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


def test_line_6_31():
    rho, theta, A, B, C = 0.1, 0.4, 0.2, -0.3, 1.5
    L = vs.interaction.line(rho, theta, A, B, C)
    c, s = np.cos(theta), np.sin(theta)
    lr = -A * rho * c - B * rho * s - C
    lt = -A * s + B * c
    want = [
        [lr * c, lr * s, -lr * rho, (1 + rho**2) * s, -(1 + rho**2) * c, 0],
        [lt * c, lt * s, -lt * rho, -rho * c, -rho * s, -1],
    ]
    np.testing.assert_allclose(L, want, atol=1e-15)


def _fd_point(X, v, h=1e-7):
    """ṡ of the image of a fixed 3-D point X (camera frame) under the camera twist v, by finite differences."""
    M = np.linalg.inv(vs.exp_se3(v, h))  # X in the moved camera frame
    Xn = M[:3, :3] @ X + M[:3, 3]
    return (Xn[:2] / Xn[2] - X[:2] / X[2]) / h


def test_point_matrix_matches_a_finite_difference_of_the_projection():
    rng = np.random.default_rng(1)
    for _ in range(20):
        X = rng.uniform([-0.3, -0.3, 0.4], [0.3, 0.3, 2.0])
        v = rng.normal(size=6)
        L = vs.interaction.point(X[0] / X[2], X[1] / X[2], X[2])
        np.testing.assert_allclose(L @ v, _fd_point(X, v), atol=2e-6)


def test_line_from_planes_matches_a_finite_difference():
    # The line X = 0.2 on the plane Z = 1 (camera frame), seen under a random twist.
    p1, p2 = np.array([1.0, 0.0, 0.0, -0.2]), np.array([0.1, 0.2, 1.0, -1.0])
    f = vs.features.line_from_planes(p1, p2)
    v = np.array([0.1, -0.2, 0.3, 0.2, -0.1, 0.3])
    h = 1e-7
    M = np.linalg.inv(vs.exp_se3(v, h))  # camera-frame coordinates after the motion: X' = M X
    Minv = np.linalg.inv(M)

    def moved(p):  # a plane nᵀX + d = 0 in the moved frame: (n, d)ᵀ M⁻¹
        return p @ Minv

    g = vs.features.line_from_planes(moved(p1), moved(p2))
    ds = (g.s - f.s) / h
    np.testing.assert_allclose(f.L @ v, ds, atol=1e-5)
    np.testing.assert_allclose(vs.interaction.line_from_planes(p1, p2), f.L)


def test_every_feature_has_consistent_shapes_and_agrees_with_its_interaction_function():
    mo = vs.moments.polygon([[0.1, 0.0], [0.3, 0.02], [0.25, 0.15], [0.05, 0.1]])
    pose = vs.pose([0.1, 0.0, 0.8], [0.1, 0.2, 0.3])
    cases = [
        ("point", (0.1, 0.2, 0.5), 2),
        ("pixel_point", (400.0, 200.0, 0.5, (800.0, 800.0, 320.0, 240.0)), 2),
        ("line", (0.1, 0.3, 0.0, 0.0, 2.0), 2),
        ("line_from_planes", ([1, 0, 0, -0.2], [0, 0, 1, -1]), 2),
        ("theta_u", ([0.1, 0.2, 0.3], "cRcd"), 3),
        ("point_3d", ([0.1, 0.2, 1.0],), 3),
        ("translation", (pose, "cto"), 3),
        ("translation", (pose, "cdtc"), 3),
        ("segment", (0.0, 0.0, 1.0, 0.2, 0.1, 1.2), 4),
        ("segment", (0.0, 0.0, 1.0, 0.2, 0.1, 1.2, True), 4),
        ("ellipse", (0.1, 0.0, 0.01, 0.002, 0.02, 0.0, 0.0, 1.0), 5),
        ("circle", ([0.1, 0.0, 1.0], [0.2, 0.0, 1.0], 0.1), 5),
        ("sphere", ([0.1, 0.0, 1.0], 0.1), 5),
        ("cylinder", ([0.0, 0.0, 1.0], [0.0, 1.0, 0.0], 0.05), 4),
        ("point_polar", (0.2, 0.5, 1.0), 2),
        ("vanishing_point", (0.3, 0.1), 5),
        ("vanishing_point_from_lines", (0.1, 0.2, 0.3, 1.2), 5),
        ("log_depth", (0.1, 0.2, 0.8, 0.5), 1),
        ("plane", ([0.0, 0.0, 1.0], 0.7), 4),
        ("range", (0.7, [0.0, 0.1, -1.0]), 1),
        ("affine", ([1.0, 0.0, 0.0, 0.0, 1.0, 0.0], 0.0, 0.0, 2.0), 6),
        ("moment", (mo, 1, 1, 0.0, 0.0, 2.0), 1),
        ("centered_moment", (mo, 2, 0, 0.0, 0.0, 2.0), 1),
        ("area", (mo, 0.0, 0.0, 2.0), 1),
        ("centroid", (mo, 0.0, 0.0, 2.0), 2),
        ("orientation", (mo, 0.0, 0.0, 2.0), 1),
        ("area_normalized", (mo, 0.0, 0.0, 2.0, 0.5), 1),
        ("centroid_normalized", (mo, 0.0, 0.0, 2.0, 0.5), 2),
    ]
    for name, args, k in cases:
        L = getattr(vs.interaction, name)(*args)
        f = getattr(vs.features, name)(*args)
        assert L.shape == (k, 6) and L.dtype == np.float64, name
        assert f.s.shape == (k,) and f.dim == k and len(f) == k, name
        np.testing.assert_array_equal(f.L, L, err_msg=name)
        assert np.all(np.isfinite(L)), name


def test_lines_and_angles_are_flagged():
    assert vs.features.line(0.1, 0.3, 0, 0, 2).angles == [1]
    assert vs.features.point(0.1, 0.2, 1).angles == []
    e = vs.features.line(0.1, 3.1, 0, 0, 2).error(vs.features.line(0.1, -3.1, 0, 0, 2))
    np.testing.assert_allclose(e, [0.0, 6.2 - 2 * np.pi], atol=1e-12)


def test_moments_of_a_rectangle_and_their_matrices():
    rect = np.array([[0.1, 0.0], [0.3, 0.0], [0.3, 0.1], [0.1, 0.1]])
    mo = vs.moments.polygon(rect[::-1])  # either order
    assert abs(mo.area - 0.02) < 1e-15 and abs(mo.m(0, 0) - 0.02) < 1e-15
    np.testing.assert_allclose(mo.centroid, [0.2, 0.05], atol=1e-15)
    np.testing.assert_allclose(mo.mu(2, 0), 0.02 * 0.2**2 / 12, rtol=1e-12)
    assert abs(mo.alpha) < 1e-12
    Z = 0.5
    La = vs.interaction.area(mo, 0.0, 0.0, 1 / Z)
    assert La.shape == (1, 6) and abs(La[0, 2] - 2 * 0.02 / Z) < 1e-15  # ȧ = 2a/Z vz
    Lg = vs.interaction.centroid(mo, 0.0, 0.0, 1 / Z)
    assert Lg.shape == (2, 6) and Lg[0, 0] == -2.0
    assert vs.interaction.moment(mo, 1, 0, 0, 0, 2).shape == (1, 6)
    assert vs.interaction.centered_moment(mo, 1, 1, 0, 0, 2).shape == (1, 6)
    assert vs.interaction.orientation(mo, 0, 0, 2).shape == (1, 6)
    pts = vs.moments.points(rect)
    assert pts.kind == "points" and abs(pts.area - (pts.mu(2, 0) + pts.mu(0, 2))) < 1e-15


def test_moment_errors():
    sq = vs.moments.polygon([[0, 0], [1, 0], [1, 1], [0, 1]])
    with pytest.raises(ValueError, match="degenerate"):
        vs.interaction.orientation(sq, 0, 0, 1)  # a square facing the camera has no orientation
    with pytest.raises(ValueError, match="must be ≤ 5"):
        vs.interaction.moment(sq, 3, 3, 0, 0, 1)
    with pytest.raises(ValueError, match="must be ≤ 6"):
        sq.m(4, 3)
    with pytest.raises(ValueError, match="at least 3 vertices"):
        vs.moments.polygon([[0, 0], [1, 0]])
    with pytest.raises(ValueError, match=r"expected shape \(n, 2\)"):
        vs.moments.polygon(np.zeros((4, 3)))


def test_zoom_column_is_the_derivative_of_the_pixel_in_the_focal_length():
    # [6.20]: px = f / lx, py = f / ly; a fixed normalized point moves in the image as f changes.
    x, y, lx, ly, u0, v0, f = 0.12, -0.07, 1e-5, 1.2e-5, 320.0, 240.0, 8e-3

    def pixel(f):
        return np.array([f / lx * x + u0, f / ly * y + v0])

    u, v = pixel(f)
    col = vs.features.zoom_column(u, v, 0.7, (f / lx, f / ly, u0, v0), f)
    h = 1e-9
    fd = (pixel(f + h) - pixel(f - h)) / (2 * h)
    np.testing.assert_allclose(col, fd, rtol=1e-6)
    with pytest.raises(vs.VisualServoingError, match="focal length is out of range"):
        vs.features.zoom_column(u, v, 0.7, (800, 800, 320, 240), 0.0)
