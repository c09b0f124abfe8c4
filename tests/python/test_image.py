"""vs.image: render_plane against ViSP 3.5's vpImageSimulator renders, scene renders, file I/O, errors."""

import json
from pathlib import Path

import numpy as np
import pytest

import visual_servoing as vs

DATA = Path(__file__).resolve().parents[1] / "data" / "visp_images"


def refs():
    return json.loads((DATA / "images.json").read_text())


@pytest.mark.parametrize("k", range(4))
def test_render_plane_matches_visp(k):
    j = refs()
    c = j["camera"]
    r = j["renders"][k]
    texture = vs.image.read(DATA / "texture.pgm")
    ours = vs.image.render_plane(
        texture, j["plane_corners"], np.array(r["cMo"]), (c["px"], c["py"], c["u0"], c["v0"]),
        (c["height"], c["width"]), interpolation=r["interpolation"],
    )
    visp = vs.image.read(DATA / r["image"])
    assert ours.shape == visp.shape == (60, 80) and ours.dtype == np.uint8
    # ViSP never draws its last row and column: compare the rest.
    d = np.abs(ours[:-1, :-1].astype(int) - visp[:-1, :-1].astype(int))
    assert (d <= 1).mean() >= 0.99
    assert d.max() <= 1
    assert (visp[-1, :] == 0).all() and (visp[:, -1] == 0).all()


def test_render_scene_depth_and_noise():
    cMo = vs.pose([0, 0, 1.0], [0, 0, 0])
    near = vs.image.polygon([[-0.05, -0.05, -0.2], [0.05, -0.05, -0.2], [0.05, 0.05, -0.2], [-0.05, 0.05, -0.2]], 200)
    far = vs.image.disc([0, 0, 0], [0, 0, 1], 0.2, 100)
    for targets in ([near, far], [far, near]):
        img = vs.image.render(targets, cMo, (400, 400, 160, 120), (240, 320))
        assert img[120, 160] == 200 and img[120, 210] == 100 and img[0, 0] == 0
    a = vs.image.render([far], cMo, (400, 400, 160, 120), (240, 320), noise=3.0, seed=5)
    b = vs.image.render([far], cMo, (400, 400, 160, 120), (240, 320), noise=3.0, seed=5)
    np.testing.assert_array_equal(a, b)
    assert vs.image.dot([0, 0, 0], 2.0, 255).kind == "dot"


def test_read_write_round_trip(tmp_path):
    img = (np.arange(35) * 7 % 256).astype(np.uint8).reshape(5, 7)
    for name in ("a.pgm", "a.png"):
        vs.image.write(tmp_path / name, img)
        np.testing.assert_array_equal(vs.image.read(tmp_path / name), img)
    with pytest.raises(vs.VisualServoingError, match="a.jpg"):
        vs.image.write(tmp_path / "a.jpg", img)
    with pytest.raises(vs.VisualServoingError, match="missing"):
        vs.image.read(tmp_path / "missing.pgm")


def test_bad_inputs():
    tex = np.zeros((4, 4), np.uint8)
    corners = [[-0.2, -0.2, 0], [0.2, -0.2, 0], [0.2, 0.2, 0], [-0.2, 0.2, 0]]
    cMo = vs.pose([0, 0, 1.0], [0, 0, 0])
    args = (cMo, (200, 200, 40, 30), (60, 80))
    with pytest.raises(vs.ShapeError, match="texture"):
        vs.image.render_plane(tex.astype(np.float64), corners, *args)
    with pytest.raises(vs.ShapeError, match="texture"):
        vs.image.render_plane(np.zeros((2, 2, 3), np.uint8), corners, *args)
    with pytest.raises(vs.VisualServoingError, match="texture"):
        vs.image.render_plane(np.zeros((0, 4), np.uint8), corners, *args)
    with pytest.raises(vs.ShapeError, match="corners"):
        vs.image.render_plane(tex, corners[:3], *args)
    with pytest.raises(vs.NonFiniteError, match="corners"):
        vs.image.render_plane(tex, [[np.nan, 0, 0]] + corners[1:], *args)
    with pytest.raises(vs.VisualServoingError, match="corners"):
        vs.image.render_plane(tex, corners[:3] + [[-0.2, 0.2, 0.1]], *args)
    with pytest.raises(vs.VisualServoingError, match="interpolation"):
        vs.image.render_plane(tex, corners, *args, interpolation="cubic")
    bad = cMo.copy()
    bad[0, 3] = np.inf
    with pytest.raises(vs.VisualServoingError, match="cMo"):
        vs.image.render_plane(tex, corners, bad, (200, 200, 40, 30), (60, 80))
    with pytest.raises(vs.VisualServoingError, match="image size"):
        vs.image.render_plane(tex, corners, cMo, (200, 200, 40, 30), (0, 80))
    with pytest.raises(vs.VisualServoingError, match="samples"):
        vs.image.render([], cMo, (200, 200, 40, 30), (60, 80), samples=0)
    # A plane behind the camera draws nothing.
    behind = vs.pose([0, 0, -1.0], [0, 0, 0])
    assert not vs.image.render_plane(np.full((4, 4), 9, np.uint8), corners, behind, (200, 200, 40, 30), (60, 80)).any()
