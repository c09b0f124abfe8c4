"""Interaction matrices from data (interaction_from_samples, learn_interaction, OnlineInteraction) and the
depth estimator: closed forms against the analytic matrices, error messages and pickling."""

import pickle

import numpy as np
import pytest

import visual_servoing as vs
from conftest import only_value_errors


def roundtrip(x):
    return pickle.loads(pickle.dumps(x))


POINTS = np.array([[0.1, -0.2, 0.8], [-0.15, 0.05, 1.1]])


def true_L():
    return np.vstack([vs.interaction.point(X / Z, Y / Z, Z) for X, Y, Z in POINTS])


def measure(d):
    """The normalized image of POINTS after the camera moved by exp(d)."""
    M = np.linalg.inv(vs.exp_se3(d))
    X = POINTS @ M[:3, :3].T + M[:3, 3]
    return (X[:, :2] / X[:, 2:]).ravel()


def test_interaction_from_samples_recovers_a_linear_map():
    rng = np.random.default_rng(0)
    L = true_L()
    dR = 1e-3 * rng.standard_normal((6, 10))
    Lhat, rank = vs.interaction_from_samples(L @ dR, dR)
    assert rank == 6 and Lhat.shape == (4, 6)
    np.testing.assert_allclose(Lhat, L, atol=1e-10)
    np.testing.assert_allclose(Lhat, (L @ dR) @ np.linalg.pinv(dR), atol=1e-10)
    # Three directions never excited: zero columns (the minimum-norm solution).
    dR[3:] = 0
    Lhat, rank = vs.interaction_from_samples(L @ dR, dR)
    assert rank == 3
    np.testing.assert_allclose(Lhat[:, :3], L[:, :3], atol=1e-10)
    np.testing.assert_array_equal(Lhat[:, 3:], 0)


def test_learn_interaction_matches_the_analytic_matrix():
    L = true_L()
    central = vs.learn_interaction(measure, np.full(6, 1e-4))
    assert central.shape == (4, 6)
    assert np.linalg.norm(central - L) < 1e-7 * np.linalg.norm(L)
    calls = []
    forward = vs.learn_interaction(lambda d: calls.append(d.copy()) or measure(d), np.full(6, 1e-6), "forward")
    assert len(calls) == 7 and np.all(calls[0] == 0)
    assert np.linalg.norm(forward - L) < 1e-4 * np.linalg.norm(L)


def test_learn_interaction_errors():
    def boom(d):
        raise RuntimeError("boom")

    with pytest.raises(RuntimeError, match="boom"):
        vs.learn_interaction(boom, np.full(6, 1e-4))
    sizes = iter([4, 2] * 6)
    with pytest.raises(vs.VisualServoingError, match=r"measure returned an array of shape \(2,\) after one of shape \(4,\)"):
        vs.learn_interaction(lambda d: np.zeros(next(sizes)), np.full(6, 1e-4))
    with pytest.raises(vs.VisualServoingError, match="learning step h is out of range"):
        vs.learn_interaction(measure, [1e-4, 1e-4, 0.0, 1e-4, 1e-4, 1e-4])
    with pytest.raises(vs.VisualServoingError, match="difference must be"):
        vs.learn_interaction(measure, np.full(6, 1e-4), "backward")
    with pytest.raises(vs.VisualServoingError, match="measured features s must be finite"):
        vs.learn_interaction(lambda d: np.full(2, np.nan), np.full(6, 1e-4))
    with pytest.raises(vs.VisualServoingError, match="1 to 16 feature rows"):
        vs.learn_interaction(lambda d: np.zeros(17), np.full(6, 1e-4))


def test_interaction_from_samples_errors():
    with pytest.raises(vs.VisualServoingError, match=r"dR: expected shape \(6, 10\) for dS of shape \(4, 10\), got \(6, 9\)"):
        vs.interaction_from_samples(np.zeros((4, 10)), np.zeros((6, 9)))
    with pytest.raises(vs.VisualServoingError, match="all zero: nothing to learn from"):
        vs.interaction_from_samples(np.zeros((4, 10)), np.zeros((6, 10)))
    with pytest.raises(vs.VisualServoingError, match="1 to 16 feature rows are supported, got 17"):
        vs.interaction_from_samples(np.zeros((17, 10)), np.ones((6, 10)))
    with pytest.raises(vs.VisualServoingError, match="1 to 64 samples"):
        vs.interaction_from_samples(np.zeros((4, 65)), np.ones((6, 65)))
    with pytest.raises(vs.VisualServoingError, match="rank tolerance is out of range"):
        vs.interaction_from_samples(np.zeros((4, 10)), np.ones((6, 10)), rank_tolerance=1.5)


def test_broyden_closed_form():
    L0 = true_L() * 1.3
    ds = np.array([0.01, -0.02, 0.005, 0.0])
    dr = np.array([0.001, 0.0, 0.002, 0.0, -0.001, 0.0005])
    est = vs.OnlineInteraction(L0, alpha=0.5)
    assert est.update(ds, dr) and est.updates == 1 and est.rows == 4 and est.rule == "broyden"
    expected = L0 + 0.5 * np.outer(ds - L0 @ dr, dr) / (dr @ dr)
    np.testing.assert_allclose(est.L, expected, atol=1e-14)
    assert est.residual == pytest.approx(np.linalg.norm(ds - L0 @ dr), rel=1e-12)
    assert not est.update(ds, np.full(6, 1e-12))  # below the minimum motion
    copy = roundtrip(est)
    np.testing.assert_array_equal(copy.L, est.L)
    assert copy.updates == 1 and copy.residual == est.residual
    est.reset()
    np.testing.assert_array_equal(est.L, L0)


def test_least_squares_learns_the_true_matrix():
    rng = np.random.default_rng(3)
    L = true_L()
    est = vs.OnlineInteraction(np.zeros((4, 6)), "rls", forgetting=0.99)
    for _ in range(12):
        dr = 1e-2 * rng.standard_normal(6)
        est.update(L @ dr, dr)
    np.testing.assert_allclose(est.L, L, atol=1e-6)
    copy = roundtrip(est)
    assert copy.rule == "rls"
    np.testing.assert_array_equal(copy.L, est.L)


def test_online_interaction_errors():
    with pytest.raises(vs.VisualServoingError, match="rule must be"):
        vs.OnlineInteraction(np.zeros((2, 6)), "kalman")
    with pytest.raises(vs.VisualServoingError, match="Broyden step α is out of range"):
        vs.OnlineInteraction(np.zeros((2, 6)), alpha=0.0)
    with pytest.raises(vs.VisualServoingError, match="forgetting factor ρ is out of range"):
        vs.OnlineInteraction(np.zeros((2, 6)), "rls", forgetting=1.5)
    with pytest.raises(vs.VisualServoingError, match="online interaction rows needs 20 entries but its capacity is 16"):
        vs.OnlineInteraction(np.zeros((20, 6)))
    with pytest.raises(vs.VisualServoingError, match=r"L: expected shape \(n, 6\), got \(2, 5\)"):
        vs.OnlineInteraction(np.zeros((2, 5)))
    with pytest.raises(vs.VisualServoingError, match="ds: expected 2 entries, got 3"):
        vs.OnlineInteraction(np.zeros((2, 6))).update(np.zeros(3), np.zeros(6))
    with pytest.raises(vs.VisualServoingError, match="camera displacement Δr must be finite"):
        vs.OnlineInteraction(np.zeros((2, 6))).update(np.zeros(2), np.full(6, np.nan))


def test_depth_estimator_lateral_translation_is_exact():
    # A lateral translation: x1 − x0 = −vx Δt / Z, so one update gives ρ = 1/Z exactly [CHA 96].
    Z = np.array([0.8, 1.1, 1.7])
    x0 = np.array([[0.1, -0.2], [-0.15, 0.05], [0.0, 0.3]])
    v = np.array([0.1, 0.0, 0.0, 0.0, 0.0, 0.0])
    dt = 0.04
    x1 = x0.copy()
    x1[:, 0] -= v[0] * dt / Z
    est = vs.DepthEstimator(np.full(3, 0.5))
    np.testing.assert_array_equal(est.depths, np.full(3, 0.5))
    np.testing.assert_allclose(est.update(x0, x1, v, dt), Z, rtol=1e-12)
    np.testing.assert_allclose(est.information, np.full(3, v[0] ** 2), rtol=1e-12)
    feats = est.features(x1)
    assert [f.name for f in feats] == ["point"] * 3
    for f, (x, y), z in zip(feats, x1, Z):
        np.testing.assert_allclose(f.L, vs.interaction.point(x, y, z), rtol=1e-10)
    np.testing.assert_allclose(est.xyz(x1), np.column_stack([x1, Z]), rtol=1e-12)
    copy = roundtrip(est)
    assert copy.n == 3 and copy.forgetting == 0.95
    np.testing.assert_array_equal(copy.depths, est.depths)
    np.testing.assert_array_equal(copy.update(x1, x0, -v, dt), est.update(x1, x0, -v, dt))
    est.reset()
    np.testing.assert_array_equal(est.depths, np.full(3, 0.5))


def test_depth_estimator_errors():
    with pytest.raises(vs.VisualServoingError, match="depth estimator points needs 17 entries but its capacity is 16"):
        vs.DepthEstimator(np.ones(17))
    with pytest.raises(vs.VisualServoingError, match="depth prior depth Z must be finite and > 0"):
        vs.DepthEstimator([1.0, 0.0])
    with pytest.raises(vs.VisualServoingError, match="depth forgetting factor is out of range"):
        vs.DepthEstimator([1.0], forgetting=0.0)
    est = vs.DepthEstimator([1.0, 1.0])
    with pytest.raises(vs.VisualServoingError, match="current: expected 2 entries, got 3"):
        est.update(np.zeros((2, 2)), np.zeros((3, 2)), np.zeros(6), 0.04)
    with pytest.raises(vs.VisualServoingError, match="time step Δt is out of range"):
        est.update(np.zeros((2, 2)), np.zeros((2, 2)), np.zeros(6), -1.0)


def test_junk_never_panics():
    for x in [0.0, -1.0, np.nan, np.inf, -np.inf, 1e308, 1e-308]:
        v = np.full(6, x)
        only_value_errors(vs.interaction_from_samples, np.full((3, 8), x), np.full((6, 8), x))
        only_value_errors(vs.interaction_from_samples, np.ones((3, 8)), np.ones((6, 8)), x)
        only_value_errors(vs.learn_interaction, lambda d: np.full(2, x) + d[:2], np.full(6, 1e-4))
        only_value_errors(vs.learn_interaction, lambda d: d, np.full(6, x))
        for rule in ("broyden", "rls"):
            only_value_errors(vs.OnlineInteraction, np.full((2, 6), x), rule)
            only_value_errors(vs.OnlineInteraction, np.ones((2, 6)), rule, alpha=x, forgetting=x,
                              initial_covariance=x, min_motion=x)
            o = vs.OnlineInteraction(np.ones((2, 6)), rule)
            only_value_errors(o.update, np.full(2, x), v)
            only_value_errors(o.update, np.ones(2), v)
        only_value_errors(vs.DepthEstimator, np.full(3, x))
        d = vs.DepthEstimator(np.ones(2))
        only_value_errors(d.update, np.full((2, 2), x), np.zeros((2, 2)), v, 0.1)
        only_value_errors(d.update, np.zeros((2, 2)), np.full((2, 2), x), np.ones(6), x)


def test_a_camera_matrix_must_have_the_pinhole_layout():
    P = np.array([[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0], [0.0, 0.05, 0.0]])
    cMo = vs.pose([0.02, -0.01, 0.8], [0.1, -0.2, 0.3])
    K = np.array([[800.0, 0, 320], [0, 810.0, 240], [0, 0, 1]])
    X = P @ cMo[:3, :3].T + cMo[:3, 3]
    uv = X[:, :2] / X[:, 2:] * [800.0, 810.0] + [320, 240]
    np.testing.assert_allclose(vs.estimate_pose(uv, P, K).cMo, cMo, atol=1e-9)
    for bad in (K.T, K + np.array([[0, 1.0, 0], [0, 0, 0], [0, 0, 0]]), 2 * K):
        with pytest.raises(vs.VisualServoingError, match=r"camera matrix K is out of range: must be \[\[px, 0, u0\]"):
            vs.estimate_pose(uv, P, bad)
