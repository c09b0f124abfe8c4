"""The package as installed: version, py.typed, stubs complete (mypy.stubtest), submodules importable."""

import subprocess
import sys
from pathlib import Path


import visual_servoing as vs


def test_py_typed_and_stubs_ship():
    root = Path(vs.__file__).parent
    assert (root / "py.typed").exists()
    assert (root / "_vs.pyi").exists()


def test_submodules_import_by_name():
    from visual_servoing.interaction import point
    from visual_servoing.features import line
    from visual_servoing.moments import polygon

    assert point(0, 0, 1).shape == (2, 6) and line(0, 0, 0, 0, 1).dim == 2 and polygon([[0, 0], [1, 0], [0, 1]]).area == 0.5


def test_public_names():
    for name in ("theta_u", "rotation", "pose", "twist_transform", "exp_se3", "simulate_points", "Robot", "Servo",
                 "Task", "Result", "Moments", "Feature", "Gain", "Camera", "VisualServoingError"):
        assert hasattr(vs, name), name
    for name in ("point", "line", "theta_u", "point_3d", "moment", "centered_moment", "area", "centroid",
                 "orientation", "segment", "ellipse", "circle", "sphere", "cylinder", "point_polar",
                 "vanishing_point", "point_3d", "log_depth", "plane", "range", "translation"):
        assert callable(getattr(vs.interaction, name)), name
    assert issubclass(vs.VisualServoingError, ValueError)


def test_stubs_match_the_compiled_module():
    out = subprocess.run([sys.executable, "-m", "mypy.stubtest", "visual_servoing._vs"], capture_output=True,
                         text=True, timeout=300)
    assert out.returncode == 0, out.stdout + out.stderr
