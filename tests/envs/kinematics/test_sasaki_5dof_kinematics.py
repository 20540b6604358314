"""Sasaki 5-DOF kinematics against MuJoCo's site pose, the DH matrices of Appendix A, and IK round trips."""

import mujoco
import numpy as np
import pytest

from armbench.envs.kinematics import UnreachablePoseError
from armbench.envs.kinematics import sasaki_5dof as kinematics
from armbench.envs.robot_spec import ASSETS_DIR

MODEL = mujoco.MjModel.from_xml_path(str(ASSETS_DIR / "sasaki_5dof" / "sasaki_5dof.xml"))


def site_in_base_frame(q):
    """Returns MuJoCo's end_effector position, rotation and positional Jacobian in base_link's frame."""
    data = mujoco.MjData(MODEL)
    data.qpos[:] = q
    mujoco.mj_forward(MODEL, data)
    base = data.body("base_link")
    rotation = base.xmat.reshape(3, 3)
    site = data.site("end_effector")
    jacobian = np.zeros((3, MODEL.nv))
    mujoco.mj_jacSite(MODEL, data, jacobian, None, site.id)
    return rotation.T @ (site.xpos - base.xpos), rotation.T @ site.xmat.reshape(3, 3), rotation.T @ jacobian


def test_forward_kinematics_and_jacobian_match_mujoco_at_random_configurations():
    """The DH product, the wrist-centre formula and its Jacobian equal the MJCF's site pose and mj_jacSite."""
    rng = np.random.default_rng(4)
    for q in rng.uniform(-np.pi, np.pi, (40, 5)):
        position, rotation, jacobian = site_in_base_frame(q)
        fk_position, fk_rotation = kinematics.forward_kinematics(q)
        np.testing.assert_allclose(fk_position, position, atol=1e-12)
        np.testing.assert_allclose(fk_rotation, rotation, atol=1e-12)
        np.testing.assert_allclose(kinematics.wrist_position(q), position, atol=1e-12)
        np.testing.assert_allclose(kinematics.wrist_jacobian(q), jacobian, atol=1e-12)


def test_link_transforms_are_table_a1():
    """1A2 has translation (26 cos q2, 26 sin q2, 0.5) cm and 2A3 (22 cos q3, 22 sin q3, 0) (eqs. A.2, A.3)."""
    q = np.array([0.3, 0.7, -1.1, 0.4, 0.9])
    transforms = kinematics.link_transforms(q)
    np.testing.assert_allclose(100 * transforms[1, :3, 3], [26 * np.cos(0.7), 26 * np.sin(0.7), 0.5], atol=1e-12)
    np.testing.assert_allclose(100 * transforms[2, :3, 3], [22 * np.cos(-1.1), 22 * np.sin(-1.1), 0.0], atol=1e-12)
    # alpha1 = alpha4 = 90 deg: z_i = (s_i, -c_i, 0) in frame i-1.
    for i in (0, 3):
        np.testing.assert_allclose(transforms[i, :3, 2], [np.sin(q[i]), -np.cos(q[i]), 0.0], atol=1e-15)


@pytest.mark.parametrize("elbow", kinematics.ELBOWS)
def test_inverse_kinematics_round_trips_on_both_elbows(elbow):
    """IK of FK returns the configuration (joints 1-3; the wrist joints are passed through).

    The solver keeps the wrist in front of the waist (reach X = a2 c2 + a3 c23 >= 0), so the samples do too.
    """
    rng = np.random.default_rng(9)
    sign = -1 if elbow == "up" else 1
    samples = [
        np.r_[rng.uniform(-2.5, 2.5), rng.uniform(-0.5, 3.6), sign * rng.uniform(0.2, 2.6), rng.uniform(-2, 2, 2)]
        for _ in range(80)
    ]
    in_front = [q for q in samples if 0.26 * np.cos(q[1]) + 0.22 * np.cos(q[1] + q[2]) > 0.01]
    assert len(in_front) >= 20
    for q in in_front:
        solution = kinematics.inverse_kinematics(kinematics.wrist_position(q), q[3:], elbow)
        np.testing.assert_allclose(np.mod(solution - q + np.pi, 2 * np.pi) - np.pi, 0.0, atol=1e-9)


def test_unreachable_wrist_position_is_an_error_naming_it():
    """A point beyond a2 + a3 = 0.48 m from the shoulder raises UnreachablePoseError with the target."""
    with pytest.raises(UnreachablePoseError, match=r"\[0\.6, 0\.0, 0\.1\]"):
        kinematics.inverse_kinematics(np.array([0.6, 0.0, 0.1]), np.zeros(2))
