"""The main job: python -m visual_servoing.figures writes one PNG per figure and summary.csv."""

import csv
import subprocess
import sys

import numpy as np
import pytest




def test_figures_main_job(tmp_path):
    out = subprocess.run([sys.executable, "-m", "visual_servoing.figures", "--out", str(tmp_path), "--dpi", "50"],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    stems = ["pbvs_cto", "pbvs_cdtc", "2.5d", "2.5d_second", "ibvs_current", "ibvs_desired", "ibvs_mean",
             "lines_desired", "sphere_hybrid", "photometric", "points_rendered", "convergence_map"]
    for s in stems:
        png = tmp_path / f"{s}.png"
        assert png.exists() and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", s
    with open(tmp_path / "summary.csv") as f:
        rows = list(csv.DictReader(f))
    # Every figure but the photometric one (its error is in grey levels) and the map has a row.
    assert [r["figure"] for r in rows] == [s for s in stems[:-1] if s != "photometric"]
    by = {r["figure"]: r for r in rows}
    assert by["ibvs_current"]["iterations_to_1e-3"] == "314"
    assert all(r["status"] == "completed" for r in rows)
    assert by["sphere_hybrid"]["law"] == "hybrid" and float(by["sphere_hybrid"]["final_error"]) < 5e-6
    assert "ibvs_desired" in out.stdout and "wrote 12 figures" in out.stdout
    # The rendered-disc run converges as the analytic one does (314 iterations to 1e-3, give or take).
    assert abs(int(by["points_rendered"]["iterations_to_1e-3"]) - 314) <= 3
    assert "photometric: 150 iterations" in out.stdout and "completed" in out.stdout


def _lines(ax):
    """The (x, y) data of every line of an axes."""
    return [(np.asarray(l.get_xdata(), dtype=float), np.asarray(l.get_ydata(), dtype=float)) for l in ax.get_lines()]


def test_plot_functions_draw_the_run():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    import visual_servoing as vs
    from visual_servoing import plot
    from visual_servoing.simulation import scenario_a, square

    cMo, cdMo = scenario_a()
    r = vs.simulate_points(square(), cMo, cdMo, "ibvs", iterations=20)
    fig, axes = plt.subplots(1, 3)
    plot.image_trajectories(r, axes[0])
    plot.velocities(r, axes[1])
    plot.error_norm(r, axes[2])
    # Image: per point, its trajectory, its initial pixel and its desired pixel, in that order.
    uv, uv_star = r.image_points(), r.desired_image_points()
    lines = _lines(axes[0])
    assert len(lines) == 3 * uv.shape[1]
    for i in range(uv.shape[1]):
        (tx, ty), (ix, iy), (dx, dy) = lines[3 * i: 3 * i + 3]
        np.testing.assert_array_equal(tx, uv[:, i, 0])
        np.testing.assert_array_equal(ty, uv[:, i, 1])
        assert (ix[0], iy[0]) == (uv[0, i, 0], uv[0, i, 1]) and (dx[0], dy[0]) == tuple(uv_star[i])
    assert axes[0].get_xlim() == (0.0, 640.0) and axes[0].get_ylim() == (480.0, 0.0)
    # Velocities: v in cm/s, ω in deg/s, then the zero line.
    lines = _lines(axes[1])
    for j in range(6):
        k, y = lines[j]
        np.testing.assert_array_equal(k, np.arange(len(r)))
        want = r.velocity[:, j] * 100.0 if j < 3 else np.degrees(r.velocity[:, j])
        np.testing.assert_allclose(y, want, rtol=0, atol=1e-12)
    assert r.velocity[:, 2].any()
    # ‖e‖ on a log scale with the tolerance line.
    (k, en), (_, tol) = _lines(axes[2])[:2]
    np.testing.assert_array_equal(en, np.linalg.norm(r.error, axis=1))
    assert axes[2].get_yscale() == "log" and tol[0] == 1e-3
    plt.close(fig)
    fig = r.plot()
    assert len(fig.axes) == 4 and fig.axes[2].name == "3d"
    centres = r.camera_centres()
    x, y, z = fig.axes[2].get_lines()[0].get_data_3d()
    np.testing.assert_allclose(np.column_stack([x, y, z]), centres, rtol=0, atol=1e-12)
    plt.close(fig)


def test_hybrid_plot_helpers_draw_the_run():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    import visual_servoing as vs
    from visual_servoing import plot

    run = vs.simulate_sphere_hybrid(iterations=30)
    fig, ax = plt.subplots()
    plot.feature_components(run, ax)
    lines = _lines(ax)
    assert len(lines) == 2 * run.features.shape[1]
    for j in range(run.features.shape[1]):
        (k, s), (_, star) = lines[2 * j], lines[2 * j + 1]
        np.testing.assert_array_equal(s, run.features[:, j])
        assert star[0] == run.desired[j]
    plt.close(fig)
    fig = plot.hybrid_figure(run)
    x, z = _lines(fig.axes[2])[0]
    centres = np.array([-(M[:3, :3].T @ M[:3, 3]) for M in run.cMo])
    np.testing.assert_allclose(np.column_stack([x, z]), centres[:, [0, 2]], rtol=0, atol=1e-12)
    plt.close(fig)
