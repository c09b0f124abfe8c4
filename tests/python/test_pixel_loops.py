"""Loops through rendered images: photometric servoing (vs.simulate_photometric) and IBVS on rendered discs
(vs.simulate_points_rendered), their records, and errors naming the input."""

import numpy as np
import pytest

import visual_servoing as vs
from visual_servoing.figures import PLANE_CORNERS, photometric_run, texture


def test_photometric_converges_from_a_displaced_start():
    r = photometric_run()
    assert r.status_kind == "completed" and len(r) == 150
    t, deg = r.pose_error()
    assert t < 1e-4 and deg < 0.01, (t, deg)
    assert r.error_norm[-1] < 1e-3 * r.error_norm[0]
    assert r.mse.shape == (150,) and r.velocity.shape == (150, 6) and r.cMo.shape == (150, 4, 4)
    np.testing.assert_allclose(r.mse, r.error_norm ** 2 / r.pixels, rtol=1e-12)
    for im in (r.initial_image, r.desired_image, r.final_image):
        assert im.shape == (120, 160) and im.dtype == np.uint8
    assert np.abs(r.final_image.astype(int) - r.desired_image).max() <= 1
    assert np.abs(r.initial_image.astype(int) - r.desired_image).max() > 50
    # The desired image is the renderer's at cdMo.
    want = vs.image.render_plane(texture(), PLANE_CORNERS, r.cdMo, (300.0, 300.0, 80.0, 60.0), (120, 160))
    np.testing.assert_array_equal(r.desired_image, want)


def test_photometric_bad_input_names_it():
    cdMo = vs.pose([0.0, 0.0, 0.6], [0.0, 0.0, 0.0])
    args = (texture(), PLANE_CORNERS, cdMo, cdMo, (300.0, 300.0, 80.0, 60.0), (120, 160))
    with pytest.raises(ValueError, match="dt"):
        vs.simulate_photometric(*args, dt=-1.0)
    with pytest.raises(ValueError, match="hessian|H source"):
        vs.simulate_photometric(*args, hessian="mean")
    with pytest.raises(vs.ShapeError, match="texture"):
        vs.simulate_photometric(texture().astype(float), *args[1:])
    away = vs.pose([5.0, 0.0, 0.6], [0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="not in view"):
        vs.simulate_photometric(texture(), PLANE_CORNERS, cdMo, away, (300.0, 300.0, 80.0, 60.0), (120, 160))


def test_rendered_discs_follow_the_analytic_run():
    cMo, cdMo = vs.scenario.poses_a()
    kw = dict(gain=1.5, iterations=120, camera=vs.Camera(400.0, 400.0, 160.0, 120.0, 320, 240))
    r = vs.simulate_points_rendered(vs.scenario.square(), cMo, cdMo, **kw)
    a = vs.simulate_points(vs.scenario.square(), cMo, cdMo, "ibvs", **kw)
    assert r.status_kind == "completed" and len(r) == len(a) == 120
    assert r.centroids.shape == r.ellipse_centres.shape == r.centre_images.shape == (120, 4, 2)
    assert r.centroid_bias("ellipse").max() < 0.1
    assert r.centroid_bias("centre").max() > 0.1  # the perspective bias of a disc's centre
    # The centres' images are the analytic points' pixels at the rendered run's poses.
    P = r.cMo
    X = np.einsum("kij,nj->kni", P[:, :3, :3], r.points) + P[:, None, :3, 3]
    np.testing.assert_allclose(r.centre_images, r.camera.pixel((X[..., :2] / X[..., 2:]).reshape(-1, 2)).reshape(120, 4, 2),
                               atol=1e-9)
    assert np.abs(r.final_cMo[:3, 3] - a.final_cMo[:3, 3]).max() < 1e-4
    assert np.abs(r.image_points()[:-1] - r.centroids).max() < 1.0


def test_rendered_tracking_loss_is_a_status():
    _, cdMo = vs.scenario.poses_a()
    r = vs.simulate_points_rendered(vs.scenario.square(), cdMo, cdMo, iterations=5, target_twist=[2.0, 0, 0, 0, 0, 0])
    assert r.status_kind == "failed" and "lost" in r.status and r.stop_iteration == 1
    assert len(r) == 1 and r.centroids.shape == (1, 4, 2)
    with pytest.raises(ValueError, match="radius"):
        vs.simulate_points_rendered(vs.scenario.square(), cdMo, cdMo, radius=0.0)
