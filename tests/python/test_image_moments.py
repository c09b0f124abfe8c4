"""Dense moments of image regions (``vs.moments.image``) against ViSP 3.5's ``DENSE_FULL_OBJECT``."""

from __future__ import annotations

import json
import pickle
from pathlib import Path

import numpy as np
import pytest

import visual_servoing as vs

DATA = Path(__file__).resolve().parents[1] / "data" / "visp_images"
REFS = json.loads((DATA / "images.json").read_text())
CAM = tuple(float(REFS["camera"][k]) for k in ("px", "py", "u0", "v0"))


def read_pgm(path: Path) -> np.ndarray:
    raw = path.read_bytes()
    fields = raw.split(maxsplit=4)
    assert fields[0] == b"P5" and fields[3] == b"255"
    w, h = int(fields[1]), int(fields[2])
    return np.frombuffer(raw[-w * h :], dtype=np.uint8).reshape(h, w)


@pytest.mark.parametrize("case", REFS["dense_moments"], ids=lambda c: c["name"])
def test_binary_regions_match_visp(case):
    image = read_pgm(DATA / case["image"])
    mo = vs.moments.image(image, case["threshold"], CAM, order=case["order"])
    for i, j, value in case["m_ij"]:
        assert abs(mo.m(i, j) - value) <= 1e-12, (i, j)
    assert mo.kind == "polygon"  # a dense region: the dense interaction matrices apply


def test_views_and_weights():
    image = read_pgm(DATA / "binary_0.pgm")
    mo = vs.moments.image(image, 128, CAM)
    # A non-contiguous view of a larger array reads the same pixels.
    padded = np.zeros((image.shape[0], 2 * image.shape[1]), dtype=np.uint8)
    padded[:, ::2] = image
    assert vs.moments.image(padded[:, ::2], 128, CAM).m(2, 0) == mo.m(2, 0)
    # Grayscale weights: 255 weighs 1, so the binary image gives the same moments.
    assert vs.moments.image(image, None, CAM).m(1, 1) == mo.m(1, 1)
    assert vs.moments.image(255 - image, None, CAM, background="white").area == mo.area
    # The moment features take it like a polygon's moments.
    f = vs.features.area(mo, 0.0, 0.0, 1 / 0.6)
    assert f.L.shape == (1, 6) and np.all(np.isfinite(f.L))
    assert mo.vertices.shape == (0, 2)
    again = pickle.loads(pickle.dumps(mo))
    assert again.m(3, 0) == mo.m(3, 0) and again.area == mo.area


@pytest.mark.parametrize(
    ("image", "kwargs", "error", "match"),
    [
        (np.zeros((60, 80), dtype=np.float64), {}, vs.ShapeError, "image: expected a \\(height, width\\) uint8 array"),
        (np.zeros((60, 80, 3), dtype=np.uint8), {}, vs.ShapeError, "image: expected a \\(height, width\\) uint8 array"),
        ([[0, 255]], {}, vs.ShapeError, "image: expected a \\(height, width\\) uint8 array"),
        (np.zeros((0, 80), dtype=np.uint8), {}, vs.VisualServoingError, "image: image size"),
        (np.zeros((60, 80), dtype=np.uint8), {}, vs.DegenerateGeometryError, "image region"),
        (np.full((60, 80), 255, dtype=np.uint8), {"order": 7}, vs.VisualServoingError, "moment order"),
        (np.full((60, 80), 255, dtype=np.uint8), {"threshold": None, "background": "grey"}, vs.VisualServoingError,
         "background"),
    ],
)
def test_bad_input_names_it(image, kwargs, error, match):
    args = {"threshold": 128, **kwargs}
    with pytest.raises(error, match=match):
        vs.moments.image(image, args.pop("threshold"), CAM, **args)
