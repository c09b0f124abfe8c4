"""Target tracking (Integrator, RateEstimator, KalmanFilter, Tracker): closed forms [6.101]–[6.102], a numpy
Kalman filter agreeing with the Rust one, error messages and pickling (the state comes back exactly)."""

import pickle

import numpy as np
import pytest

import visual_servoing as vs
from conftest import only_value_errors


def roundtrip(x):
    return pickle.loads(pickle.dumps(x))


E0 = np.array([0.1, -0.2, 0.3, 0.05, -0.01, 0.02])
DRIFT = np.array([0.3, -0.1, 0.02, 0.0, 0.05, -0.2])
DT = 0.04


def test_integrator_sums_mu_e():
    i = vs.Integrator(0.5)
    assert i.dim == 6 and i.mu == 0.5
    np.testing.assert_array_equal(i.value, np.zeros(6))
    np.testing.assert_allclose(i.update(np.ones(6)), 0.5 * np.ones(6))
    np.testing.assert_allclose(i.update(E0), 0.5 * (np.ones(6) + E0), rtol=1e-15)
    j = roundtrip(i)
    np.testing.assert_array_equal(j.value, i.value)
    np.testing.assert_array_equal(j.update(E0), i.update(E0))
    i.reset()
    np.testing.assert_array_equal(i.value, np.zeros(6))
    np.testing.assert_array_equal(roundtrip(i).value, np.zeros(6))


def test_rate_estimator_closed_form():
    # e_k = e_0 + k Δt (r + J v): the estimate [6.102] removes J v and returns the target's rate r.
    J = np.diag([2.0, 1.0, 0.5, 1.0, 3.0, 1.0]) + 0.1
    v = np.array([0.01, 0.02, -0.03, 0.0, 0.01, 0.02])
    est = vs.RateEstimator()
    assert est.dim == 6
    for k in range(20):
        e = E0 + k * DT * (DRIFT + J @ v)
        rate = est.update(e, v, DT, J=J)
        if k == 0:
            np.testing.assert_array_equal(rate, np.zeros(6))
        else:
            np.testing.assert_allclose(rate, DRIFT, atol=1e-12)
    np.testing.assert_allclose(est.pseudo_position, E0 + 19 * DT * DRIFT, atol=1e-12)
    # J defaults to the identity (the task function of the pseudo-inverse law).
    ident = vs.RateEstimator()
    ident.update(E0, v, DT)
    np.testing.assert_allclose(ident.update(E0 + DT * (DRIFT + v), v, DT), DRIFT, atol=1e-12)
    copy = roundtrip(est)
    np.testing.assert_array_equal(copy.rate, est.rate)
    np.testing.assert_array_equal(copy.pseudo_position, est.pseudo_position)
    e = E0 + 20 * DT * (DRIFT + J @ v)
    np.testing.assert_array_equal(copy.update(e, v, DT, J), est.update(e, v, DT, J))


def numpy_kalman(zs, dt, q, r, var):
    """The constant-velocity filter of vs_core::tracking::Kalman for one component, in numpy."""
    F = np.array([[1.0, dt], [0.0, 1.0]])
    Q = q * np.array([[dt**3 / 3, dt**2 / 2], [dt**2 / 2, dt]])
    x = np.array([zs[0], 0.0])
    P = np.eye(2) * var
    P[0, 0] = r
    rates = [0.0]
    for z in zs[1:]:
        x = F @ x
        P = F @ P @ F.T + Q
        s = P[0, 0] + r
        k = P[:, 0] / s
        x = x + k * (z - x[0])
        ikh = np.eye(2) - np.outer(k, [1.0, 0.0])
        P = ikh @ P @ ikh.T + np.outer(k, k) * r
        P = (P + P.T) / 2
        rates.append(x[1])
    return np.array(rates), P


def test_kalman_agrees_with_numpy_and_converges():
    rng = np.random.default_rng(1)
    zs = np.array([E0 + k * DT * DRIFT for k in range(60)]) + 1e-4 * rng.standard_normal((60, 6))
    kf = vs.KalmanFilter("velocity", 1e-3, 1e-6, initial_variance=2.0)
    rates = np.array([kf.update(z, DT) for z in zs])
    for c in range(6):
        ref, P = numpy_kalman(zs[:, c], DT, 1e-3, 1e-6, 2.0)
        np.testing.assert_allclose(rates[:, c], ref, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(kf.covariance, P, rtol=1e-9, atol=1e-15)
    assert kf.covariance.shape == (2, 2) and kf.model == "velocity"
    np.testing.assert_array_equal(kf.acceleration, np.zeros(6))
    # The doc example of vs-core: a noiseless drift is recovered.
    kf = vs.KalmanFilter()
    for k in range(50):
        rate = kf.update(E0 + k * DT * DRIFT, DT)
    np.testing.assert_allclose(rate, DRIFT, atol=1e-6)
    np.testing.assert_allclose(kf.position, E0 + 49 * DT * DRIFT, atol=1e-6)


def test_constant_acceleration_model():
    kf = vs.KalmanFilter("acceleration", 1e-2, 1e-8)
    acc = np.array([0.2, -0.1, 0.0, 0.05, 0.0, 0.3])
    for k in range(200):
        t = k * DT
        kf.update(E0 + DRIFT * t + 0.5 * acc * t**2, DT)
    assert kf.covariance.shape == (3, 3) and kf.model == "acceleration"
    np.testing.assert_allclose(kf.acceleration, acc, atol=1e-3)
    np.testing.assert_allclose(kf.rate, DRIFT + acc * 199 * DT, atol=1e-3)
    k2 = roundtrip(kf)
    assert (k2.model, k2.process_noise, k2.measurement_noise, k2.initial_variance) == ("acceleration", 1e-2, 1e-8, 1.0)
    np.testing.assert_array_equal(k2.covariance, kf.covariance)
    np.testing.assert_array_equal(k2.update(E0, DT), kf.update(E0, DT))
    kf.reset()
    np.testing.assert_array_equal(kf.update(E0, DT), np.zeros(6))


def test_tracker_chains_estimator_and_filter():
    v = np.array([0.01, 0.0, 0.02, 0.0, -0.01, 0.0])
    tr = vs.Tracker("velocity", 1e-3, 1e-5)
    raw, kf = vs.RateEstimator(), vs.KalmanFilter("velocity", 1e-3, 1e-5)
    for k in range(100):
        e = E0 + k * DT * (DRIFT + v)
        r = tr.update(e, v, DT)
        raw.update(e, v, DT)
        np.testing.assert_array_equal(r, kf.update(raw.pseudo_position, DT))
    np.testing.assert_array_equal(tr.raw_rate, raw.rate)
    np.testing.assert_array_equal(tr.pseudo_position, raw.pseudo_position)
    np.testing.assert_array_equal(tr.position, kf.position)
    np.testing.assert_array_equal(tr.covariance, kf.covariance)
    np.testing.assert_allclose(tr.rate, DRIFT, atol=1e-3)
    t2 = roundtrip(tr)
    assert t2.model == "velocity" and t2.dim == 6
    e = E0 + 100 * DT * (DRIFT + v)
    np.testing.assert_array_equal(t2.update(e, v, DT), tr.update(e, v, DT))


def test_errors():
    with pytest.raises(vs.VisualServoingError, match="integrator gain μ is out of range"):
        vs.Integrator(-1.0)
    with pytest.raises(vs.VisualServoingError, match="e: expected 6 entries, got 5"):
        vs.Integrator(0.1).update(np.zeros(5))
    with pytest.raises(vs.VisualServoingError, match="integrated error e_k must be finite"):
        vs.Integrator(0.1).update(np.full(6, np.nan))
    with pytest.raises(vs.VisualServoingError, match="time step Δt is out of range"):
        vs.RateEstimator().update(E0, np.zeros(6), 0.0)
    with pytest.raises(vs.VisualServoingError, match=r"J rows \(the size of e\): expected 6 entries, got 2"):
        vs.RateEstimator().update(E0, np.zeros(6), DT, J=np.zeros((2, 6)))
    with pytest.raises(vs.VisualServoingError, match="model must be"):
        vs.KalmanFilter("jerk")
    with pytest.raises(vs.VisualServoingError, match="Kalman measurement variance r"):
        vs.KalmanFilter("velocity", 1e-3, 0.0)
    with pytest.raises(vs.VisualServoingError, match="Kalman initial variance"):
        vs.Tracker(initial_variance=-1.0)
    with pytest.raises(ValueError, match="Kalman measurement z must be finite"):
        vs.KalmanFilter().update([np.inf] * 6, DT)


JUNK = [0.0, -1.0, np.nan, np.inf, -np.inf, 1e308, 1e-308]


def test_junk_never_panics():
    for x in JUNK:
        v = np.full(6, x)
        only_value_errors(vs.Integrator, x)
        only_value_errors(vs.Integrator(0.1).update, v)
        only_value_errors(vs.RateEstimator().update, v, v, x)
        only_value_errors(vs.RateEstimator().update, v, v, 0.1, np.full((6, 6), x))
        for m in ("velocity", "acceleration"):
            only_value_errors(vs.KalmanFilter, m, x, x)
            k = vs.KalmanFilter(m)
            only_value_errors(k.update, v, 0.1)
            only_value_errors(k.update, np.ones(6) * x, 1e300)
            t = vs.Tracker(m)
            only_value_errors(t.update, np.ones(6), v, x)
            only_value_errors(t.update, np.ones(6) * 2, v, x)
