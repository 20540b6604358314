"""ArmEnv's keyword arguments, checked where they enter (``ArmEnv(...)``, ``gymnasium.make``); the episode length limit.

An episode keeps its whole reference (sampled once at construction) and, in ``armbench.benchmarks.loop``, its
whole history in memory, so its length is bounded before anything is allocated: at most ``max_steps``
control steps. The default, ``DEFAULT_MAX_STEPS``, is one million (1000 s at the usual 1 kHz, 6 h at
Sasaki's 22 ms): a run of the heaviest cell (the Roboturb with the adaptive law, 1.4 kB of history and
reference per step, 3.1 kB per step at the peak of ``armbench run``, measured over 100 000 steps) then
stays near 3 GB. It is raised for one env with ``ArmEnv(..., max_steps=...)`` and for a whole process with
the environment variable ``ARMBENCH_LIMIT_MAX_STEPS``, the variable that also bounds the steps
``replay --verify`` re-simulates (``armbench.record.Limits.max_steps``, the same default).
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from typing import Any

import mujoco
import numpy as np

from armbench import checks
from armbench.envs.robot_spec import RobotSpec
from armbench.envs.scenarios import Scenario

DEFAULT_MAX_STEPS = 1_000_000
MAX_STEPS_VARIABLE = "ARMBENCH_LIMIT_MAX_STEPS"
# The most physics steps per control period: 10 s sampling (the sampling scenario's bound) at a 0.1 ms timestep.
# A timestep so short that one control period takes millions of steps would look like a hang.
MAX_FRAME_SKIP = 100_000
# The largest render size, pixels: an 8K frame; the offscreen buffer of a larger one takes hundreds of MB.
MAX_RENDER_SIZE = 8192


def max_steps_limit(max_steps: int | None = None, environ: Mapping[str, str] | None = None) -> int:
    """Returns the episode length limit: max_steps if given, else ``ARMBENCH_LIMIT_MAX_STEPS``, else the default.

    Raises:
        ValueError: when max_steps or the variable is not a positive integer.
    """
    if max_steps is not None:
        return checks.integer(max_steps, "max_steps", checks.Range(1))
    text = (os.environ if environ is None else environ).get(MAX_STEPS_VARIABLE)
    if text is None:
        return DEFAULT_MAX_STEPS
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value <= 0:
        raise ValueError(f"{MAX_STEPS_VARIABLE} must be a positive integer, got {text!r}")
    return value


def episode_steps(duration: float, control_period: float, max_steps: int | None = None) -> int:
    """Returns the number of control steps of an episode, round(duration / control_period).

    Raises:
        ValueError: when it is below 1, or above the limit (``max_steps_limit``; the message says how to
            raise it).
    """
    limit = max_steps_limit(max_steps)
    ratio = duration / control_period
    if math.isfinite(ratio) and round(ratio) < 1:
        raise ValueError(f"duration ({duration} s) is shorter than one control period ({control_period} s)")
    if not math.isfinite(ratio) or round(ratio) > limit:
        steps = f"{ratio:,.0f}" if ratio < 1e15 else f"{ratio:.3g}"
        raise ValueError(
            f"an episode of {duration:g} s at a control period of {control_period:g} s has {steps} control "
            f"steps, over the limit max_steps = {limit:,} (an episode keeps its reference and history in memory, "
            f"up to ~3 kB per step); raise it with ArmEnv(..., max_steps=...) or the environment variable "
            f"{MAX_STEPS_VARIABLE}"
        )
    return int(round(ratio))


def check_reference(reference: tuple[np.ndarray, ...], times: np.ndarray, task: str) -> None:
    """Checks that a sampled reference is finite: parameters each in range can still combine into an overflow.

    Raises:
        ValueError: naming the task and the first instant whose q_ref, qd_ref or qdd_ref is not finite.
    """
    for name, values in zip(("q_ref", "qd_ref", "qdd_ref"), reference, strict=True):
        bad = ~np.isfinite(values).all(axis=1)
        if bad.any():
            raise ValueError(f"task {task!r}: its parameters give a non-finite {name} at t = {times[bad.argmax()]:g} s "
                             "(an overflow: choose less extreme values)")


def check_arguments(
    robot: Any,
    task: Any,
    scenario: Any,
    task_params: Any,
    duration: Any,
    timestep: Any,
    control_period: Any,
    initial_noise: Any,
    reward_weights: tuple[Any, Any],
    plant_model: Any,
    render_mode: Any,
    render_modes: list[str],
    size: tuple[Any, Any],
) -> None:
    """Checks ArmEnv's arguments (see its Arguments table) before anything is built from them.

    Raises:
        ValueError: naming the first bad argument, what it must be, and its value.
    """
    if not isinstance(robot, (str, RobotSpec)):
        raise ValueError(f"robot must be a robot name (armbench list) or a RobotSpec, got {robot!r}")
    checks.text(task, "task")
    if not isinstance(scenario, (str, Scenario)):
        raise ValueError(f"scenario must be a scenario name (armbench list) or a Scenario, got {scenario!r}")
    if task_params is not None:
        checks.table(task_params, "task_params")
    checks.optional_number(duration, "duration", checks.POSITIVE, "s")
    checks.optional_number(timestep, "timestep", checks.POSITIVE, "s")
    checks.optional_number(control_period, "control_period", checks.POSITIVE, "s")
    checks.number(initial_noise, "initial_noise", checks.NON_NEGATIVE, "joint units")
    checks.number(reward_weights[0], "reward_tracking_weight", checks.NON_NEGATIVE, "1/rad^2")
    checks.number(reward_weights[1], "reward_effort_weight", checks.NON_NEGATIVE)
    if plant_model is not None and not isinstance(plant_model, mujoco.MjModel):
        raise ValueError(f"plant_model must be a mujoco.MjModel or None, got {type(plant_model).__name__}")
    if render_mode is not None and render_mode not in render_modes:
        raise ValueError(f"render_mode must be None or one of {render_modes}, got {render_mode!r}")
    for name, value in zip(("width", "height"), size, strict=True):
        checks.integer(value, name, checks.Range(1, MAX_RENDER_SIZE), "pixels")
