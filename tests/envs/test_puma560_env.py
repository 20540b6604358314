"""The PUMA 560 environment: regulation under PD+gravity, every law and task, Cartesian paths, scenarios."""

import mujoco
import numpy as np
import pytest

from armbench.benchmarks.episode import RunConfig, run_episode
from armbench.controllers import controller_names, make_controller
from armbench.envs import ArmEnv
from armbench.envs.kinematics import puma560
from armbench.envs.robots import get_robot
from armbench.envs.tasks import TASKS, task_is_supported

# The PUMA has no planar redundant chain, so it runs every task but the redundancy-resolution circles.
PUMA_TASKS = [name for name, cls in TASKS.items() if task_is_supported(cls, get_robot("puma560").task_space)]

QR = [0.0, np.pi / 2, -np.pi / 2, 0.0, 0.0, 0.0]
QR_TO_QN = {"start_configuration": QR, "offset": 0.0}  # the step's goal is home = qn


def test_pd_gravity_regulates_qr_to_qn_without_friction():
    """With the friction removed, PD+gravity brings the arm from qr to qn within 1e-3 rad in 3 s."""
    result = run_episode(RunConfig("puma560", "pd_gravity", "step", scenario="friction_off", task_params=QR_TO_QN))
    assert not result.diverged
    np.testing.assert_allclose(result.history.q[-1], result.history.q_ref[-1], atol=1e-3)


def test_pd_gravity_with_friction_stops_inside_the_coulomb_dead_band():
    """With dry friction F, PD+gravity stops where |Kp e| <= F per joint (static friction holds it there)."""
    env = ArmEnv("puma560")
    kp = make_controller("pd_gravity", env).kp
    dry_friction = env.model.dof_frictionloss
    result = run_episode(RunConfig("puma560", "pd_gravity", "step", task_params=QR_TO_QN, duration=4.0))
    error = result.history.q_ref[-1] - result.history.q[-1]
    # MuJoCo's dry friction is a soft constraint (the default solref lets it creep by a few %): 10 % margin.
    assert np.all(np.abs(kp * error) <= 1.1 * dry_friction), (kp * error, dry_friction)
    assert np.abs(error).max() < 0.05  # and the move did happen (qr is 0.8 rad away on three joints)


@pytest.mark.parametrize("controller", controller_names())
@pytest.mark.parametrize("task", PUMA_TASKS)
def test_every_controller_runs_every_task_on_the_puma(controller, task):
    """Half a second of each law on each task: no divergence, finite metrics.

    The settling time is NaN when a joint has not settled by the end, which half a second may not allow.
    """
    result = run_episode(RunConfig("puma560", controller, task, duration=0.5))
    assert not result.diverged, result.reason
    values = [value for key, value in result.metrics.items() if key != "settling_time"]
    assert result.steps == 500 and all(np.isfinite(np.hstack(values)))


@pytest.mark.parametrize("task", ["circle", "line"])
def test_cartesian_paths_hold_the_home_orientation_in_front_of_the_robot(task):
    """FK of the joint reference stays on the path's plane/line with the tool orientation of home."""
    env = ArmEnv("puma560", task=task)
    home_position, home_rotation = puma560.forward_kinematics(env.home_configuration)
    for q in env.reference.q[::100]:
        position, rotation = puma560.forward_kinematics(q)
        np.testing.assert_allclose(rotation, home_rotation, atol=1e-9)
        assert position[0] == pytest.approx(home_position[0], abs=1e-9)  # x held: the y-z plane in front
    assert home_position[0] > 0.4  # in front of the robot


def test_cartesian_circle_reference_is_continuous_through_the_elbow_at_minus_pi():
    """Qn has q3 = -pi; the IK's wrapped angles are unwrapped so the reference never jumps by 2 pi."""
    env = ArmEnv("puma560", task="circle")
    steps = np.abs(np.diff(env.reference.q, axis=0)).max()
    assert steps < 1e-2
    np.testing.assert_allclose(env.reference.q[0], env.home_configuration, atol=1e-9)


def test_payload_scenario_attaches_the_rated_payload_at_the_tool():
    """The plant gets a 2.5 kg body at the end effector; gravity at home rises accordingly."""
    nominal, loaded = ArmEnv("puma560"), ArmEnv("puma560", scenario="payload")
    payload = get_robot("puma560").payload
    assert loaded.model.body("payload_link").mass[0] == pytest.approx(payload.mass)
    np.testing.assert_allclose(loaded.model.body("payload_link").inertia, payload.inertia)
    gravity = []
    for env in (nominal, loaded):
        data = mujoco.MjData(env.model)
        data.qpos[:] = env.home_configuration
        mujoco.mj_forward(env.model, data)
        gravity.append(data.qfrc_bias.copy())
    # The shoulder carries the payload's weight at the wrist centre's horizontal distance plus the offset.
    assert gravity[1][1] - gravity[0][1] > 2.5 * 9.81 * 0.3


def test_friction_off_scenario_removes_damping_and_dry_friction():
    """friction_off zeroes every joint's damping and frictionloss in the plant only."""
    env = ArmEnv("puma560", scenario="friction_off")
    assert not env.model.dof_damping.any() and not env.model.dof_frictionloss.any()
    assert env.nominal_model.dof_frictionloss.all()
