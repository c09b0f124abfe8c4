"""Robustness to calibration errors with the batch API: 4-point IBVS of scenario A when the controller's
depths are off by a factor and its focal length is wrong, with current and desired interaction matrices.

Each run is one dict of :func:`visual_servoing.simulate_points` arguments; :func:`simulate_batch` runs them in
threads (the Rust loop releases the GIL).
"""

import itertools

import numpy as np

import visual_servoing as vs
from visual_servoing.scenario import camera, poses_a, square

cMo, cdMo = poses_a()
depth_scales = [0.5, 1.0, 2.0, 4.0]
focal_errors = [0.8, 1.0, 1.25]  # the focal length the controller believes, relative to the true 800 px
px, py, u0, v0 = camera().intrinsics
cases = list(itertools.product(["current", "desired"], depth_scales, focal_errors))
runs = [
    dict(points=square(), cMo=cMo, cdMo=cdMo, law="ibvs", interaction=interaction, depth_scale=ds,
         model_intrinsics=(px * f, py * f, u0, v0))
    for interaction, ds, f in cases
]
results = vs.simulate_batch(runs)

print(f"{'L̂':8} {'depth ×':>8} {'focal ×':>8} {'iters to 1e-3':>14} {'final ‖e‖':>10} {'pose error (mm)':>16}")
for (interaction, ds, f), r in zip(cases, results):
    k = r.first_below(1e-3)
    mm = 1000 * np.linalg.norm(r.final_cMo[:3, 3] - cdMo[:3, 3])  # where the camera really ended
    print(f"{interaction:8} {ds:8.2f} {f:8.2f} {('—' if k is None else k):>14} {r.error_norm[-1]:10.1e} {mm:16.1f}")

# The same question as a Monte-Carlo study in Rust (parallel, without the GIL): 5 % focal error, 5 px on
# the principal point, 20 % on the depths.
study = vs.calibration_study(square(), cMo, cdMo, "ibvs", runs=200, focal=0.05, principal_point=5, depth=0.2, seed=1)
print(f"\nMonte-Carlo, 200 runs: {100 * study.converged_fraction:.0f} % reach ‖e‖ < 1e-3; final camera centre error "
      f"median {1000 * np.median(study.final_translation_error):.1f} mm, max {1000 * study.final_translation_error.max():.1f} mm")
