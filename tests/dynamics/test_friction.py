"""The model's joint friction against the plant's: MuJoCo's damping and soft dry-friction constraint."""

import mujoco
import numpy as np
import pytest

from armbench.dynamics import JointFriction, RobotModel
from armbench.envs import ArmEnv


def plant_friction(model, qpos, qvel):
    """Returns the friction torque MuJoCo applies at a state, N m: damping plus the dry-friction constraint.

    The PUMA has no other constraints (no contacts, the joint limits inactive near home), so the whole
    constraint force is the dry friction; both it and the passive force oppose the motion.
    """
    data = mujoco.MjData(model)
    data.qpos[:], data.qvel[:] = qpos, qvel
    mujoco.mj_forward(model, data)
    assert all(data.efc_type == mujoco.mjtConstraint.mjCNSTR_FRICTION_DOF)
    return -(data.qfrc_passive + data.qfrc_constraint)


def test_model_friction_is_the_plants_wherever_the_joints_slide():
    """At joint speeds beyond MuJoCo's friction zone the model's D qd + F tanh(qd / w) is the plant's friction.

    MuJoCo's soft dry friction saturates at F beyond about 0.08 rad/s (the PUMA's waist at rest), and
    tanh(v / 0.003) is 1 to 1e-12 there: the two agree to 1e-9 N m at random states.
    """
    env = ArmEnv("puma560")
    model = env.model
    robot = RobotModel(model, env.joint_names)
    rng = np.random.default_rng(0)
    for _ in range(20):
        q = env.home_configuration + rng.uniform(-0.3, 0.3, 6)
        qd = rng.choice([-1.0, 1.0], 6) * rng.uniform(0.5, 2.0, 6)
        np.testing.assert_allclose(robot.friction(q, qd), plant_friction(model, q, qd), atol=1e-9)


def test_model_friction_differs_from_the_plants_by_at_most_twice_the_coulomb_level_inside_the_zone():
    """Near zero velocity MuJoCo's dry friction is not a function of the velocity: the gap stays below 2 F.

    Inside its zone the soft constraint resists the acceleration too, so its force can even have the sign of
    the velocity (here the arm at rest falls under gravity); |F s_plant - F tanh(qd / w)| <= 2 F is the bound
    sliding mode's switching gain covers, and some joint uses more than F of it.
    """
    env = ArmEnv("puma560")
    model = env.model
    robot = RobotModel(model, env.joint_names)
    rng = np.random.default_rng(1)
    largest = 0.0
    for _ in range(20):
        q = env.home_configuration + rng.uniform(-0.3, 0.3, 6)
        qd = rng.uniform(-0.05, 0.05, 6)
        gap = np.abs(robot.friction(q, qd) - plant_friction(model, q, qd))
        assert np.all(gap <= 2 * model.dof_frictionloss * (1 + 1e-9))
        largest = max(largest, np.max(gap / model.dof_frictionloss))
    assert largest > 1.0


def test_the_coulomb_sign_can_come_from_another_velocity():
    """friction(q, v, sign_velocity=s) = D v + F tanh(s / w): the viscous part follows v, the sign follows s."""
    friction = JointFriction(viscous=[2.0, 0.5], coulomb=[3.0, 1.0], width=0.01)
    v, s = np.array([0.2, -0.4]), np.array([-1.0, 0.001])
    np.testing.assert_allclose(friction.torque(v, s), [0.4 - 3.0 * np.tanh(100.0), -0.2 + np.tanh(0.1)], rtol=1e-15)
    np.testing.assert_allclose(friction.torque(v), [0.4 + 3.0 * np.tanh(20.0), -0.2 - np.tanh(40.0)], rtol=1e-15)


@pytest.mark.parametrize("width", [0.0, -1.0, float("inf"), float("nan")])
def test_a_sign_width_that_is_not_positive_and_finite_is_refused(width):
    """The smoothing width must be a positive finite velocity; the error names the value."""
    with pytest.raises(ValueError, match="sign width"):
        JointFriction([1.0], [1.0], width)
