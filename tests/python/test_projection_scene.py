"""Projections of object-frame primitives (project_line, _circle, _sphere, _cylinder, _polygon) against the
camera-frame features computed in numpy, and the Scene (visibility, occlusion, range sensors, pickling)."""

import pickle

import numpy as np
import pytest

import visual_servoing as vs
from conftest import only_value_errors


def roundtrip(x):
    return pickle.loads(pickle.dumps(x))


CMO = vs.pose([0.05, -0.02, 1.2], np.radians([10.0, -15.0, 30.0]))


def to_camera(X, M=CMO):
    return M[:3, :3] @ np.asarray(X, dtype=float) + M[:3, 3]


def test_project_line_closed_form():
    # The object's x axis seen from 1 m, shifted by 0.05: the image line y = 0.05, on the plane
    # 0.05 Y + Z = 1.0025 (1/Z = (0.05 y + 1)/1.0025).
    cMo = vs.pose([0.0, 0.05, 1.0], [0.0, 0.0, 0.0])
    f = vs.project_line([0, 0, 0], [2, 0, 0], cMo)
    rho, theta = f.s
    assert f.name == "line" and f.angles == [1]
    np.testing.assert_allclose([rho * np.cos(theta), rho * np.sin(theta)], [0.0, 0.05], atol=1e-15)
    np.testing.assert_allclose(f.L, vs.interaction.line(rho, theta, 0.0, 0.05 / 1.0025, 1 / 1.0025), atol=1e-14)


def test_project_line_matches_its_planes():
    p, u = np.array([0.1, 0.2, 0.0]), np.array([0.3, -1.0, 0.2])
    f = vs.project_line(p, u, CMO)
    pc, uc = to_camera(p), CMO[:3, :3] @ (u / np.linalg.norm(u))
    n1 = np.cross(pc, uc)
    n1 /= np.linalg.norm(n1)
    n2 = np.cross(uc, n1)
    g = vs.features.line_from_planes(np.append(n1, 0.0), np.append(n2, -n2 @ pc))
    np.testing.assert_allclose(f.s, g.s, atol=1e-12)
    np.testing.assert_allclose(f.L, g.L, atol=1e-12)


def test_project_circle_sphere_cylinder():
    c, n, r = np.array([0.02, -0.01, 0.0]), np.array([0.1, 0.2, 1.0]), 0.1
    f = vs.project_circle(c, n, r, CMO)
    g = vs.features.circle(to_camera(c), CMO[:3, :3] @ (n / np.linalg.norm(n)), r)
    assert f.name == g.name and f.dim == 5
    np.testing.assert_allclose(f.s, g.s, atol=1e-12)
    np.testing.assert_allclose(f.L, g.L, atol=1e-12)
    # The vs-sim doc example: n20 = r²/4 for a fronto-parallel circle of radius 0.1 at 1 m.
    e = vs.project_circle([0, 0, 0], [0, 0, 1], 0.1, vs.pose([0, 0.05, 1.0], [0, 0, 0]))
    assert e.s[2] == pytest.approx(0.0025, abs=1e-15)
    f = vs.project_sphere(c, 0.05, CMO)
    np.testing.assert_allclose(f.s, vs.features.sphere(to_camera(c), 0.05).s, atol=1e-12)
    np.testing.assert_allclose(f.L, vs.features.sphere(to_camera(c), 0.05).L, atol=1e-12)
    d = np.array([0.0, 1.0, 0.1])
    f = vs.project_cylinder(c, d, 0.03, CMO)
    g = vs.features.cylinder(to_camera(c), CMO[:3, :3] @ (d / np.linalg.norm(d)), 0.03)
    assert f.dim == 4
    np.testing.assert_allclose(f.s, g.s, atol=1e-12)
    np.testing.assert_allclose(f.L, g.L, atol=1e-12)


def test_project_polygon_fronto_parallel_square():
    V = np.array([[-0.1, -0.1, 0.0], [0.1, -0.1, 0.0], [0.1, 0.1, 0.0], [-0.1, 0.1, 0.0]])
    cMo = vs.pose([0.0, 0.0, 2.0], [0.0, 0.0, 0.0])
    cam = vs.Camera(700, 710, 300, 250)
    pixels, normalized, m, plane = vs.project_polygon(V, cMo, cam)
    np.testing.assert_allclose(normalized, V[:, :2] / 2.0, atol=1e-15)
    np.testing.assert_allclose(pixels, np.column_stack([700 * V[:, 0] / 2 + 300, 710 * V[:, 1] / 2 + 250]), atol=1e-12)
    assert isinstance(m, vs.Moments) and m.area == pytest.approx(0.01, rel=1e-12)
    np.testing.assert_allclose(plane, (0.0, 0.0, 0.5), atol=1e-15)
    # A tilted view: the moments are those of the projected vertices.
    pixels, normalized, m, (A, B, C) = vs.project_polygon(V, CMO)
    X = V @ CMO[:3, :3].T + CMO[:3, 3]
    np.testing.assert_allclose(normalized, X[:, :2] / X[:, 2:], atol=1e-15)
    assert m.area == pytest.approx(vs.moments.polygon(normalized).area, rel=1e-12)
    np.testing.assert_allclose(1 / X[:, 2], A * normalized[:, 0] + B * normalized[:, 1] + C, rtol=1e-12)
    np.testing.assert_allclose(pixels, vs.Camera().pixel(normalized), atol=1e-12)


def test_projection_errors():
    with pytest.raises(vs.VisualServoingError, match="passes within 1e-6 m of the optical centre"):
        vs.project_line([0, 0, 0], [0, 0, 1], np.eye(4))
    with pytest.raises(vs.VisualServoingError, match="3-D line direction is degenerate"):
        vs.project_line([0, 0, 1], [0, 0, 0], np.eye(4))
    with pytest.raises(vs.VisualServoingError, match="cMo"):
        vs.project_sphere([0, 0, 1], 0.1, np.diag([2.0, 1, 1, 1]))
    with pytest.raises(vs.VisualServoingError, match="sphere radius is out of range"):
        vs.project_sphere([0, 0, 1], -0.1, np.eye(4))
    with pytest.raises(vs.VisualServoingError, match="at least 3 vertices, got 2"):
        vs.project_polygon([[0, 0, 1], [1, 0, 1]], np.eye(4))
    with pytest.raises(vs.VisualServoingError, match=r"polygon vertices\[1\] is not in front of the camera"):
        vs.project_polygon([[0, 0, 1], [0.1, 0, -1], [0, 0.1, 1]], np.eye(4))
    with pytest.raises(vs.VisualServoingError, match="not coplanar"):
        vs.project_polygon([[0, 0, 1], [0.1, 0, 1], [0.1, 0.1, 1], [0, 0.1, 1.2]], np.eye(4))


def ball_scene():
    scene = vs.Scene()
    scene.add_obstacle("ball", ("ball", 0.05), vs.pose([0, 0, 0.5], [0, 0, 0]))
    scene.add_target("floor", ("half_space", [0, 0, -1]), vs.pose([0, 0, 2.0], [0, 0, 0]))
    return scene


def test_scene_visibility():
    scene = ball_scene()
    assert len(scene) == 2
    P = np.array([[0, 0, 1.0], [0.2, 0, 1.0], [0, 0, -1.0], [5.0, 0, 1.0], [0.3, 0.1, 2.5]])
    cam = vs.Camera()
    expected = ["occluded", "visible", "behind_camera", "outside_image", "occluded"]
    assert scene.visibility(cam, np.eye(4), P) == expected
    assert scene.occluders(cam, np.eye(4), P) == [0, None, None, None, 1]
    # A point on the floor's surface is not hidden by it (the occlusion tolerance).
    assert scene.visibility(cam, np.eye(4), [[0.3, 0.1, 2.0]]) == ["visible"]
    name, role, shape, wMb = scene.bodies[0]
    assert (name, role, shape) == ("ball", "obstacle", ("ball", 0.05))
    np.testing.assert_array_equal(wMb, vs.pose([0, 0, 0.5], [0, 0, 0]))
    scene.set_pose(0, vs.pose([1.0, 0, 0.5], [0, 0, 0]))
    assert scene.visibility(cam, np.eye(4), P[:1]) == ["visible"]


def test_scene_range_closed_form():
    scene = ball_scene()
    scene.set_pose(0, vs.pose([5.0, 0, 0.5], [0, 0, 0]))
    a = 0.3
    wMc = vs.pose([0, 0, 0], [a, 0, 0])
    d, n = scene.range(wMc)
    assert d == pytest.approx(2 / np.cos(a), rel=1e-12)
    np.testing.assert_allclose(n, wMc[:3, :3].T @ [0, 0, -1], atol=1e-12)
    assert scene.range(wMc, max_range=1.0) is None
    d, n = scene.range(np.eye(4), origin=[0.1, 0, 0.5], axis=[0, 0, 2])
    assert d == pytest.approx(1.5, rel=1e-12)
    f = vs.features.range(d, n, [0.1, 0, 0.5], [0, 0, 1])
    assert f.s[0] == d


def test_scene_shapes_and_pickle():
    scene = vs.Scene(occlusion_tolerance=1e-4)
    cube = np.array([[x, y, z] for x in (0, 0.1) for y in (0, 0.1) for z in (0, 0.1)])
    scene.add_target("box", ("cuboid", [0.1, 0.2, 0.05]), vs.pose([0, 0, 1], [0, 0, 0]))
    scene.add_obstacle("can", ("cylinder", 0.1, 0.02), vs.pose([0.3, 0, 1], [0.2, 0, 0]))
    scene.add_obstacle("hull", ("convex_hull", cube))
    s2 = roundtrip(scene)
    assert s2.occlusion_tolerance == 1e-4 and len(s2) == 3
    for (a, b) in zip(scene.bodies, s2.bodies):
        assert a[:2] == b[:2] and a[2][0] == b[2][0]
        np.testing.assert_array_equal(a[3], b[3])
    np.testing.assert_array_equal(s2.bodies[2][2][1], cube)
    P = np.random.default_rng(0).uniform([-0.5, -0.4, 0.5], [0.5, 0.4, 2.0], (50, 3))
    wMc = vs.pose([0, 0, -0.5], [0, 0, 0])
    assert s2.visibility(vs.Camera(), wMc, P) == scene.visibility(vs.Camera(), wMc, P)


def test_scene_errors():
    scene = vs.Scene()
    with pytest.raises(vs.VisualServoingError, match="a shape must be"):
        scene.add_target("x", ("ball",))
    with pytest.raises(vs.VisualServoingError, match="a shape must be"):
        scene.add_target("x", "ball")
    with pytest.raises(vs.VisualServoingError, match="ball radius is invalid: must be finite and > 0"):
        scene.add_target("x", ("ball", -1.0))
    with pytest.raises(vs.VisualServoingError, match="convex hull points: at least 4"):
        scene.add_obstacle("x", ("convex_hull", np.zeros((3, 3))))
    with pytest.raises(vs.VisualServoingError, match="not a body of this scene"):
        scene.set_pose(3, np.eye(4))
    with pytest.raises(vs.VisualServoingError, match="occlusion_tolerance"):
        vs.Scene(-1.0)
    with pytest.raises(vs.VisualServoingError, match="range sensor axis is degenerate"):
        scene.range(np.eye(4), axis=[0, 0, 0])
    with pytest.raises(vs.VisualServoingError, match=r"feature points\[1\] must be finite"):
        scene.visibility(vs.Camera(), np.eye(4), [[0, 0, 1], [np.nan, 0, 1]])


def test_junk_never_panics():
    for x in [0.0, -1.0, np.nan, np.inf, -np.inf, 1e308, 1e-308]:
        p3 = np.full(3, x)
        M = np.eye(4)
        M[:3, 3] = x
        front = vs.pose([0, 0, 1], [0, 0, 0])
        only_value_errors(vs.project_line, p3, p3, M)
        only_value_errors(vs.project_line, [0, 0.1, 1.0], [1, 0, x], M)
        only_value_errors(vs.project_circle, p3, p3, x, M)
        only_value_errors(vs.project_circle, np.zeros(3), [0, 0, 1.0], x, M)
        only_value_errors(vs.project_sphere, p3, x, M)
        only_value_errors(vs.project_cylinder, np.zeros(3), [0, 1.0, 0], x, front)
        only_value_errors(vs.project_polygon, np.full((4, 3), x), M)
        only_value_errors(vs.project_polygon, [[0, 0, 0], [x, 0, 0], [0, x, 0]], front)
        only_value_errors(vs.Scene, x)
        s = vs.Scene()
        for shape in [("ball", x), ("cuboid", p3), ("cylinder", x, x), ("convex_hull", np.full((5, 3), x)),
                      ("half_space", p3), ("ball", "a"), ("cuboid", 1.0), (1,)]:
            only_value_errors(s.add_target, "b", shape, M)
        only_value_errors(s.visibility, vs.Camera(), M, np.full((2, 3), x))
        only_value_errors(s.range, M, p3, p3, x)
        only_value_errors(s.range, np.eye(4), None, None, x)
