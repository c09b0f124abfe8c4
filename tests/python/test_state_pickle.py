"""Pickles of the stateful tracking and estimation classes are their (configuration, state) parts as JSON,
rebuilt through the Rust ``from_parts``: an unpickled object continues bit for bit, a tampered state raises
``VisualServoingError``, the pickle stays small whatever the history, and every size from 1 to 16 works."""

import inspect
import json
import pickle

import numpy as np
import pytest

import visual_servoing as vs

DT = 0.04


def roundtrip(x):
    return pickle.loads(pickle.dumps(x))


def same(a, b):
    """Bit-identical arrays (or scalars)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    assert a.shape == b.shape and a.tobytes() == b.tobytes()


def makers(dim, rng):
    """(name, constructor, one update, read-outs) for each class at size dim."""
    e = rng.standard_normal((32, dim))
    v = 1e-2 * rng.standard_normal((32, dim))
    J = np.eye(dim) + 0.1 * rng.standard_normal((dim, dim))
    L0 = rng.standard_normal((dim, 6))
    dr = 1e-2 * rng.standard_normal((32, 6))
    x0 = 0.2 * rng.standard_normal((32, dim, 2))
    tw = 0.1 * rng.standard_normal((32, 6))
    return [
        ("Integrator", lambda: vs.Integrator(0.05, dim=dim), lambda o, k: o.update(e[k % 32]), ("value",)),
        ("RateEstimator", lambda: vs.RateEstimator(dim=dim), lambda o, k: o.update(e[k % 32], v[k % 32], DT, J),
         ("rate", "pseudo_position")),
        ("KalmanFilter", lambda: vs.KalmanFilter("acceleration", 1e-2, 1e-6, dim=dim),
         lambda o, k: o.update(e[k % 32] + k * DT, DT), ("position", "rate", "acceleration", "covariance")),
        ("Tracker", lambda: vs.Tracker("velocity", 1e-3, 1e-5, dim=dim),
         lambda o, k: o.update(e[k % 32] + k * DT, v[k % 32], DT), ("rate", "raw_rate", "pseudo_position", "position",
                                                                   "covariance")),
        ("OnlineInteraction", lambda: vs.OnlineInteraction(L0, "rls", forgetting=0.98),
         lambda o, k: o.update(L0 @ dr[k % 32] + 1e-5 * e[k % 32], dr[k % 32]), ("L", "residual", "updates")),
        ("DepthEstimator", lambda: vs.DepthEstimator(np.full(dim, 0.5), forgetting=0.9),
         lambda o, k: o.update(x0[k % 32], x0[k % 32] + 1e-3 * x0[(k + 1) % 32], tw[k % 32], DT),
         ("depths", "information")),
    ]


@pytest.mark.parametrize("dim", [1, 3, 6, 16])
def test_unpickled_objects_continue_bit_for_bit(dim):
    for name, make, update, reads in makers(dim, np.random.default_rng(dim)):
        a = make()
        for k in range(500):
            update(a, k)
        b = roundtrip(a)
        assert type(b) is type(a), name
        for r in reads:
            same(getattr(b, r), getattr(a, r))
        for k in range(500, 800):
            same(update(b, k), update(a, k))
        for r in reads:
            same(getattr(b, r), getattr(a, r))


def test_pickles_stay_small_whatever_the_history():
    for name, make, update, _ in makers(6, np.random.default_rng(0)):
        o = make()
        update(o, 0)
        short = len(pickle.dumps(o))
        for k in range(1, 5000):
            update(o, k)
        assert len(pickle.dumps(o)) < 8000, name
        assert abs(len(pickle.dumps(o)) - short) < 1500, name
        assert not hasattr(o, "log")


class Tampered:
    """Pickles as the `from_parts` call of `obj`, with the state edited by `edit(state_dict)`."""

    def __init__(self, obj, edit):
        rebuild, (config, state) = obj.__reduce__()
        state = json.loads(state)
        edit(state)
        self.reduced = (rebuild, (config, json.dumps(state)))

    def __reduce__(self):
        return self.reduced


def rejects(obj, edit, match):
    data = pickle.dumps(Tampered(obj, edit))
    with pytest.raises(vs.VisualServoingError, match=match):
        pickle.loads(data)


def test_tampered_states_raise():
    rng = np.random.default_rng(5)
    objs = {name: make() for name, make, _, _ in makers(3, rng)}
    for name, make, update, _ in makers(3, rng):
        for k in range(50):
            update(objs[name], k)

    def put(path, value):
        def edit(state):
            node = state
            for key in path[:-1]:
                node = node[key]
            node[path[-1]] = value(node[path[-1]]) if callable(value) else value
        return edit

    i, r, kf, t = objs["Integrator"], objs["RateEstimator"], objs["KalmanFilter"], objs["Tracker"]
    rejects(i, put(["integrator", "value", 3], 1.0), "integrator value I is out of range: entries past the size")
    rejects(i, put(["integrator", "value", 0], float("nan")), "expected value at line 1")  # NaN is not JSON
    rejects(r, put(["dim"], 17), "tracked error size needs 17 entries but its capacity is 16")
    rejects(r, put(["estimator", "previous"], None), "must be 0 before the first measurement")
    ca = ["filter", "ConstantAcceleration"]
    rejects(kf, put(ca + ["p", 4], -1.0), "Kalman covariance is out of range: variances")
    rejects(kf, put(ca + ["p", 1], lambda p: p + 1e-9), "Kalman covariance is out of range: must be symmetric")
    rejects(kf, put(ca + ["initialized"], False), "Kalman state is out of range: must be 0 before")
    rejects(kf, put(["filter"], {"ConstantVelocity": {"x": [0.0] * 32, "p": [0.0] * 4, "initialized": False}}),
            "Kalman state order")
    rejects(t, put(["raw", "previous"], None), "rate estimate ∂ê/∂t is out of range: must be 0 before")
    o, d = objs["OnlineInteraction"], objs["DepthEstimator"]
    rejects(o, put(["l", 3], 1.0), "estimated interaction matrix is out of range: rows past the rows in use")
    rejects(o, put(["residual"], -1.0), "prediction error")
    rejects(o, put(["p", 0], -5.0), "least-squares covariance")
    rejects(d, put(["rho", 1], -2.0), "inverse depth ρ is out of range")
    rejects(d, put(["information", 0], -1.0), "depth information is out of range")
    # Untampered, the same path works.
    for obj in objs.values():
        pickle.loads(pickle.dumps(Tampered(obj, lambda s: None)))


def test_sizes_up_to_16():
    for dim in (1, 3, 16):
        e = np.linspace(0.1, 0.2, dim)
        assert vs.Integrator(0.1, dim=dim).update(e).shape == (dim,)
        assert vs.RateEstimator(dim=dim).update(e, np.zeros(dim), DT).shape == (dim,)
        for model in ("velocity", "acceleration"):
            assert vs.KalmanFilter(model, dim=dim).update(e, DT).shape == (dim,)
            t = vs.Tracker(model, dim=dim)
            assert t.dim == dim and t.update(e, np.zeros(dim), DT).shape == (dim,)
        # A Jacobian of dim rows and as many columns as v_previous has entries (joints, say).
        r = vs.RateEstimator(dim=dim)
        r.update(e, np.zeros(4), DT, J=np.ones((dim, 4)))
        np.testing.assert_allclose(r.update(e + DT, np.full(4, 0.5), DT, J=np.ones((dim, 4))), -np.ones(dim), rtol=1e-12)
        assert vs.OnlineInteraction(np.ones((dim, 6))).rows == dim
        assert vs.DepthEstimator(np.ones(dim)).n == dim
    # The default size (vs_sim's DEFAULT_DIM) is the one the signatures show.
    for cls, made in ((vs.Integrator, vs.Integrator(0.1)), (vs.RateEstimator, vs.RateEstimator()),
                      (vs.KalmanFilter, vs.KalmanFilter()), (vs.Tracker, vs.Tracker())):
        assert inspect.signature(cls).parameters["dim"].default == made.dim == 6
    # The spelled-out signature of the filters shows the Rust defaults (vs_core::tracking::DEFAULT_*).
    k = vs.KalmanFilter()
    for name in ("process_noise", "measurement_noise", "initial_variance"):
        assert inspect.signature(vs.KalmanFilter).parameters[name].default == getattr(k, name), name
        assert inspect.signature(vs.Tracker).parameters[name].default == getattr(k, name), name
    for make in (lambda: vs.Integrator(0.1, dim=17), lambda: vs.RateEstimator(dim=17),
                 lambda: vs.KalmanFilter(dim=17), lambda: vs.Tracker("acceleration", dim=17)):
        with pytest.raises(vs.VisualServoingError, match="tracked error size needs 17 entries but its capacity is 16"):
            make()
    with pytest.raises(vs.VisualServoingError, match="tracked error size"):
        vs.Integrator(0.1, dim=0)
    with pytest.raises(vs.VisualServoingError, match="capacity is 16"):
        vs.OnlineInteraction(np.ones((17, 6)))
    with pytest.raises(vs.VisualServoingError, match="capacity is 16"):
        vs.DepthEstimator(np.ones(17))
