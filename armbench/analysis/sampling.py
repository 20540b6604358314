"""Where the torque statistics draw their states (Galhano 1992): ranges, distributions, task space through the IK.

``StateRanges`` holds, per coordinate, the centre c and half-width h of the positions and the
half-widths of the velocities and accelerations (centred on 0):

- ``uniform``: x ~ U(c - h, c + h);
- ``normal``: x ~ N(c, (h / 2)^2), so 95.4 % of the draws fall where the uniform's do; joint positions are
  truncated to the joint range (draws outside it are redrawn).

Ranges (``joint_ranges``, ``task_ranges``; speeds and accelerations can be overridden):

- joint space: positions over the MJCF joint range (home +- pi for an unlimited hinge); speeds up to the
  robot's joint speed limits (``RobotSpec.joint_speed_limits``) or, where its source gives none, an assumed
  1 rad/s (0.2 m/s for a slide, the Roboturb rail's limit); accelerations up to speed / 0.5 s (assumption:
  a joint reaches its top speed from rest in half a second).
- task space: positions in a box about the home tool pose, half-width the robot's ``circle`` task radius
  for lengths and 0.1 rad for angles; speeds up to 0.5 m/s (1 rad/s), accelerations up to speed / 0.5 s
  (assumptions). Coordinates the task space leaves out (the PUMA's and the spatial Roboturb's tool
  orientation) are held at home with zero rates. Each draw is mapped through the robot's inverse kinematics
  on home's branch: q(t) along x + xd t + xdd t^2 / 2 at t = -h, 0, h gives qd and qdd by central differences
  (h = 1 ms: truncation ~h^2, and a numerical IK's 1e-9 tolerance costs ~1e-3 rad/s^2).

Draws the inverse kinematics cannot reach, or where a closed chain's loops do not close, are redrawn and
counted (``TorqueStatistics.rejected``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from armbench.envs.robot_spec import RobotSpec
from armbench.envs.task_space import TaskSpace

DISTRIBUTIONS = ("uniform", "normal")
SPACES = ("joint", "task")
# Assumed where the source gives no joint speed limit: rad/s for a hinge, m/s for a slide.
DEFAULT_JOINT_SPEED = {"rad": 1.0, "m": 0.2}
# Assumed task-space speeds (m/s, rad/s) and position half-width of angle coordinates (rad).
DEFAULT_TASK_SPEED = {"m": 0.5, "rad": 1.0}
DEFAULT_TASK_ANGLE_HALF_WIDTH = 0.1
# Accelerations up to speed / ACCELERATION_TIME (assumption: top speed from rest in 0.5 s).
ACCELERATION_TIME = 0.5
# Time step of the central differences along a task-space draw, s.
TASK_DIFFERENCE_STEP = 1e-3


@dataclass(frozen=True)
class StateRanges:
    """Where the states are drawn, per coordinate (joints, or task coordinates).

    Attributes:
        space: "joint" or "task".
        coordinates: names, shape (m,).
        units: "rad" or "m" per coordinate.
        centre: position centre, shape (m,).
        half_width: position half-width, shape (m,) (in the coordinate's unit).
        speed: velocity half-width, shape (m,) (unit/s).
        acceleration: acceleration half-width, shape (m,) (unit/s^2).
        low, high: hard bounds of the positions (the joint range), shape (m,); +-inf in task space.
    """

    space: str
    coordinates: tuple[str, ...]
    units: tuple[str, ...]
    centre: np.ndarray
    half_width: np.ndarray
    speed: np.ndarray
    acceleration: np.ndarray
    low: np.ndarray
    high: np.ndarray

    def to_dict(self) -> dict[str, Any]:
        """Returns the ranges as JSON-compatible data."""
        return {"space": self.space, "coordinates": list(self.coordinates), "units": list(self.units),
                "position_low": (self.centre - self.half_width).tolist(),
                "position_high": (self.centre + self.half_width).tolist(),
                "speed": self.speed.tolist(), "acceleration": self.acceleration.tolist()}  # fmt: skip


def _per_coordinate(value: float | list[float] | np.ndarray | None, default: np.ndarray, what: str) -> np.ndarray:
    """Returns value broadcast to default's shape (default where None); refuses negative or misshaped values."""
    if value is None:
        return default
    array = np.broadcast_to(np.asarray(value, dtype=float), default.shape) if np.size(value) in (1, default.size) \
        else None  # fmt: skip
    if array is None or not np.all(np.isfinite(array)) or np.any(array < 0):
        raise ValueError(f"{what} must be one non-negative number or {default.size} of them, got {value!r}")
    return np.array(array)


def joint_ranges(
    robot: RobotSpec, model: mujoco.MjModel, speed: Any = None, acceleration: Any = None
) -> StateRanges:
    """Returns the joint-space ranges of ``robot`` (module docstring), speeds/accelerations overridable.

    Args:
        robot: the robot's spec.
        model: its compiled nominal MJCF (joint ranges, types, home keyframe).
        speed: velocity half-width(s), rad/s (m/s); None: the defaults.
        acceleration: acceleration half-width(s), rad/s^2 (m/s^2); None: speed / ACCELERATION_TIME.
    """
    ids = np.array([model.joint(name).id for name in robot.joints])
    units = tuple("m" if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_SLIDE else "rad" for j in ids)
    home = model.key(robot.home_key).qpos[model.jnt_qposadr[ids]]
    limited = model.jnt_limited[ids].astype(bool)
    low = np.where(limited, model.jnt_range[ids, 0], home - np.pi)
    high = np.where(limited, model.jnt_range[ids, 1], home + np.pi)
    limits = robot.joint_speed_limits
    default_speed = np.array(limits if limits is not None else [DEFAULT_JOINT_SPEED[unit] for unit in units], float)
    speed = _per_coordinate(speed, default_speed, "speed")
    acceleration = _per_coordinate(acceleration, speed / ACCELERATION_TIME, "acceleration")
    return StateRanges("joint", robot.joints, units, (low + high) / 2, (high - low) / 2, speed, acceleration, low, high)


def task_ranges(robot: RobotSpec, home: np.ndarray, speed: Any = None, acceleration: Any = None) -> StateRanges:
    """Returns the task-space ranges of ``robot`` about its home tool pose (module docstring).

    Raises:
        ValueError: for a robot without a task space.
    """
    if robot.task_space is None:
        raise ValueError(f"{robot.name} has no task space; use the joint space")
    space = robot.task_space
    radius = float(robot.task_defaults.get("circle", {}).get("radius", 0.05))
    half_width = np.array([radius if unit == "m" else DEFAULT_TASK_ANGLE_HALF_WIDTH for unit in space.units])
    speed = _per_coordinate(speed, np.array([DEFAULT_TASK_SPEED[u] for u in space.units]), "speed")
    acceleration = _per_coordinate(acceleration, speed / ACCELERATION_TIME, "acceleration")
    infinite = np.full(space.dimension, np.inf)
    centre = np.asarray(space.forward(home), dtype=float)
    return StateRanges("task", space.coordinates, space.units, centre, half_width, speed, acceleration,
                       -infinite, infinite)  # fmt: skip


def draw_states(
    ranges: StateRanges, distribution: str, count: int, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Returns ``count`` positions, velocities and accelerations, each shape (count, m), drawn in that order.

    Raises:
        ValueError: for an unknown distribution.
    """
    if distribution not in DISTRIBUTIONS:
        raise ValueError(f"unknown distribution {distribution!r}; valid: {', '.join(DISTRIBUTIONS)}")
    m = len(ranges.coordinates)

    def one(centre: np.ndarray, half_width: np.ndarray) -> np.ndarray:
        if distribution == "uniform":
            return centre + half_width * rng.uniform(-1.0, 1.0, (count, m))
        return centre + 0.5 * half_width * rng.standard_normal((count, m))

    x = one(ranges.centre, ranges.half_width)
    outside = np.any((x < ranges.low) | (x > ranges.high), axis=1)
    while np.any(outside):  # truncation of the normal (never taken for the uniform)
        redraw = np.flatnonzero(outside)
        x[redraw] = one(ranges.centre, ranges.half_width)[: len(redraw)]
        outside[redraw] = np.any((x[redraw] < ranges.low) | (x[redraw] > ranges.high), axis=1)
    zero = np.zeros(m)
    return x, one(zero, ranges.speed), one(zero, ranges.acceleration)


def _wrap(angle: np.ndarray) -> np.ndarray:
    """Returns angles wrapped to [-pi, pi)."""
    return np.mod(angle + np.pi, 2 * np.pi) - np.pi


def joint_states_from_task(
    task_space: TaskSpace,
    x: np.ndarray,
    xd: np.ndarray,
    xdd: np.ndarray,
    q_start: np.ndarray,
    revolute: np.ndarray,
    step: float = TASK_DIFFERENCE_STEP,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Returns (q, qd, qdd, reachable) of task-space draws through the inverse kinematics (module docstring).

    Args:
        task_space: the robot's task space (its ``inverse_path`` on the branch of ``q_start``).
        x: task positions, shape (N, m).
        xd: task velocities, shape (N, m).
        xdd: task accelerations, shape (N, m).
        q_start: the configuration whose branch the solutions keep, shape (n,).
        revolute: which joints are angles (their differences are wrapped), shape (n,).
        step: the central-difference time step, s.

    Returns:
        q, qd, qdd of shape (N, n) (NaN where unreachable) and the reachable mask, shape (N,).
    """
    times = np.array([-step, 0.0, step])
    count, n = len(x), len(q_start)
    q, qd, qdd = np.full((count, n), np.nan), np.full((count, n), np.nan), np.full((count, n), np.nan)
    reachable = np.zeros(count, dtype=bool)
    for k in range(count):
        path = x[k] + np.outer(times, xd[k]) + 0.5 * np.outer(times**2, xdd[k])
        try:
            solution = np.asarray(task_space.inverse_path(path, q_start), dtype=float)
        except ValueError:  # unreachable target (UnreachablePoseError), loops that do not close
            continue
        backward, forward = solution[1] - solution[0], solution[2] - solution[1]
        backward[revolute], forward[revolute] = _wrap(backward[revolute]), _wrap(forward[revolute])
        q[k], qd[k], qdd[k] = solution[1], (backward + forward) / (2 * step), (forward - backward) / step**2
        reachable[k] = True
    return q, qd, qdd, reachable
