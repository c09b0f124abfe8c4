"""Photometric servoing from Python: ``vs.interaction.luminance`` against ViSP 3.5's ``vpFeatureLuminance``
(``tests/data/visp_images``), the photometric law against a dense solve, PCA/DCT bases, errors naming the
input, pickling."""

import json
import pickle
from pathlib import Path

import numpy as np
import pytest

import visual_servoing as vs

DATA = Path(__file__).resolve().parents[1] / "data" / "visp_images"
CAMERA = (200.0, 200.0, 40.0, 30.0)


def read_pgm(path: Path) -> np.ndarray:
    raw = path.read_bytes()
    tokens, k = [], 0
    while len(tokens) < 4:
        while raw[k : k + 1].isspace():
            k += 1
        start = k
        while not raw[k : k + 1].isspace():
            k += 1
        tokens.append(raw[start:k].decode())
    assert tokens[0] == "P5" and tokens[3] == "255"
    w, h = int(tokens[1]), int(tokens[2])
    return np.frombuffer(raw[k + 1 :], dtype=np.uint8).reshape(h, w)


def references():
    doc = json.loads((DATA / "images.json").read_text())
    return [r for r in doc["renders"] if "luminance" in r]


@pytest.mark.parametrize("ref", references(), ids=lambda r: r["name"])
def test_luminance_matches_visp(ref):
    image = read_pgm(DATA / ref["image"])
    lum = ref["luminance"]
    s, L = vs.interaction.luminance(image, lum["Z"], CAMERA, border=lum["border"])
    assert s.shape == (2400,) and L.shape == (2400, 6)
    np.testing.assert_array_equal(s, np.array(lum["s"]))
    assert np.max(np.abs(L - np.array(lum["L"]))) <= 1e-9
    # The default border is ViSP's; float images and a constant depth map give the same numbers.
    s2, L2 = vs.interaction.luminance(image.astype(np.float32), np.full(image.shape, 0.6), CAMERA)
    np.testing.assert_array_equal(s2, s)
    np.testing.assert_array_equal(L2, L)
    # A non-contiguous view is read as the image it shows.
    wide = np.zeros((60, 160), dtype=np.uint8)
    wide[:, ::2] = image
    np.testing.assert_array_equal(vs.interaction.luminance(wide[:, ::2], 0.6, CAMERA)[1], L)


def test_luminance_errors_name_the_input():
    image = read_pgm(DATA / "render_0_bilinear.pgm")
    with pytest.raises(vs.DegenerateGeometryError, match="luminance Z"):
        vs.interaction.luminance(image, -1.0, CAMERA)
    with pytest.raises(vs.NonFiniteError, match="luminance Z"):
        vs.interaction.luminance(image, np.nan, CAMERA)
    depth = np.full(image.shape, 0.6)
    depth[20, 30] = 0.0
    with pytest.raises(vs.DegenerateGeometryError, match="depth map"):
        vs.interaction.luminance(image, depth, CAMERA)
    with pytest.raises(vs.ShapeError, match="depth map"):
        vs.interaction.luminance(image, np.ones((10, 10)), CAMERA)
    with pytest.raises(vs.VisualServoingError, match="border"):
        vs.interaction.luminance(image, 0.6, CAMERA, border=2)
    with pytest.raises(vs.DegenerateGeometryError, match="region inside the border is empty"):
        vs.interaction.luminance(image, 0.6, CAMERA, border=30)
    with pytest.raises(vs.ShapeError, match="image"):
        vs.interaction.luminance(image.ravel(), 0.6, CAMERA)
    with pytest.raises(vs.ShapeError, match="image"):
        vs.interaction.luminance(image.astype(bool), 0.6, CAMERA)
    with pytest.raises(vs.ShapeError, match="Z"):
        vs.interaction.luminance(image, "far", CAMERA)
    with pytest.raises(vs.VisualServoingError, match="px"):
        vs.interaction.luminance(image, 0.6, (0.0, 200.0, 40.0, 30.0))


def test_photometric_servo_matches_a_dense_solve_and_pickles():
    s, L = vs.interaction.luminance(read_pgm(DATA / "render_1_bilinear.pgm"), 0.6, CAMERA)
    s_star, L_star = vs.interaction.luminance(read_pgm(DATA / "render_0_bilinear.pgm"), 0.6, CAMERA)
    e = s - s_star
    servo = vs.PhotometricServo()  # ViSP's example: λ = 30, μ = 0.01, H at the desired image
    v = servo.step(L_star, e)
    H = L_star.T @ L_star
    want = -30.0 * np.linalg.solve(H + 0.01 * np.diag(np.diag(H)), L_star.T @ e)
    np.testing.assert_allclose(v, want, rtol=1e-10, atol=1e-14)
    d = servo.diagnostics
    assert (d["iteration"], d["rows"], d["rank"], d["mu"]) == (1, 2400, 6, 0.01)
    assert d["cost"] == pytest.approx(float(e @ e))
    again = pickle.loads(pickle.dumps(servo))
    np.testing.assert_array_equal(again.step(L_star, e), servo.step(L_star, e))
    w = np.where(np.arange(2400) % 3 == 0, 0.0, 1.0)
    cur = vs.PhotometricServo(2.0, 0.0, "current", None)
    v = cur.step(L, e, weights=w)
    Lw = L * w[:, None]
    np.testing.assert_allclose(v, -2.0 * np.linalg.solve(L.T @ Lw, Lw.T @ e), rtol=1e-9)
    with pytest.raises(vs.ShapeError, match="photometric e"):
        cur.step(L, e[1:])
    with pytest.raises(vs.VisualServoingError, match="photometric weights"):
        cur.step(L, e, weights=-w)
    with pytest.raises(vs.VisualServoingError, match="photometric H source"):
        vs.PhotometricServo(source="mean")
    with pytest.raises(vs.VisualServoingError, match="gain"):
        vs.PhotometricServo(gain=0.0)


def test_pca_and_dct_bases():
    s, L = vs.interaction.luminance(read_pgm(DATA / "render_0_bilinear.pgm"), 0.6, CAMERA)
    rng = np.random.default_rng(3)
    samples = np.array([s + L @ (1e-3 * rng.standard_normal(6)) for _ in range(12)])
    pca = vs.LuminanceBasis.pca(samples, 4)
    assert len(pca) == 4 and pca.vectors.shape == (4, 2400)
    np.testing.assert_allclose(pca.vectors @ pca.vectors.T, np.eye(4), atol=1e-10)
    np.testing.assert_allclose(pca.mean, samples.mean(axis=0), atol=1e-9)
    np.testing.assert_allclose(pca.coefficients(s), pca.vectors @ (s - pca.mean), atol=1e-9)
    np.testing.assert_allclose(pca.interaction(L), pca.vectors @ L, rtol=1e-12, atol=1e-9)
    dct = vs.LuminanceBasis.dct(40, 60, 3)
    assert dct.vectors.shape == (9, 2400) and not dct.mean.any()
    np.testing.assert_allclose(dct.coefficients(np.ones(2400))[0], np.sqrt(2400))
    with pytest.raises(vs.VisualServoingError, match="PCA components k"):
        vs.LuminanceBasis.pca(samples, 12)
    with pytest.raises(vs.ShapeError, match="subspace s"):
        pca.coefficients(s[1:])
    with pytest.raises(vs.VisualServoingError, match="DCT size k"):
        vs.LuminanceBasis.dct(40, 60, 0)
