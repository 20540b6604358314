"""Gymnasium environments: ArmEnv, robot specs, tasks, scenarios and kinematics."""

from armbench.envs.arm_env import ArmEnv
from armbench.envs.robot_spec import Payload, RobotSpec
from armbench.envs.robots import ROBOTS, get_robot
from armbench.envs.scenarios import (
    KINDS,
    SCENARIOS,
    ParameterInfo,
    Scenario,
    get_scenario,
    scenario_parameters,
    with_level,
)
from armbench.envs.tasks import TASKS, make_task

__all__ = [
    "ArmEnv",
    "Payload",
    "RobotSpec",
    "ROBOTS",
    "get_robot",
    "KINDS",
    "SCENARIOS",
    "ParameterInfo",
    "Scenario",
    "get_scenario",
    "scenario_parameters",
    "with_level",
    "TASKS",
    "make_task",
]
