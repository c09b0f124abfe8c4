"""Closed-loop simulations, each one call into Rust's loops: a free-flying camera on points
(:func:`simulate_points`), on the lines of a polygon (:func:`simulate_lines`), on any task of features and
callables (:func:`simulate_task`), the sphere hybrid task (:func:`simulate_sphere_hybrid`), a robot
(:func:`simulate_robot`), and many runs (:func:`simulate_batch` in threads — the Rust loop releases the
GIL — :func:`convergence_map`, :func:`calibration_study`).

Row ``i`` of every array of a :class:`Result` is the state **before** the ``i``-th velocity is applied;
``final_cMo`` is the pose after the last one.
"""

from __future__ import annotations

import dataclasses
import math
from concurrent.futures import ThreadPoolExecutor
from typing import Any, Callable, Dict, Iterable, List, Literal, Optional, Sequence, Tuple, Union, overload

import numpy as np

from . import _vs
from ._vs import Camera, Gain, NonFiniteError, ShapeError, VisualServoingError
from ._vs import scenario as _scenario

__all__ = [
    "Result",
    "Outcomes",
    "simulate_points",
    "simulate_lines",
    "simulate_batch",
    "convergence_map",
    "calibration_study",
    "square",
    "scenario_a",
    "HybridRun",
    "simulate_sphere_hybrid",
    "RobotResult",
    "simulate_robot",
    "simulate_task",
    "RenderedResult",
    "simulate_points_rendered",
    "PhotometricResult",
    "simulate_photometric",
]

GainLike = Union[float, Gain, tuple]

#: The ``status_kind`` values of a run that went to its end (see vs-py's ``set_status``).
_COMPLETED_KINDS = ("completed", "converged")


def square(side: float = _vs.scenario.SIDE) -> np.ndarray:
    """The scenario's planar square (4, 3) in the object frame, corners P1..P4: :func:`scenario.square`
    (scaled when ``side`` is not the scenario's 0.2 m)."""
    P = _vs.scenario.square()
    if not np.isfinite(side):
        raise NonFiniteError(f"side must be finite, got {side}")
    if not side > 0:
        raise VisualServoingError(f"side must be > 0, got {side}")
    return P if side == _vs.scenario.SIDE else P * (side / _vs.scenario.SIDE)


def scenario_a() -> tuple:
    """``(cMo, cdMo)`` of SCENARIO.md's scenario A (an alias of :func:`scenario.poses_a`):
    ``cMo = (-0.1, -0.1, 1.0, 40°, 10°, 60°)``, ``cdMo = (0, 0, 0.5, 0, 0, 0)``."""
    return _vs.scenario.poses_a()


@dataclasses.dataclass
class Result:
    """The record of one run (see the module documentation for the row convention)."""

    law: str
    interaction: str
    points: np.ndarray  #: object points (n, 3)
    cdMo: np.ndarray  #: desired pose (4, 4)
    camera: Camera
    dt: float
    velocity: np.ndarray  #: camera twist (N, 6), (v, ω) in the camera frame (m/s, rad/s)
    features: np.ndarray  #: s (N, k)
    error: np.ndarray  #: e = s − s* (N, k)
    desired: np.ndarray  #: s* (k,)
    cMo: np.ndarray  #: (N, 4, 4)
    final_cMo: np.ndarray  #: (4, 4), after the last step
    visible: np.ndarray  #: (N, n) whether each point is in the image
    status: str  #: "completed", "converged at iteration 12", "point 2 behind the camera at iteration 31"...
    status_kind: str  #: "completed", "converged", "point_behind_camera", "point_occluded", "failed", "diverged", "cancelled"
    stop_iteration: Optional[int]  #: the iteration where the run stopped (None when it completed)
    behind_point: Optional[int] = None  #: the point that went behind the camera
    rank: Optional[np.ndarray] = None  #: rank of L̂ per iteration
    condition: Optional[np.ndarray] = None  #: condition number of L̂ per iteration
    gain: Optional[np.ndarray] = None  #: λ per iteration
    feature_kind: str = "points"  #: "points" or "lines"

    def __len__(self) -> int:
        return int(self.velocity.shape[0])

    @property
    def iterations(self) -> int:
        """Number of recorded iterations."""
        return len(self)

    @property
    def error_norm(self) -> np.ndarray:
        """‖e‖ per iteration (N,)."""
        return np.linalg.norm(self.error, axis=1) if len(self) else np.zeros(0)

    @property
    def completed(self) -> bool:
        """Whether the run went through all its iterations (or stopped on convergence)."""
        return self.status_kind in _COMPLETED_KINDS

    def first_below(self, tol: float = 1e-3) -> Optional[int]:
        """The first iteration with ‖e‖ < tol, or None."""
        below = np.flatnonzero(self.error_norm < tol)
        return int(below[0]) if below.size else None

    def poses(self) -> np.ndarray:
        """Every pose of the run, ``cMo`` and then ``final_cMo`` (N + 1, 4, 4)."""
        return np.concatenate([self.cMo, self.final_cMo[None]], axis=0)

    def image_points(self) -> np.ndarray:
        """Pixel trajectories of the object points (N + 1, n, 2) with :attr:`camera` (NaN behind it)."""
        P = self.poses()
        X = np.einsum("kij,nj->kni", P[:, :3, :3], self.points) + P[:, None, :3, 3]
        Z = X[..., 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            xy = X[..., :2] / Z[..., None]
        front = (Z > 0) & np.isfinite(xy).all(axis=-1)
        uv = np.full(xy.shape, np.nan)
        if front.any():
            uv[front] = self.camera.pixel(xy[front])
        return uv

    def desired_image_points(self) -> np.ndarray:
        """Pixels (n, 2) of the object points at the desired pose."""
        X = self.points @ self.cdMo[:3, :3].T + self.cdMo[:3, 3]
        return self.camera.pixel(X[:, :2] / X[:, 2:3])

    def camera_centres(self) -> np.ndarray:
        """The camera centre in the desired camera frame, ``c*t_c`` (N + 1, 3)."""
        P = self.poses()
        R, t = P[:, :3, :3], P[:, :3, 3]
        o_t_c = -np.einsum("kji,kj->ki", R, t)  # oMc translation: −Rᵀ t
        return o_t_c @ self.cdMo[:3, :3].T + self.cdMo[:3, 3]

    def summary(self, tol: float = 1e-3) -> Dict[str, Any]:
        """Iterations to ‖e‖ < tol, final ‖e‖, peak |v| (cm/s) and |ω| (deg/s), status."""
        en = self.error_norm
        v = self.velocity
        return {
            "law": self.law,
            "interaction": self.interaction,
            "features": self.feature_kind,
            "iterations": len(self),
            "iterations_to_tol": self.first_below(tol),
            "final_error": float(en[-1]) if en.size else math.nan,
            "peak_v_cm_s": float(np.abs(v[:, :3]).max() * 100) if v.size else math.nan,
            "peak_w_deg_s": float(np.degrees(np.abs(v[:, 3:]).max())) if v.size else math.nan,
            "status": self.status,
        }

    def plot(self, **kwargs: Any):
        """The chapter's four panels of this run (see :func:`visual_servoing.plot.result_figure`)."""
        from .plot import result_figure

        return result_figure(self, **kwargs)


def _intrinsics(m: Optional[Sequence[float]]) -> Optional[Tuple[float, float, float, float]]:
    if m is None:
        return None
    if len(m) != 4:
        raise ShapeError(f"model_intrinsics must be (px, py, u0, v0), got {len(m)} values")
    return (float(m[0]), float(m[1]), float(m[2]), float(m[3]))


def _camera(camera: Optional[Camera]) -> Camera:
    return camera if camera is not None else Camera()


def simulate_points(
    points: Any,
    cMo: Any,
    cdMo: Any,
    law: str,
    interaction: str = "current",
    gain: GainLike = _scenario.GAIN,
    dt: float = _scenario.DT,
    iterations: int = _scenario.ITERATIONS,
    *,
    camera: Optional[Camera] = None,
    model_intrinsics: Optional[Sequence[float]] = None,
    depth_scale: float = 1.0,
    noise: float = 0.0,
    quantize: bool = False,
    seed: int = 0,
    stop_error: Optional[float] = None,
    target_twist: Any = None,
    integration: str = "exponential",
    substeps: int = 4,
    scene: Any = None,
) -> Result:
    """Simulates a free-flying camera servoing on object ``points`` (n, 3) from ``cMo`` to ``cdMo``.

    ``law``: ``"ibvs"``, ``"pbvs_cdtc"`` (``s = (c*t_c, θu)``), ``"pbvs_cto"`` (``s = (c t_o, θu)``),
    ``"2.5d"`` or ``"2.5d_second"``; ``interaction`` (IBVS): ``"current"``, ``"desired"`` (``L`` at the
    desired pose with the desired depths, computed once) or ``"mean"``. Errors of the model:
    ``model_intrinsics=(px, py, u0, v0)`` the controller believes, ``depth_scale`` on the depths it uses,
    pixel ``noise`` (σ) and ``quantize``; ``target_twist`` a screw of the object (object frame);
    ``integration="continuous"`` integrates the continuous-time closed loop (RKMK4, ``substeps`` per ``dt``).

    Points behind the camera at the start raise ``ValueError``; a point passing behind it during the run
    stops the run, and :attr:`Result.status` says so and when; so does a point hidden by a body of ``scene``
    (a :class:`Scene` in the object frame). The loop runs in Rust without the GIL.
    """
    cam = _camera(camera)
    pts = np.asarray(points, dtype=np.float64)
    d = _vs.simulate_points(
        pts,
        cMo,
        cdMo,
        law,
        interaction,
        gain,
        dt,
        iterations,
        camera=cam,
        model_intrinsics=_intrinsics(model_intrinsics),
        depth_scale=depth_scale,
        noise=noise,
        quantize=quantize,
        seed=seed,
        stop_error=stop_error,
        target_twist=target_twist,
        integration=integration,
        substeps=substeps,
        scene=scene,
    )
    return _result(d, pts.reshape(-1, 3).copy(), cdMo, cam, dt, "points")


def _result(d: Dict[str, Any], points: np.ndarray, cdMo: Any, camera: Camera, dt: float, feature_kind: str) -> Result:
    """The :class:`Result` of a run's dict from the bindings."""
    return Result(
        law=d["law"],
        interaction=d["interaction"],
        points=points,
        cdMo=np.asarray(cdMo, dtype=np.float64).copy(),
        camera=camera,
        dt=float(dt),
        velocity=d["velocity"],
        features=d["features"],
        error=d["error"],
        desired=d["desired"],
        cMo=d["cMo"],
        final_cMo=d["final_cMo"],
        visible=d["visible"],
        status=d["status"],
        status_kind=d["status_kind"],
        stop_iteration=d["stop_iteration"],
        behind_point=d["behind_point"],
        rank=d["rank"],
        condition=d["condition"],
        gain=d["lambda"],
        feature_kind=feature_kind,
    )


def simulate_lines(
    points: Any,
    cMo: Any,
    cdMo: Any,
    interaction: str = "desired",
    gain: GainLike = _scenario.GAIN,
    dt: float = _scenario.DT,
    iterations: int = _scenario.ITERATIONS,
    *,
    camera: Optional[Camera] = None,
) -> Result:
    """IBVS on the image lines ``(ρ, θ)`` of the edges of a planar polygon ``points`` (n, 3), closed: each
    edge is the intersection of the polygon's plane with the plane through it orthogonal to the polygon.

    The same conventions and :class:`Result` as :func:`simulate_points`; the loop runs in Rust
    (:func:`simulate_task` with ``[("lines", points)]``).
    """
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    cam = _camera(camera)
    d = _vs.simulate_task([("lines", pts)], cMo, cdMo, interaction, gain, dt, iterations, camera=cam)
    return _result(d, pts.copy(), cdMo, cam, dt, "lines")


def simulate_task(
    features: Sequence[Any],
    cMo: Any,
    cdMo: Any,
    interaction: str = "current",
    gain: GainLike = _scenario.GAIN,
    dt: float = _scenario.DT,
    iterations: int = _scenario.ITERATIONS,
    *,
    camera: Optional[Camera] = None,
    model_intrinsics: Optional[Sequence[float]] = None,
    depth_scale: float = 1.0,
    noise: float = 0.0,
    quantize: bool = False,
    seed: int = 0,
    stop_error: Optional[float] = None,
    target_twist: Any = None,
    integration: str = "exponential",
    substeps: int = 4,
    secondary_velocity: Any = None,
    projector: str = "classic",
    scene: Any = None,
) -> Result:
    """A free-flying camera servoing on a task of several features, from ``cMo`` towards the features seen
    at ``cdMo``, the loop in Rust. Each entry of ``features`` is ``("points", P)``, ``("lines", P)`` (the
    edges of polygon ``P``), ``("moments", P)`` (``x_n, y_n, a_n, α`` of polygon ``P``), ``("sphere",
    centre, radius)``, ``("circle", centre, normal, radius)`` (object frame), or a callable ``f(cMo) -> (s,
    L)`` (or a pair ``(f, angles)``) called from the loop with the current (and, once, the desired) pose.
    Rows are stacked in order and regulated by vs-core's law with the ``interaction`` matrix; with
    ``secondary_velocity`` (6,) the hybrid task moves along the free directions through the ``projector``
    (``"classic"`` or ``"large"``). ``scene`` (a :class:`Scene` in the object frame) hides points: the run
    stops when one is occluded. The other options are :func:`simulate_points`'s.
    """
    cam = _camera(camera)
    d = _vs.simulate_task(
        list(features), cMo, cdMo, interaction, gain, dt, iterations, camera=cam,
        model_intrinsics=_intrinsics(model_intrinsics), depth_scale=depth_scale, noise=noise, quantize=quantize,
        seed=seed, stop_error=stop_error, target_twist=target_twist, integration=integration, substeps=substeps,
        secondary_velocity=None if secondary_velocity is None else np.asarray(secondary_velocity, dtype=np.float64),
        projector=projector, scene=scene,
    )
    return _result(d, d["points"], cdMo, cam, dt, "task")


@overload
def simulate_batch(
    runs: Iterable[Dict[str, Any]],
    *,
    workers: Optional[int] = ...,
    progress: Optional[bool] = ...,
    keep_going: Literal[False] = ...,
) -> List[Result]: ...


@overload
def simulate_batch(
    runs: Iterable[Dict[str, Any]],
    *,
    workers: Optional[int] = ...,
    progress: Optional[bool] = ...,
    keep_going: bool,
) -> List[Union[Result, Exception]]: ...


def simulate_batch(
    runs: Iterable[Dict[str, Any]],
    *,
    workers: Optional[int] = None,
    progress: Optional[bool] = None,
    keep_going: bool = False,
) -> Sequence[Union[Result, Exception]]:
    """Runs :func:`simulate_points` for each dict of keyword arguments in ``runs``, in ``workers`` threads
    (the Rust loop releases the GIL; default: the number of CPUs), in order. Shows a tqdm progress bar when
    tqdm is installed (``progress=None``: when there are more than 20 runs). Ctrl-C stops the batch. With
    ``keep_going``, a run that raises gives its exception in the list instead of stopping the batch.
    """
    import os

    cases = list(runs)
    n_workers = workers if workers is not None else (os.cpu_count() or 1)
    if n_workers < 1:
        raise VisualServoingError(f"workers must be ≥ 1, got {n_workers}")
    total = len(cases)
    bar, close = _progress_callback(progress, total, "simulate_batch", auto_above=20)

    def one(kw: Dict[str, Any]) -> Union[Result, Exception]:
        try:
            return simulate_points(**kw)
        except ValueError as exc:
            if keep_going:
                return exc
            raise

    out: List[Union[Result, Exception]] = []
    try:
        if n_workers == 1:
            for kw in cases:
                out.append(one(kw))
                if bar:
                    bar(len(out), total)
        else:
            with ThreadPoolExecutor(max_workers=n_workers) as pool:
                futures = [pool.submit(one, kw) for kw in cases]
                try:
                    for f in futures:
                        out.append(f.result())
                        if bar:
                            bar(len(out), total)
                except BaseException:
                    for f in futures:
                        f.cancel()
                    raise
    finally:
        close()
    return out


@dataclasses.dataclass
class Outcomes:
    """What a batch study keeps of each run (arrays of length N, in input order)."""

    converged: np.ndarray  #: ‖e‖ fell below the tolerance (bool)
    iterations: np.ndarray  #: the first iteration with ‖e‖ < tol (NaN: never)
    final_error: np.ndarray  #: ‖e‖ of the last recorded iteration
    final_translation_error: np.ndarray  #: distance between the final and desired camera centres (m)
    steps: np.ndarray  #: iterations simulated
    status: List[str]  #: how each run ended ("skipped" after a cancellation)

    def __len__(self) -> int:
        return len(self.status)

    @property
    def converged_fraction(self) -> float:
        return float(np.mean(self.converged)) if len(self) else math.nan

    @classmethod
    def _of(cls, d: Dict[str, Any]) -> "Outcomes":
        return cls(
            converged=np.asarray(d["converged"], dtype=bool),
            iterations=d["iterations"],
            final_error=d["final_error"],
            final_translation_error=d["final_translation_error"],
            steps=d["steps"].astype(int),
            status=list(d["status"]),
        )


def _progress_callback(
    progress: Any, total: int, desc: str, auto_above: int = 200
) -> Tuple[Optional[Callable[[int, int], None]], Callable[[], None]]:
    """A ``callback(done, total)`` for a batch and the function that closes it: the user's callable, a tqdm
    bar (``progress=None``: when there are more than ``auto_above`` runs and tqdm is installed), or none."""
    if callable(progress):
        return progress, lambda: None
    if not (progress is None or isinstance(progress, (bool, np.bool_))):
        raise TypeError(f"progress must be None, a bool or a callable progress(done, total), got {type(progress).__name__}")
    if progress is None:
        progress = total > auto_above
    if not progress:
        return None, lambda: None
    try:
        from tqdm.auto import tqdm  # type: ignore[import-not-found, import-untyped, unused-ignore]
    except ImportError:
        return None, lambda: None
    bar = tqdm(total=total, desc=desc)

    def update(done: int, _total: int) -> None:
        bar.update(done - bar.n)

    return update, bar.close


def convergence_map(
    points: Any,
    initial: Any,
    cdMo: Any,
    law: str,
    interaction: str = "current",
    gain: GainLike = _scenario.GAIN,
    dt: float = _scenario.DT,
    iterations: int = _scenario.ITERATIONS,
    *,
    tol: float = 1e-3,
    progress: Any = None,
    **options: Any,
) -> Outcomes:
    """One run from each initial pose of ``initial`` (N, 4, 4) to ``cdMo``, stopped at ‖e‖ < ``tol``, in
    parallel in Rust (rayon, without the GIL). ``progress``: a ``callback(done, total)``, True for a tqdm bar
    (``None``: when N > 200 and tqdm is installed). Ctrl-C cancels. ``options`` as for
    :func:`simulate_points` (camera, model_intrinsics, depth_scale, noise, quantize, seed)."""
    P = np.asarray(initial, dtype=np.float64)
    cb, close = _progress_callback(progress, int(P.shape[0]) if P.ndim == 3 else 0, "convergence_map")
    try:
        d = _vs.convergence_map(points, P, cdMo, law, interaction, gain, dt, iterations, tol=tol, progress=cb, **options)
    finally:
        close()
    return Outcomes._of(d)


def calibration_study(
    points: Any,
    cMo: Any,
    cdMo: Any,
    law: str,
    interaction: str = "current",
    gain: GainLike = _scenario.GAIN,
    dt: float = _scenario.DT,
    iterations: int = _scenario.ITERATIONS,
    *,
    runs: int = 100,
    focal: float = 0.0,
    principal_point: float = 0.0,
    depth: float = 0.0,
    tol: float = 1e-3,
    progress: Any = None,
    **options: Any,
) -> Outcomes:
    """A Monte-Carlo study of calibration errors: ``runs`` runs from ``cMo`` with the controller's focal
    lengths off by a relative σ ``focal``, its principal point by σ ``principal_point`` pixels and its depths
    by a relative σ ``depth``; in parallel in Rust, without the GIL, reproducible for a ``seed``."""
    cb, close = _progress_callback(progress, runs, "calibration_study")
    try:
        d = _vs.calibration_study(points, cMo, cdMo, law, interaction, gain, dt, iterations, runs=runs, focal=focal,
                                  principal_point=principal_point, depth=depth, tol=tol, progress=cb, **options)
    finally:
        close()
    return Outcomes._of(d)


@dataclasses.dataclass
class HybridRun:
    """A hybrid-task run of :func:`simulate_sphere_hybrid`; row ``i`` is the state before the ``i``-th
    velocity. ``features`` (N, 5) are the sphere's ellipse ``(xc, yc, n20, n11, n02)``, ``desired`` (5,)
    its desired value, ``velocity`` (N, 6) the camera twist, ``primary`` (N, 6) the primary task's part
    ``v₁``, ``cMo`` (N, 4, 4) the poses, ``rank`` (N,) the rank of ``L_s``."""

    features: np.ndarray
    desired: np.ndarray
    error: np.ndarray
    velocity: np.ndarray
    primary: np.ndarray
    cMo: np.ndarray
    final_cMo: np.ndarray
    rank: np.ndarray
    dt: float
    secondary: np.ndarray
    law: str = "hybrid"
    interaction: str = "current"
    feature_kind: str = "sphere"
    status: str = "completed"

    def __len__(self) -> int:
        return int(self.velocity.shape[0])

    @property
    def error_norm(self) -> np.ndarray:
        return np.linalg.norm(self.error, axis=1)

    def summary(self, tol: float = 1e-3) -> Dict[str, Any]:
        """The same keys as :meth:`Result.summary`."""
        en = self.error_norm
        below = np.flatnonzero(en < tol)
        v = self.velocity
        return {
            "law": self.law,
            "interaction": self.interaction,
            "features": self.feature_kind,
            "iterations": len(self),
            "iterations_to_tol": int(below[0]) if below.size else None,
            "final_error": float(en[-1]) if en.size else math.nan,
            "peak_v_cm_s": float(np.abs(v[:, :3]).max() * 100) if v.size else math.nan,
            "peak_w_deg_s": float(np.degrees(np.abs(v[:, 3:]).max())) if v.size else math.nan,
            "status": self.status,
        }


def simulate_sphere_hybrid(
    cMo: Any = None,
    centre_star: Sequence[float] = (0.0, 0.0, 1.0),
    radius: float = 0.1,
    secondary_velocity: Sequence[float] = (0.2, 0.0, 0.0, 0.0, 0.0, 0.0),
    gain: GainLike = _scenario.GAIN,
    dt: float = _scenario.DT,
    iterations: int = 600,
    projector: str = "classic",
) -> HybridRun:
    """The chapter's sphere hybrid task: the primary task keeps the image ellipse of a sphere (centre = the
    object origin, ``radius``) at its desired value — centred, at the size it has at ``centre_star`` in the
    camera frame — which leaves 3 DOF free (a pivot-ball link); the secondary task is a constant velocity
    ``secondary_velocity`` carried out through the projector, which turns the camera round the sphere.

    The loop runs in Rust (:func:`simulate_task` on ``("sphere", 0, radius)`` with a secondary velocity):
    each iteration is one step of vs-core's ``HybridTask`` on the sphere's ellipse, and the camera moves by
    ``cMo ← exp(v dt)⁻¹ cMo``. Defaults as vs-core's ``tests/hybrid.rs``: from ``cMo = (0.15, −0.1, 1.3)``,
    24 s at ``dt = 0.04``.
    """
    M = _vs.pose([0.15, -0.1, 1.3], [0, 0, 0]) if cMo is None else cMo
    cdMo = _vs.pose(np.asarray(centre_star, dtype=np.float64), [0.0, 0.0, 0.0])
    sec = np.asarray(secondary_velocity, dtype=np.float64)
    d = _vs.simulate_task([("sphere", np.zeros(3), radius)], M, cdMo, "current", gain, dt, iterations,
                          secondary_velocity=sec, projector=projector)
    return HybridRun(
        features=d["features"],
        desired=d["desired"],
        error=d["error"],
        velocity=d["velocity"],
        primary=d["primary"],
        cMo=d["cMo"],
        final_cMo=d["final_cMo"],
        rank=d["rank"].astype(int),
        dt=dt,
        secondary=sec,
        status=d["status"],
    )


@dataclasses.dataclass
class RobotResult:
    """A robot run of :func:`simulate_robot`; row ``i`` is the state before the ``i``-th joint velocity.

    ``q``, ``qdot`` (N, dof); ``features``, ``error`` (N, k) with ``k = 2 · points · cameras`` (the cameras'
    points stacked); ``desired`` (k,); ``cMo`` (N, cameras, 4, 4); ``visible`` (N, cameras, points);
    ``rank`` (N,) of ``J``; ``clamped`` (N, dof): a position limit stopped joint ``j`` at row ``i`` (it ends
    the step on its limit while the law drives it further); ``limits_kept``: no limit ever stopped a joint
    (``clamped`` all false); ``final_q``;
    ``status`` (``"completed"``, ``"converged at iteration i"``, ``"point p behind the camera at iteration
    i"``...), ``setup`` (``"eye_in_hand"`` or ``"eye_to_hand"``)."""

    q: np.ndarray
    qdot: np.ndarray
    features: np.ndarray
    error: np.ndarray
    desired: np.ndarray
    cMo: np.ndarray
    visible: np.ndarray
    rank: np.ndarray
    clamped: np.ndarray
    limits_kept: bool
    final_q: np.ndarray
    status: str
    status_kind: str
    stop_iteration: Optional[int]
    behind_point: Optional[int]
    setup: str
    cameras: int
    dt: float
    gain: np.ndarray  #: λ per row
    camera_velocity: np.ndarray  #: the camera twist per row of configuration "camera" (else (0, 6))
    configuration: str  #: the task Jacobian used

    def __len__(self) -> int:
        return int(self.q.shape[0])

    @property
    def error_norm(self) -> np.ndarray:
        """``‖s − s*‖`` per row."""
        return np.linalg.norm(self.error, axis=1)

    @property
    def completed(self) -> bool:
        return self.status_kind in _COMPLETED_KINDS


def simulate_robot(
    robot: Any,
    points: Any,
    q0: Any,
    q_star: Any = None,
    *,
    eMc: Any = None,
    fMc: Any = None,
    eMo: Any = None,
    fMo: Any = None,
    gain: Optional[GainLike] = _scenario.GAIN,
    dt: float = _scenario.DT,
    iterations: int = _scenario.ITERATIONS,
    camera: Optional[Camera] = None,
    stop_error: Optional[float] = None,
    interaction: str = "current",
    inversion: str = "pinv",
    damping: Optional[float] = None,
    configuration: Optional[str] = None,
    cdMo: Any = None,
    noise: float = 0.0,
    quantize: bool = False,
    seed: int = 0,
    model_intrinsics: Optional[Sequence[float]] = None,
    depth_scale: float = 1.0,
    scene: Any = None,
) -> RobotResult:
    """Joint-space IBVS on a :class:`~visual_servoing.Robot`, the loop in Rust without the GIL: vs-core's
    ``JointServo`` law ``q̇ = −λ (L̂ M)⁺ (s − s*)`` with ``M = cVe eJe`` eye-in-hand (``eMc``, default the
    robot's camera mount; the object ``points`` (n, 3) at ``fMo`` in the base frame) or ``M = −cVe eJe``
    eye-to-hand (``fMc``: one (4, 4) camera or several (m, 4, 4), their features stacked; the object at
    ``eMo`` on the tool). ``configuration``: ``"camera"`` (the camera twist, then ``(cVe eJe)⁺``),
    ``"eye_in_hand"``, ``"eye_to_hand"``, ``"eye_to_hand_cVf_fVe_eJe"`` or ``"eye_to_hand_cVf_fJe"``
    (default: the setup's). ``interaction``: ``"current"``, ``"desired"`` or ``"mean"`` ``L̂``;
    ``inversion="pinv"`` or ``"dls"`` with ``damping``. The goal is the features seen at ``q_star`` or from
    the camera pose ``cdMo``. ``gain`` is evaluated at ``‖J⁺e‖∞`` (ViSP's and :class:`Servo`'s rule).
    Pixel ``noise``/``quantize`` (``seed``), ``model_intrinsics``/``depth_scale`` (calibration errors) and a
    ``scene`` (a :class:`Scene` in the base frame, whose bodies hide points) as in :func:`simulate_points`.
    Joint velocities are scaled to their limits and the joints clamped to their position limits; a failing
    solve ends the run with ``status_kind == "failed"``."""
    d = _vs.simulate_robot(robot, points, q0, q_star, eMc=eMc, fMc=fMc, eMo=eMo, fMo=fMo, gain=gain, dt=dt,
                           iterations=iterations, camera=camera, stop_error=stop_error, interaction=interaction,
                           inversion=inversion, damping=damping, configuration=configuration, cdMo=cdMo,
                           noise=noise, quantize=quantize, seed=seed,
                           model_intrinsics=_intrinsics(model_intrinsics), depth_scale=depth_scale, scene=scene)
    return RobotResult(**d)


@dataclasses.dataclass
class RenderedResult(Result):
    """A :class:`Result` of IBVS on discs measured as blobs in rendered frames
    (:func:`simulate_points_rendered`), with per iteration and point the pixels (N, n, 2) of the blob
    centroids, of the centres of the discs' image ellipses and of the images of the discs' centres (what the
    analytic :func:`simulate_points` servoes on; under perspective the two centres differ)."""

    centroids: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros((0, 0, 2)))
    ellipse_centres: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros((0, 0, 2)))
    centre_images: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros((0, 0, 2)))
    desired_centroids: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros((0, 2)))

    def centroid_bias(self, reference: Literal["ellipse", "centre"] = "ellipse") -> np.ndarray:
        """Pixel distance (N, n) of each centroid to the ellipse centre or to the image of the centre."""
        ref = self.ellipse_centres if reference == "ellipse" else self.centre_images
        return np.linalg.norm(self.centroids - ref, axis=-1)


def simulate_points_rendered(
    points: Any,
    cMo: Any,
    cdMo: Any,
    interaction: str = "current",
    gain: GainLike = _scenario.GAIN,
    dt: float = _scenario.DT,
    iterations: int = _scenario.ITERATIONS,
    *,
    camera: Optional[Camera] = None,
    model_intrinsics: Optional[Sequence[float]] = None,
    **options: Any,
) -> RenderedResult:
    """Image-based servoing on discs round object ``points`` (n, 3) on the plane z = 0, each frame rendered,
    the discs found as blobs (intensity-weighted centroids), matched to the model then tracked
    (vs-sim's ``rendered_points``). ``options``: ``depth_scale``, ``radius`` (m), ``samples``, ``blur``,
    ``noise`` (the renderer's), ``seed``, ``search_radius``, ``match_distance`` (pixels), ``stop_error``,
    ``target_twist``. A lost or merged blob stops the run: ``status_kind == "failed"`` and ``status`` says
    which blob."""
    cam = _camera(camera)
    pts = np.asarray(points, dtype=np.float64)
    d = _vs.simulate_points_rendered(pts, cMo, cdMo, interaction, gain, dt, iterations, camera=cam,
                                     model_intrinsics=_intrinsics(model_intrinsics), **options)
    base = _result(d, pts.reshape(-1, 3).copy(), cdMo, cam, dt, "points")
    return RenderedResult(**{f.name: getattr(base, f.name) for f in dataclasses.fields(base)}, centroids=d["centroids"],
                          ellipse_centres=d["ellipse_centres"], centre_images=d["centre_images"],
                          desired_centroids=d["desired_centroids"])


@dataclasses.dataclass
class PhotometricResult:
    """The record of a photometric run (:func:`simulate_photometric`); row ``i`` is before the ``i``-th
    velocity."""

    error_norm: np.ndarray  #: ‖s − s*‖ (grey levels) (N,)
    mse: np.ndarray  #: mean squared grey-level error (N,)
    velocity: np.ndarray  #: (N, 6)
    cMo: np.ndarray  #: (N, 4, 4)
    final_cMo: np.ndarray  #: (4, 4)
    cdMo: np.ndarray  #: (4, 4)
    initial_image: np.ndarray  #: (h, w) uint8
    desired_image: np.ndarray  #: (h, w) uint8
    final_image: np.ndarray  #: (h, w) uint8
    pixels: int  #: luminance features (pixels inside the border)
    dt: float
    status: str
    status_kind: str
    stop_iteration: Optional[int]

    def __len__(self) -> int:
        return int(self.velocity.shape[0])

    def pose_error(self) -> Tuple[float, float]:
        """(translation in m, rotation in degrees) of the final pose to ``cdMo``."""
        D = self.final_cMo @ np.linalg.inv(self.cdMo)
        angle = math.acos(max(-1.0, min(1.0, (np.trace(D[:3, :3]) - 1.0) / 2.0)))
        return float(np.linalg.norm(D[:3, 3])), math.degrees(angle)


def simulate_photometric(
    texture: Any, corners: Any, cMo: Any, cdMo: Any, intrinsics: Optional[Sequence[float]] = None,
    size: Optional[Sequence[int]] = None, **options: Any,
) -> PhotometricResult:
    """Photometric servoing (Collewet & Marchand) of a free-flying camera on the textured plane ``texture``
    ((h, w) uint8) at ``corners`` (4, 3) (top-left, top-right, bottom-right, bottom-left, as
    :func:`visual_servoing.image.render_plane`), from ``cMo`` to the image seen at ``cdMo``, with
    ``intrinsics = (px, py, u0, v0)`` and ``size = (height, width)`` (default: the scenario's camera).
    ``options``: ``interpolation``, ``gain`` (λ, ViSP's 30), ``mu`` (0.01), ``mu_switch`` ((89, 1e-4), None
    for none), ``hessian`` (``"desired"``: H of the desired image, ViSP's example; or ``"current"``),
    ``border``, ``depth`` (Z of L; default the desired distance), ``dt``, ``iterations``, ``samples``, ``blur``,
    ``noise``, ``seed``, ``stop_mse``. Runs in Rust without the GIL."""
    m = None if intrinsics is None else tuple(float(x) for x in intrinsics)
    s = None if size is None else tuple(int(x) for x in size)
    d = _vs.simulate_photometric(texture, corners, cMo, cdMo, m, s, **options)
    return PhotometricResult(
        error_norm=d["error_norm"], mse=d["mse"], velocity=d["velocity"], cMo=d["cMo"], final_cMo=d["final_cMo"],
        cdMo=np.asarray(cdMo, dtype=np.float64).copy(), initial_image=d["initial_image"],
        desired_image=d["desired_image"], final_image=d["final_image"], pixels=int(d["pixels"]), dt=float(d["dt"]),
        status=d["status"], status_kind=d["status_kind"], stop_iteration=d["stop_iteration"])
