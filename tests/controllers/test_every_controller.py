"""Properties every registered law must have on every robot."""

import numpy as np
import pytest

from armbench.benchmarks.episode import RunConfig, run_episode
from armbench.controllers import controller_names
from armbench.envs import ROBOTS

# Laws without a model of the robot: they cannot cancel gravity, so they sag where Kp e balances it.
MODEL_FREE = ("pd", "p_velocity", "pid")
HOLD_HOME = {"offset": 0.0}  # a step task whose goal is the start: hold home


@pytest.mark.parametrize("robot", list(ROBOTS))
@pytest.mark.parametrize("controller", [name for name in controller_names() if name not in MODEL_FREE])
def test_every_model_based_law_holds_home_on_every_robot(robot, controller):
    """A law with the exact model keeps the robot at rest at home when home is the reference.

    Its torque there is the gravity torque that makes home an equilibrium.
    """
    result = run_episode(RunConfig(robot, controller, "step", task_params=HOLD_HOME, duration=1.0))
    assert not result.diverged
    assert max(result.metrics.get("max_error_rad", 0.0), result.metrics.get("max_error_m", 0.0)) < 1e-9


@pytest.mark.parametrize("robot", ["planar_2r", "roboturb_planar"])
def test_pid_integral_removes_the_gravity_sag_that_pd_keeps(robot):
    """Holding home under gravity, PD keeps a steady error; PID's integral brings it below 1e-3 rad."""
    def final_error(controller):
        result = run_episode(RunConfig(robot, controller, "step", task_params=HOLD_HOME, duration=8.0))
        return max(result.metrics.get("final_error_rad", 0.0), result.metrics.get("final_error_m", 0.0))

    assert final_error("pd") > 1e-2
    assert final_error("pid") < 1e-3


@pytest.mark.parametrize("robot", list(ROBOTS))
def test_equal_configurations_give_identical_episodes(robot):
    """Two runs of the same configuration (noise and model error seeded) agree to the last bit."""
    config = RunConfig(robot, "adaptive", "sinusoid", scenario="sensor_noise+model_error", seed=7, duration=0.3)
    first, second = run_episode(config), run_episode(config)
    np.testing.assert_array_equal(first.history.qpos, second.history.qpos)
    np.testing.assert_array_equal(first.history.tau, second.history.tau)
