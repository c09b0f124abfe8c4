"""``visual_servoing.interaction``: the interaction matrices ``L_s`` of the features, as ``(k, 6)`` arrays.

:mod:`visual_servoing.features` is the one feature namespace; every function here is an alias with the
same name and arguments that returns only the matrix: ``interaction.point(x, y, Z)`` is
``features.point(x, y, Z).L`` (``ṡ = L_s v``, ``v = (v, ω)`` the camera twist in the camera frame).

One exception: :func:`luminance` returns ``(s, L)``. A luminance feature is the image itself (one row per
pixel inside the border), so there is no small feature object to alias, and ``s`` is what a photometric
loop needs along with ``L`` (issue 11 fixes that signature).
"""

from __future__ import annotations

from typing import Any, Callable

import numpy as np

from . import _vs

__all__ = [
    "luminance",
    "point",
    "pixel_point",
    "line",
    "line_from_planes",
    "theta_u",
    "point_3d",
    "translation",
    "segment",
    "ellipse",
    "circle",
    "sphere",
    "cylinder",
    "point_polar",
    "vanishing_point",
    "vanishing_point_from_lines",
    "log_depth",
    "plane",
    "range",
    "affine",
    "moment",
    "centered_moment",
    "area",
    "centroid",
    "orientation",
    "area_normalized",
    "centroid_normalized",
]


def _alias(name: str) -> Callable[..., np.ndarray]:
    feature = getattr(_vs.features, name)

    def interaction(*args: Any, **kwargs: Any) -> np.ndarray:
        return feature(*args, **kwargs).L

    interaction.__name__ = interaction.__qualname__ = name
    interaction.__doc__ = (
        f"``L_s`` (k, 6) of :func:`visual_servoing.features.{name}` (same arguments): "
        f"``features.{name}(...).L``.\n\n{feature.__doc__ or ''}"
    )
    return interaction


def luminance(
    image: Any, Z: Any, intrinsics: tuple[float, float, float, float], border: int = _vs.DEFAULT_LUMINANCE_BORDER
) -> tuple[np.ndarray, np.ndarray]:
    """``(s, L)`` of the luminance feature (ViSP's ``vpFeatureLuminance``, Collewet & Marchand).

    ``image``: ``(h, w)`` array (uint8 or float; read as float64). ``Z``: the depth, a float or an ``(h, w)``
    depth map. ``intrinsics = (px, py, u0, v0)``. ``s`` (n,): the pixels ``I(i, j)`` of rows
    ``border..h − border`` and columns ``border..w − border``, row by row; ``L`` (n, 6):
    ``L_I = −(I_x L_x + I_y L_y)`` with ViSP's 7-tap gradient, so ``border ≥ 3`` (default 10, ViSP's).
    """
    return _vs.luminance(image, Z, intrinsics, border)


point = _alias("point")
pixel_point = _alias("pixel_point")
line = _alias("line")
line_from_planes = _alias("line_from_planes")
theta_u = _alias("theta_u")
point_3d = _alias("point_3d")
translation = _alias("translation")
segment = _alias("segment")
ellipse = _alias("ellipse")
circle = _alias("circle")
sphere = _alias("sphere")
cylinder = _alias("cylinder")
point_polar = _alias("point_polar")
vanishing_point = _alias("vanishing_point")
vanishing_point_from_lines = _alias("vanishing_point_from_lines")
log_depth = _alias("log_depth")
plane = _alias("plane")
range = _alias("range")  # noqa: A001 - the feature's name
affine = _alias("affine")
moment = _alias("moment")
centered_moment = _alias("centered_moment")
area = _alias("area")
centroid = _alias("centroid")
orientation = _alias("orientation")
area_normalized = _alias("area_normalized")
centroid_normalized = _alias("centroid_normalized")
