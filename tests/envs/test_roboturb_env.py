"""The Roboturb environments: mixed prismatic/revolute joints, Cartesian paths, speed limits, every law."""

import numpy as np
import pytest

from armbench.benchmarks.episode import RunConfig, run_episode
from armbench.controllers import controller_names
from armbench.envs import ArmEnv
from armbench.envs.kinematics import roboturb, roboturb_planar

ROBOTS = ["roboturb_planar", "roboturb"]


@pytest.mark.parametrize("robot", ROBOTS)
def test_joint_units_are_metres_for_the_rail_and_radians_for_the_rest(robot):
    """Joint units are metres for the rail and radians for the rest."""
    env = ArmEnv(robot)
    assert env.joint_units[0] == "m" and set(env.joint_units[1:]) == {"rad"}


def test_planar_paths_hold_the_rail_and_the_tool_angle():
    """The PRRR circle keeps L_A at home and theta_P constant; FK of the reference traces the circle."""
    env = ArmEnv("roboturb_planar", task="circle")
    reference = env.reference.q
    np.testing.assert_allclose(reference[:, 0], env.home_configuration[0], atol=1e-12)
    poses = roboturb_planar.forward_kinematics(reference)
    np.testing.assert_allclose(poses[:, 2], poses[0, 2], atol=1e-12)
    np.testing.assert_allclose(poses, env.task.path(env.times), atol=1e-9)


def test_spatial_paths_are_smooth_and_reach_the_pose():
    """The 7-DOF circle's joint reference reproduces the flange path with the home orientation.

    Its redundancy resolution is smooth enough to differentiate (bounded joint accelerations).
    """
    env = ArmEnv("roboturb", task="circle")
    positions, rotations = roboturb.forward_kinematics(env.reference.q[::25])
    np.testing.assert_allclose(positions, env.task.path(env.times[::25]), atol=1e-8)
    np.testing.assert_allclose(rotations, np.broadcast_to(rotations[0], rotations.shape), atol=1e-8)
    assert np.abs(env.reference.qdd).max() < 5.0  # rad/s^2 and m/s^2: no scatter from the IK


@pytest.mark.parametrize("robot", ROBOTS)
@pytest.mark.parametrize("controller", controller_names())
def test_every_controller_tracks_the_cartesian_circle(robot, controller):
    """Every law runs the Cartesian circle on both robots without diverging."""
    result = run_episode(RunConfig(robot, controller, "circle", duration=0.5))
    assert not result.diverged, result.reason


@pytest.mark.parametrize("robot", ROBOTS)
def test_model_based_control_tracks_the_cartesian_path_closely(robot):
    """Computed torque holds the tool on the circle to within 0.1 mm (task-space error from the joints)."""
    result = run_episode(RunConfig(robot, "computed_torque", "circle"))
    forward = ArmEnv(robot).robot.task_space.forward
    tool = np.array([forward(q) for q in result.history.q[::20]])
    target = np.array([forward(q) for q in result.history.q_ref[::20]])
    assert np.abs(tool - target)[:, :2].max() < 1e-4


def test_joint_speed_limits_are_counted_not_enforced():
    """Driving the PRRR rail past 0.2 m/s is counted in info and in the episode's speed_violation_ratio."""
    env = ArmEnv("roboturb_planar")
    env.reset(seed=0)
    info = {}
    for _ in range(100):
        _, _, _, _, info = env.step(np.array([70.0, 0.0, 0.0, 0.0]))
    assert env.true_state()[1][0] > roboturb_planar.JOINT_SPEED_LIMITS[0]
    assert info["speed_limit_exceeded"] >= 1 and info["speed_limit_exceeded_total"] >= 1
    fast = run_episode(RunConfig("roboturb_planar", "pd", "step", gains={"kp": 2000.0}, duration=0.5))
    assert fast.metrics["speed_violation_ratio"] > 0
    slow = run_episode(RunConfig("roboturb_planar", "pd_gravity", "sinusoid", duration=2.0))
    assert slow.metrics["speed_violation_ratio"] == 0
