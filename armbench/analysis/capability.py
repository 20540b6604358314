"""Wrench capability: the largest force a robot can apply along a direction, its redundancy exploited.

Weihmann (2011) states the problem for redundant planar robots: the largest force F_dir along a
direction that the actuators can apply within their limits, with the secondary actions (the
perpendicular force, the moment) held at zero or left free, over the robot's free posture
variables: the working mode, a rail or prismatic lengths, a free platform orientation or position.
The thesis searches all of them at once with differential evolution (11.8 s per case in 2011). Here
the fixed-posture problem is a linear program (``wrench_lp``) and the posture search is split off
(``search``): modes by enumeration, continuous variables by an exact scan or differential evolution.
Gravity and friction are left out, as in the thesis's statics.

Usage::

    study = CapabilityStudy(get_capability_robot("parallel_3rrr"))
    best = study.search(direction=planar_direction(0.0))   # 46.46 N, mode (a)
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field

import mujoco
import numpy as np

from armbench.analysis.capability_robots import CapabilityRobot
from armbench.analysis.posture_statics import StaticsModel
from armbench.analysis.search import maximise
from armbench.analysis.wrench_lp import HELD_SECONDARY, ForceAtPosture, SecondaryActions, max_force
from armbench.envs.kinematics import UnreachablePoseError

POSE_FREEDOMS = ("orientation", "position")
"""Free pose variables the search accepts (besides the robot's redundant coordinates)."""
_ORIENTATION_RANGE = math.pi / 2  # the thesis's theta_p in (-pi/2, pi/2), sec. 7.1.7
_TIE = 1e-9
_DEFAULT_BOX_HALF_WIDTH = 0.05  # the thesis's position box, a 0.1 m square (sec. 7.1.8, eq. 7.48)


def planar_direction(degrees: float) -> np.ndarray:
    """Returns the unit vector at ``degrees`` from the task frame's x axis, shape (2,)."""
    angle = math.radians(degrees)
    return np.array([math.cos(angle), math.sin(angle)])


@dataclass(frozen=True)
class Capability:
    """The best force found, and the posture and actions that give it.

    Attributes:
        robot: the robot label ("parallel_3rrr/3rprr").
        force: the force along the direction, N.
        direction: unit force direction in task coordinates, shape (k_f,).
        mode: the working mode.
        pose: the task pose, shape (len(pose_coordinates),), m and rad.
        redundancy: the redundant coordinates by name, m or rad.
        qpos: the posture, shape (nq,).
        actuator_forces: actuator forces by actuated joint name, N m or N.
        saturated: the actuated joints at a limit.
        secondary_force: perpendicular force components, N.
        secondary_moment: moment components, N m.
        wrench: the wrench on the environment in task coordinates, N and N m.
        by_mode: the best force of every mode searched, N.
        evaluations: fixed-posture problems solved.
    """

    robot: str
    force: float
    direction: np.ndarray
    mode: str
    pose: np.ndarray
    redundancy: dict[str, float]
    qpos: np.ndarray
    actuator_forces: dict[str, float]
    saturated: tuple[str, ...]
    secondary_force: np.ndarray
    secondary_moment: np.ndarray
    wrench: np.ndarray
    by_mode: dict[str, float] = field(default_factory=dict)
    evaluations: int = 1


class CapabilityStudy:
    """The capability of one robot, at a posture or searched over its free posture variables.

    Args:
        robot: the robot and variant.
        limits: actuator limits to use instead of the MJCF's ctrlrange, by actuator name:
            (low, high) or a symmetric bound, N m or N (e.g. ``{"d": 6.0}`` for the wrist limit
            that Weihmann's Tables 7.15/7.16 imply).

    Raises:
        ValueError: for an unknown actuator name in ``limits``.
    """

    def __init__(self, robot: CapabilityRobot, limits: Mapping[str, float | tuple[float, float]] | None = None):
        """Loads the model; see the class docstring."""
        self.robot = robot
        self.spec = mujoco.MjSpec.from_file(str(robot.model_path))
        self.statics = StaticsModel(self.spec.compile(), robot.frame)
        self.limits = self.statics.limits.copy()
        names = self.statics.actuator_names
        for name, bound in (limits or {}).items():
            if name not in names:
                raise ValueError(f"unknown actuator {name!r} in limits; {robot.label} has {', '.join(names)}")
            low, high = (-bound, bound) if np.isscalar(bound) else bound
            self.limits[names.index(name)] = (low, high)

    def at(
        self,
        direction: np.ndarray,
        pose: np.ndarray | None = None,
        mode: str | None = None,
        redundancy: Mapping[str, float] | None = None,
        secondary: SecondaryActions = HELD_SECONDARY,
    ) -> Capability:
        """Returns the capability at one posture: a pose, a mode and the redundant coordinates, by an LP.

        Raises:
            UnreachablePoseError: if the posture cannot be reached.
            ValueError: for an unknown mode or redundant coordinate.
        """
        robot = self.robot
        pose = self._pose(pose)
        mode = robot.resolve_mode(mode if mode is not None else robot.modes[0])
        values = self._redundancy(redundancy or {}, required=True)
        qpos = robot.posture(pose, mode, values)
        optimum = max_force(self.statics.at(qpos), self.limits, direction, secondary)
        return self._capability(optimum, direction, mode, pose, values, qpos, {mode: optimum.force}, 1)

    def search(
        self,
        direction: np.ndarray,
        pose: np.ndarray | None = None,
        modes: Iterable[str] | None = None,
        free: Iterable[str] = (),
        box: tuple[tuple[float, float], tuple[float, float]] | None = None,
        fixed: Mapping[str, float] | None = None,
        secondary: SecondaryActions = HELD_SECONDARY,
        method: str = "auto",
    ) -> Capability:
        """Returns the best capability over the modes and the free posture variables.

        Args:
            direction: force direction in task coordinates, shape (k_f,).
            pose: the task pose; the robot's home pose if None. Free coordinates start from it.
            modes: the modes to search (names or aliases); all if None.
            free: free pose variables, from ``POSE_FREEDOMS``; the robot's redundant coordinates
                (rail, prismatic lengths) are free unless ``fixed``, and may be named here too.
            box: (x range, y range) of a free position, m; +-0.05 m about the pose if None.
            fixed: redundant coordinates pinned at a value, by name, m or rad.
            secondary: bounds of the secondary actions.
            method: the search method (``search.METHODS``).

        Raises:
            ValueError: for unknown modes, freedoms or coordinates, or a value outside its range.
        """
        robot = self.robot
        pose = self._pose(pose)
        modes = [robot.resolve_mode(m) for m in (robot.modes if modes is None else modes)]
        fixed = dict(fixed or {})
        base_values = self._redundancy(fixed, required=False)
        variables = self._variables(set(free), box, fixed, pose)
        bounds = [bound for _, bound in variables]

        def unpack(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            point, values = pose.copy(), base_values.copy()
            for (target, _), value in zip(variables, x, strict=True):
                kind, index = target
                (point if kind == "pose" else values)[index] = value
            return point, values

        by_mode, best, evaluations = {}, None, 0
        for mode in modes:

            def objective(x: np.ndarray, mode: str = mode) -> float:
                point, values = unpack(x)
                try:
                    qpos = robot.posture(point, mode, values)
                except UnreachablePoseError:
                    return -math.inf
                return max_force(self.statics.at(qpos), self.limits, direction, secondary, exact_lp=False).force

            result = maximise(objective, bounds, method)
            evaluations += result.evaluations
            by_mode[mode] = result.value
            # Ties (mirror-image modes) go to the first mode searched, not to round-off; an unreachable mode
            # (-inf) loses to any other (-inf + tie * inf would be NaN, which compares False).
            if best is None or best[1] == -math.inf or result.value > best[1] + _TIE * abs(best[1]):
                best = (mode, result.value, result.x)
        if best is None or best[1] == -math.inf:
            raise UnreachablePoseError(f"{robot.label} cannot reach pose {pose.tolist()} in modes {modes}")
        mode, _, x = best
        point, values = unpack(x)
        qpos = robot.posture(point, mode, values)
        optimum = max_force(self.statics.at(qpos), self.limits, direction, secondary)
        return self._capability(optimum, direction, mode, point, values, qpos, by_mode, evaluations + 1)

    def _pose(self, pose: np.ndarray | None) -> np.ndarray:
        """Returns the pose as a float array, or raises ValueError naming the coordinates."""
        coordinates = self.robot.pose_coordinates
        pose = self.robot.home_pose.copy() if pose is None else np.array(pose, dtype=float)
        if pose.shape != (len(coordinates),):
            raise ValueError(
                f"pose must give {', '.join(coordinates)} ({len(coordinates)} values), got {pose.tolist()}"
            )
        return pose

    def _redundancy(self, given: Mapping[str, float], required: bool) -> np.ndarray:
        """Returns the redundant coordinates from named values (mid-range where missing, unless required)."""
        coordinates = self.robot.redundancy
        names = [coordinate.name for coordinate in coordinates]
        unknown = [name for name in given if name not in names]
        if unknown:
            valid = ", ".join(names) or "none"
            raise ValueError(f"unknown coordinate {unknown[0]!r} to fix on {self.robot.label}; valid: {valid}")
        values = []
        for coordinate in coordinates:
            low, high = coordinate.bounds
            if coordinate.name not in given:
                if required:
                    raise ValueError(f"a posture of {self.robot.label} needs a value of {coordinate.name!r}")
                values.append(0.5 * (low + high))
                continue
            value = float(given[coordinate.name])
            if not low <= value <= high:
                raise ValueError(f"{coordinate.name} = {value} is outside its range [{low}, {high}]")
            values.append(value)
        return np.array(values)

    def _variables(self, free: set[str], box, fixed: Mapping[str, float], pose: np.ndarray) -> list:
        """Returns the search variables as ((kind, index), (low, high)) pairs."""
        robot = self.robot
        names = [coordinate.name for coordinate in robot.redundancy]
        valid = [*robot.pose_freedoms, *names]
        unknown = sorted(free - set(valid))
        if unknown:
            raise ValueError(f"cannot free {unknown[0]!r} on {robot.label}; valid: {', '.join(valid)}")
        variables = []
        if "orientation" in free:
            index = robot.orientation_index
            variables.append((("pose", index), (pose[index] - _ORIENTATION_RANGE, pose[index] + _ORIENTATION_RANGE)))
        if "position" in free:
            ranges = box or tuple(
                (pose[i] - _DEFAULT_BOX_HALF_WIDTH, pose[i] + _DEFAULT_BOX_HALF_WIDTH) for i in (0, 1)
            )
            for index, (low, high) in enumerate(ranges):
                if high < low:
                    raise ValueError(f"box range {low}:{high} is empty")
                if high > low:
                    variables.append((("pose", index), (float(low), float(high))))
                else:
                    pose[index] = low
        for index, coordinate in enumerate(robot.redundancy):
            if coordinate.name not in fixed:
                variables.append((("redundancy", index), coordinate.bounds))
        return variables

    def _capability(
        self,
        optimum: ForceAtPosture,
        direction: np.ndarray,
        mode: str,
        pose: np.ndarray,
        values: np.ndarray,
        qpos: np.ndarray,
        by_mode: dict[str, float],
        evaluations: int,
    ) -> Capability:
        """Packs an optimum with its posture."""
        joints = self.statics.actuator_joints
        return Capability(
            robot=self.robot.label,
            force=optimum.force,
            direction=np.asarray(direction, dtype=float) / np.linalg.norm(direction),
            mode=mode,
            pose=pose,
            redundancy={c.name: float(v) for c, v in zip(self.robot.redundancy, values, strict=True)},
            qpos=np.asarray(qpos, dtype=float),
            actuator_forces={joint: float(u) for joint, u in zip(joints, optimum.actuator_forces, strict=True)},
            saturated=tuple(joints[i] for i in optimum.saturated),
            secondary_force=optimum.secondary_force,
            secondary_moment=optimum.secondary_moment,
            wrench=optimum.wrench,
            by_mode=by_mode,
            evaluations=evaluations,
        )
