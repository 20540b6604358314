"""The 3-RRR environment: actuated coordinates, platform-pose tasks, loop closure, every law."""

import numpy as np
import pytest

from armbench.benchmarks.episode import RunConfig, run_episode
from armbench.controllers import controller_names
from armbench.dynamics import ClosedChainRobotModel
from armbench.envs import ArmEnv
from armbench.envs.kinematics import parallel_3rrr
from armbench.record import read_log


def test_controlled_coordinates_are_the_actuated_joints_and_info_has_the_platform():
    """Obs holds the three base angles; info the platform pose (x, y, phi) and the loop gap."""
    env = ArmEnv("parallel_3rrr")
    obs, info = env.reset(seed=0)
    assert obs["q"].shape == (3,)
    np.testing.assert_allclose(info["platform_pose"], parallel_3rrr.HOME_POSE, atol=1e-12)
    assert info["loop_closure_error"] < 1e-12
    assert isinstance(env.robot_model(), ClosedChainRobotModel)


@pytest.mark.parametrize("task", ["pose_step", "circle", "line"])
def test_platform_paths_become_actuated_references_through_the_ik(task):
    """The forward kinematics of the joint reference (home working mode) lies on the task's platform path."""
    env = ArmEnv("parallel_3rrr", task=task)
    poses = [parallel_3rrr.forward_kinematics(q, parallel_3rrr.HOME_MODE) for q in env.reference.q[::50]]
    np.testing.assert_allclose(poses, env.task.path(env.times[::50]), atol=1e-9)


def test_perturbed_start_closes_the_loops():
    """A start perturbed in the actuated joints is assembled (passive joints solved) before the episode."""
    env = ArmEnv("parallel_3rrr", initial_noise=0.05)
    _, info = env.reset(seed=3)
    assert info["loop_closure_error"] < 1e-9
    assert not np.allclose(env.true_state()[0], env.home_configuration)


def test_computed_torque_with_the_exact_reduced_model_tracks_a_platform_circle():
    """The reduced model, drive damping included, is exact: RMS error < 1e-4 rad on the plant as it is."""
    result = run_episode(RunConfig("parallel_3rrr", "computed_torque", "circle"))
    assert not result.diverged
    assert result.metrics["rms_error_rad"] < 1e-4
    assert result.metrics["max_loop_closure_error"] < 1e-5


@pytest.mark.parametrize("controller", controller_names())
@pytest.mark.parametrize("task", ["step", "pose_step", "circle"])
def test_every_controller_runs_on_the_closed_chain_with_the_loops_closed(controller, task):
    """Every law runs unchanged on the reduced model; the loop gap stays below 1e-4 m."""
    result = run_episode(RunConfig("parallel_3rrr", controller, task, duration=0.5))
    assert not result.diverged, result.reason
    assert result.metrics["max_loop_closure_error"] < 1e-4


def test_full_torque_keeps_the_loops_closed_within_the_stated_bound():
    """Saturating PD gains drive the actuators at +-4.2 N m through a step; the gap stays below 1e-4 m."""
    result = run_episode(RunConfig("parallel_3rrr", "pd", "step", gains={"kp": 400.0, "kd": 2.0}, duration=1.0))
    assert result.metrics["saturation_ratio"] > 0.01  # the actuators did reach their limit
    assert result.metrics["max_loop_closure_error"] < 1e-4


def test_platform_pose_and_loop_gap_are_logged(tmp_path):
    """The log's /armbench/plant topic carries platform_pose (N, 3) and loop_closure_error (N,)."""
    path = tmp_path / "run.mcap"
    run_episode(RunConfig("parallel_3rrr", "pd_plus", "circle", duration=0.2), log_path=path)
    plant = read_log(path).topics["/armbench/plant"]
    assert plant["platform_pose"].shape == (200, 3)
    assert plant["loop_closure_error"].shape == (200,) and plant["loop_closure_error"].max() < 1e-6
