"""visual_servoing — visual servoing with a Rust core.

numpy in, numpy out; poses are 4×4 float64 arrays (``cMo`` maps object points into the camera frame);
twists are ``(v, ω)``, linear part first, in the frame their name says; errors are ``e = s − s*`` and laws
``v = −λ …``. Bad input raises :class:`VisualServoingError`, a subclass of :class:`ValueError`, with the
core's message, as the subclass of its family where one applies: :class:`ShapeError`,
:class:`NonFiniteError`, :class:`DegenerateGeometryError`, :class:`UrdfError`, :class:`SolverError`,
:class:`TrackingError`.

- geometry: :func:`theta_u`, :func:`rotation`, :func:`pose`, :func:`twist_transform`, :func:`exp_se3`…
- :mod:`visual_servoing.features`: every feature as a :class:`Feature` object (``.s``, ``.L``, angles);
  :mod:`visual_servoing.interaction`: aliases of the same names returning only ``L_s`` as ``(k, 6)`` arrays;
  :mod:`visual_servoing.moments`: image moments (:class:`Moments`).
- :mod:`visual_servoing.image`: grayscale images as (H, W) uint8 arrays: ``read``/``write`` (PGM, PNG),
  ``render_plane`` (ViSP's ``vpImageSimulator``) and ``render`` of textured planes, polygons, discs, dots.
- control: :class:`Gain`, :class:`Servo` (``step``, ``step_points``, ``diagnostics``; ``t=`` for continuous
  sequencing, ``de_dt=`` for the feed-forward law) and :class:`Task`, which stacks built-in features with
  features written in Python; position-based and 2½-D laws stepped from poses: :class:`PBVS`,
  :class:`TwoHalfD`, :class:`TwoHalfDSecond`.
- hybrid tasks: :class:`HybridTask` with a :class:`Secondary` task through the classic or large projector,
  :class:`JointLimits` avoidance, :class:`VirtualLink` (class, name and kernel of ``L_s``),
  :func:`simulate_sphere_hybrid` (the chapter's sphere example).
- simulation: :class:`Camera`, :func:`simulate_points` (→ :class:`Result`), :func:`simulate_task`, :func:`simulate_lines`,
  :func:`simulate_batch`, and the Rust batch studies :func:`convergence_map`,
  :func:`calibration_study`; robots: :class:`Robot` (URDF chains) and :func:`simulate_robot` (→ :class:`RobotResult`,
  joint-space IBVS eye-in-hand or eye-to-hand with several cameras) and its law, :class:`JointServo`
  (``q̇ = −λ (L̂ M)⁺ (s − s*)`` with ViSP's five configurations ``M``).
- target tracking (errors of any size up to 16, default 6): :class:`Integrator` [6.101], :class:`RateEstimator` [6.102],
  :class:`KalmanFilter` (constant velocity or acceleration) and :class:`Tracker` (the two chained).
- interaction matrices from data: :func:`interaction_from_samples`, :func:`learn_interaction`,
  :class:`OnlineInteraction` (Broyden / least squares), :class:`DepthEstimator` (depths of image points).
- projections of object-frame primitives: :func:`project_line`, :func:`project_circle`,
  :func:`project_sphere`, :func:`project_cylinder` (→ :class:`Feature`), :func:`project_polygon`; a
  :class:`Scene` of targets and obstacles (visibility, occlusion, range sensors).
- pose estimation: :func:`estimate_pose` (RANSAC with ``ransac=threshold``), :func:`refine_pose`
  (→ :class:`PoseEstimate`); hand-eye calibration: :func:`calibrate_eye_in_hand`,
  :func:`calibrate_eye_to_hand` (→ :class:`HandEyeCalibration`).
- :mod:`visual_servoing.scenario`: the canonical task (``square()``, ``poses_a()``, ``GAIN``, ``DT``,
  ``ITERATIONS``, ``camera()``), the same values as the Rust ``vs_sim::scenario``.
- :mod:`visual_servoing.plot` (matplotlib, optional) and ``python -m visual_servoing.figures``.
"""

import sys as _sys

from . import _vs
from ._vs import (
    Camera,
    DepthEstimator,
    Diagnostics,
    Feature,
    Gain,
    HybridTask,
    Integrator,
    JointLimits,
    JointServo,
    KalmanFilter,
    LuminanceBasis,
    Moments,
    OnlineInteraction,
    PBVS,
    PhotometricServo,
    RateEstimator,
    Robot,
    Scene,
    Secondary,
    Servo,
    Tracker,
    TwoHalfD,
    TwoHalfDSecond,
    VirtualLink,
    DegenerateGeometryError,
    NonFiniteError,
    ShapeError,
    SolverError,
    TrackingError,
    UrdfError,
    VisualServoingError,
    __version__,
    exp_se3,
    features,
    image,
    interaction_from_samples,
    learn_interaction,
    log_se3,
    moments,
    pose,
    project_circle,
    project_cylinder,
    project_line,
    project_polygon,
    project_sphere,
    rotation,
    scenario,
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
    PhotometricResult,
    RenderedResult,
    Result,
    RobotResult,
    calibration_study,
    convergence_map,
    simulate_batch,
    simulate_lines,
    simulate_photometric,
    simulate_points,
    simulate_points_rendered,
    simulate_robot,
    simulate_sphere_hybrid,
    simulate_task,
)
from . import interaction
from .task import Task

# The compiled submodules importable by name (`from visual_servoing.features import point`).
for _name, _mod in (("features", features), ("image", image), ("moments", moments), ("scenario", scenario)):
    _sys.modules[f"{__name__}.{_name}"] = _mod
del _name, _mod

__all__ = [
    "Camera",
    "DepthEstimator",
    "Diagnostics",
    "Feature",
    "Gain",
    "HandEyeCalibration",
    "HybridRun",
    "HybridTask",
    "Integrator",
    "JointLimits",
    "JointServo",
    "KalmanFilter",
    "LuminanceBasis",
    "Moments",
    "OnlineInteraction",
    "Outcomes",
    "PBVS",
    "PhotometricServo",
    "PoseEstimate",
    "RateEstimator",
    "Result",
    "Robot",
    "RobotResult",
    "Scene",
    "Secondary",
    "Servo",
    "Task",
    "Tracker",
    "TwoHalfD",
    "TwoHalfDSecond",
    "VirtualLink",
    "VisualServoingError",
    "ShapeError",
    "NonFiniteError",
    "DegenerateGeometryError",
    "UrdfError",
    "SolverError",
    "TrackingError",
    "calibrate_eye_in_hand",
    "calibrate_eye_to_hand",
    "calibration_study",
    "convergence_map",
    "estimate_pose",
    "exp_se3",
    "features",
    "image",
    "interaction",
    "interaction_from_samples",
    "learn_interaction",
    "log_se3",
    "moments",
    "pose",
    "project_circle",
    "project_cylinder",
    "project_line",
    "project_polygon",
    "project_sphere",
    "refine_pose",
    "rotation",
    "scenario",
    "simulate_batch",
    "simulate_lines",
    "simulate_points",
    "simulate_points_rendered",
    "simulate_photometric",
    "RenderedResult",
    "PhotometricResult",
    "simulate_robot",
    "simulate_sphere_hybrid",
    "simulate_task",
    "skew",
    "theta_u",
    "twist_transform",
    "__version__",
]
