"""Tasks: the reference trajectories q_ref(t), qd_ref(t), qdd_ref(t) a controller must follow.

A task is a small dataclass built from the robot's home configuration and a few parameters (per-robot
defaults live in the robot spec, ``RobotSpec.task_defaults``). It never touches MuJoCo data: the env asks
for the whole reference at the control instants once per episode, so stepping costs an array lookup.
Joint quantities are in joint units (rad for revolute, m for prismatic joints); times in s.
"""

from __future__ import annotations

import dataclasses
from collections import OrderedDict
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar, NamedTuple

import numpy as np

from armbench import checks
from armbench.checks import FINITE, NON_NEGATIVE, POSITIVE, Range
from armbench.envs.redundancy import clp_reference, fit_distal_joints, olm_reference
from armbench.envs.task_space import TaskSpace


class Reference(NamedTuple):
    """A sampled joint reference; each array has shape (N, n)."""

    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray


def ramped_phase(t: np.ndarray, angular_rate: np.ndarray, ramp_time: float) -> tuple[np.ndarray, ...]:
    """Returns a phase phi(t) whose rate rises smoothly from 0 to ``angular_rate`` over ``ramp_time``.

    The rate follows the smootherstep 10s^3 - 15s^4 + 6s^5 (s = t / ramp_time), so phi and its first four
    derivatives are continuous: a path driven by this phase starts at rest without an acceleration or jerk
    jump, and finite differences of it (Cartesian tasks) stay accurate across the end of the ramp.

    Args:
        t: times, shape (N,), s.
        angular_rate: final rate(s) of the phase, shape () or (n,), rad/s.
        ramp_time: duration of the ramp, s (0 for no ramp).

    Returns:
        (phi, phi_dot, phi_ddot), each shape (N,) or (N, n).
    """
    t = np.asarray(t, dtype=float)[:, None] if np.ndim(angular_rate) else np.asarray(t, dtype=float)
    w = np.asarray(angular_rate, dtype=float)
    if ramp_time <= 0:
        return w * t, w * np.ones_like(t), np.zeros_like(t * w)
    T = ramp_time
    in_ramp = t < T
    s = np.clip(t, None, T) / T  # the polynomial extends smoothly to t < 0, which finite differences use
    phi = np.where(in_ramp, w * T * (2.5 * s**4 - 3 * s**5 + s**6), w * (t - T / 2))
    phi_dot = np.where(in_ramp, w * (10 * s**3 - 15 * s**4 + 6 * s**5), w)
    phi_ddot = np.where(in_ramp, w * (30 * s**2 - 60 * s**3 + 30 * s**4) / T, 0.0)
    return phi, phi_dot, phi_ddot


@dataclass(frozen=True)
class Parameter:
    """How a task parameter is checked: the interval of its values and how many values it takes.

    Attributes:
        valid: the interval every value must lie in.
        unit: the values' unit, for error messages.
        size: ``"one"`` (a number), ``"joints"`` (one value for every joint, or one per joint: an array of
            shape (n,)), ``"coordinates"`` (likewise per task coordinate: shape (m,)), or an int k (exactly k
            integers: a tuple).
        optional: None is valid too (the task's own default applies).
    """

    valid: Range = FINITE
    unit: str = ""
    size: str | int = "one"
    optional: bool = False

    def check(self, value: Any, name: str, count: int | None) -> Any:
        """Returns the value checked and converted; count is n or m for a per-joint or per-coordinate size.

        Raises:
            ValueError: naming the parameter, what it must be, and the value.
        """
        if value is None and self.optional:
            return None
        if self.size == "one":
            return checks.number(value, name, self.valid, self.unit)
        if isinstance(self.size, int):
            try:
                values = checks.numbers(value, name, self.valid, self.size, self.unit)
            except ValueError:
                values = None
            if values is None or len(values) != self.size or not all(float(x).is_integer() for x in values):
                raise ValueError(f"{name} must be {self.size} integers {self.valid} ({self.unit}), got {value!r}")
            return tuple(int(x) for x in values)
        return checks.numbers(value, name, self.valid, count, self.unit)


def parameter_rules(cls: type) -> dict[str, Parameter]:
    """Returns the rules of a task class's parameters, its own ``rules`` over those of its bases."""
    rules: dict[str, Parameter] = {}
    for base in reversed(cls.__mro__):
        rules.update(base.__dict__.get("rules", {}))
    return rules


@dataclass
class Task:
    """Base of every task: the start configuration and a reference sampled at given times.

    Every parameter is checked on construction against its rule (``rules``, merged along the class
    hierarchy by ``parameter_rules``): the right type, finite, in range, the right number of values.

    Attributes:
        home: start configuration of the robot, shape (n,), joint units.
        duration: the episode length this task is designed for, s.
    """

    name: ClassVar[str]
    description: ClassVar[str]
    # True when the reference ends at a constant goal, so the response has overshoot, rise and settling times.
    set_point: ClassVar[bool] = False
    rules: ClassVar[dict[str, Parameter]] = {"duration": Parameter(POSITIVE, "s")}
    home: np.ndarray
    duration: float = 3.0

    def __post_init__(self) -> None:
        """Checks and converts every parameter by its rule (per-joint values become arrays of shape (n,)).

        Raises:
            ValueError: naming the first bad parameter, its valid values and its value.
        """
        for key, rule in parameter_rules(type(self)).items():
            count = None
            if rule.size == "joints":
                count = len(self.home)
            elif rule.size == "coordinates":
                task_space = getattr(self, "task_space", None)
                if task_space is None:
                    raise ValueError(f"task {self.name!r} needs a Cartesian task space")
                count = task_space.dimension
            setattr(self, key, rule.check(getattr(self, key), f"task parameter {key!r} of {self.name!r}", count))

    @property
    def start(self) -> np.ndarray:
        """Returns the configuration the robot starts each episode in, shape (n,)."""
        return self.home

    @property
    def default_duration(self) -> float:
        """Returns the episode length this task is designed for, s."""
        return self.duration

    def reference(self, t: np.ndarray) -> Reference:
        """Returns the reference at times t, shape (N,), s."""
        raise NotImplementedError


@dataclass
class _PointToPoint(Task):
    """Base of the tasks that go from a start configuration to home + offset.

    Attributes:
        offset: goal minus home, shape (n,) or a scalar for every joint.
        start: the start configuration, shape (n,) (None: home), e.g. the PUMA's qr for a qr -> qn move.
    """

    rules: ClassVar[dict[str, Parameter]] = {
        "offset": Parameter(FINITE, "joint units", "joints"),
        "start_configuration": Parameter(FINITE, "joint units", "joints", optional=True),
    }
    offset: Any = 0.2
    start_configuration: Any = None

    @property
    def start(self) -> np.ndarray:
        """Returns the start configuration."""
        return self.home if self.start_configuration is None else self.start_configuration

    @property
    def goal(self) -> np.ndarray:
        """Returns home + offset."""
        return self.home + self.offset


@dataclass
class SetPointStep(_PointToPoint):
    """A step: the reference is the goal home + offset from t = 0 on; the robot starts at rest at start."""

    name: ClassVar[str] = "step"
    description: ClassVar[str] = "set-point step to home + offset at t = 0"
    set_point: ClassVar[bool] = True

    def reference(self, t: np.ndarray) -> Reference:
        """Returns the constant goal home + offset with zero velocity and acceleration."""
        shape = (len(t), len(self.home))
        return Reference(np.broadcast_to(self.goal, shape).copy(), np.zeros(shape), np.zeros(shape))


@dataclass
class QuinticPointToPoint(_PointToPoint):
    """A rest-to-rest quintic from start to home + offset in ``move_time``, then a hold."""

    name: ClassVar[str] = "quintic"
    description: ClassVar[str] = "rest-to-rest quintic polynomial from start to home + offset, then hold"
    set_point: ClassVar[bool] = True
    rules: ClassVar[dict[str, Parameter]] = {
        "move_time": Parameter(POSITIVE, "s"),
        "hold_time": Parameter(NON_NEGATIVE, "s"),
        "duration": Parameter(POSITIVE, "s", optional=True),
    }
    move_time: float = 2.0
    hold_time: float = 1.0
    duration: float | None = None  # None: move_time + hold_time

    @property
    def default_duration(self) -> float:
        """Returns the duration if given, else the move plus hold time, s."""
        return self.duration if self.duration is not None else self.move_time + self.hold_time

    def reference(self, t: np.ndarray) -> Reference:
        """Returns start + s(t) (goal - start), s = 10 u^3 - 15 u^4 + 6 u^5, u = t / move_time."""
        u = np.clip(np.asarray(t, dtype=float) / self.move_time, 0.0, 1.0)[:, None]
        s = 10 * u**3 - 15 * u**4 + 6 * u**5
        s_dot = (30 * u**2 - 60 * u**3 + 30 * u**4) / self.move_time
        s_ddot = (60 * u - 180 * u**2 + 120 * u**3) / self.move_time**2
        move = self.goal - self.start
        return Reference(self.start + s * move, s_dot * move, s_ddot * move)


@dataclass
class JointSinusoid(Task):
    """q_ref = home + A sin(phi(t)), one frequency per joint: a persistently exciting trajectory.

    The phase rate ramps up smoothly over ``ramp_time`` (see ``ramped_phase``) so the motion starts at rest.
    """

    name: ClassVar[str] = "sinusoid"
    description: ClassVar[str] = "sinusoid per joint around home (distinct frequencies, smooth start)"
    rules: ClassVar[dict[str, Parameter]] = {
        "amplitude": Parameter(FINITE, "joint units", "joints"),
        "frequency": Parameter(NON_NEGATIVE, "Hz", "joints"),
        "ramp_time": Parameter(NON_NEGATIVE, "s"),
    }
    amplitude: Any = 0.3
    frequency: Any = 0.5
    ramp_time: float = 0.5
    duration: float = 5.0

    def reference(self, t: np.ndarray) -> Reference:
        """Returns the sinusoid and its analytic derivatives."""
        phi, phi_dot, phi_ddot = ramped_phase(t, 2 * np.pi * self.frequency, self.ramp_time)
        a = self.amplitude
        return Reference(
            self.home + a * np.sin(phi),
            a * np.cos(phi) * phi_dot,
            a * (np.cos(phi) * phi_ddot - np.sin(phi) * phi_dot**2),
        )


# Joint paths already solved in this process, newest last: a benchmark runs the same Cartesian reference for
# every controller and scenario, and a redundant robot's numerical inverse kinematics costs seconds per path.
_SOLVED_PATHS: OrderedDict[tuple, np.ndarray] = OrderedDict()
_SOLVED_PATHS_KEPT = 16


def _solve_path(task_space: TaskSpace, x: np.ndarray, q_start: np.ndarray) -> np.ndarray:
    """Returns task_space.inverse_path(x, q_start), memoised on the exact inputs."""
    key = (id(task_space.inverse_path), x.tobytes(), q_start.tobytes())
    if key in _SOLVED_PATHS:
        _SOLVED_PATHS.move_to_end(key)
        return _SOLVED_PATHS[key].copy()
    q = np.asarray(task_space.inverse_path(x, q_start), dtype=float)
    _SOLVED_PATHS[key] = q.copy()
    if len(_SOLVED_PATHS) > _SOLVED_PATHS_KEPT:
        _SOLVED_PATHS.popitem(last=False)
    return q


# Step of the finite differences that turn a Cartesian path into joint rates, s. With a 5-point stencil
# the truncation error is ~h^4 and the round-off of the second derivative ~64 eps |q| / (12 h^2) ~ 1e-9.
_DIFFERENCE_STEP = 1e-3


@dataclass
class CartesianPath(Task):
    """Base of the task-space paths: x(t) is mapped to joints through the robot's inverse kinematics.

    Joint rates and accelerations come from 5-point central differences of the joint path, so one piece of
    code serves every robot, with or without an analytic Jacobian or a closed-form inverse.
    """

    task_space: TaskSpace = field(default=None, repr=False)  # type: ignore[assignment]

    def path(self, t: np.ndarray) -> np.ndarray:
        """Returns the task-space path x(t), shape (N, m)."""
        raise NotImplementedError

    def reference(self, t: np.ndarray) -> Reference:
        """Returns the joint reference through inverse kinematics of the sampled path."""
        t = np.asarray(t, dtype=float)
        h = _DIFFERENCE_STEP
        stencil = t[:, None] + h * np.arange(-2, 3)[None, :]
        times, where = np.unique(stencil, return_inverse=True)
        q_samples = _solve_path(self.task_space, self.path(times), self.home)
        q = q_samples[where.reshape(stencil.shape)]  # (N, 5, n)
        qd = (q[:, 0] - 8 * q[:, 1] + 8 * q[:, 3] - q[:, 4]) / (12 * h)
        qdd = (-q[:, 0] + 16 * q[:, 1] - 30 * q[:, 2] + 16 * q[:, 3] - q[:, 4]) / (12 * h**2)
        return Reference(q[:, 2].copy(), qd, qdd)

    @property
    def home_pose(self) -> np.ndarray:
        """Returns the task coordinates of the home configuration, shape (m,)."""
        return np.asarray(self.task_space.forward(self.home), dtype=float)


@dataclass
class CartesianCircle(CartesianPath):
    """A circle through the home pose in the plane of two task coordinates; the others are held."""

    name: ClassVar[str] = "circle"
    description: ClassVar[str] = "task-space circle through the home pose (inverse kinematics)"
    rules: ClassVar[dict[str, Parameter]] = {
        "radius": Parameter(POSITIVE, "task units"),
        "period": Parameter(POSITIVE, "s"),
        "plane": Parameter(NON_NEGATIVE, "task coordinate indices", 2),
        "ramp_time": Parameter(NON_NEGATIVE, "s"),
    }
    radius: float = 0.05
    period: float = 2.0
    plane: Any = (0, 1)
    ramp_time: float = 0.5
    duration: float = 4.0

    def __post_init__(self) -> None:
        """Checks the parameters by their rules, then that the plane names two distinct task coordinates."""
        super().__post_init__()
        m = self.task_space.dimension
        if self.plane[0] == self.plane[1] or max(self.plane) >= m:
            raise ValueError(f"task parameter 'plane' of 'circle' must be two distinct task coordinate indices in "
                             f"[0, {m - 1}] ({', '.join(self.task_space.coordinates)}), got {list(self.plane)}")


    def path(self, t: np.ndarray) -> np.ndarray:
        """Returns the circle: centre one radius behind home along the first plane axis."""
        i, j = self.plane
        phi, _, _ = ramped_phase(t, 2 * np.pi / self.period, self.ramp_time)
        x = np.tile(self.home_pose, (len(t), 1))
        x[:, i] += self.radius * (np.cos(phi) - 1.0)
        x[:, j] += self.radius * np.sin(phi)
        return x


@dataclass
class CartesianLine(CartesianPath):
    """A straight line from the home pose to home + displacement and back, smooth at both ends."""

    name: ClassVar[str] = "line"
    description: ClassVar[str] = "task-space straight line from home and back (inverse kinematics)"
    rules: ClassVar[dict[str, Parameter]] = {
        "displacement": Parameter(FINITE, "task units", "coordinates"),
        "period": Parameter(POSITIVE, "s"),
        "ramp_time": Parameter(NON_NEGATIVE, "s"),
    }
    displacement: Any = 0.1
    period: float = 2.0
    ramp_time: float = 0.5
    duration: float = 4.0

    def path(self, t: np.ndarray) -> np.ndarray:
        """Returns home + displacement (1 - cos phi) / 2 with the smoothly ramped phase phi."""
        phi, _, _ = ramped_phase(t, 2 * np.pi / self.period, self.ramp_time)
        return self.home_pose + 0.5 * (1.0 - np.cos(phi))[:, None] * self.displacement


@dataclass
class CartesianSetPoint(CartesianPath):
    """A task-space step: the reference jumps at t = 0 to the home pose + offset and stays there.

    The reference holds the joints that put the tool (or the platform) at that pose.
    """

    name: ClassVar[str] = "pose_step"
    description: ClassVar[str] = "task-space set point: home pose + offset from t = 0 (inverse kinematics)"
    set_point: ClassVar[bool] = True
    rules: ClassVar[dict[str, Parameter]] = {"offset": Parameter(FINITE, "task units", "coordinates")}
    offset: Any = 0.02

    def path(self, t: np.ndarray) -> np.ndarray:
        """Returns the constant goal pose."""
        return np.tile(self.home_pose + self.offset, (len(t), 1))


# Margin past the last whole cycle of a redundancy-resolution task, s: the drift metrics sample the path at
# the end of the last cycle, which must lie inside the episode whatever the control period.
_CYCLE_MARGIN = 0.05


@dataclass
class RedundantCircle(Task):
    """Base of the redundancy-resolution tasks: Duarte's repeated tool-point circle (2002, ch. 4).

    The robot's planar chain (``TaskSpace.planar_subchain``) moves its tool point round a circle of radius
    rho whose centre lies at distance r from the chain's base, in the direction ``centre_angle``; the rest
    of the robot is held at home. The path starts at the circle's point farthest from the base, at rest; the
    phase rate rises to omega0 over ``ramp_time`` (``ramped_phase``), after which the path repeats every
    2 pi / |omega0|. Subclasses turn the path into joints.

    Attributes:
        centre_distance: r, m (Duarte's default case r = 1 m of a 3 m arm).
        radius: rho, m; must be below r, so the circle does not go round the base.
        angular_rate: omega0, rad/s (counter-clockwise when positive; Duarte: 3 rad/s).
        centre_angle: direction of the centre seen from the base, from the plane's x axis, rad.
        ramp_time: s.
        cycles: whole cycles after the ramp; the default duration is ramp_time + cycles 2 pi / |omega0|
            plus a 0.05 s margin.
    """

    centre_distance: float = 1.0
    radius: float = 0.5
    angular_rate: float = 3.0
    centre_angle: float = 0.0
    ramp_time: float = 0.5
    cycles: int = 20
    duration: float | None = None  # None: the whole cycles plus the ramp
    task_space: TaskSpace = field(default=None, repr=False)  # type: ignore[assignment]
    rules: ClassVar[dict[str, Parameter]] = {
        "centre_distance": Parameter(POSITIVE, "m"),
        "radius": Parameter(POSITIVE, "m"),
        "angular_rate": Parameter(FINITE, "rad/s"),
        "centre_angle": Parameter(FINITE, "rad"),
        "ramp_time": Parameter(NON_NEGATIVE, "s"),
        "cycles": Parameter(Range(1, 1e6), "cycles"),
        "duration": Parameter(POSITIVE, "s", optional=True),
    }

    def __post_init__(self) -> None:
        """Checks the parameters by their rules and the circle against the chain's reach; finds the start."""
        super().__post_init__()
        subchain = self.task_space.planar_subchain
        chain = subchain.chain
        if not 0 < self.radius < self.centre_distance:
            raise ValueError(
                f"task parameter 'radius' ({self.radius} m) must be positive and below 'centre_distance' "
                f"({self.centre_distance} m): a circle round the chain's base turns joint 1 a full turn per cycle"
            )
        if self.centre_distance + self.radius >= chain.reach:
            raise ValueError(
                f"the circle reaches {self.centre_distance + self.radius} m from the base, beyond the chain's "
                f"reach of {chain.reach:.6g} m (centre_distance + radius must be below it)"
            )
        if self.angular_rate == 0 or int(self.cycles) != self.cycles or self.cycles < 1:
            raise ValueError(
                f"angular_rate must be non-zero and cycles a positive integer, got {self.angular_rate}, {self.cycles}"
            )
        self._fit = fit_distal_joints(chain, self.centre_distance - self.radius, self.centre_distance + self.radius,
                                      subchain.chain_angles(self.home), degree=self._fit_degree)  # fmt: skip
        p, p_dot, p_ddot = self.path(np.zeros(1))
        q_chain, _, _ = olm_reference(chain, self._fit, subchain.chain_angles(self.home)[0], p, p_dot, p_ddot)
        self._start = subchain.robot_configurations(q_chain[0], self.home)

    @property
    def _fit_degree(self) -> int:
        """Returns the degree of the distal joints' fit (the start configuration is the OLM's)."""
        return 3

    @property
    def start(self) -> np.ndarray:
        """Returns the robot at the path's first point, in the (fitted) maximum-manipulability configuration."""
        return self._start

    @property
    def cycle_period(self) -> float:
        """Returns the time the path takes to repeat after the ramp, 2 pi / |omega0|, s."""
        return 2 * np.pi / abs(self.angular_rate)

    @property
    def cycle_start(self) -> float:
        """Returns the first instant from which the path repeats every ``cycle_period``, s."""
        return self.ramp_time

    @property
    def default_duration(self) -> float:
        """Returns the duration if given, else the ramp plus the whole cycles plus a small margin, s."""
        if self.duration is not None:
            return self.duration
        return self.ramp_time + self.cycles * self.cycle_period + _CYCLE_MARGIN

    def manipulability(self, q: np.ndarray) -> np.ndarray:
        """Returns the chain's mu = sqrt(det(J J^T)) at robot configurations q, shape (N,), m^2."""
        return self.task_space.planar_subchain.manipulability(q)

    def path(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Returns the tool point on the circle and its first two time derivatives, each shape (N, 2)."""
        chain = self.task_space.planar_subchain.chain
        phi, rate, acceleration = ramped_phase(np.asarray(t, dtype=float), self.angular_rate, self.ramp_time)
        angle = phi + self.centre_angle
        radial, tangent = np.c_[np.cos(angle), np.sin(angle)], np.c_[-np.sin(angle), np.cos(angle)]
        centre = np.asarray(chain.base) + self.centre_distance * np.array(
            [np.cos(self.centre_angle), np.sin(self.centre_angle)]
        )
        rho = self.radius
        return (centre + rho * radial, rho * tangent * rate[:, None],
                rho * (tangent * acceleration[:, None] - radial * rate[:, None] ** 2))  # fmt: skip

    def _robot_reference(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> Reference:
        """Returns the chain's reference embedded in the robot's joints (the others held at home)."""
        subchain = self.task_space.planar_subchain
        still = np.zeros_like(self.home)
        return Reference(subchain.robot_configurations(q, self.home), subchain.robot_configurations(qd, still),
                         subchain.robot_configurations(qdd, still))  # fmt: skip


@dataclass
class ClosedLoopPseudoinverseCircle(RedundantCircle):
    """Duarte's CLP ("PMF"): q_dot = J# (p_dot + K e) integrated at the control period; it drifts per cycle.

    The reference is integrated once over the requested instants, which must be evenly spaced (the env's
    control instants): q_{k+1} = q_k + T qd_k, K = feedback_gain / T (``armbench.envs.redundancy``).

    Attributes:
        feedback_gain: K T, dimensionless in (0, 2); the default 1 removes the whole task-space error of the
            linearised loop every period (K = 1000 1/s at T = 1 ms). Duarte gives no gain.
    """

    name: ClassVar[str] = "clp_circle"
    description: ClassVar[str] = "Duarte's redundant-arm circle by closed-loop pseudoinverse (drifts per cycle)"
    feedback_gain: float = 1.0
    rules: ClassVar[dict[str, Parameter]] = {"feedback_gain": Parameter(Range(0, 2, low_open=True, high_open=True))}

    def reference(self, t: np.ndarray) -> Reference:
        """Returns the CLP reference at the evenly spaced times t (from t[0], the path's start)."""
        t = np.asarray(t, dtype=float)
        steps = np.diff(t)
        if len(t) > 1 and (steps.min() <= 0 or np.ptp(steps) > 1e-9 * steps.max()):
            raise ValueError("clp_circle integrates at the control period: its times must be evenly spaced, increasing")
        period = float(steps[0]) if len(t) > 1 else 1.0
        p, p_dot, _ = self.path(t)
        chain = self.task_space.planar_subchain.chain
        start = self.task_space.planar_subchain.chain_angles(self.start)
        q, qd, qdd = _remembered(
            ("clp", chain, start.tobytes(), p.tobytes(), p_dot.tobytes(), period, self.feedback_gain),
            lambda: clp_reference(chain, start, p, p_dot, period, self.feedback_gain),
        )
        return self._robot_reference(q, qd, qdd)


@dataclass
class ManipulabilityOptimalCircle(RedundantCircle):
    """Duarte's OLM ("MMA"): distal joints fitted to max-mu as polynomials of r, joints 1-2 by 2R IK; periodic.

    The maximum-manipulability distal joints are computed over the circle's radial span [r - rho, r + rho],
    on the branch of the robot's home, and fitted by least squares (``armbench.envs.redundancy``); q and its
    derivatives are then exact functions of the path.

    Attributes:
        fit_degree: degree of the polynomials in r (Duarte's 3R and 5R fits are cubics).
    """

    name: ClassVar[str] = "olm_circle"
    description: ClassVar[str] = "Duarte's redundant-arm circle by fitted max-manipulability joints (repeatable)"
    fit_degree: int = 3
    rules: ClassVar[dict[str, Parameter]] = {"fit_degree": Parameter(Range(1, 12), "polynomial degree")}

    @property
    def _fit_degree(self) -> int:
        """Returns the requested degree of the fit, which must be a whole number."""
        if not float(self.fit_degree).is_integer():
            raise ValueError(f"task parameter 'fit_degree' of 'olm_circle' must be an integer, got {self.fit_degree!r}")
        return int(self.fit_degree)

    def reference(self, t: np.ndarray) -> Reference:
        """Returns the OLM reference and its exact derivatives at times t."""
        subchain = self.task_space.planar_subchain
        q1_start = subchain.chain_angles(self.start)[0]
        q, qd, qdd = olm_reference(subchain.chain, self._fit, q1_start, *self.path(t))
        return self._robot_reference(q, qd, qdd)


# The CLP references already integrated in this process: a benchmark runs the same one for every controller
# and scenario.
_REMEMBERED: OrderedDict[tuple, tuple[np.ndarray, ...]] = OrderedDict()


def _remembered(key: tuple, compute) -> tuple[np.ndarray, ...]:
    """Returns compute(), memoised on key (the newest few kept), as fresh copies."""
    if key not in _REMEMBERED:
        _REMEMBERED[key] = tuple(np.asarray(a) for a in compute())
        if len(_REMEMBERED) > _SOLVED_PATHS_KEPT:
            _REMEMBERED.popitem(last=False)
    _REMEMBERED.move_to_end(key)
    return tuple(a.copy() for a in _REMEMBERED[key])


def task_is_supported(cls: type[Task], task_space: TaskSpace | None) -> bool:
    """Returns True when a robot with this task space can run tasks of class cls.

    Cartesian paths need a task space; the redundancy-resolution tasks need its planar chain.
    """
    if issubclass(cls, RedundantCircle):
        return task_space is not None and task_space.planar_subchain is not None
    return task_space is not None or not issubclass(cls, CartesianPath)


TASKS: dict[str, type[Task]] = {
    cls.name: cls
    for cls in (SetPointStep, QuinticPointToPoint, JointSinusoid, CartesianSetPoint, CartesianCircle, CartesianLine,
                ClosedLoopPseudoinverseCircle, ManipulabilityOptimalCircle)
}


def task_parameters(cls: type[Task]) -> list[str]:
    """Returns the names of the parameters a user may set for a task class."""
    return [f.name for f in dataclasses.fields(cls) if f.name not in ("home", "task_space")]


def make_task(
    name: str,
    home: np.ndarray,
    task_space: TaskSpace | None,
    defaults: Mapping[str, Any] | None = None,
    params: Mapping[str, Any] | None = None,
) -> Task:
    """Returns the task ``name`` for a robot, its parameters taken from defaults then params.

    Args:
        name: a key of ``TASKS``.
        home: start configuration, shape (n,).
        task_space: the robot's task space, needed by Cartesian tasks (None if the robot has none).
        defaults: the robot's default parameters for this task.
        params: the user's overrides.

    Raises:
        ValueError: for an unknown task or parameter (the message lists the valid ones), a parameter of the
            wrong type or out of its range (the message names it and its valid values), a Cartesian task
            on a robot without a task space, or a redundancy-resolution task on one without a planar chain.
    """
    if not isinstance(name, str) or name not in TASKS:
        raise ValueError(f"unknown task {name!r}; valid tasks: {', '.join(sorted(TASKS))}")
    cls = TASKS[name]
    merged = {**checks.table(defaults or {}, "task defaults"), **checks.table(params or {}, "task parameters")}
    valid = task_parameters(cls)
    unknown = sorted(set(merged) - set(valid))
    if unknown:
        raise ValueError(f"unknown parameter(s) {unknown} for task {name!r}; valid parameters: {valid}")
    home = np.asarray(home, dtype=float).copy()
    if issubclass(cls, RedundantCircle):
        if not task_is_supported(cls, task_space):
            raise ValueError(f"task {name!r} needs a planar revolute chain (TaskSpace.planar_subchain), which "
                             "this robot does not have")  # fmt: skip
        return cls(home=home, task_space=task_space, **merged)
    if issubclass(cls, CartesianPath):
        if task_space is None:
            raise ValueError(f"task {name!r} needs a Cartesian task space, which this robot does not have")
        return cls(home=home, task_space=task_space, **merged)
    return cls(home=home, **merged)
