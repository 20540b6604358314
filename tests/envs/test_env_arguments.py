"""ArmEnv's keyword arguments and the task parameters are checked on construction; the episode length is bounded."""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import armbench  # noqa: F401  (registers the ids)
from armbench.envs import ArmEnv
from armbench.envs.arguments import DEFAULT_MAX_STEPS, MAX_STEPS_VARIABLE
from armbench.envs.robots import ROBOTS
from armbench.envs.tasks import TASKS, make_task, parameter_rules, task_is_supported, task_parameters
from armbench.record import Limits
from armbench.record.limits import env_name

QUICK = settings(max_examples=60, deadline=None)

# Anything a caller could pass: numbers of every kind (NaN, infinities, huge ints), text, bools, None,
# containers (nested too).
ANYTHING = st.recursive(
    st.one_of(st.none(), st.booleans(), st.integers(-(2**70), 2**70), st.floats(allow_nan=True, allow_infinity=True),
              st.text(max_size=5), st.sampled_from([0, 1, -1, 0.5, 1e-300, 1e300, 640, 2**31])),  # fmt: skip
    lambda inner: st.one_of(st.lists(inner, max_size=4), st.tuples(inner, inner),
                            st.dictionaries(st.text(max_size=3), inner, max_size=2)),  # fmt: skip
    max_leaves=6,
)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"duration": float("inf")}, "duration must be a finite number > 0 (s), got inf"),
        ({"duration": float("nan")}, "duration must be a finite number > 0 (s), got nan"),
        ({"duration": "2"}, "duration must be a finite number > 0 (s), got '2'"),
        ({"duration": True}, "duration must be a finite number > 0 (s), got True"),
        ({"timestep": -1e-3}, "timestep must be a finite number > 0 (s)"),
        ({"control_period": float("inf")}, "control_period must be a finite number > 0 (s), got inf"),
        ({"control_period": 0.0}, "control_period must be a finite number > 0"),
        ({"initial_noise": float("nan")}, "initial_noise must be a finite number >= 0"),
        ({"initial_noise": -0.1}, "initial_noise must be a finite number >= 0"),
        ({"reward_tracking_weight": float("nan")}, "reward_tracking_weight must be a finite number >= 0"),
        ({"reward_effort_weight": -1.0}, "reward_effort_weight must be a finite number >= 0"),
        ({"width": 0}, "width must be an integer in [1, 8192] (pixels), got 0"),
        ({"height": 1e6}, "height must be an integer in [1, 8192] (pixels)"),
        ({"width": "640"}, "width must be an integer"),
        ({"render_mode": "window"}, "render_mode must be None or one of"),
        ({"task": ["step"]}, "task must be text"),
        ({"task_params": [("offset", 1)]}, "task_params must be a table"),
        ({"scenario": 3}, "scenario must be a scenario name"),
        ({"plant_model": "model.xml"}, "plant_model must be a mujoco.MjModel"),
        ({"max_steps": 0}, "max_steps must be an integer >= 1"),
        ({"duration": 1e5}, "100,000,000 control steps, over the limit max_steps = 1,000,000"),
        ({"duration": 1.0, "max_steps": 999}, "1,000 control steps, over the limit max_steps = 999"),
        ({"timestep": 1e-9}, "physics timesteps (1e-09 s), more than 100,000"),
    ],
)
def test_a_bad_keyword_argument_is_a_value_error_that_names_it(kwargs, message):
    """Each argument of the Arguments table is checked for type, finiteness and range before anything is built."""
    with pytest.raises(ValueError) as error:
        ArmEnv("planar_2r", **kwargs)
    assert message in str(error.value)


def test_gym_make_checks_the_keyword_arguments_too():
    """gymnasium.make passes its kwargs to ArmEnv, which refuses a NaN control period in one line."""
    with pytest.raises(ValueError, match="control_period must be a finite number > 0"):
        gymnasium.make("armbench/Planar2R-v0", control_period=float("nan"))


def test_the_step_limit_comes_from_the_argument_then_the_environment(monkeypatch):
    """max_steps wins over ARMBENCH_LIMIT_MAX_STEPS, which wins over the default; an episode at the limit runs."""
    monkeypatch.setenv(MAX_STEPS_VARIABLE, "100")
    assert ArmEnv("planar_2r", duration=0.1).n_steps == 100
    with pytest.raises(ValueError, match=f"over the limit max_steps = 100 .*{MAX_STEPS_VARIABLE}"):
        ArmEnv("planar_2r", duration=0.101)
    assert ArmEnv("planar_2r", duration=0.2, max_steps=200).n_steps == 200


def test_the_episode_limit_and_the_replay_limit_are_one_limit():
    """The env's default and variable are those of replay --verify (armbench.record.Limits.max_steps)."""
    assert Limits().max_steps == DEFAULT_MAX_STEPS
    assert env_name("max_steps") == MAX_STEPS_VARIABLE


@QUICK
@given(key=st.sampled_from(["duration", "timestep", "control_period", "initial_noise", "reward_tracking_weight",
                            "reward_effort_weight", "width", "height", "task", "scenario", "task_params",
                            "render_mode", "max_steps"]), value=ANYTHING)  # fmt: skip
def test_any_keyword_argument_value_builds_an_env_or_raises_value_error(key, value):
    """ArmEnv(**{key: anything}) either builds (and steps) or raises ValueError; no other exception."""
    kwargs = {"duration": 0.01, key: value}
    if key == "duration" and isinstance(value, (int, float)) and 0.05 < value < 1e6:
        kwargs[key] = 0.01  # a valid long episode would only cost time
    try:
        env = ArmEnv("planar_2r", **kwargs)
    except ValueError:
        return
    env.reset(seed=0)
    env.step(np.zeros(env.n_joints))
    env.close()


def test_every_task_parameter_has_a_rule():
    """A parameter without a rule would go unchecked: each user-settable field of every task has one."""
    for name, cls in TASKS.items():
        assert set(task_parameters(cls)) == set(parameter_rules(cls)), name


def test_every_robot_default_task_parameter_passes_its_rule():
    """The robots' own task defaults are valid under the rules (the rules do not refuse the shipped values)."""
    for robot in ROBOTS.values():
        for task, cls in TASKS.items():
            if task_is_supported(cls, robot.task_space):  # on the robot's home: a circle is checked against reach
                ArmEnv(robot.name, task=task, duration=robot.control_period).close()


@settings(max_examples=150, deadline=None)
@given(robot=st.sampled_from(["planar_2r", "puma560", "parallel_3rrr"]), task=st.sampled_from(list(TASKS)),
       data=st.data())  # fmt: skip
def test_any_task_parameters_build_a_task_or_raise_value_error(robot, task, data):
    """make_task with random names and values builds a task or raises ValueError, and a built task samples."""
    spec = ROBOTS[robot]
    names = st.one_of(st.sampled_from(task_parameters(TASKS[task])), st.text(max_size=3))
    values = st.one_of(ANYTHING, st.lists(st.floats(-2, 2), min_size=len(spec.joints), max_size=len(spec.joints)))
    params = data.draw(st.dictionaries(names, values, max_size=3))
    home = np.zeros(len(spec.joints)) if task in ("step", "quintic", "sinusoid") else None
    try:
        if home is None:  # a Cartesian task needs a reachable home: the robot's own
            home = ArmEnv(robot, duration=0.01).home_configuration
        made = make_task(task, home, spec.task_space, spec.task_defaults.get(task), params)
        reference = made.reference(np.linspace(0.0, 0.05, 6))
    except ValueError:
        return
    assert all(array.shape == (6, len(spec.joints)) for array in reference)
