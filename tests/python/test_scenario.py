"""``visual_servoing.scenario``: the canonical task of SCENARIO.md, read from Rust's ``vs_sim::scenario``, and
the ``simulation.square`` / ``scenario_a`` aliases of it."""

import numpy as np

import visual_servoing as vs
from visual_servoing import simulation


def test_the_values_are_the_scenarios():
    sc = vs.scenario
    assert (sc.GAIN, sc.DT, sc.ITERATIONS, sc.SIDE) == (0.5, 0.04, 400, 0.2)
    assert np.array_equal(sc.square(), [[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]])
    cMo, cdMo = sc.poses_a()
    # Built as vs.pose builds them: bit for bit.
    assert np.array_equal(cMo, vs.pose([-0.1, -0.1, 1.0], np.radians([40.0, 10.0, 60.0])))
    assert np.array_equal(cdMo, vs.pose([0.0, 0.0, 0.5], [0.0, 0.0, 0.0]))
    cam, default = sc.camera(), vs.Camera()
    assert (cam.intrinsics, cam.width, cam.height) == (default.intrinsics, default.width, default.height)


def test_importable_by_name_and_fresh_arrays():
    from visual_servoing.scenario import poses_a, square

    P = square()
    P[0, 0] = 1.0  # a copy: the next call is unchanged
    assert square()[0, 0] == -0.1
    assert len(poses_a()) == 2


def test_simulation_aliases():
    assert np.array_equal(simulation.square(), vs.scenario.square())
    assert np.allclose(simulation.square(0.4), 2 * vs.scenario.square())
    for a, b in zip(simulation.scenario_a(), vs.scenario.poses_a()):
        assert np.array_equal(a, b)
