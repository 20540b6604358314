"""The planar 2R MJCF against Galhano's closed-form dynamics (eqs. 4.14-4.16, Table 3.1)."""

import mujoco
import numpy as np
import pytest

from armbench.dynamics import RobotModel
from armbench.envs.plant import build_plant_spec
from armbench.envs.robots import get_robot
from armbench.envs.scenarios import Scenario

# Table 3.1 and the README's assumptions (centres of mass at mid-link).
L1, L2 = 0.3, 0.3
M1, M2 = 2.16, 1.68
I1, I2 = 0.01755, 0.01324
R1, R2 = 0.15, 0.15
GRAVITY = 9.81
JOINTS = ("shoulder_joint", "elbow_joint")


def galhano_terms(q, qd, m0):
    """Returns (D, C, G) of eqs. 4.14-4.16 for a tip point mass m0."""
    c2, s2 = np.cos(q[1]), np.sin(q[1])
    c1, c12 = np.cos(q[0]), np.cos(q[0] + q[1])
    a2 = M2 * R2 + m0 * L2
    j1, j2 = I1 + M1 * R1**2, I2 + M2 * R2**2
    d11 = j1 + j2 + (m0 + M2) * L1**2 + m0 * L2**2 + 2 * L1 * a2 * c2
    d12 = j2 + m0 * L2**2 + L1 * a2 * c2
    d22 = j2 + m0 * L2**2
    coriolis = np.array([-L1 * a2 * s2 * (2 * qd[0] * qd[1] + qd[1] ** 2), L1 * a2 * s2 * qd[0] ** 2])
    gravity = GRAVITY * np.array([(M1 * R1 + (m0 + M2) * L1) * c1 + a2 * c12, a2 * c12])
    return np.array([[d11, d12], [d12, d22]]), coriolis, gravity


def plant_model(payload_mass):
    """Returns the compiled plant with a tip payload of the given mass (kg)."""
    robot = get_robot("planar_2r")
    scale = payload_mass / robot.payload.mass
    return build_plant_spec(robot, Scenario("test", "", payload_scale=scale)).compile()


def random_states(n, seed):
    """Returns n random (q, qd, qdd) triples over the joint ranges and a few rad/s."""
    rng = np.random.default_rng(seed)
    return [(rng.uniform(-np.pi, np.pi, 2), rng.uniform(-5, 5, 2), rng.uniform(-20, 20, 2)) for _ in range(n)]


@pytest.mark.parametrize("payload_mass", [0.0, 0.5, 2.0])
def test_mass_matrix_gravity_and_coriolis_match_galhano_closed_form(payload_mass):
    """MuJoCo's M(q), g(q) and velocity-product torque equal eqs. 4.14-4.16 at random states."""
    model = plant_model(payload_mass)
    data = mujoco.MjData(model)
    mass_matrix = np.zeros((2, 2))
    for q, qd, _ in random_states(50, seed=1):
        data.qpos[:], data.qvel[:] = q, qd
        mujoco.mj_forward(model, data)
        mujoco.mj_fullM(model, data, mass_matrix)
        expected_d, expected_c, expected_g = galhano_terms(q, qd, payload_mass)
        # The MJCF holds the thesis numbers exactly, so only round-off separates the two: 1e-9 is loose.
        np.testing.assert_allclose(mass_matrix, expected_d, atol=1e-9, err_msg=f"M at q={q}")
        np.testing.assert_allclose(data.qfrc_bias, expected_c + expected_g, atol=1e-9, err_msg=f"bias at {q}, {qd}")
        data.qvel[:] = 0
        mujoco.mj_forward(model, data)
        np.testing.assert_allclose(data.qfrc_bias, expected_g, atol=1e-9, err_msg=f"gravity at q={q}")


@pytest.mark.parametrize("payload_mass", [0.0, 0.5])
def test_robot_model_terms_match_galhano_closed_form(payload_mass):
    """RobotModel's M, g, C(q, qd) qd and inverse dynamics equal the closed form."""
    robot_model = RobotModel(plant_model(payload_mass), JOINTS)
    for q, qd, qdd in random_states(30, seed=2):
        expected_d, expected_c, expected_g = galhano_terms(q, qd, payload_mass)
        np.testing.assert_allclose(robot_model.mass_matrix(q), expected_d, atol=1e-9)
        np.testing.assert_allclose(robot_model.gravity(q), expected_g, atol=1e-9)
        np.testing.assert_allclose(robot_model.coriolis(q, qd, qd), expected_c, atol=1e-9)
        np.testing.assert_allclose(
            robot_model.inverse_dynamics(q, qd, qdd), expected_d @ qdd + expected_c + expected_g, atol=1e-9
        )


def christoffel_matrix(q, qd, m0):
    """Returns the Christoffel-form C(q, qd) of the 2R, derived by hand from D(q) of eq. 4.14."""
    h = -L1 * (M2 * R2 + m0 * L2) * np.sin(q[1])
    return np.array([[h * qd[1], h * (qd[0] + qd[1])], [-h * qd[0], 0.0]])


def test_coriolis_matrix_is_christoffel_form_and_mdot_minus_2c_is_skew():
    """C(q, qd) is the hand-derived Christoffel matrix, and dM/dt - 2C is skew-symmetric.

    C(q, qd) v comes from the polarization identity.
    """
    robot_model = RobotModel(plant_model(0.0), JOINTS)
    for q, qd, v in random_states(30, seed=3):
        expected = christoffel_matrix(q, qd, 0.0)
        np.testing.assert_allclose(robot_model.coriolis(q, qd, v), expected @ v, atol=1e-9)
        c_matrix = robot_model.coriolis_matrix(q, qd)
        np.testing.assert_allclose(c_matrix, expected, atol=1e-9)
        # dM/dt along qd by central differences of M(q): truncation ~h^2, so 1e-6 is ample.
        h = 1e-5
        m_dot = (robot_model.mass_matrix(q + h * qd) - robot_model.mass_matrix(q - h * qd)) / (2 * h)
        n = m_dot - 2 * c_matrix
        np.testing.assert_allclose(n, -n.T, atol=1e-6, err_msg=f"dM/dt - 2C not skew at q={q}, qd={qd}")
