"""visual_servoing — visual servoing with a Rust core.

numpy in, numpy out; poses are 4×4 float64 arrays (``cMo`` maps object points into the camera frame);
twists are ``(v, ω)``, linear part first, in the frame their name says; errors are ``e = s − s*`` and laws
``v = −λ …``. Bad input raises :class:`VisualServoingError`, a subclass of :class:`ValueError`, with the
core's message.

- geometry: :func:`theta_u`, :func:`rotation`, :func:`pose`, :func:`twist_transform`, :func:`exp_se3`…
- :mod:`visual_servoing.interaction`: interaction matrices ``L_s`` as ``(k, 6)`` arrays;
  :mod:`visual_servoing.features`: the same features as :class:`Feature` objects (``.s``, ``.L``);
  :mod:`visual_servoing.moments`: image moments (:class:`Moments`).
- control: :class:`Gain`, :class:`Servo` (``step``, ``step_points``, ``diagnostics``) and :class:`Task`,
  which stacks built-in features with features written in Python.
- hybrid tasks: :class:`HybridTask` with a :class:`Secondary` task through the classic or large projector,
  :class:`JointLimits` avoidance, :class:`VirtualLink` (class, name and kernel of ``L_s``),
  :func:`simulate_sphere_hybrid` (the chapter's sphere example).
- simulation: :class:`Camera`, :func:`simulate_points` (→ :class:`Result`), :func:`simulate_lines`,
  :func:`simulate_batch`, and the Rust batch studies :func:`convergence_map`,
  :func:`calibration_study`; robots: :class:`Robot` (URDF chains) and :func:`simulate_robot` (→ :class:`RobotResult`,
  joint-space IBVS eye-in-hand or eye-to-hand with several cameras).
- pose estimation: :func:`estimate_pose` (RANSAC with ``ransac=threshold``), :func:`refine_pose`
  (→ :class:`PoseEstimate`); hand-eye calibration: :func:`calibrate_eye_in_hand`,
  :func:`calibrate_eye_to_hand` (→ :class:`HandEyeCalibration`).
- :mod:`visual_servoing.plot` (matplotlib, optional) and ``python -m visual_servoing.figures``.
"""

import sys as _sys

from . import _vs
from ._vs import (
    Camera,
    Diagnostics,
    Feature,
    Gain,
    HybridTask,
    JointLimits,
    Moments,
    Robot,
    Secondary,
    Servo,
    VirtualLink,
    VisualServoingError,
    __version__,
    exp_se3,
    features,
    interaction,
    log_se3,
    moments,
    pose,
    rotation,
    skew,
    theta_u,
    twist_transform,
)
from .calibration import (
    HandEyeCalibration,
    PoseEstimate,
    calibrate_eye_in_hand,
    calibrate_eye_to_hand,
    estimate_pose,
    refine_pose,
)
from .simulation import (
    HybridRun,
    Outcomes,
    Result,
    RobotResult,
    calibration_study,
    convergence_map,
    simulate_batch,
    simulate_lines,
    simulate_points,
    simulate_robot,
    simulate_sphere_hybrid,
)
from .task import Task

# The compiled submodules importable by name (`from visual_servoing.interaction import point`).
for _name, _mod in (("interaction", interaction), ("features", features), ("moments", moments)):
    _sys.modules[f"{__name__}.{_name}"] = _mod
del _name, _mod

__all__ = [
    "Camera",
    "Diagnostics",
    "Feature",
    "Gain",
    "HandEyeCalibration",
    "HybridRun",
    "HybridTask",
    "JointLimits",
    "Moments",
    "Outcomes",
    "PoseEstimate",
    "Result",
    "Robot",
    "RobotResult",
    "Secondary",
    "Servo",
    "Task",
    "VirtualLink",
    "VisualServoingError",
    "__version__",
    "calibrate_eye_in_hand",
    "calibrate_eye_to_hand",
    "calibration_study",
    "estimate_pose",
    "convergence_map",
    "exp_se3",
    "features",
    "interaction",
    "log_se3",
    "moments",
    "pose",
    "refine_pose",
    "rotation",
    "simulate_batch",
    "simulate_lines",
    "simulate_points",
    "simulate_robot",
    "simulate_sphere_hybrid",
    "skew",
    "theta_u",
    "twist_transform",
]
