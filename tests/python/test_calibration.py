"""Pose estimation (both planar candidates, pixels, RANSAC, refinement) and hand-eye calibration."""

import numpy as np
import pytest

import visual_servoing as vs

SQUARE = vs.scenario.square()


def project(P, cMo):
    X = P @ cMo[:3, :3].T + cMo[:3, 3]
    return X[:, :2] / X[:, 2:]


def test_planar_pose_has_both_candidates():
    cMo = vs.pose([0.05, -0.02, 0.6], [0.3, -0.2, 0.1])
    r = vs.estimate_pose(project(SQUARE, cMo), SQUARE)
    assert r.coplanar and r.alternative is not None and len(r.candidates) == 2
    assert np.abs(r.cMo - cMo).max() < 1e-9 and r.residual < 1e-12 and r.start.startswith("homography")
    assert r.alternative.residual >= r.residual and r.inliers is None


def test_pixels_ransac_and_refine():
    rng = np.random.default_rng(1)
    P = rng.uniform(-0.2, 0.2, (30, 3))
    cMo = vs.pose([0.02, 0.01, 1.0], [0.1, 0.2, -0.3])
    cam = vs.Camera()
    uv = cam.pixel(project(P, cMo))
    K = np.array([[800, 0, 320], [0, 800, 240], [0, 0, 1.0]])
    r = vs.estimate_pose(uv, P, K)
    assert not r.coplanar and r.start == "dlt" and np.abs(r.cMo - cMo).max() < 1e-8
    r2 = vs.estimate_pose(uv, P, intrinsics=(800, 800, 320, 240))
    np.testing.assert_allclose(r2.cMo, r.cMo, atol=1e-12)
    bad = uv.copy()
    bad[:5] += 40.0
    rr = vs.estimate_pose(bad, P, K, ransac=2.0, seed=3)
    assert rr.inliers is not None and not rr.inliers[:5].any() and rr.inliers[5:].all() and rr.trials >= 1
    assert np.abs(rr.cMo - cMo).max() < 1e-8
    rf = vs.refine_pose(uv, P, vs.pose([0.0, 0.0, 0.9], [0.1, 0.15, -0.25]), K)
    assert rf.start == "given" and np.abs(rf.cMo - cMo).max() < 1e-8


def test_pose_errors():
    with pytest.raises(vs.VisualServoingError, match="point correspondences"):
        vs.estimate_pose(np.zeros((3, 2)), np.zeros((3, 3)))
    with pytest.raises(vs.VisualServoingError, match="not both"):
        vs.estimate_pose(np.zeros((4, 2)), SQUARE, np.eye(3), intrinsics=(1, 1, 0, 0))
    with pytest.raises(vs.VisualServoingError, match="collinear"):
        vs.estimate_pose(np.zeros((4, 2)), np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0.0]]))
    with pytest.raises(vs.VisualServoingError, match="threshold"):
        vs.estimate_pose(project(SQUARE, vs.pose([0, 0, 1], [0, 0, 0])), SQUARE, ransac=-1.0)


def stations(n=6):
    return [vs.pose([0.5 + 0.05 * k, 0.1 * np.sin(k), 0.5], [3.0 + 0.1 * k, 0.2 * np.cos(k), 0.3 * k]) for k in range(n)]


def test_hand_eye_in_and_to_hand():
    eMc = vs.pose([0.02, -0.01, 0.1], [0.1, 0.2, -1.5])
    fMo = vs.pose([0.6, 0.1, 0.0], [3.1, 0.0, 0.0])
    fMe = np.array(stations())
    cMo = np.array([np.linalg.inv(f @ eMc) @ fMo for f in fMe])
    cal = vs.calibrate_eye_in_hand(fMe, cMo)
    assert np.abs(cal.eMc - eMc).max() < 1e-9 and np.abs(cal.Y - fMo).max() < 1e-9 and cal.translation_rms < 1e-9
    with pytest.raises(AttributeError):
        cal.fMc
    fMc = vs.pose([1.0, 0.2, 0.8], [2.5, 0.3, 0.1])
    eMo = vs.pose([0.0, 0.0, 0.05], [0.0, 0.0, 0.4])
    cMo2 = np.array([np.linalg.inv(fMc) @ f @ eMo for f in fMe])
    cal2 = vs.calibrate_eye_to_hand(fMe, cMo2)
    assert np.abs(cal2.fMc - fMc).max() < 1e-9 and np.abs(cal2.Y - eMo).max() < 1e-9
    with pytest.raises(vs.VisualServoingError, match="fMe"):
        vs.calibrate_eye_in_hand(fMe[:2], cMo[:2])
