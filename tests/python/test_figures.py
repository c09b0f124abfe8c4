"""The main job: python -m visual_servoing.figures writes one PNG per figure and summary.csv."""

import csv
import subprocess
import sys

import pytest

pytest.importorskip("matplotlib")


def test_figures_main_job(tmp_path):
    out = subprocess.run([sys.executable, "-m", "visual_servoing.figures", "--out", str(tmp_path), "--dpi", "50"],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    stems = ["pbvs_cto", "pbvs_cdtc", "2.5d", "2.5d_second", "ibvs_current", "ibvs_desired", "ibvs_mean",
             "lines_desired", "sphere_hybrid", "convergence_map"]
    for s in stems:
        png = tmp_path / f"{s}.png"
        assert png.exists() and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", s
    rows = list(csv.DictReader(open(tmp_path / "summary.csv")))
    assert [r["figure"] for r in rows] == stems[:-1]
    by = {r["figure"]: r for r in rows}
    assert by["ibvs_current"]["iterations_to_1e-3"] == "314"
    assert all(r["status"] == "completed" for r in rows)
    assert by["sphere_hybrid"]["law"] == "hybrid" and float(by["sphere_hybrid"]["final_error"]) < 5e-6
    assert "ibvs_desired" in out.stdout and "wrote 10 figures" in out.stdout


def test_plot_functions_take_axes():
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
    plt.close(fig)
    plt.close(r.plot())


def test_hybrid_plot_helpers():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    import visual_servoing as vs
    from visual_servoing import plot

    run = vs.simulate_sphere_hybrid(iterations=30)
    fig, ax = plt.subplots()
    plot.feature_components(run, ax)
    plt.close(fig)
    plt.close(plot.hybrid_figure(run))
