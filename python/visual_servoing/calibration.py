"""Pose estimation and hand-eye calibration (vs-sim's ``pose_estimation`` and ``hand_eye``, in Rust), with
small results: :func:`estimate_pose` / :func:`refine_pose` → :class:`PoseEstimate`,
:func:`calibrate_eye_in_hand` / :func:`calibrate_eye_to_hand` → :class:`HandEyeCalibration`."""

from __future__ import annotations

import dataclasses
from typing import Any, List, Optional, Tuple

import numpy as np

from . import _vs

__all__ = ["PoseEstimate", "HandEyeCalibration", "estimate_pose", "refine_pose", "calibrate_eye_in_hand",
           "calibrate_eye_to_hand"]


@dataclasses.dataclass
class PoseEstimate:
    """``cMo`` (4, 4); ``residual``: RMS reprojection error in the input's units (normalized or pixels);
    ``iterations`` of the refinement; ``condition`` of the interaction matrix at the estimate; ``start``:
    the linear start (``"dlt"``, ``"p3p"``, ``"posit"``, ``"homography0/1"``, ``"given"``);
    ``alternative``: the other pose of the planar ambiguity (or another local minimum), best first;
    ``coplanar``; with RANSAC, ``inliers`` (n,) and ``trials``."""

    cMo: np.ndarray
    residual: float
    iterations: int
    condition: float
    start: str
    alternative: Optional["PoseEstimate"] = None
    coplanar: Optional[bool] = None
    inliers: Optional[np.ndarray] = None
    trials: Optional[int] = None

    @classmethod
    def _of(cls, d: dict) -> "PoseEstimate":
        d = dict(d)
        alt = d.pop("alternative", None)
        inl = d.pop("inliers", None)
        return cls(**d, alternative=None if alt is None else cls._of(alt),
                   inliers=None if inl is None else np.asarray(inl, dtype=bool))

    @property
    def candidates(self) -> List["PoseEstimate"]:
        """The estimate and its alternative, best first."""
        return [self] + ([self.alternative] if self.alternative is not None else [])


def estimate_pose(points_2d: Any, points_3d: Any, K: Any = None, *, intrinsics: Optional[Tuple[float, float, float, float]] = None,
                  ransac: Optional[float] = None, seed: int = 0, **options: Any) -> PoseEstimate:
    """``cMo`` from ``n ≥ 4`` correspondences ``points_2d`` (n, 2) ↔ ``points_3d`` (n, 3): normalized
    coordinates, or pixels with ``K`` (3, 3) or ``intrinsics=(px, py, u0, v0)``. ``ransac=threshold`` (the
    input's units) runs RANSAC (seeded; ``max_trials``, ``confidence``, ``min_inliers``). Other options:
    ``max_iterations``, ``tolerance``, ``coplanarity_tolerance``."""
    return PoseEstimate._of(_vs.estimate_pose(points_2d, points_3d, K, intrinsics=intrinsics, ransac=ransac,
                                              seed=seed, **options))


def refine_pose(points_2d: Any, points_3d: Any, cMo: Any, K: Any = None, *,
                intrinsics: Optional[Tuple[float, float, float, float]] = None, **options: Any) -> PoseEstimate:
    """Refines ``cMo`` by virtual visual servoing (Gauss–Newton on the reprojection error)."""
    return PoseEstimate._of(_vs.refine_pose(points_2d, points_3d, cMo, K, intrinsics=intrinsics, **options))


@dataclasses.dataclass
class HandEyeCalibration:
    """``X`` the camera mount (``eMc`` eye-in-hand, ``fMc`` eye-to-hand), ``Y`` the target (``fMo`` or
    ``eMo``), ``linear`` the linear estimate of ``X``, RMS residuals (m, rad), refinement iterations."""

    X: np.ndarray
    Y: np.ndarray
    linear: np.ndarray
    translation_rms: float
    rotation_rms: float
    iterations: int
    setup: str

    @property
    def eMc(self) -> np.ndarray:
        if self.setup != "eye_in_hand":
            raise AttributeError("an eye-to-hand calibration has fMc, not eMc")
        return self.X

    @property
    def fMc(self) -> np.ndarray:
        if self.setup != "eye_to_hand":
            raise AttributeError("an eye-in-hand calibration has eMc, not fMc")
        return self.X


def calibrate_eye_in_hand(fMe: Any, cMo: Any, **options: Any) -> HandEyeCalibration:
    """``eMc`` (and the target's ``fMo``) from robot poses ``fMe`` (N, 4, 4) and camera poses ``cMo``."""
    d = _vs.calibrate_eye_in_hand(fMe, cMo, **options)
    return HandEyeCalibration(d["eMc"], d["fMo"], d["linear"], d["translation_rms"], d["rotation_rms"],
                              d["iterations"], "eye_in_hand")


def calibrate_eye_to_hand(fMe: Any, cMo: Any, **options: Any) -> HandEyeCalibration:
    """``fMc`` (and the target's ``eMo``) from robot poses ``fMe`` (N, 4, 4) and camera poses ``cMo``."""
    d = _vs.calibrate_eye_to_hand(fMe, cMo, **options)
    return HandEyeCalibration(d["fMc"], d["eMo"], d["linear"], d["translation_rms"], d["rotation_rms"],
                              d["iterations"], "eye_to_hand")
