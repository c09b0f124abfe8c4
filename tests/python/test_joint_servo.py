"""``vs.JointServo``: the joint-space law ``q̇ = −λ (L̂ M)⁺ (s − s*)`` of vs-core for each of ViSP's five
configurations, recomputed with numpy (``M`` built from the given matrices, eye-to-hand with its sign) to
1e-12 for a 7-joint and a 4-joint arm; the adaptive gain at ``‖J⁺e‖∞``, damped least squares, velocity
limits scaling the whole vector, pickles continuing bit for bit, and bad sizes naming the argument."""

import pickle

import numpy as np
import pytest

import visual_servoing as vs

TOL = 1e-6  # vs_core::solve::VISP_RANK_TOLERANCE, the default tolerance


def arm(dof):
    """A Panda-like arm of 7 joints, or its first 4 (tip at panda_link4), and joint positions."""
    robot = vs.Robot.panda_like() if dof == 7 else vs.Robot.panda_like("panda_link4")
    assert robot.dof == dof
    q = np.array([0.1, -0.4, 0.2, -2.0, 0.3, 1.6, 0.7])[:dof]
    return robot, q


def task(rng, k=8):
    """s, s*, L_s, L_{s*} of k rows (a generic, well-conditioned interaction matrix)."""
    return rng.normal(size=k), rng.normal(size=k), rng.normal(size=(k, 6)), rng.normal(size=(k, 6))


def matrices(dof, rng):
    """Every matrix a configuration may take, and M = (sign) product for each configuration."""
    robot, q = arm(dof)
    eJe = robot.jacobian(q, "tip")
    fJe = robot.jacobian(q, "base")
    assert eJe.shape == fJe.shape == (6, dof)
    cVe = vs.twist_transform(vs.pose(rng.normal(size=3), 0.5 * rng.normal(size=3)))
    cVf = vs.twist_transform(vs.pose(rng.normal(size=3), 0.5 * rng.normal(size=3)))
    fVe = vs.twist_transform(robot.fkine(q))
    return {
        "eye_in_hand": (dict(cVe=cVe, eJe=eJe), cVe @ eJe),
        "eye_to_hand": (dict(cVe=cVe, eJe=eJe), -cVe @ eJe),
        "eye_to_hand_cVf_fVe_eJe": (dict(cVf=cVf, fVe=fVe, eJe=eJe), -cVf @ fVe @ eJe),
        "eye_to_hand_cVf_fJe": (dict(cVf=cVf, fJe=fJe), -cVf @ fJe),
    }


CONFIGURATIONS = ["eye_in_hand", "eye_to_hand", "eye_to_hand_cVf_fVe_eJe", "eye_to_hand_cVf_fJe"]


@pytest.mark.parametrize("dof", [7, 4])
@pytest.mark.parametrize("configuration", CONFIGURATIONS)
def test_the_law_is_the_chapters_for_each_configuration(dof, configuration):
    rng = np.random.default_rng(dof)
    given, M = matrices(dof, rng)[configuration]
    s, s_star, L, _ = task(rng)
    servo = vs.JointServo(dof, gain=0.7)
    qdot = servo.step(s, s_star, L, configuration=configuration, **given)
    J = L @ M
    e1 = np.linalg.pinv(J, rcond=TOL) @ (s - s_star)
    assert qdot.shape == (dof,)
    np.testing.assert_allclose(qdot, -0.7 * e1, rtol=0, atol=1e-12)
    np.testing.assert_allclose(servo.e1, e1, rtol=0, atol=1e-12)
    np.testing.assert_allclose(servo.singular_values, np.linalg.svd(J, compute_uv=False), rtol=0, atol=1e-12)
    assert servo.rank == min(dof, 6) and servo.lambda_ == 0.7 and servo.scale == 1.0  # L is 8 × 6


def test_camera_velocity_is_the_camera_twist_for_six_joints():
    rng = np.random.default_rng(6)
    s, s_star, L, _ = task(rng)
    servo = vs.JointServo(6, gain=0.5)
    qdot = servo.step(s, s_star, L, configuration="camera")
    np.testing.assert_allclose(qdot, -0.5 * np.linalg.pinv(L, rcond=TOL) @ (s - s_star), rtol=0, atol=1e-12)
    # The same as vs.Servo's camera twist.
    np.testing.assert_allclose(qdot, vs.Servo(0.5).step(s, s_star, L), rtol=0, atol=1e-12)
    with pytest.raises(vs.ShapeError, match="configuration camera"):
        vs.JointServo(7).step(s, s_star, L, configuration="camera")


@pytest.mark.parametrize("dof", [7, 4])
def test_adaptive_gain_at_the_velocity_inf_norm(dof):
    rng = np.random.default_rng(10 + dof)
    given, M = matrices(dof, rng)["eye_to_hand"]
    s, s_star, L, _ = task(rng)
    gain = vs.Gain.visp_default()
    servo = vs.JointServo(dof, gain=gain)
    qdot = servo.step(s, s_star, L, configuration="eye_to_hand", **given)
    e1 = np.linalg.pinv(L @ M, rcond=TOL) @ (s - s_star)
    lam = gain(np.abs(e1).max())
    assert abs(servo.lambda_ - lam) < 1e-14
    np.testing.assert_allclose(qdot, -lam * e1, rtol=0, atol=1e-12)


@pytest.mark.parametrize("dof", [7, 4])
def test_damped_least_squares(dof):
    rng = np.random.default_rng(20 + dof)
    given, M = matrices(dof, rng)["eye_in_hand"]
    s, s_star, L, _ = task(rng)
    mu = 0.3
    servo = vs.JointServo(dof, gain=0.5, inversion="dls", damping=mu)
    qdot = servo.step(s, s_star, L, **given)
    J = L @ M
    e1 = np.linalg.solve(J.T @ J + mu**2 * np.eye(dof), J.T @ (s - s_star))
    np.testing.assert_allclose(qdot, -0.5 * e1, rtol=0, atol=1e-12)
    with pytest.raises(vs.VisualServoingError, match="damping"):
        vs.JointServo(dof, inversion="dls")


def test_limits_scale_the_whole_vector():
    rng = np.random.default_rng(30)
    given, M = matrices(7, rng)["eye_in_hand"]
    s, s_star, L, _ = task(rng)
    free = vs.JointServo(7, gain=0.5).step(s, s_star, L, **given)
    limits = np.full(7, np.inf)
    limits[2] = 0.5 * abs(free[2])
    limits[5] = 0.25 * abs(free[5])
    servo = vs.JointServo(7, gain=0.5, limits=limits)
    qdot = servo.step(s, s_star, L, **given)
    assert servo.scale == pytest.approx(0.25, abs=1e-15)
    np.testing.assert_allclose(qdot, 0.25 * free, rtol=0, atol=1e-15)
    assert np.all(np.abs(qdot) <= limits * (1 + 1e-15))


def test_pickle_continues_bit_for_bit():
    rng = np.random.default_rng(40)
    given, _ = matrices(7, rng)["eye_to_hand_cVf_fVe_eJe"]
    limits = np.array([0.3, np.inf, 0.2, 0.4, np.inf, 0.5, 0.6])
    a = vs.JointServo(7, gain=vs.Gain.visp_default(), interaction="desired", inversion="dls", damping=0.05,
                      limits=limits)
    steps = [task(rng) for _ in range(10)]
    for s, s_star, L, L_star in steps[:5]:
        a.step(s, s_star, L, L_star, configuration="eye_to_hand_cVf_fVe_eJe", **given)
    b = pickle.loads(pickle.dumps(a))
    assert type(b) is vs.JointServo and b.dof == 7
    for name in ("e1", "singular_values", "rank", "scale", "lambda_"):
        np.testing.assert_array_equal(getattr(b, name), getattr(a, name))
    for s, s_star, L, L_star in steps[5:]:
        qa = a.step(s, s_star, L, L_star, configuration="eye_to_hand_cVf_fVe_eJe", **given)
        qb = b.step(s, s_star, L, L_star, configuration="eye_to_hand_cVf_fVe_eJe", **given)
        assert qa.tobytes() == qb.tobytes()
    config, state = a.to_parts()
    assert vs.JointServo.from_parts(config, state).to_parts() == (config, state)


def test_desired_and_user_interaction():
    rng = np.random.default_rng(50)
    given, M = matrices(4, rng)["eye_in_hand"]
    s, s_star, L, L_star = task(rng)
    servo = vs.JointServo(4, interaction="desired")
    servo.step(s, s_star, L, L_star, **given)
    # L_{s*} is kept from the first step until refresh_desired.
    s2, _, L2, L_star2 = task(rng)
    q = servo.step(s2, s_star, L2, L_star2, **given)
    np.testing.assert_allclose(q, -0.5 * np.linalg.pinv(L_star @ M, rcond=TOL) @ (s2 - s_star), rtol=0, atol=1e-12)
    servo.refresh_desired()
    q = servo.step(s2, s_star, L2, L_star2, **given)
    np.testing.assert_allclose(q, -0.5 * np.linalg.pinv(L_star2 @ M, rcond=TOL) @ (s2 - s_star), rtol=0, atol=1e-12)
    with pytest.raises(vs.VisualServoingError, match="L_star"):
        vs.JointServo(4, interaction="mean").step(s, s_star, L, **given)
    user = vs.JointServo(4, interaction="user")
    user.set_interaction(L_star)
    q = user.step(s, s_star, L, **given)
    np.testing.assert_allclose(q, -0.5 * np.linalg.pinv(L_star @ M, rcond=TOL) @ (s - s_star), rtol=0, atol=1e-12)


def test_bad_sizes_raise_shape_errors_naming_the_argument():
    rng = np.random.default_rng(60)
    given, _ = matrices(7, rng)["eye_in_hand"]
    s, s_star, L, _ = task(rng)
    servo = vs.JointServo(7)
    with pytest.raises(vs.ShapeError, match="eJe"):
        servo.step(s, s_star, L, cVe=given["cVe"], eJe=given["eJe"].T)
    with pytest.raises(vs.ShapeError, match="eJe"):
        servo.step(s, s_star, L, cVe=given["cVe"], eJe=given["eJe"][:, :6])
    with pytest.raises(vs.ShapeError, match="cVe"):
        servo.step(s, s_star, L, cVe=given["cVe"][:5], eJe=given["eJe"])
    with pytest.raises(vs.ShapeError, match="cVf"):
        servo.step(s, s_star, L, configuration="eye_to_hand_cVf_fJe", cVf=np.eye(5), fJe=given["eJe"])
    with pytest.raises(vs.ShapeError, match="fJe"):
        servo.step(s, s_star, L, configuration="eye_to_hand_cVf_fJe", cVf=np.eye(6), fJe=np.ones((6, 4)))
    with pytest.raises(vs.ShapeError, match="L"):
        servo.step(s, s_star, L[:, :5], **given)
    with pytest.raises(vs.ShapeError, match="s_star"):
        servo.step(s, s_star[:7], L, **given)
    with pytest.raises(vs.ShapeError, match="joint velocity limits"):
        vs.JointServo(7, limits=np.ones(6))
    with pytest.raises(vs.ShapeError, match="dof"):
        vs.JointServo(17)
    with pytest.raises(vs.VisualServoingError, match="eJe"):
        servo.step(s, s_star, L, cVe=given["cVe"])
    with pytest.raises(vs.VisualServoingError, match="fJe"):
        servo.step(s, s_star, L, fJe=given["eJe"], **given)
    with pytest.raises(vs.VisualServoingError, match="configuration"):
        servo.step(s, s_star, L, configuration="eye_on_hand", **given)
