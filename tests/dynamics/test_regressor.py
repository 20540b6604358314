"""The Slotine-Li regressor Y against MuJoCo's inverse dynamics, on a spatial chain with every kind of offset."""

import mujoco
import numpy as np
import pytest
from mujoco_reference import inverse_dynamics, joint_friction

from armbench.dynamics import RobotModel, perturbed_model

# A 3-joint spatial chain (hinge, slide, hinge) with tilted axes, rotated frames, off-diagonal inertias,
# armature, viscous and dry friction and gravity off the z axis: every term of the regressor is exercised.
CHAIN_XML = """
<mujoco>
  <option gravity="0.3 -1 -9.81"/>
  <worldbody>
    <body name="a" pos="0.1 0.2 0.3" quat="0.9 0.1 0.3 0.2">
      <joint name="j1" axis="0.3 0.5 0.8" armature="0.2" damping="0.7" frictionloss="1.3"/>
      <inertial pos="0.1 -0.05 0.2" mass="2.3" fullinertia="0.3 0.2 0.25 0.01 -0.02 0.03"/>
      <body name="b" pos="0.4 0.1 -0.1" quat="0.7 -0.2 0.5 0.1">
        <joint name="j2" type="slide" axis="1 0.2 0.1" armature="0.1" damping="2.1" frictionloss="0.4"/>
        <inertial pos="0 0.1 0.05" mass="1.1" fullinertia="0.05 0.04 0.03 0.002 0.001 -0.003"/>
        <body name="c" pos="0 0.3 0">
          <joint name="j3" axis="0 1 0"/>
          <inertial pos="0.2 0 0.01" mass="0.7" diaginertia="0.01 0.02 0.015"/>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
"""
JOINTS = ("j1", "j2", "j3")


@pytest.fixture(scope="module")
def chain():
    """Returns the compiled 3-joint test chain."""
    return mujoco.MjModel.from_xml_string(CHAIN_XML)




def test_regressor_times_parameters_is_inverse_dynamics(chain):
    """Y(q, qd, qd, qdd) theta = mj_rne + armature qdd + D qd + F tanh(qd / w) to 1e-9 at random states.

    The same torque is the model's inverse dynamics, friction included.
    """
    robot = RobotModel(chain, JOINTS)
    theta = robot.parameters()
    assert len(theta) == len(robot.parameter_names()) == 3 * 10 + 3 * 3
    width = robot.joint_friction_model.width
    rng = np.random.default_rng(0)
    # Half the velocities inside the Coulomb sign's smoothing zone, half far outside it.
    for q, qd, qdd in rng.normal(0, 2, size=(20, 3, 3)):
        for velocity in (qd, qd * width):
            expected = inverse_dynamics(chain, q, velocity, qdd) + joint_friction(chain, velocity, width)
            np.testing.assert_allclose(robot.regressor(q, velocity, velocity, qdd) @ theta, expected, atol=1e-9)
            np.testing.assert_allclose(robot.inverse_dynamics(q, velocity, qdd), expected, atol=1e-9)


def test_regressor_with_reference_velocity_uses_the_christoffel_coriolis(chain):
    """Y(q, qd, qd_r, qdd_r) theta = M qdd_r + C(q, qd) qd_r + g + f(qd_r) with the polarization C."""
    robot = RobotModel(chain, JOINTS)
    theta = robot.parameters()
    width = robot.joint_friction_model.width
    for q, qd, qd_r, qdd_r in np.random.default_rng(1).normal(0, 2, size=(20, 4, 3)):
        expected = (robot.mass_matrix(q) @ qdd_r + robot.coriolis(q, qd, qd_r) + robot.gravity(q)
                    + joint_friction(chain, qd_r, width))  # fmt: skip
        np.testing.assert_allclose(robot.regressor(q, qd, qd_r, qdd_r) @ theta, expected, atol=1e-9)


def test_regressor_depends_on_kinematics_only(chain):
    """A model with wrong inertial parameters has the same Y: Y_wrong theta_true is the true dynamics."""
    robot = RobotModel(chain, JOINTS)
    wrong = RobotModel(perturbed_model(chain, 0.3, np.random.default_rng(2)), JOINTS)
    assert not np.allclose(wrong.parameters(), robot.parameters())
    theta = robot.parameters()
    for q, qd, qd_r, qdd_r in np.random.default_rng(3).normal(0, 2, size=(10, 4, 3)):
        np.testing.assert_allclose(wrong.regressor(q, qd, qd_r, qdd_r) @ theta,
                                   robot.regressor(q, qd, qd_r, qdd_r) @ theta, atol=1e-9)  # fmt: skip


def test_parameters_are_the_standard_inertial_parameters(chain):
    """Theta of body c is (m, m c, I about the body origin) computed by hand from its MJCF numbers."""
    robot = RobotModel(chain, JOINTS)
    theta = dict(zip(robot.parameter_names(), robot.parameters(), strict=True))
    m, c = 0.7, np.array([0.2, 0.0, 0.01])
    inertia = np.diag([0.01, 0.02, 0.015]) + m * (c @ c * np.eye(3) - np.outer(c, c))
    assert theta["c.m"] == pytest.approx(m)
    np.testing.assert_allclose([theta["c.mcx"], theta["c.mcy"], theta["c.mcz"]], m * c, atol=1e-12)
    np.testing.assert_allclose([theta["c.Ixx"], theta["c.Ixz"], theta["c.Iyy"], theta["c.Izz"]],
                               [inertia[0, 0], inertia[0, 2], inertia[1, 1], inertia[2, 2]], atol=1e-12)  # fmt: skip
    assert theta["j1.armature"] == pytest.approx(0.2)
    assert (theta["j1.viscous"], theta["j2.viscous"], theta["j1.coulomb"], theta["j2.coulomb"]) == (0.7, 2.1, 1.3, 0.4)


@pytest.mark.parametrize("robot", ["planar_2r", "puma560", "roboturb_planar", "roboturb"])
def test_regressor_of_every_serial_robot_reproduces_its_inverse_dynamics(robot):
    """On the shipped models too: Y theta = mj_rne + armature qdd + friction at random states.

    The tolerance is 1e-9 of the torque scale.
    """
    from armbench.envs import ArmEnv

    env = ArmEnv(robot)
    model = env.nominal_model
    robot_model = RobotModel(model, env.joint_names)
    theta = robot_model.parameters()
    rng = np.random.default_rng(4)
    for _ in range(10):
        q = env.home_configuration + rng.normal(0, 0.3, model.nv)
        qd, qdd = rng.normal(0, 1, (2, model.nv))
        width = robot_model.joint_friction_model.width
        expected = inverse_dynamics(model, q, qd, qdd) + joint_friction(model, qd, width)
        np.testing.assert_allclose(robot_model.regressor(q, qd, qd, qdd) @ theta, expected,
                                   atol=1e-9 * max(1.0, np.abs(expected).max()))  # fmt: skip
