"""simulate_points, simulate_lines and simulate_batch: the fixed names, the row convention, agreement with a
Python loop over the bindings, failures kept as results."""

import threading
import time

import numpy as np
import pytest

import visual_servoing as vs

from conftest import project

LAWS = ["ibvs", "pbvs_cdtc", "pbvs_cto", "2.5d", "2.5d_second"]


@pytest.mark.parametrize("law", LAWS)
def test_every_law_converges_on_scenario_a(scenario, law):
    P, cMo, cdMo = scenario
    r = vs.simulate_points(P, cMo, cdMo, law)
    assert r.status == "completed" and r.status_kind == "completed" and r.stop_iteration is None
    n = 400
    assert r.velocity.shape == (n, 6) and r.cMo.shape == (n, 4, 4)
    assert r.error.shape == r.features.shape == (n, r.desired.size)
    np.testing.assert_allclose(r.error, r.features - r.desired, atol=1e-12)
    assert r.error_norm[-1] < 1e-3
    np.testing.assert_allclose(r.final_cMo, cdMo, atol=2e-3)
    # Row i is the state before the i-th velocity: cMo[i+1] = exp(v_i dt)⁻¹ cMo[i].
    for i in (0, 1, 200):
        np.testing.assert_allclose(r.cMo[i + 1], np.linalg.inv(vs.exp_se3(r.velocity[i], 0.04)) @ r.cMo[i], atol=1e-12)
    np.testing.assert_allclose(r.cMo[0], cMo, atol=1e-15)


def test_iterations_to_1e_3_match_visp(scenario):
    # ViSP 3.5's runs of scenario A (crates/vs-core/tests/data/visp_run_A_*.json, also checked in Rust).
    P, cMo, cdMo = scenario
    want = {("ibvs", "current"): 314, ("ibvs", "desired"): 348, ("ibvs", "mean"): 351}
    for (law, interaction), k in want.items():
        assert vs.simulate_points(P, cMo, cdMo, law, interaction).first_below(1e-3) == k


def test_ibvs_matches_a_python_loop_over_the_bindings(scenario):
    P, cMo, cdMo = scenario
    for interaction in ("current", "desired", "mean"):
        r = vs.simulate_points(P, cMo, cdMo, "ibvs", interaction, gain=0.5, dt=0.04, iterations=50)
        servo, des, M = vs.Servo(0.5, interaction), project(P, cdMo), cMo.copy()
        for k in range(50):
            v = servo.step_points(project(P, M), des)
            np.testing.assert_allclose(v, r.velocity[k], atol=1e-12)
            M = np.linalg.inv(vs.exp_se3(v, 0.04)) @ M


def test_behind_the_camera_at_the_start_raises(scenario):
    P, _, cdMo = scenario
    with pytest.raises(vs.DegenerateGeometryError, match=r"cMo: point 0 of the object is behind the camera there"):
        vs.simulate_points(P, vs.pose([0, 0, -0.5], [0, 0, 0]), cdMo, "ibvs")


def test_a_point_passing_behind_the_camera_keeps_the_partial_run(scenario):
    P, cMo, _ = scenario
    r = vs.simulate_points(P, cMo, vs.pose([0, 0, 0.01], [0, 0, 0]), "ibvs", gain=60.0)
    assert r.status_kind == "point_behind_camera"
    assert "behind the camera at iteration" in r.status
    assert r.stop_iteration == len(r) and r.behind_point is not None
    assert r.velocity.shape == (len(r), 6) and len(r) < 400
    assert not r.completed


def test_options(scenario):
    P, cMo, cdMo = scenario
    r = vs.simulate_points(P, cMo, cdMo, "ibvs", stop_error=1e-3)
    assert r.status_kind == "converged" and r.stop_iteration == 314 and r.status == "converged at iteration 314"
    noisy = vs.simulate_points(P, cMo, cdMo, "ibvs", noise=0.5, seed=3)
    again = vs.simulate_points(P, cMo, cdMo, "ibvs", noise=0.5, seed=3)
    np.testing.assert_array_equal(noisy.velocity, again.velocity)
    assert not np.array_equal(noisy.velocity, vs.simulate_points(P, cMo, cdMo, "ibvs").velocity)
    cont = vs.simulate_points(P, cMo, cdMo, "pbvs_cdtc", integration="continuous", substeps=2)
    c = cont.camera_centres()
    d = (c[-1] - c[0]) / np.linalg.norm(c[-1] - c[0])
    off = c - c[0] - np.outer((c - c[0]) @ d, d)
    assert np.abs(off).max() < 1e-5  # the camera centre moves on a straight line
    g = vs.simulate_points(P, cMo, cdMo, "ibvs", gain=vs.Gain.adaptive(2.0, 0.5, 10.0))
    assert g.gain is not None and g.gain[0] < g.gain[-1]
    assert vs.simulate_points(P, cMo, cdMo, "2.5d_second").law == "2.5d_second"
    cam = vs.Camera(600, 600, 320, 240, 640, 480)
    uv = vs.simulate_points(P, cMo, cdMo, "ibvs", camera=cam).image_points()
    assert uv.shape == (401, 4, 2)
    with pytest.raises(ValueError, match="law is invalid: must be one of"):
        vs.simulate_points(P, cMo, cdMo, "visual")
    with pytest.raises(ValueError, match="interaction must be"):
        vs.simulate_points(P, cMo, cdMo, "ibvs", "average")
    with pytest.raises(ValueError, match="dt is invalid"):
        vs.simulate_points(P, cMo, cdMo, "ibvs", dt=0)
    with pytest.raises(ValueError, match=r"points: expected shape \(n, 3\)"):
        vs.simulate_points(P[:, :2], cMo, cdMo, "ibvs")


def test_result_helpers(scenario):
    P, cMo, cdMo = scenario
    r = vs.simulate_points(P, cMo, cdMo, "pbvs_cdtc")
    s = r.summary()
    assert s["iterations_to_tol"] == r.first_below(1e-3) and s["peak_w_deg_s"] > 0
    c = r.camera_centres()
    np.testing.assert_allclose(c[-1], 0, atol=1e-3)  # ends at the desired camera centre
    uv = r.image_points()
    np.testing.assert_allclose(uv[-1], r.desired_image_points(), atol=0.5)


def test_lines_converge_with_the_desired_interaction(scenario):
    P, cMo, cdMo = scenario
    r = vs.simulate_lines(P, cMo, cdMo, "desired")
    assert r.status == "completed" and r.feature_kind == "lines"
    assert r.features.shape == (400, 8) and r.error_norm[-1] < 1e-3
    np.testing.assert_allclose(r.final_cMo, cdMo, atol=2e-3)
    with pytest.raises(ValueError, match="behind the camera"):
        vs.simulate_lines(P, vs.pose([0, 0, -1], [0, 0, 0]), cdMo)


def test_batch_in_threads_and_errors_kept(scenario):
    P, cMo, cdMo = scenario
    runs = [dict(points=P, cMo=cMo, cdMo=cdMo, law=law) for law in LAWS]
    runs.append(dict(points=P, cMo=vs.pose([0, 0, -1], [0, 0, 0]), cdMo=cdMo, law="ibvs"))
    out = vs.simulate_batch(runs, workers=2, keep_going=True)
    assert [r.law for r in out[:-1]] == LAWS
    assert isinstance(out[-1], ValueError)
    with pytest.raises(ValueError):
        vs.simulate_batch(runs, workers=1)


def test_batch_progress_bar_counts_every_run(scenario, capsys):
    import tqdm  # noqa: F401  (the test extra installs it)
    P, cMo, cdMo = scenario
    runs = [dict(points=P, cMo=cMo, cdMo=cdMo, law="ibvs", iterations=5)] * 3
    for workers in (1, 2):
        out = vs.simulate_batch(runs, workers=workers, progress=True)
        err = capsys.readouterr().err
        assert len(out) == 3 and "simulate_batch" in err and "3/3" in err
    vs.simulate_batch(runs, workers=1, progress=False)
    assert capsys.readouterr().err == ""


def test_invalid_settings_are_rejected_with_their_name(scenario):
    P, cMo, cdMo = scenario
    for kw, msg in ((dict(noise=-1.0), "noise is invalid: must be finite and ≥ 0, got -1"),
                    (dict(noise=np.nan), "noise is invalid: must be finite"),
                    (dict(stop_error=np.nan), "stop_error is invalid: must be finite and ≥ 0"),
                    (dict(integration="rk45"), "integration is invalid: must be"),
                    (dict(integration="continuous", substeps=0), r"substeps is invalid: must be in 1\.\.=10000, got 0")):
        with pytest.raises(ValueError, match=msg):
            vs.simulate_points(P, cMo, cdMo, "ibvs", **kw)
    with pytest.raises(ValueError, match="tol is invalid: must be finite and ≥ 0, got -1"):
        vs.convergence_map(P, cMo[None], cdMo, "ibvs", tol=-1.0)
    with pytest.raises(ValueError, match="noise is invalid: must be finite"):
        vs.calibration_study(P, cMo, cdMo, "ibvs", runs=2, noise=-1.0)


def test_the_simulation_releases_the_gil(scenario):
    P, cMo, cdMo = scenario
    ticks = []
    done = threading.Event()

    def ticker():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.0005)

    t = threading.Thread(target=ticker)
    t.start()
    try:
        for _ in range(3):
            vs.simulate_points(P, cMo, cdMo, "ibvs", iterations=20000)
    finally:
        done.set()
        t.join()
    assert len(ticks) > 5  # the other thread ran while Rust looped


def test_rust_batch_studies(scenario):
    P, cMo, cdMo = scenario
    initial = np.array([cMo, vs.pose([0, 0, 1.0], [0, 0, np.pi]), vs.pose([0.05, 0, 0.8], [0, 0, 0.3])])
    calls = []
    out = vs.convergence_map(P, initial, cdMo, "ibvs", progress=lambda d, n: calls.append((d, n)))
    assert len(out) == 3 and out.converged.dtype == bool
    assert out.converged[0] and out.iterations[0] == vs.simulate_points(P, cMo, cdMo, "ibvs").first_below(1e-3)
    assert not out.converged[1]  # a rotation of π about the optical axis: IBVS retreats
    assert calls[-1] == (3, 3)
    a = vs.calibration_study(P, cMo, cdMo, "ibvs", runs=20, focal=0.05, depth=0.2, seed=7)
    b = vs.calibration_study(P, cMo, cdMo, "ibvs", runs=20, focal=0.05, depth=0.2, seed=7)
    np.testing.assert_array_equal(a.final_error, b.final_error)
    assert len(a) == 20 and 0 <= a.converged_fraction <= 1
    with pytest.raises(ValueError, match=r"initial: expected shape \(N, 4, 4\)"):
        vs.convergence_map(P, np.zeros((2, 3, 4)), cdMo, "ibvs")
    with pytest.raises(ValueError, match="focal is invalid: must be finite"):
        vs.calibration_study(P, cMo, cdMo, "ibvs", focal=-1.0)
    with pytest.raises(ZeroDivisionError):  # an error in the progress callback stops the batch
        vs.convergence_map(P, np.repeat(initial, 200, axis=0), cdMo, "ibvs", progress=lambda d, n: 1 / 0)


def test_ctrl_c_cancels_a_rust_batch(scenario):
    import os
    import signal

    P, cMo, cdMo = scenario
    initial = np.repeat(cMo[None], 20000, axis=0)
    timer = threading.Timer(0.2, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    t0 = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        vs.convergence_map(P, initial, cdMo, "ibvs", tol=0.0, progress=False)
    assert time.perf_counter() - t0 < 5.0
    timer.join()


def test_image_points_are_nan_behind_the_camera(scenario):
    P, _, cdMo = scenario
    # IBVS with L_{s*} from a 160° rotation about the optical axis: a point passes behind the camera.
    r = vs.simulate_points(P, vs.pose([0, 0, 0.9], np.radians([0, 0, 160])), cdMo, "ibvs", "desired")
    assert r.status_kind == "point_behind_camera"
    uv = r.image_points()
    X = np.einsum("kij,nj->kni", r.poses()[:, :3, :3], P) + r.poses()[:, None, :3, 3]
    behind = X[..., 2] <= 0
    assert behind.any() and np.isnan(uv[behind]).all() and np.isfinite(uv[~behind]).all()
