"""Blobs from Python: ``vs.image.detect_blobs``, ``vs.image.BlobTracker``, ``vs.image.match_blobs``."""

from __future__ import annotations

import numpy as np
import pytest

import visual_servoing as vs

H, W = 72, 96


def dots(discs, background=10, value=200):
    """Discs (u, v, r) with their edge pixels' coverage from 8 × 8 samples."""
    v, u = np.mgrid[0:H, 0:W].astype(float)
    offsets = (np.arange(8) + 0.5) / 8 - 0.5
    cover = np.zeros((H, W))
    for cu, cv, r in discs:
        c = np.zeros((H, W))
        for a in offsets:
            for b in offsets:
                c += ((u + a - cu) ** 2 + (v + b - cv) ** 2 <= r * r) / 64
        cover = np.maximum(cover, c)
    return np.round(background + (value - background) * cover).astype(np.uint8)


def test_detect_blobs_sub_pixel():
    discs = [(20.3, 15.7, 4.0), (60.55, 40.2, 6.5)]
    img = dots(discs)
    binary = vs.image.detect_blobs(img, threshold=105)
    weighted = vs.image.detect_blobs(img, threshold=105, centroid="intensity", background=10)
    truth = np.array([d[:2] for d in discs])
    assert binary["centroid"].shape == (2, 2) and binary["bbox"].shape == (2, 4)
    assert np.abs(weighted["centroid"] - truth).max() < 0.02
    assert np.abs(binary["centroid"] - truth).max() < 0.3
    assert list(binary["area"]) == list(weighted["area"])
    assert not binary["touches_border"].any()
    dark = vs.image.detect_blobs(255 - img, threshold=150, polarity="dark")
    assert np.allclose(dark["centroid"], binary["centroid"])
    assert vs.image.detect_blobs(img, threshold=105, min_area=200)["centroid"].shape == (0, 2)


def test_tracker_follows_then_reports_loss():
    discs = [[20.0, 20.0, 4.0], [60.0, 30.0, 4.0]]
    tracker = vs.image.BlobTracker(dots(discs), threshold=105, centroid="intensity", background=10, search_radius=10)
    assert len(tracker) == 2
    for _ in range(5):
        discs[0][0] += 1.5
        discs[1][1] -= 1.0
        out = tracker.track(dots(discs))
        assert np.abs(out["centroid"] - np.array([d[:2] for d in discs])).max() < 0.02
    before = tracker.blobs["centroid"].copy()
    with pytest.raises(vs.TrackingError, match="blob 0 is lost"):
        tracker.track(dots([[discs[0][0] + 30, discs[0][1], 4.0], discs[1]]))
    assert np.array_equal(tracker.blobs["centroid"], before)


def test_match_blobs_and_errors():
    blobs = vs.image.detect_blobs(dots([(20, 20, 3), (60, 20, 3), (60, 50, 3), (20, 50, 3)]), threshold=105)
    predicted = np.array([[61.0, 51.0], [19.0, 21.0], [58.0, 22.0], [22.0, 49.0]])
    idx = vs.image.match_blobs(blobs["centroid"], predicted, 5.0)
    assert np.abs(blobs["centroid"][idx] - predicted).max() < 3
    with pytest.raises(vs.TrackingError, match="predicted point 1"):
        vs.image.match_blobs(blobs["centroid"], [[20, 20], [21, 21]], 5.0)
    with pytest.raises(vs.VisualServoingError, match="polarity"):
        vs.image.detect_blobs(np.zeros((4, 4), np.uint8), polarity="grey")
    with pytest.raises(vs.VisualServoingError, match="connectivity"):
        vs.image.detect_blobs(np.zeros((4, 4), np.uint8), connectivity=6)
    with pytest.raises(vs.VisualServoingError, match="blob area bounds"):
        vs.image.detect_blobs(np.zeros((4, 4), np.uint8), min_area=5, max_area=4)
    with pytest.raises(vs.ShapeError, match="image"):
        vs.image.detect_blobs(np.zeros((4, 4)))
