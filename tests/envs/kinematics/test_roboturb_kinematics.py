"""Roboturb kinematics against MuJoCo's site poses, the thesis's closed form, round trips."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest

import armbench
from armbench.envs.kinematics import UnreachablePoseError
from armbench.envs.kinematics import roboturb as spatial
from armbench.envs.kinematics import roboturb_planar as planar

ASSETS = Path(armbench.__file__).resolve().parent / "assets"
# Weihmann (2011) Table 7.12: the PRRR posture of the x-direction capability case, P = (0.7, 0.1),
# theta_P = 0.
TABLE_7_12_Q = np.array(
    [0.223102947199773, -1.819189850276430, 2.264573132674993, -0.445383492704798]
)


def _model(robot: str) -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_path(str(ASSETS / robot / f"{robot}.xml"))


def _site_in_base_frame(
    model: mujoco.MjModel, q: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Returns MuJoCo's end_effector position, rotation, (6, n) Jacobian in base_link's frame."""
    data = mujoco.MjData(model)
    data.qpos[:] = q
    mujoco.mj_forward(model, data)
    base_rotation = data.body("base_link").xmat.reshape(3, 3)
    site = data.site("end_effector")
    jacobian = np.zeros((6, model.nv))
    mujoco.mj_jacSite(model, data, jacobian[:3], jacobian[3:], site.id)
    position = base_rotation.T @ (site.xpos - data.body("base_link").xpos)
    rotation = base_rotation.T @ site.xmat.reshape(3, 3)
    return (
        position,
        rotation,
        np.vstack([base_rotation.T @ jacobian[:3], base_rotation.T @ jacobian[3:]]),
    )


def _random_q(module, rng: np.random.Generator, count: int) -> np.ndarray:
    return rng.uniform(
        module.JOINT_LOWER_LIMITS, module.JOINT_UPPER_LIMITS, size=(count, len(module.JOINT_NAMES))
    )


def _wrapped(angles: np.ndarray) -> np.ndarray:
    return np.mod(angles + np.pi, 2 * np.pi) - np.pi


def test_planar_forward_kinematics_and_jacobian_match_mujoco_at_random_configurations():
    """Asserts (X_P, Y_P, theta_P) and the 3x4 Jacobian against the site pose and mj_jacSite."""
    model = _model("roboturb_planar")
    for q in _random_q(planar, np.random.default_rng(0), 50):
        position, rotation, jacobian = _site_in_base_frame(model, q)
        pose = planar.forward_kinematics(q)
        # 1e-12: both are double-precision evaluations of the same chain.
        np.testing.assert_allclose(
            pose[:2], position[:2], atol=1e-12, err_msg=f"X_P, Y_P at q = {q}"
        )
        np.testing.assert_allclose(
            position[2], 0, atol=1e-12, err_msg="the tool left the plane of motion"
        )
        theta = np.arctan2(rotation[1, 0], rotation[0, 0])
        np.testing.assert_allclose(
            _wrapped(pose[2] - theta), 0, atol=1e-12, err_msg=f"theta_P at q = {q}"
        )
        np.testing.assert_allclose(
            planar.jacobian(q),
            jacobian[[0, 1, 5]],
            atol=1e-12,
            err_msg=f"Jacobian (x, y, theta) at q = {q}",
        )


def test_planar_forward_kinematics_is_the_thesis_closed_form():
    """Asserts eqs. 7.51/7.54/7.55 written out, with X_A = 0.3 cos(pi/6) (printed: 0.26)."""
    for q in _random_q(planar, np.random.default_rng(1), 20):
        rail, b, c, d = q
        x = (
            0.3 * np.cos(np.pi / 6)
            + rail * np.cos(np.pi / 6)
            + 0.3 * np.cos(b)
            + 0.3 * np.cos(b + c)
            + 0.05 * np.cos(b + c + d)
        )
        y = (
            0.15
            + rail * np.sin(np.pi / 6)
            + 0.3 * np.sin(b)
            + 0.3 * np.sin(b + c)
            + 0.05 * np.sin(b + c + d)
        )
        np.testing.assert_allclose(
            planar.forward_kinematics(q), [x, y, b + c + d], atol=1e-14, err_msg=f"q = {q}"
        )
    # Table 7.12 closes on P = (0.7, 0.1) to 2e-8 m and on theta_P = 0 to 2.1e-7 rad: the DE stopped
    # at e_g = 5 e_pos + e_or ~ 4e-14 (sec. 7.2.2). With X_A = 0.26 the tip would miss by 2e-4 m.
    pose = planar.forward_kinematics(TABLE_7_12_Q)
    np.testing.assert_allclose(
        pose[:2], [0.7, 0.1], rtol=0, atol=3e-8, err_msg="Table 7.12 tool position"
    )
    np.testing.assert_allclose(pose[2], 0.0, atol=3e-7, err_msg="Table 7.12 tool angle")


@pytest.mark.parametrize("elbow, sign", [("up", -1.0), ("down", 1.0)])
def test_planar_inverse_kinematics_round_trips_on_both_elbow_branches(elbow, sign):
    """Asserts IK(FK(q), L_A, elbow) = q on each branch, at random reachable poses."""
    rng = np.random.default_rng(2)
    q = _random_q(planar, rng, 200)
    # Keep 0.1 rad away from the stretched (theta_C = 0) and folded (|theta_C| = pi) singularities,
    # where acos amplifies rounding errors without bound.
    q[:, 2] = sign * rng.uniform(0.1, np.pi - 0.1, size=len(q))
    solved = planar.inverse_kinematics(planar.forward_kinematics(q), q[:, 0], elbow=elbow)
    # 1e-9: the required bound; this far from the singularities the closed form stays within 1.5e-14
    # (measured over 1e5 samples).
    np.testing.assert_array_equal(solved[:, 0], q[:, 0], err_msg="rail position is passed through")
    np.testing.assert_allclose(
        _wrapped(solved[:, 1:] - q[:, 1:]), 0, atol=1e-9, err_msg=f"{elbow} branch"
    )
    assert planar.elbow_of(solved[0]) == elbow


def test_planar_inverse_kinematics_recovers_the_table_7_12_posture():
    """Asserts the closed form (sec. 7.2.6) gives Table 7.12's angles from pose, rail, mode."""
    solved = planar.inverse_kinematics([0.7, 0.1, 0.0], TABLE_7_12_Q[0], elbow="down")
    # 5e-7 rad: the table's posture misses theta_P = 0 by 2.1e-7 rad, and that lands on theta_D.
    np.testing.assert_allclose(
        solved, TABLE_7_12_Q, rtol=0, atol=5e-7, err_msg="Table 7.12 posture"
    )


def test_planar_inverse_kinematics_names_the_target_when_it_is_unreachable():
    """Asserts UnreachablePoseError with the target, for a far target and off-stroke rail."""
    with pytest.raises(UnreachablePoseError, match=r"pose \[2.0, 0.0, 0.0\].*reach"):
        planar.inverse_kinematics([2.0, 0.0, 0.0], 0.2)
    with pytest.raises(UnreachablePoseError, match=r"rail position 0.4 m.*stroke"):
        planar.inverse_kinematics([0.7, 0.1, 0.0], 0.4)
    with pytest.raises(ValueError, match="elbow must be one of"):
        planar.inverse_kinematics([0.7, 0.1, 0.0], 0.2, elbow="left")
    assert issubclass(UnreachablePoseError, ValueError)


def test_planar_limits_are_the_thesis_data():
    """Asserts the module constants: Table 7.19 speeds, eq. 7.62/7.64 forces and stroke."""
    np.testing.assert_array_equal(planar.JOINT_SPEED_LIMITS, [0.2, 4.0, 5.0, 5.0])
    np.testing.assert_array_equal(planar.JOINT_FORCE_LIMITS, [70.0, 10.0, 8.0, 4.0])
    np.testing.assert_array_equal(
        [planar.JOINT_LOWER_LIMITS[0], planar.JOINT_UPPER_LIMITS[0]], [0.05, 0.3]
    )


def test_spatial_forward_kinematics_and_jacobian_match_mujoco_at_random_configurations():
    """Asserts the site position, rotation and geometric Jacobian (v; omega) against MuJoCo."""
    model = _model("roboturb")
    for q in _random_q(spatial, np.random.default_rng(3), 50):
        position, rotation, jacobian = _site_in_base_frame(model, q)
        fk_position, fk_rotation = spatial.forward_kinematics(q)
        # 1e-12: both are double-precision evaluations of the same chain.
        np.testing.assert_allclose(
            fk_position, position, atol=1e-12, err_msg=f"position at q = {q}"
        )
        np.testing.assert_allclose(
            fk_rotation, rotation, atol=1e-12, err_msg=f"rotation at q = {q}"
        )
        np.testing.assert_allclose(
            spatial.jacobian(q), jacobian, atol=1e-12, err_msg=f"Jacobian at q = {q}"
        )


def test_spatial_arm_reduces_to_the_planar_chain_when_b_e_g_are_zero():
    """Asserts the planar model is the spatial C-D-F chain: same links and angle sums."""
    rng = np.random.default_rng(4)
    for planar_q in _random_q(planar, rng, 20):
        q = np.array([0.175, 0.0, planar_q[1], planar_q[2], 0.0, planar_q[3], 0.0])
        position, rotation = spatial.forward_kinematics(q)
        shoulder = np.array([0.0, -0.175, 0.0]) + spatial.SHOULDER_OFFSET
        planar_pose = planar.forward_kinematics(planar_q)
        planar_shoulder = planar.RAIL_ORIGIN + planar_q[0] * planar.RAIL_DIRECTION
        np.testing.assert_allclose(
            (position - shoulder)[:2], planar_pose[:2] - planar_shoulder, atol=1e-12
        )
        np.testing.assert_allclose(
            position[2], spatial.SHOULDER_OFFSET[2], atol=1e-12, err_msg="left the arm plane"
        )
        np.testing.assert_allclose(
            _wrapped(np.arctan2(rotation[1, 0], rotation[0, 0]) - planar_pose[2]), 0, atol=1e-12
        )


def test_spatial_inverse_kinematics_round_trips_at_random_reachable_poses():
    """Asserts FK(IK(FK(q))) = FK(q) to 1e-9 m and 1e-9 rad from a cold start, in limits."""
    for q in _random_q(spatial, np.random.default_rng(5), 30):
        position, rotation = spatial.forward_kinematics(q)
        solved = spatial.inverse_kinematics(position, rotation)
        achieved_position, achieved_rotation = spatial.forward_kinematics(solved)
        # 1e-9: the solver's default tolerance, which it guarantees or raises (over 300 random
        # poses: median 1e-16, max 7e-10).
        np.testing.assert_allclose(
            achieved_position, position, atol=1e-9, err_msg=f"position, target q = {q}"
        )
        angle = np.linalg.norm(spatial.rotation_error(rotation, achieved_rotation))
        np.testing.assert_allclose(angle, 0, atol=1e-9, err_msg=f"orientation, target q = {q}")
        assert np.all(solved >= spatial.JOINT_LOWER_LIMITS) and np.all(
            solved <= spatial.JOINT_UPPER_LIMITS
        )


def test_spatial_inverse_kinematics_resolves_the_home_pose_to_home():
    """Asserts the null-space objective's minimum: the home pose gives back home."""
    position, rotation = spatial.forward_kinematics(spatial.HOME)
    # 1e-6: the null-space descent stops once its step is below 1e-7.
    np.testing.assert_allclose(
        spatial.inverse_kinematics(position, rotation), spatial.HOME, rtol=0, atol=1e-6
    )


def test_spatial_inverse_kinematics_names_the_target_when_it_is_unreachable():
    """Asserts UnreachablePoseError with the target position for a point 2 m from the base."""
    with pytest.raises(UnreachablePoseError, match=r"position \[2.0, 0.0, 0.0\] m"):
        spatial.inverse_kinematics(np.array([2.0, 0.0, 0.0]), np.eye(3))


def _check_continuous_path(positions: np.ndarray, rotations: np.ndarray) -> spatial.JointPath:
    path = spatial.joint_path(positions, rotations, spatial.HOME)
    np.testing.assert_allclose(path.position_error, 0, atol=1e-9, err_msg="path position error")
    np.testing.assert_allclose(
        path.orientation_error, 0, atol=1e-9, err_msg="path orientation error"
    )
    # Samples are <= 2.5 mm apart: 0.02 rad per sample is ~8x the largest joint motion they need,
    # and far below a branch change (a wrist flip or elbow swap moves a joint by ~1 rad or more).
    steps = np.abs(np.diff(path.q, axis=0))
    assert steps.max() < 0.02, (
        f"joint jump of {steps.max():.3g} between samples (joint {steps.max(axis=0).argmax()})"
    )
    return path


def test_path_to_joints_is_continuous_along_a_line():
    """Asserts a 0.27 m line at constant orientation gives a continuous, exact joint path."""
    start, rotation = spatial.forward_kinematics(spatial.HOME)
    s = np.linspace(0.0, 1.0, 201)
    positions = start + np.outer(s, [-0.15, 0.2, 0.1])
    _check_continuous_path(positions, np.broadcast_to(rotation, (len(s), 3, 3)))


def test_path_to_joints_is_continuous_around_a_circle_and_closes():
    """Asserts a 0.08 m circle gives a continuous joint path that closes on itself."""
    start, rotation = spatial.forward_kinematics(spatial.HOME)
    angle = np.linspace(0.0, 2 * np.pi, 201)
    positions = start + 0.08 * np.stack(
        [np.cos(angle) - 1, np.sin(angle), np.zeros_like(angle)], axis=1
    )
    tilted = rotation @ np.array(
        [[np.cos(0.3), 0, np.sin(0.3)], [0, 1, 0], [-np.sin(0.3), 0, np.cos(0.3)]]
    )
    path = _check_continuous_path(positions, np.broadcast_to(tilted, (len(angle), 3, 3)))
    # The redundancy resolution is a function of the pose, so a closed path closes in joint space
    # too (1e-6: the null-space descent stops at a 1e-7 step).
    np.testing.assert_allclose(
        path.q[-1], path.q[0], rtol=0, atol=1e-6, err_msg="the circle did not close in joint space"
    )


def test_path_to_joints_names_the_sample_it_cannot_reach():
    """Asserts UnreachablePoseError naming the first unreachable sample."""
    start, rotation = spatial.forward_kinematics(spatial.HOME)
    positions = start + np.outer(np.linspace(0.0, 1.0, 5), [1.0, 0.0, 0.0])
    with pytest.raises(UnreachablePoseError, match="path sample"):
        spatial.joint_path(positions, np.broadcast_to(rotation, (5, 3, 3)))
