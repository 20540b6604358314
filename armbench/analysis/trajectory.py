"""Capability along a path: F_Traj, the largest constant force a robot can apply at every point.

Weihmann (2011) sec. 6.2 and 7.3: the path is sampled; the working mode is fixed (changing it needs
a singular posture); the first point is optimised over the redundant coordinates, and each next
point only within what the joints can travel in one step (speed limit times the step time) from
the previous solution. F_Traj is the best mode's smallest capability along the path.

The thesis's §7.3 numbers (30.96 N elbow-up, 27.32 N elbow-down) are those of the pointwise optimum,
with the rail free at every point: its own solution moves the rail 0.25 m in one 0.5 s step, past
the 0.1 m per step of Table 7.19. Both are computed here: ``step_time=None`` gives the pointwise
optimum and the speeds its solution needs; a ``step_time`` enforces the limits, which can only
lower F_Traj.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from armbench.analysis.capability import CapabilityStudy
from armbench.analysis.search import maximise
from armbench.analysis.wrench_lp import HELD_SECONDARY, SecondaryActions, max_force
from armbench.envs.kinematics import UnreachablePoseError

# Per path point, a scan of the redundant coordinate on 21 points and a polish of the best: the
# capability along a path changes little from point to point, and the path has many points.
_POINTS = 21


@dataclass(frozen=True)
class TrajectoryCapability:
    """The capability at each point of a path, in one working mode.

    Attributes:
        mode: the working mode.
        forces: the capability at each point, shape (N,), N (0 where the limits left no posture).
        qpos: the posture at each point, shape (N, nq) (NaN where there was none).
        redundancy: the redundant coordinates at each point, shape (N, r).
        saturated: the saturated actuators at each point (indices into the model's actuators).
        speeds: the mean joint speeds of each step, |q_k+1 - q_k| / step time, shape (N - 1, nq),
            rad/s or m/s (NaN without a step time).
        force: F_Traj in this mode, the smallest of ``forces``, N.
        bottleneck: the index of the point where it occurs.
    """

    mode: str
    forces: np.ndarray
    qpos: np.ndarray
    redundancy: np.ndarray
    saturated: list[tuple[int, ...]]
    speeds: np.ndarray
    force: float
    bottleneck: int


def trajectory_capability(
    study: CapabilityStudy,
    poses: np.ndarray,
    direction: np.ndarray,
    mode: str,
    speed_limits: np.ndarray | None = None,
    step_time: float | None = None,
    secondary: SecondaryActions = HELD_SECONDARY,
) -> TrajectoryCapability:
    """Returns the capability along a path of task poses in one working mode.

    Args:
        study: the robot.
        poses: the path, shape (N, len(pose_coordinates)), m and rad.
        direction: the force direction in task coordinates.
        mode: the working mode (kept along the path).
        speed_limits: per qpos entry, rad/s or m/s (e.g. Table 7.19 for the PRRR); with
            ``step_time``, each step may move a joint at most limit * step time. None: no limit.
        step_time: time between path points, s (also used to report the speeds).
        secondary: bounds of the secondary actions.

    Raises:
        ValueError: for an unknown mode, or a speed limit without a step time.
    """
    robot = study.robot
    mode = robot.resolve_mode(mode)
    poses = np.asarray(poses, dtype=float)
    if speed_limits is not None and step_time is None:
        raise ValueError("speed_limits need a step_time (s) to become per-step joint limits")
    max_step = None if speed_limits is None else np.asarray(speed_limits, dtype=float) * step_time
    ranges = [coordinate.bounds for coordinate in robot.redundancy]
    nq = study.statics.model.nq
    forces, qpos = np.zeros(len(poses)), np.full((len(poses), nq), np.nan)
    values, saturated = np.full((len(poses), len(ranges)), np.nan), []
    previous = None
    for k, pose in enumerate(poses):

        def objective(x: np.ndarray, pose: np.ndarray = pose, previous: np.ndarray | None = previous) -> float:
            try:
                q = robot.posture(pose, mode, x)
            except UnreachablePoseError:
                return -math.inf
            if previous is not None and max_step is not None and np.any(_step(q, previous) > max_step):
                return -math.inf
            return max_force(study.statics.at(q), study.limits, direction, secondary, exact_lp=False).force

        bounds = ranges
        if previous is not None and max_step is not None:
            bounds = [
                _window(c.joint, b, previous, max_step, study) for c, b in zip(robot.redundancy, ranges, strict=True)
            ]
        result = maximise(objective, bounds, points=_POINTS, candidates=1)
        if result.value == -math.inf:
            saturated.append(())
            previous = None if max_step is None else previous
            continue
        q = robot.posture(pose, mode, result.x)
        # The closed form where it applies: it is the LP's optimum (tests/analysis/test_wrench_lp.py).
        optimum = max_force(study.statics.at(q), study.limits, direction, secondary, exact_lp=False)
        forces[k], qpos[k], values[k] = optimum.force, q, result.x
        saturated.append(optimum.saturated)
        previous = q
    speeds = np.full((len(poses) - 1, nq), np.nan) if step_time is None else _step(qpos[1:], qpos[:-1]) / step_time
    bottleneck = int(np.argmin(forces))
    return TrajectoryCapability(mode, forces, qpos, values, saturated, speeds, float(forces[bottleneck]), bottleneck)


def _step(q: np.ndarray, previous: np.ndarray) -> np.ndarray:
    """Returns |q - previous| with angle differences wrapped to [-pi, pi] (a hinge's 2 pi is no move)."""
    difference = np.asarray(q) - np.asarray(previous)
    return np.abs(np.where(np.isfinite(difference), np.mod(difference + np.pi, 2 * np.pi) - np.pi, np.nan))


def _window(
    joint: str, bounds: tuple[float, float], previous: np.ndarray, max_step: np.ndarray, study: CapabilityStudy
) -> tuple[float, float]:
    """Returns the range of a redundant coordinate reachable in one step from the previous posture."""
    index = study.statics.model.joint(joint).qposadr[0]
    low, high = bounds
    return max(low, previous[index] - max_step[index]), min(high, previous[index] + max_step[index])
