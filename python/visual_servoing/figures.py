"""The chapter's simulations of the 4-point square (SCENARIO.md, scenario A), one PNG per figure.

    python -m visual_servoing.figures --out figures

writes into ``--out``:

- ``pbvs_cto.png`` — ``s = (c t_o, θu)`` [6.70]; ``pbvs_cdtc.png`` — ``s = (c* t_c, θu)`` [6.71];
- ``2.5d.png`` — ``e = (x − x*, y − y*, log Z/Z*, θu)`` [6.73]; ``2.5d_second.png`` — ``(c* t_c, x, y, θu_z)``
  [6.75];
- ``ibvs_current.png``, ``ibvs_desired.png``, ``ibvs_mean.png`` — 4 points with ``L_s``, ``L_{s*}``,
  ``½(L_s + L_{s*})``;
- ``lines_desired.png`` — the 4 edges as lines ``(ρ, θ)`` with ``L_{s*}``;
- ``sphere_hybrid.png`` — the hybrid task on a sphere [6.92]–[6.97]: the ellipse kept centred at its size
  (3 constraints, a pivot-ball link) while a constant secondary velocity along x, through the projector
  ``I − W⁺W``, turns the camera round the sphere: the components of ``s`` and of ``v_c``;
- ``photometric.png`` — photometric servoing (Collewet & Marchand, ViSP's law and defaults) on a textured
  plane through rendered 160 × 120 images from a start 7 cm and 5° off: initial, desired and difference
  images at the start and the end, ``‖I − I*‖`` per iteration, ``v_c``;
- ``points_rendered.png`` — scenario A's 4-point IBVS on discs rendered in each frame and measured as blob
  centroids, against the analytic run: image trajectories, ``‖e‖``, the centroid bias;
- ``convergence_map.png`` — a batch run: iterations to ``‖e‖ < 1e-3`` of 4-point IBVS over initial
  rotations about the optical axis and tilts;
- ``summary.csv`` — per figure: iterations to ``‖e‖ < 1e-3``, final ``‖e‖``, peak ``|v|`` (cm/s) and
  ``|ω|`` (deg/s), status; the table is printed too.

Each run is the scenario's (:mod:`visual_servoing.scenario`): ``λ = 0.5``, ``dt = 0.04 s``, 400 iterations,
the 640 × 480 camera with ``px = py = 800``.
"""

from __future__ import annotations

import argparse
import csv
import sys
import time
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np

from . import _vs
from ._vs import scenario
from .simulation import (
    HybridRun,
    PhotometricResult,
    RenderedResult,
    Result,
    convergence_map,
    simulate_lines,
    simulate_photometric,
    simulate_points,
    simulate_points_rendered,
    simulate_sphere_hybrid,
)

TOL = 1e-3
#: The scenario's gain, sampling period and run length (:mod:`visual_servoing.scenario`).
_SCENARIO: Dict[str, Any] = dict(gain=scenario.GAIN, dt=scenario.DT, iterations=scenario.ITERATIONS)

#: (file stem, title, how to run it)
FIGURES: List[Tuple[str, str, Callable[[], Result]]] = []


def _points(law: str, interaction: str = "current") -> Callable[[], Result]:
    def run() -> Result:
        cMo, cdMo = scenario.poses_a()
        return simulate_points(scenario.square(), cMo, cdMo, law, interaction, **_SCENARIO)

    return run


def _lines() -> Result:
    cMo, cdMo = scenario.poses_a()
    return simulate_lines(scenario.square(), cMo, cdMo, "desired", **_SCENARIO)


FIGURES += [
    ("pbvs_cto", r"PBVS $s = ({}^{c}t_o, \theta u)$", _points("pbvs_cto")),
    ("pbvs_cdtc", r"PBVS $s = ({}^{c^*}t_c, \theta u)$", _points("pbvs_cdtc")),
    ("2.5d", r"2½-D $e = (x - x^*, y - y^*, \log Z/Z^*, \theta u)$", _points("2.5d")),
    ("2.5d_second", r"2½-D $e = ({}^{c^*}t_c, x - x^*, y - y^*, \theta u_z)$", _points("2.5d_second")),
    ("ibvs_current", r"IBVS, 4 points, $\hat L = L_s$", _points("ibvs", "current")),
    ("ibvs_desired", r"IBVS, 4 points, $\hat L = L_{s^*}$", _points("ibvs", "desired")),
    ("ibvs_mean", r"IBVS, 4 points, $\hat L = \frac{1}{2}(L_s + L_{s^*})$", _points("ibvs", "mean")),
    ("lines_desired", r"IBVS, 4 lines $(\rho, \theta)$, $\hat L = L_{s^*}$", _lines),
]

COLUMNS = ["figure", "law", "interaction", "features", "iterations_to_1e-3", "final_error", "peak_v_cm_s", "peak_w_deg_s", "status"]


def _row(stem: str, r: "Result | HybridRun") -> dict:
    s = r.summary(TOL)
    return {
        "figure": stem,
        "law": s["law"],
        "interaction": s["interaction"],
        "features": s["features"],
        "iterations_to_1e-3": "" if s["iterations_to_tol"] is None else s["iterations_to_tol"],
        "final_error": f"{s['final_error']:.3e}",
        "peak_v_cm_s": f"{s['peak_v_cm_s']:.2f}",
        "peak_w_deg_s": f"{s['peak_w_deg_s']:.2f}",
        "status": s["status"],
    }


def _table(rows: Sequence[dict]) -> str:
    widths = {c: max(len(c), *(len(str(r[c])) for r in rows)) for c in COLUMNS}
    line = "  ".join(c.ljust(widths[c]) for c in COLUMNS)
    out = [line, "  ".join("-" * widths[c] for c in COLUMNS)]
    for r in rows:
        out.append("  ".join(str(r[c]).ljust(widths[c]) for c in COLUMNS))
    return "\n".join(out)


def convergence_grid(
    interaction: str = "current",
    rz_deg: Optional[np.ndarray] = None,
    tilt_deg: Optional[np.ndarray] = None,
    distance: float = 1.0,
) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Iterations to ‖e‖ < 1e-3 (NaN: not reached) of 4-point IBVS from ``cMo`` at ``distance`` on the
    optical axis, rotated by ``rz`` about it and tilted by ``tilt`` about x, to scenario A's desired pose
    (the Rust batch :func:`~visual_servoing.convergence_map`)."""
    rz = np.arange(-180.0, 181.0, 10.0) if rz_deg is None else np.asarray(rz_deg, dtype=float)
    tilt = np.arange(0.0, 71.0, 10.0) if tilt_deg is None else np.asarray(tilt_deg, dtype=float)
    _, cdMo = scenario.poses_a()
    initial = []
    for b in tilt:
        for a in rz:
            M = np.eye(4)
            M[:3, :3] = _vs.rotation([0.0, 0.0, np.radians(a)]) @ _vs.rotation([np.radians(b), 0.0, 0.0])
            M[:3, 3] = [0.0, 0.0, distance]
            initial.append(M)
    out = convergence_map(scenario.square(), np.array(initial), cdMo, "ibvs", interaction, tol=TOL, progress=False,
                          **_SCENARIO)
    values = np.where(out.converged, out.iterations, np.nan)
    return rz, tilt, values.reshape(len(tilt), len(rz))


def texture(size: int = 200) -> np.ndarray:
    """A smooth procedural texture (size, size) uint8: a sum of sinusoids of periods 80 to 150 texels (6 to 12 cm
    on the 0.4 m plane: a photometric loop converges from a few centimetres off; periods of 40 texels do not)."""
    i, j = np.mgrid[0:size, 0:size].astype(float)
    t = 128 + 50 * np.sin(2 * np.pi * j / 80.0) * np.cos(2 * np.pi * i / 110.0) + 40 * np.sin(2 * np.pi * (i + j) / 150.0)
    return np.clip(np.rint(t), 0, 255).astype(np.uint8)


#: The textured 0.4 m square of the photometric figure (texture top-left, top-right, bottom-right, bottom-left).
PLANE_CORNERS = np.array([[-0.2, -0.2, 0.0], [0.2, -0.2, 0.0], [0.2, 0.2, 0.0], [-0.2, 0.2, 0.0]])


def photometric_run(iterations: int = 150) -> PhotometricResult:
    """Photometric servoing from ``(3, −2, 65) cm, (3, −2, 4)°`` to ``(0, 0, 60) cm`` on :func:`texture` with
    a 160 × 120 camera, ``px = py = 300``: ViSP's law (λ = 30, μ = 0.01 then 1e-4, H of the desired image)."""
    cdMo = _vs.pose([0.0, 0.0, 0.6], [0.0, 0.0, 0.0])
    cMo = _vs.pose([0.03, -0.02, 0.65], np.radians([3.0, -2.0, 4.0]))
    return simulate_photometric(texture(), PLANE_CORNERS, cMo, cdMo, (300.0, 300.0, 80.0, 60.0), (120, 160),
                                iterations=iterations)


def rendered_points_run() -> Tuple[RenderedResult, Result]:
    """Scenario A through rendered discs (2 cm radius) and the analytic run from the same start."""
    cMo, cdMo = scenario.poses_a()
    rendered = simulate_points_rendered(scenario.square(), cMo, cdMo, "current", **_SCENARIO)
    analytic = simulate_points(scenario.square(), cMo, cdMo, "ibvs", "current", **_SCENARIO)
    return rendered, analytic


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m visual_servoing.figures", description=__doc__.split("\n")[0])
    parser.add_argument("--out", default="figures", help="output folder (created if needed)")
    parser.add_argument("--dpi", type=int, default=110)
    parser.add_argument("--no-map", action="store_true", help="skip the convergence-domain map")
    args = parser.parse_args(argv)

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from . import plot

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    rows = []
    written = []
    for stem, title, run in FIGURES:
        r = run()
        rows.append(_row(stem, r))
        fig = plot.result_figure(r, title=title)
        path = out / f"{stem}.png"
        fig.savefig(path, dpi=args.dpi)
        plt.close(fig)
        written.append(path)
    sphere = simulate_sphere_hybrid()
    rows.append(_row("sphere_hybrid", sphere))
    fig = plot.hybrid_figure(sphere, title=r"hybrid task: sphere centred at its size, $v_2 = (0.2, 0, 0, 0, 0, 0)$ "
                                           r"through $I - W^+W$")
    path = out / "sphere_hybrid.png"
    fig.savefig(path, dpi=args.dpi)
    plt.close(fig)
    written.append(path)
    photo = photometric_run()
    t_err, r_err = photo.pose_error()
    print(f"photometric: {len(photo)} iterations, final ‖I − I*‖ = {photo.error_norm[-1]:.3g}, "
          f"pose error {t_err * 1e3:.3g} mm / {r_err:.3g}°, {photo.status}")
    fig = plot.photometric_figure(photo, title="photometric servoing (Collewet & Marchand), ViSP's law: "
                                               f"final pose error {t_err * 1e3:.2g} mm, {r_err:.2g}°")
    path = out / "photometric.png"
    fig.savefig(path, dpi=args.dpi)
    plt.close(fig)
    written.append(path)
    rendered, analytic = rendered_points_run()
    rows.append(_row("points_rendered", rendered))
    fig = plot.rendered_points_figure(rendered, analytic, title=r"4-point IBVS through rendered discs, "
                                      r"$\hat L = L_s$, against the analytic run")
    path = out / "points_rendered.png"
    fig.savefig(path, dpi=args.dpi)
    plt.close(fig)
    written.append(path)
    if not args.no_map:
        fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
        for ax, interaction in zip(axes, ("current", "desired")):
            rz, tilt, values = convergence_grid(interaction)
            plot.convergence_map(rz, tilt, values, ax=ax, xlabel="initial rotation about the optical axis (deg)",
                                 ylabel="initial tilt about x (deg)",
                                 title=f"4-point IBVS, {interaction} interaction: iterations to ‖e‖ < 1e-3")
        fig.tight_layout()
        path = out / "convergence_map.png"
        fig.savefig(path, dpi=args.dpi)
        plt.close(fig)
        written.append(path)
    with open(out / "summary.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS)
        w.writeheader()
        w.writerows(rows)
    print(_table(rows))
    print(f"\nwrote {len(written)} figures and summary.csv to {out}/ in {time.perf_counter() - t0:.1f} s")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
