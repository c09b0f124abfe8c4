"""Robustness: any float dtype and layout is accepted; every bad value raises ValueError (a
VisualServoingError) with the core's message; nothing panics or crashes, whatever is thrown at it."""

import itertools
import math

import numpy as np
import pytest

import visual_servoing as vs


def test_any_dtype_and_layout_is_accepted():
    T = vs.pose([0.1, 0.2, 0.3], [0.3, -0.2, 0.1])
    want = vs.twist_transform(T)
    for arr in (np.asfortranarray(T), T.astype(np.float32).astype(np.float64), T.tolist(), T[:, ::-1][:, ::-1],
                np.ascontiguousarray(T), T.astype(np.longdouble)):
        np.testing.assert_allclose(vs.twist_transform(arr), want, atol=1e-6)
    big = np.zeros((8, 8))
    big[::2, ::2] = T  # a strided view
    np.testing.assert_allclose(vs.twist_transform(big[::2, ::2]), want)
    np.testing.assert_allclose(vs.rotation(np.array([0, 0, 1], dtype=np.int64)), vs.rotation([0.0, 0.0, 1.0]))
    np.testing.assert_allclose(vs.interaction.point_3d(np.float32([0.1, 0.2, 1.0])), vs.interaction.point_3d([0.1, 0.2, 1.0]), atol=1e-7)
    P = np.asfortranarray(np.array([[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]], dtype=np.float32))
    cMo, cdMo = vs.pose([0, 0, 1.0], [0, 0, 0.2]), vs.pose([0, 0, 0.5], [0, 0, 0])
    r = vs.simulate_points(P, cMo.tolist(), np.asfortranarray(cdMo), "ibvs", iterations=5)
    assert r.velocity.shape == (5, 6)


def test_wrong_shapes_and_non_numbers_are_value_errors():
    with pytest.raises(vs.VisualServoingError, match=r"expected a 2-D array of numbers, got an array of shape \(3,\)"):
        vs.theta_u(np.zeros(3))
    with pytest.raises(ValueError, match="expected a 1-D array of numbers"):
        vs.rotation("abc")
    with pytest.raises(ValueError, match="expected a 1-D array of numbers"):
        vs.rotation([[1, 2], [3]])
    with pytest.raises(ValueError, match=r"theta_u: expected shape \(3,\), got \(4,\)"):
        vs.rotation(np.zeros(4))
    with pytest.raises(ValueError, match=r"cMo: expected shape \(4, 4\), got \(3, 4\)"):
        vs.simulate_points(np.zeros((4, 3)), np.zeros((3, 4)), np.eye(4), "ibvs")


def test_error_messages_carry_the_core_message():
    cases = [
        (lambda: vs.interaction.point(0, 0, 0), "depth Z must be finite and > 0, got 0"),
        (lambda: vs.interaction.point(np.nan, 0, 1), "must be finite, got NaN"),
        (lambda: vs.interaction.line(0.1, 0.2, np.inf, 0, 1), "must be finite"),
        (lambda: vs.interaction.sphere([0, 0, 0.05], 0.1), "sphere"),
        (lambda: vs.interaction.theta_u([0, 0, np.nan], "cdRc"), "must be finite"),
        (lambda: vs.interaction.translation(np.eye(4), "ctx"), "kind must be"),
        (lambda: vs.features.segment(0, 0, 1, 0, 0, 1), "segment|apart"),
        (lambda: vs.Camera(px=-1), "px is out of range: must be > 0"),
        (lambda: vs.Camera().project([[0, 0, -1.0]]), "depth Z must be finite and > 0"),
        (lambda: vs.Gain(1.0, 2.0, 1.0), "must be ≥ λ\\(∞\\)"),
        (lambda: vs.Gain(1.0, 0.5), "needs lambda_infinity and slope_zero"),
        (lambda: vs.Moments([[0, 0], [1, 0], [1, 1]], "blob"), r'moments kind must be one of "polygon" \(a region\), "points"'),
    ]
    for f, msg in cases:
        with pytest.raises(ValueError, match=msg):
            f()


JUNK_SCALARS = [0.0, -1.0, math.nan, math.inf, -math.inf, 1e308, 1e-308]
JUNK_VECTORS = [np.zeros(3), np.full(3, np.nan), np.array([0, 0, -1.0]), np.array([1e308, 1e308, 1e308]), np.zeros(2)]


def _call_all(fn, args):
    """Calls fn(*args); only ValueError is an acceptable failure."""
    try:
        out = fn(*args)
    except ValueError:
        return None
    if isinstance(out, np.ndarray):
        assert np.all(np.isfinite(out)), (fn, args, out)
    return out


def test_junk_never_panics_nor_gives_non_finite_matrices():
    mo = vs.moments.polygon([[0.1, 0.0], [0.3, 0.02], [0.25, 0.15]])
    scalar_fns = {
        "point": 3, "line": 5, "point_polar": 3, "vanishing_point": 2, "log_depth": 4,
        "vanishing_point_from_lines": 4, "segment": 6, "ellipse": 8,
    }
    for name, n in scalar_fns.items():
        for combo in itertools.islice(itertools.product(JUNK_SCALARS, repeat=n), 0, 400, 7):
            _call_all(getattr(vs.interaction, name), combo)
            _call_all(getattr(vs.features, name), combo)
    for name, nv, ns in (("point_3d", 1, 0), ("theta_u", 1, 0), ("circle", 2, 1), ("sphere", 1, 1),
                         ("cylinder", 2, 1), ("plane", 1, 1), ("range", 1, 1)):
        for vecs in itertools.product(JUNK_VECTORS, repeat=nv):
            for sc in itertools.product(JUNK_SCALARS, repeat=ns):
                args = (sc + vecs) if name == "range" else (vecs + sc)
                _call_all(getattr(vs.interaction, name), args)
    for a, b, c in itertools.product(JUNK_SCALARS, repeat=3):
        for f in (vs.interaction.area, vs.interaction.centroid, vs.interaction.orientation):
            _call_all(f, (mo, a, b, c))
        _call_all(vs.interaction.moment, (mo, 2, 1, a, b, c))
    for M in (np.full((4, 4), np.nan), np.zeros((4, 4)), np.eye(4) * 2, np.diag([1.0, 1.0, -1.0, 1.0])):
        for f in (vs.twist_transform, vs.theta_u, vs.log_se3):
            _call_all(f, (M if f is not vs.theta_u else M[:3, :3],))
    for v in (np.full(6, np.nan), np.full(6, 1e308), np.zeros(6)):
        _call_all(vs.exp_se3, (v, 1.0))
        _call_all(vs.exp_se3, (np.zeros(6), math.nan))


def test_servo_and_simulation_junk():
    servo = vs.Servo()
    for s, L in ((np.full(2, np.nan), np.ones((2, 6))), (np.ones(2), np.full((2, 6), np.inf)),
                 (np.ones(2), np.zeros((2, 6))), (np.full(2, 1e308), np.full((2, 6), 1e308))):
        _call_all(servo.step, (s, np.zeros(2), L))
    P = vs.scenario.square()
    cMo, cdMo = vs.pose([0, 0, 1.0], [0, 0, 0.2]), vs.pose([0, 0, 0.5], [0, 0, 0])
    for kw in (dict(gain=1e6), dict(dt=1e6), dict(depth_scale=-1.0), dict(noise=-1.0), dict(noise=np.nan),
               dict(model_intrinsics=(0, 0, 0, 0)), dict(iterations=0), dict(stop_error=np.nan),
               dict(target_twist=[np.nan] * 6), dict(integration="rk45"), dict(substeps=0, integration="continuous")):
        try:
            r = vs.simulate_points(P, cMo, cdMo, "ibvs", **kw)
        except ValueError:
            continue
        assert isinstance(r.status, str)
    for law in ("ibvs", "pbvs_cdtc", "pbvs_cto", "2.5d", "2.5d_second"):
        r = vs.simulate_points(np.full((4, 3), 0.0) + [0, 0, 0], cMo, cdMo, law, iterations=3)  # all points equal
        assert isinstance(r.status, str)
    with pytest.raises(ValueError, match="at least one point"):
        vs.simulate_points(np.zeros((0, 3)), cMo, cdMo, "ibvs")
    with pytest.raises(ValueError, match="at most 32 points"):
        vs.simulate_points(np.tile(P, (9, 1)), cMo, cdMo, "ibvs")


def test_the_exception_tree_maps_each_family_of_core_error():
    tree = (vs.ShapeError, vs.NonFiniteError, vs.DegenerateGeometryError, vs.UrdfError, vs.SolverError, vs.TrackingError)
    for cls in tree:
        assert issubclass(cls, vs.VisualServoingError) and issubclass(cls, ValueError)
        assert cls.__module__ == "visual_servoing"
    cases = [
        (vs.ShapeError, lambda: vs.rotation(np.zeros(4)), r"theta_u: expected shape \(3,\), got \(4,\)"),
        (vs.ShapeError, lambda: vs.theta_u(np.zeros(3)), "expected a 2-D array of numbers"),
        (vs.ShapeError, lambda: vs.Feature("f", [1.0, 2.0], np.zeros((3, 6))), r"L: expected shape \(2, 6\)"),
        (vs.NonFiniteError, lambda: vs.features.point(np.nan, 0, 1), "must be finite, got NaN"),
        (vs.NonFiniteError, lambda: vs.Feature("f", [np.inf], np.zeros((1, 6))), "feature `f`: feature s must be finite"),
        (vs.DegenerateGeometryError, lambda: vs.features.point(0, 0, 0), "depth Z must be finite and > 0"),
        (vs.DegenerateGeometryError, lambda: vs.features.sphere([0, 0, 0.05], 0.1), "sphere"),
        (vs.UrdfError, lambda: vs.Robot.from_urdf_string("<robot name='r'><link name='a'/><link name='a'/></robot>", "a", "a"),
         "declared more than once"),
    ]
    for cls, f, msg in cases:
        with pytest.raises(cls, match=msg):
            f()
    # values outside their domain raise the base class itself
    with pytest.raises(vs.VisualServoingError) as info:
        vs.Camera(px=-1)
    assert type(info.value) is vs.VisualServoingError


def test_interaction_functions_are_aliases_of_the_features():
    f = vs.features.point(0.1, -0.2, 0.5)
    np.testing.assert_array_equal(vs.interaction.point(0.1, -0.2, 0.5), f.L)
    m = vs.moments.polygon([[0, 0], [0.1, 0], [0.1, 0.05], [0, 0.05]])
    np.testing.assert_array_equal(vs.interaction.area(m, 0, 0, 2.0), vs.features.area(m, 0, 0, 2.0).L)
    # luminance is the one function of its own: it returns (s, L) (the image is the feature).
    assert "(s, L)" in vs.interaction.luminance.__doc__
    for name in (n for n in vs.interaction.__all__ if n != "luminance"):
        assert callable(getattr(vs.features, name)), name
        assert f"features.{name}" in getattr(vs.interaction, name).__doc__


def test_silently_wrong_geometry_and_settings_are_refused():
    # Objects behind the camera: a line on 1/Z = C ≤ 0, a cylinder whose limbs are behind, a region whose
    # plane puts its centroid or one vertex behind (they used to give features).
    with pytest.raises(vs.DegenerateGeometryError, match=r"line plane \(A, B, C\).*behind the camera"):
        vs.features.line(0.1, 0.3, 0, 0, -1.0)
    with pytest.raises(vs.DegenerateGeometryError, match=r"3-D line \(two planes\).*behind the camera"):
        vs.features.line_from_planes([1.0, 0, 0, -0.2], [0, 0, 1.0, 1.0])
    with pytest.raises(vs.DegenerateGeometryError, match="cylinder.*limb is behind the camera"):
        vs.features.cylinder([0, 0, -1.0], [0, 1.0, 0], 0.1)
    tri = vs.moments.polygon([[0.1, 0.0], [0.3, 0.0], [0.1, 0.2]])
    for f in (vs.features.area, vs.features.centroid, vs.features.orientation):
        for A, B, C in ((0, 0, -1.0), (-5.0, 0, 1.2)):  # the second: 1/Z = −0.3 at (0.3, 0), > 0 at the centroid
            with pytest.raises(vs.DegenerateGeometryError, match=r"plane \(A, B, C\).*a vertex of the object .*behind"):
                f(tri, A, B, C)
    assert vs.features.area(tri, -2.0, 1.0, 1.0).dim == 1
    # Polygons that are not simple: the two edges (or vertices) are named.
    with pytest.raises(vs.DegenerateGeometryError, match="edges 0 and 2 intersect"):
        vs.moments.polygon([[0, 0], [2, 1], [2, 0], [0, 1]])
    with pytest.raises(vs.DegenerateGeometryError, match="vertices 0 and 3 coincide"):
        vs.moments.polygon([[0, 0], [1, 0], [1, 1], [0, 0]])
    assert vs.moments.polygon([[0, 0], [0.5, 0], [1, 0], [1, 1], [0, 1]]).area == 1.0
    # A gain is a function of a norm.
    g = vs.Gain(4.0, 0.4, 30.0)
    with pytest.raises(vs.VisualServoingError, match="gain input x"):
        g(-1.0)
    with pytest.raises(vs.NonFiniteError, match="gain input x"):
        g.value(math.nan)
    assert g(math.inf) == 0.4
    # Joint limits too far apart to subtract gave NaN thresholds.
    with pytest.raises(vs.VisualServoingError, match="joint range q_max − q_min.*must be finite"):
        vs.JointLimits(np.full(6, -1e308), np.full(6, 1e308))
    # A combination matrix only applies to inversion "user".
    with pytest.raises(vs.VisualServoingError, match='inversion "user".*applies only to it'):
        vs.Servo(0.5, "current", "pinv").set_combination(np.ones((6, 8)))
    with pytest.raises(vs.VisualServoingError, match=r"call set_combination\(C\)"):
        vs.Servo(0.5, "current", "user").step(np.ones(8), np.zeros(8), np.eye(8, 6))
    with pytest.raises(vs.VisualServoingError, match=r"call set_interaction\(L\)"):
        vs.Servo(0.5, "user").step(np.ones(8), np.zeros(8), np.eye(8, 6))
