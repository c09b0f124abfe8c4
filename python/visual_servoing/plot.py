"""The chapter's panels for a :class:`~visual_servoing.Result` (matplotlib, imported when first used).

- :func:`image_trajectories`: the points' trajectories in the image (pixels), initial (○) and desired (✕)
  positions; for a line run, the initial (dashed) and desired (solid) lines too;
- :func:`velocities`: the components of ``v_c`` per iteration, ``v`` in cm/s and ``ω`` in deg/s;
- :func:`camera_trajectory`: the camera centre's 3-D trajectory in the desired camera frame;
- :func:`error_norm`: ``‖e‖`` on a log scale;
- :func:`result_figure`: the four in one figure; :func:`convergence_map`: a batch run's outcome over a grid;
- :func:`photometric_figure`: a photometric run (images, differences, ``‖e‖``, ``v_c``);
  :func:`rendered_points_figure`: IBVS on rendered discs against the analytic run, with the centroid bias;
- :func:`feature_components` and :func:`hybrid_figure`: a hybrid-task run (the chapter's sphere figure: the
  components of ``s`` and of ``v_c`` per iteration, and the camera's path round the sphere).

``pip install visual-servoing[plot]`` brings matplotlib.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Optional, Sequence

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from .simulation import HybridRun, PhotometricResult, RenderedResult, Result

__all__ = ["image_trajectories", "velocities", "camera_trajectory", "error_norm", "result_figure", "convergence_map",
           "feature_components", "hybrid_figure", "photometric_figure", "rendered_points_figure"]

_COLOURS = ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown", "tab:pink", "tab:gray"]


def _pyplot():
    try:
        import matplotlib.pyplot as plt
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError(
            "visual_servoing.plot needs matplotlib: pip install 'visual-servoing[plot]'"
        ) from exc
    return plt


def _line_pixels(result: "Result", rho: float, theta: float, n: int = 200) -> np.ndarray:
    """Pixels of the image line x cos θ + y sin θ = ρ across the image."""
    cam = result.camera
    span = max(cam.width / cam.px, cam.height / cam.py) * 1.5
    t = np.linspace(-span, span, n)
    x = rho * np.cos(theta) - t * np.sin(theta)
    y = rho * np.sin(theta) + t * np.cos(theta)
    return cam.pixel(np.column_stack([x, y]))


def image_trajectories(result: "Result", ax: Optional["Axes"] = None, *, legend: bool = True) -> "Axes":
    """The object points' trajectories in the image (pixels), with their initial and desired positions."""
    plt = _pyplot()
    if ax is None:
        _, ax = plt.subplots()
    uv = result.image_points()
    uv_star = result.desired_image_points()
    for i in range(uv.shape[1]):
        c = _COLOURS[i % len(_COLOURS)]
        ax.plot(uv[:, i, 0], uv[:, i, 1], "-", color=c, lw=1.2)
        ax.plot(uv[0, i, 0], uv[0, i, 1], "o", mfc="none", color=c, ms=7, label="initial" if i == 0 else None)
        ax.plot(uv_star[i, 0], uv_star[i, 1], "x", color="k", ms=8, mew=2, label="desired" if i == 0 else None)
    if result.feature_kind == "lines" and result.features.shape[0]:
        s0, ss = result.features[0], result.desired
        for j in range(0, s0.size, 2):
            c = _COLOURS[(j // 2) % len(_COLOURS)]
            a = _line_pixels(result, s0[j], s0[j + 1])
            b = _line_pixels(result, ss[j], ss[j + 1])
            ax.plot(a[:, 0], a[:, 1], "--", color=c, lw=0.8, alpha=0.7)
            ax.plot(b[:, 0], b[:, 1], "-", color="k", lw=0.8, alpha=0.5)
    cam = result.camera
    ax.set_xlim(0, cam.width)
    ax.set_ylim(cam.height, 0)
    ax.set_aspect("equal")
    ax.set_xlabel("u (pixels)")
    ax.set_ylabel("v (pixels)")
    ax.set_title("image trajectories")
    if legend:
        ax.legend(loc="upper right", fontsize=8)
    return ax


def velocities(result: "Result", ax: Optional["Axes"] = None, *, legend: bool = True) -> "Axes":
    """``v_c`` per iteration: ``v`` in cm/s and ``ω`` in deg/s."""
    plt = _pyplot()
    if ax is None:
        _, ax = plt.subplots()
    v = result.velocity
    k = np.arange(v.shape[0])
    names = ["$v_x$", "$v_y$", "$v_z$", r"$\omega_x$", r"$\omega_y$", r"$\omega_z$"]
    for j in range(3):
        ax.plot(k, v[:, j] * 100.0, color=_COLOURS[j], label=f"{names[j]} (cm/s)")
    for j in range(3, 6):
        ax.plot(k, np.degrees(v[:, j]), "--", color=_COLOURS[j - 3], label=f"{names[j]} (deg/s)")
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set_xlabel("iteration")
    ax.set_ylabel("cm/s, deg/s")
    ax.set_title("camera velocity $v_c$")
    if legend:
        ax.legend(loc="upper right", fontsize=7, ncol=2)
    return ax


def camera_trajectory(result: "Result", ax: Optional["Axes"] = None) -> "Axes":
    """The camera centre's trajectory in the desired camera frame (m), with the object."""
    plt = _pyplot()
    if ax is None:
        fig = plt.figure()
        ax = fig.add_subplot(projection="3d")
    c = result.camera_centres()
    ax.plot(c[:, 0], c[:, 1], c[:, 2], "-", color="tab:blue", lw=1.5)
    ax.scatter(*c[0], color="tab:blue", marker="o", label="start")
    ax.scatter(0, 0, 0, color="k", marker="x", label="desired")
    obj = result.points @ result.cdMo[:3, :3].T + result.cdMo[:3, 3]
    loop = np.vstack([obj, obj[:1]])
    ax.plot(loop[:, 0], loop[:, 1], loop[:, 2], "-", color="tab:gray")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    getattr(ax, "set_zlabel")("z (m)")  # a 3-D axes
    ax.set_title("camera centre in the desired frame")
    ax.legend(loc="upper left", fontsize=8)
    return ax


def error_norm(result: "Result", ax: Optional["Axes"] = None, *, tol: Optional[float] = 1e-3) -> "Axes":
    """``‖e‖`` per iteration on a log scale."""
    plt = _pyplot()
    if ax is None:
        _, ax = plt.subplots()
    en = result.error_norm
    ax.semilogy(np.arange(en.size), en, color="tab:blue")
    if tol is not None:
        ax.axhline(tol, color="tab:gray", ls=":", lw=1)
    ax.set_xlabel("iteration")
    ax.set_ylabel(r"$\|e\|$")
    ax.set_title("error norm")
    ax.grid(True, which="both", alpha=0.3)
    return ax


def result_figure(result: "Result", *, title: Optional[str] = None, figsize: Sequence[float] = (11, 8.5)) -> "Figure":
    """The four panels of a run in one figure."""
    plt = _pyplot()
    fig = plt.figure(figsize=tuple(figsize))
    image_trajectories(result, fig.add_subplot(2, 2, 1))
    velocities(result, fig.add_subplot(2, 2, 2))
    camera_trajectory(result, fig.add_subplot(2, 2, 3, projection="3d"))
    error_norm(result, fig.add_subplot(2, 2, 4))
    head = title or f"{result.law} ({result.interaction} interaction, {result.feature_kind})"
    if not result.completed:
        head += f" — {result.status}"
    fig.suptitle(head)
    fig.tight_layout()
    return fig


def convergence_map(
    x: np.ndarray,
    y: np.ndarray,
    values: np.ndarray,
    *,
    xlabel: str = "",
    ylabel: str = "",
    title: str = "convergence domain",
    label: str = "iterations to ‖e‖ < 1e-3 (blank: not reached)",
    ax: Optional["Axes"] = None,
) -> "Axes":
    """A map of a batch run over a grid: ``values[i, j]`` at ``(x[j], y[i])``; NaN cells are left blank."""
    plt = _pyplot()
    if ax is None:
        _, ax = plt.subplots()
    v = np.ma.masked_invalid(np.asarray(values, dtype=float))
    mesh = ax.pcolormesh(x, y, v, shading="nearest", cmap="viridis")
    ax.figure.colorbar(mesh, ax=ax, label=label)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    return ax


_ELLIPSE_NAMES = ["$x_c$", "$y_c$", r"$n_{20}$", r"$n_{11}$", r"$n_{02}$"]


def feature_components(
    run: "HybridRun", ax: Optional["Axes"] = None, *, names: Optional[Sequence[str]] = None, legend: bool = True
) -> "Axes":
    """The components of ``s`` per iteration (solid) with their desired values (dotted)."""
    plt = _pyplot()
    if ax is None:
        _, ax = plt.subplots()
    s = run.features
    k = np.arange(s.shape[0])
    labels = list(names) if names is not None else (_ELLIPSE_NAMES if s.shape[1] == 5 else
                                                     [f"$s_{j}$" for j in range(s.shape[1])])
    for j in range(s.shape[1]):
        c = _COLOURS[j % len(_COLOURS)]
        ax.plot(k, s[:, j], color=c, label=labels[j])
        ax.axhline(run.desired[j], color=c, ls=":", lw=0.8)
    ax.set_xlabel("iteration")
    ax.set_ylabel("s")
    ax.set_title("features $s$ (dotted: $s^*$)")
    if legend:
        ax.legend(loc="upper right", fontsize=8)
    return ax


def hybrid_figure(run: "HybridRun", *, title: Optional[str] = None, figsize: Sequence[float] = (14, 4.5)) -> "Figure":
    """A hybrid-task run: the components of ``s``, of ``v_c`` (cm/s, deg/s), and the camera centre in the
    object frame seen from above (x, z), round the sphere."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, 3, figsize=tuple(figsize))
    feature_components(run, axes[0])
    velocities(run, axes[1])  # type: ignore[arg-type]
    ax = axes[2]
    centres = np.array([-(M[:3, :3].T @ M[:3, 3]) for M in run.cMo])
    ax.plot(centres[:, 0], centres[:, 2], color="tab:blue", lw=1.5, label="camera centre")
    ax.plot(centres[0, 0], centres[0, 2], "o", color="tab:blue", mfc="none", label="start")
    radius = float(np.linalg.norm(centres[-1]))
    ax.add_patch(plt.Circle((0.0, 0.0), radius, fill=False, ls="--", color="tab:gray", lw=0.8))
    ax.plot(0.0, 0.0, "x", color="k", ms=8, mew=2, label="sphere centre")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (m, object frame)")
    ax.set_ylabel("z (m, object frame)")
    ax.set_title("camera centre round the sphere")
    ax.legend(loc="upper right", fontsize=8)
    fig.suptitle(title or "hybrid task: sphere centred at a given size, secondary velocity through the projector")
    fig.tight_layout()
    return fig


def photometric_figure(run: "PhotometricResult", *, title: Optional[str] = None,
                       figsize: Sequence[float] = (13, 7)) -> "Figure":
    """A photometric run as Collewet & Marchand draw it: the initial image ``I``, the desired image ``I*``,
    the difference ``I − I*`` at the start and at the end (grey 0, ±255 black/white), ``‖e‖`` per iteration
    (log) and ``v_c``."""
    plt = _pyplot()
    fig, axes = plt.subplots(2, 3, figsize=tuple(figsize))
    d0 = run.initial_image.astype(float) - run.desired_image
    d1 = run.final_image.astype(float) - run.desired_image
    panels = [(run.initial_image, "initial image $I$", "gray", (0, 255)),
              (run.desired_image, "desired image $I^*$", "gray", (0, 255)),
              (d0, "$I - I^*$ at the start", "gray", (-255, 255)),
              (d1, "$I - I^*$ at the end", "gray", (-255, 255))]
    for ax, (im, name, cmap, (lo, hi)) in zip(axes.flat, panels):
        ax.imshow(im, cmap=cmap, vmin=lo, vmax=hi, interpolation="nearest")
        ax.set_title(name)
        ax.set_xticks([])
        ax.set_yticks([])
    ax = axes[1, 1]
    ax.semilogy(np.arange(len(run)), run.error_norm, color="tab:blue")
    ax.set_xlabel("iteration")
    ax.set_title(r"$\|e\| = \|I - I^*\|$ (grey levels)")
    velocities(run, axes[1, 2])  # type: ignore[arg-type]
    fig.suptitle(title or "photometric visual servoing")
    fig.tight_layout()
    return fig


def rendered_points_figure(rendered: "RenderedResult", analytic: "Result", *, title: Optional[str] = None,
                           figsize: Sequence[float] = (15, 4.5)) -> "Figure":
    """IBVS on rendered discs against the analytic run from the same start: the image trajectories (blob
    centroids solid, analytic points dashed), ``‖e‖`` of both, and the bias per iteration (largest over the
    points) of the centroids to the discs' ellipse centres and to the images of their centres."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, 3, figsize=tuple(figsize))
    ax = axes[0]
    uv = analytic.image_points()
    for i in range(rendered.centroids.shape[1]):
        c = _COLOURS[i % len(_COLOURS)]
        ax.plot(rendered.centroids[:, i, 0], rendered.centroids[:, i, 1], color=c, lw=1.5)
        ax.plot(uv[:, i, 0], uv[:, i, 1], "--", color="k", lw=0.8)
        ax.plot(*rendered.desired_centroids[i], "x", color=c, ms=8, mew=2)
    ax.set_xlim(0.0, float(rendered.camera.width))
    ax.set_ylim(float(rendered.camera.height), 0.0)
    ax.set_aspect("equal")
    ax.set_xlabel("u (pixels)")
    ax.set_ylabel("v (pixels)")
    ax.set_title("image: blob centroids (—), analytic points (--)")
    ax = axes[1]
    ax.semilogy(rendered.error_norm, label="rendered discs")
    ax.semilogy(analytic.error_norm, "--", color="k", label="analytic")
    ax.set_xlabel("iteration")
    ax.set_title(r"$\|e\|$")
    ax.legend(fontsize=8)
    ax = axes[2]
    ax.plot(rendered.centroid_bias("ellipse").max(axis=1), label="centroid − ellipse centre")
    ax.plot(rendered.centroid_bias("centre").max(axis=1), label="centroid − image of the disc's centre")
    ax.set_xlabel("iteration")
    ax.set_ylabel("pixels (largest over the points)")
    ax.set_title("centroid bias")
    ax.legend(fontsize=8)
    fig.suptitle(title or "4-point IBVS through rendered images")
    fig.tight_layout()
    return fig
