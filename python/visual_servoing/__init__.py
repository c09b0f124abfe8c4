"""visual_servoing — visual servoing with a Rust core.

numpy in, numpy out; poses are 4×4 float64 arrays (``cMo`` maps object points into the camera frame);
twists are ``(v, ω)``, linear part first, in the frame their name says. Errors raise
:class:`VisualServoingError`, a subclass of :class:`ValueError`, with the core's message.
"""

from ._vs import (
    VisualServoingError,
    __version__,
    exp_se3,
    interaction,
    log_se3,
    pose,
    rotation,
    skew,
    theta_u,
    twist_transform,
)

__all__ = [
    "VisualServoingError",
    "__version__",
    "exp_se3",
    "interaction",
    "log_se3",
    "pose",
    "rotation",
    "skew",
    "theta_u",
    "twist_transform",
]
