"""Duarte's planar nR MJCFs against a point-mass Lagrangian and the assumptions their README states.

The reference is written from the README, not from the XML: l_i = 3/n m and m_i = 3/n kg (Duarte L2335),
each mass a point at mid-link with a nominal 1e-9 kg m^2 inertia, gravity 9.81 m/s^2 in the plane, torque
limits twice the worst static gravity torque rounded up to 1 N m, and drives of armature 0.01 s^2 tau_max.
"""

import mujoco
import numpy as np
import pytest

from armbench.envs.robot_spec import ASSETS_DIR

ROBOTS = {"planar_2r_duarte": 2, "planar_3r": 3, "planar_4r": 4, "planar_5r": 5}
GRAVITY = 9.81
POINT_INERTIA = 1e-9


def torque_limits(n):
    """Returns ceil(2 x 9 g (n - j + 1)^2 / (2 n^2)), N m, for j = 1 ... n."""
    return np.ceil([9 * GRAVITY * (n - j + 1) ** 2 / n**2 for j in range(1, n + 1)])


def lagrangian_terms(n, q):
    """Returns M(q) and g(q) of n equal point masses at mid-link, from their positions' Jacobians."""
    length, mass = 3.0 / n, 3.0 / n
    phi = np.cumsum(q)
    joints = np.vstack([np.zeros(2), np.cumsum(length * np.c_[np.cos(phi), np.sin(phi)], axis=0)])
    mass_matrix = np.diag(0.01 * torque_limits(n))
    gravity = np.zeros(n)
    for i in range(n):
        centre = joints[i] + 0.5 * length * np.array([np.cos(phi[i]), np.sin(phi[i])])
        jacobian = np.zeros((2, n))
        for j in range(i + 1):
            lever = centre - joints[j]
            jacobian[:, j] = [-lever[1], lever[0]]
        rotating = (np.arange(n) <= i).astype(float)
        mass_matrix += mass * jacobian.T @ jacobian + POINT_INERTIA * np.outer(rotating, rotating)
        gravity += mass * GRAVITY * jacobian[1]
    return mass_matrix, gravity


@pytest.mark.parametrize("robot", list(ROBOTS))
def test_mass_matrix_and_gravity_match_the_point_mass_lagrangian(robot):
    """mj_fullM and the gravity torque equal the closed form at 30 random configurations, to round-off."""
    n = ROBOTS[robot]
    model = mujoco.MjModel.from_xml_path(str(ASSETS_DIR / robot / f"{robot}.xml"))
    data = mujoco.MjData(model)
    mass_matrix = np.zeros((n, n))
    for q in np.random.default_rng(n).uniform(-np.pi, np.pi, (30, n)):
        data.qpos[:] = q
        mujoco.mj_forward(model, data)
        mujoco.mj_fullM(model, data, mass_matrix)
        expected_m, expected_g = lagrangian_terms(n, q)
        np.testing.assert_allclose(mass_matrix, expected_m, atol=1e-12, err_msg=f"M at {q}")
        np.testing.assert_allclose(data.qfrc_bias, expected_g, atol=1e-12, err_msg=f"g at {q}")


@pytest.mark.parametrize("robot", list(ROBOTS))
def test_arm_is_three_metres_and_three_kilograms_split_equally_with_the_stated_drives(robot):
    """Link lengths, masses, torque limits and armature are the README's."""
    n = ROBOTS[robot]
    model = mujoco.MjModel.from_xml_path(str(ASSETS_DIR / robot / f"{robot}.xml"))
    moving = [model.body(f"q{i}_link") for i in range(1, n + 1)]
    np.testing.assert_allclose([body.mass[0] for body in moving], 3.0 / n, rtol=1e-12)
    np.testing.assert_allclose([body.pos[0] for body in moving[1:]], 3.0 / n, rtol=1e-12)
    assert model.site("end_effector").pos[0] == pytest.approx(3.0 / n, rel=1e-12)
    np.testing.assert_array_equal(model.actuator_ctrlrange[:, 1], torque_limits(n))
    np.testing.assert_allclose(model.dof_armature, 0.01 * torque_limits(n), rtol=1e-12)
    assert not model.jnt_limited.any() and not model.dof_frictionloss.any() and not model.dof_damping.any()


@pytest.mark.parametrize("robot", list(ROBOTS))
def test_home_key_is_a_rest_state(robot):
    """The home key's ctrl is the gravity torque at its qpos (to the 6 decimals written)."""
    model = mujoco.MjModel.from_xml_path(str(ASSETS_DIR / robot / f"{robot}.xml"))
    key = model.key("home")
    _, gravity = lagrangian_terms(ROBOTS[robot], key.qpos)
    np.testing.assert_allclose(key.ctrl, gravity, atol=5e-7 + 1e-12)
