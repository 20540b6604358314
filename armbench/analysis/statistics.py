"""Torque statistics (Galhano 1992): draw states, split the inverse-dynamics torque, condense each part by IP95.

Galhano's statistical model of a manipulator ignores time: positions, velocities and accelerations are
independent random variables drawn from chosen distributions, in joint space or in task space (then mapped
through the inverse kinematics), and pushed through the inverse dynamics. Each joint's torque is split into

    inertial M(q) qdd,  Coriolis/centripetal C(q, qd) qd,  gravity g(q),  friction f(qd)

through the robot's dynamics model (the friction part is not in the thesis: armbench's models carry the
plant's joint friction, f = D qd + F tanh(qd / w)), and each part, and their sum, is condensed by its 95 %
inter-percentile range IP95 = P97.5 - P2.5 (3.92 sigma for a Gaussian; percentiles by linear interpolation).

Distributions. ``StateRanges`` holds, per coordinate, the centre c and half-width h of the positions and the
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

from armbench.dynamics import DynamicsModel, GalhanoPuma560, RobotModel, robot_model_for, simplified_model_for
from armbench.envs.plant import build_plant_spec
from armbench.envs.robot_spec import RobotSpec
from armbench.envs.robots import get_robot
from armbench.envs.scenarios import get_scenario
from armbench.envs.task_space import TaskSpace

PARTS = ("inertial", "coriolis", "gravity", "friction")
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
# Give up when fewer than this share of the draws is usable (e.g. joint-space draws of a closed chain).
MIN_ACCEPTANCE = 0.01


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


# -- the torque split -------------------------------------------------------------------------------


def torque_parts_plain(
    model: DynamicsModel, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray
) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """Returns the four parts, each (N, n), and the valid mask (N,), sample by sample through the protocol.

    inertial = M(q) qdd, coriolis = bias(q, qd) - g(q), gravity = g(q), friction = f(q, qd). A sample where
    the model raises ValueError (a closed chain whose loops do not close there) is NaN and not valid.
    """
    parts = {part: np.full(q.shape, np.nan) for part in PARTS}
    valid = np.zeros(len(q), dtype=bool)
    for k in range(len(q)):
        try:
            gravity = model.gravity(q[k])
            values = (model.mass_matrix(q[k]) @ qdd[k], model.bias(q[k], qd[k]) - gravity, gravity,
                      model.friction(q[k], qd[k]))  # fmt: skip
        except ValueError:
            continue
        for part, value in zip(PARTS, values, strict=True):
            parts[part][k] = value
        valid[k] = True
    return parts, valid


def _serial_parts(model: RobotModel, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> dict[str, np.ndarray]:
    """Returns the four parts of a serial MuJoCo model: per sample one position stage, mj_mulM and two mj_rne.

    The same quantities as ``torque_parts_plain`` on a RobotModel, without its per-call overhead: M qdd by
    mj_mulM (armature included), g by RNE at zero velocity, C qd by RNE at qd minus g.
    """
    mj, data = model.model, mujoco.MjData(model.model)
    ids = [mj.joint(name).id for name in model.joints]
    qpos_index, dof_index = mj.jnt_qposadr[ids], mj.jnt_dofadr[ids]
    inertial, gravity, coriolis = np.empty(q.shape), np.empty(q.shape), np.empty(q.shape)
    acceleration, result, rne = np.zeros(mj.nv), np.zeros(mj.nv), np.zeros(mj.nv)
    for k in range(len(q)):
        data.qpos[qpos_index] = q[k]
        mujoco.mj_kinematics(mj, data)
        mujoco.mj_comPos(mj, data)
        mujoco.mj_crb(mj, data)
        acceleration[dof_index] = qdd[k]
        mujoco.mj_mulM(mj, data, result, acceleration)
        inertial[k] = result[dof_index]
        data.qvel[:] = 0.0
        mujoco.mj_comVel(mj, data)
        mujoco.mj_rne(mj, data, 0, rne)
        gravity[k] = rne[dof_index]
        data.qvel[dof_index] = qd[k]
        mujoco.mj_comVel(mj, data)
        mujoco.mj_rne(mj, data, 0, rne)
        coriolis[k] = rne[dof_index] - gravity[k]
    friction = model.joint_friction_model.torque(qd)
    return {"inertial": inertial, "coriolis": coriolis, "gravity": gravity, "friction": friction}


def _batched_parts(model: GalhanoPuma560, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> dict[str, np.ndarray]:
    """Returns the four parts of a model whose methods take batches (a vectorised closed form)."""
    return {"inertial": np.einsum("kij,kj->ki", model.mass_matrix(q), qdd), "coriolis": model.coriolis(q, qd, qd),
            "gravity": model.gravity(q), "friction": model.friction(q, qd)}  # fmt: skip


def torque_parts(
    model: DynamicsModel, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray
) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """Returns the four torque parts, each (N, n), and the valid mask, by the fastest path the model allows.

    A vectorised closed form (``GalhanoPuma560``) in one call, a serial MuJoCo ``RobotModel`` by a lean
    loop, anything else (closed chains) by ``torque_parts_plain``; every path gives the same numbers.

    Args:
        model: the dynamics model.
        q: joint positions, shape (N, n).
        qd: joint velocities, shape (N, n).
        qdd: joint accelerations, shape (N, n).
    """
    q, qd, qdd = (np.atleast_2d(np.asarray(a, dtype=float)) for a in (q, qd, qdd))
    if isinstance(model, GalhanoPuma560):
        return _batched_parts(model, q, qd, qdd), np.ones(len(q), dtype=bool)
    if type(model) is RobotModel:
        return _serial_parts(model, q, qd, qdd), np.ones(len(q), dtype=bool)
    return torque_parts_plain(model, q, qd, qdd)


def percentiles(values: np.ndarray) -> dict[str, np.ndarray]:
    """Returns P2.5, P97.5 and IP95 = P97.5 - P2.5 of each column of values (N, n), each shape (n,)."""
    low, high = np.percentile(values, [2.5, 97.5], axis=0)
    return {"p2_5": low, "p97_5": high, "ip95": high - low}


def histogram(values: np.ndarray, bins: int) -> dict[str, Any]:
    """Returns a histogram of each column of values (N, n) over its [P0.5, P99.5] range, tails counted apart."""
    edges, counts, below, above = [], [], [], []
    for column in values.T:
        low, high = np.percentile(column, [0.5, 99.5])
        if not high > low:  # a constant part (e.g. no friction): one bin around it
            low, high = low - 0.5, high + 0.5
        count, edge = np.histogram(column, bins=bins, range=(low, high))
        edges.append(edge.tolist())
        counts.append(count.tolist())
        below.append(int(np.count_nonzero(column < low)))
        above.append(int(np.count_nonzero(column > high)))
    return {"edges": edges, "counts": counts, "below": below, "above": above}


# -- the study --------------------------------------------------------------------------------------


@dataclass
class TorqueStatistics:
    """The torque statistics of a robot: per part (and their sum, ``total``) percentiles and histograms.

    Attributes:
        robot, model, space, distribution, samples, seed: what was computed (model: "exact" or a simplified
            model's name).
        joints: the joints, in order; torque_units: "N m" or "N" per joint.
        ranges: where the states were drawn.
        rejected: draws that were redrawn (unreachable, or loops that do not close).
        parts: {part: {"p2_5", "p97_5", "ip95": arrays (n,)}} for PARTS and "total".
        rates: the same for the joint velocities "qd" and accelerations "qdd".
        histograms: {part: ``histogram`` output}.
    """

    robot: str
    model: str
    space: str
    distribution: str
    samples: int
    seed: int
    joints: tuple[str, ...]
    torque_units: tuple[str, ...]
    ranges: StateRanges
    rejected: int
    parts: dict[str, dict[str, np.ndarray]]
    rates: dict[str, dict[str, np.ndarray]]
    histograms: dict[str, dict[str, Any]]

    def to_dict(self) -> dict[str, Any]:
        """Returns the statistics as JSON-compatible data (finite numbers only)."""
        listed = lambda table: {key: {k: v.tolist() for k, v in value.items()} for key, value in table.items()}  # noqa: E731
        return {"robot": self.robot, "model": self.model, "space": self.space, "distribution": self.distribution,
                "samples": self.samples, "seed": self.seed, "rejected": self.rejected, "joints": list(self.joints),
                "torque_units": list(self.torque_units), "ranges": self.ranges.to_dict(),
                "parts": listed(self.parts), "rates": listed(self.rates), "histograms": self.histograms}  # fmt: skip


def _draw_joint_states(
    robot: RobotSpec, model: DynamicsModel, ranges: StateRanges, distribution: str, count: int,
    rng: np.random.Generator, home: np.ndarray, revolute: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, dict[str, np.ndarray], int]:
    """Returns ``count`` usable (q, qd, qdd), their torque parts and the number of draws redrawn."""
    kept: list[tuple] = []
    have, drawn = 0, 0
    while have < count:
        batch = count - have
        x, xd, xdd = draw_states(ranges, distribution, batch, rng)
        if ranges.space == "task":
            q, qd, qdd, ok = joint_states_from_task(robot.task_space, x, xd, xdd, home, revolute)
            q, qd, qdd = q[ok], qd[ok], qdd[ok]
        else:
            q, qd, qdd = x, xd, xdd
        parts, valid = torque_parts(model, q, qd, qdd)
        kept.append((q[valid], qd[valid], qdd[valid], {p: v[valid] for p, v in parts.items()}))
        have, drawn = have + int(np.count_nonzero(valid)), drawn + batch
        if have < MIN_ACCEPTANCE * drawn:
            raise ValueError(f"{robot.name}: only {have} of {drawn} {ranges.space}-space draws are usable "
                             "(unreachable, or loops that do not close); narrow the ranges or use the other space")
    stack = lambda index: np.concatenate([entry[index] for entry in kept])  # noqa: E731
    parts = {p: np.concatenate([entry[3][p] for entry in kept]) for p in PARTS}
    return stack(0), stack(1), stack(2), parts, drawn - count


def torque_statistics(
    robot: str,
    samples: int = 100_000,
    space: str | None = None,
    distribution: str = "uniform",
    seed: int = 0,
    speed: Any = None,
    acceleration: Any = None,
    model: str = "exact",
    bins: int = 40,
) -> TorqueStatistics:
    """Returns the torque statistics of a registered robot (module docstring).

    Args:
        robot: robot name (``armbench list``).
        samples: number of usable draws N.
        space: "joint" or "task"; None: "task" for a closed chain, else "joint".
        distribution: "uniform" or "normal".
        seed: seeds the draws.
        speed: velocity half-width(s), one value or one per coordinate, in the space's units (rad/s, m/s);
            None: the default of ``joint_ranges`` / ``task_ranges``.
        acceleration: acceleration half-width(s), likewise (rad/s^2, m/s^2); None: speed / ACCELERATION_TIME.
        model: "exact" (the robot's dynamics model, friction included) or a simplified model's name
            (``armbench.dynamics.SIMPLIFIED_MODELS``).
        bins: histogram bins per joint and part.

    Raises:
        ValueError: for an unknown robot, space, distribution or model, a robot without task space, the joint
            space of a closed chain (draws of its actuated joints mostly do not assemble), too few usable draws,
            or samples < 1.
    """
    if space not in (*SPACES, None):
        raise ValueError(f"unknown space {space!r}; valid: {', '.join(SPACES)}")
    if not (isinstance(samples, int) and samples >= 1):
        raise ValueError(f"samples must be a positive integer, got {samples!r}")
    spec = get_robot(robot)
    mj_model = build_plant_spec(spec, get_scenario("nominal")).compile()
    space = space or ("task" if mj_model.neq else "joint")
    if space == "joint" and mj_model.neq:
        raise ValueError(f"{robot} is a closed chain: joint-space draws of its actuated joints mostly do not assemble "
                         "(10 % on the 3-RRR, 0.2 s per failed closure); use the task space")  # fmt: skip
    dynamics = robot_model_for(mj_model, spec.joints) if model == "exact" else \
        simplified_model_for(model, spec.name, mj_model, spec.joints)  # fmt: skip
    ids = [mj_model.joint(name).id for name in spec.joints]
    home = mj_model.key(spec.home_key).qpos[mj_model.jnt_qposadr[ids]].copy()
    revolute = mj_model.jnt_type[ids] == mujoco.mjtJoint.mjJNT_HINGE
    if space == "joint":
        ranges = joint_ranges(spec, mj_model, speed, acceleration)
    else:
        ranges = task_ranges(spec, home, speed, acceleration)
    rng = np.random.default_rng(seed)
    _, qd, qdd, parts, rejected = _draw_joint_states(spec, dynamics, ranges, distribution, samples, rng, home,
                                                     revolute)  # fmt: skip
    parts["total"] = sum(parts[p] for p in PARTS)
    units = tuple("N m" if is_hinge else "N" for is_hinge in revolute)
    return TorqueStatistics(
        robot=spec.name, model=model, space=space, distribution=distribution, samples=samples, seed=seed,
        joints=spec.joints, torque_units=units, ranges=ranges, rejected=rejected,
        parts={part: percentiles(values) for part, values in parts.items()},
        rates={"qd": percentiles(qd), "qdd": percentiles(qdd)},
        histograms={part: histogram(values, bins) for part, values in parts.items()},
    )  # fmt: skip


def format_statistics(stats: TorqueStatistics) -> str:
    """Returns a text table: per joint, each part's P2.5, P97.5 and IP95."""
    lines = [f"{stats.robot} ({stats.model} model): {stats.samples} {stats.space}-space draws, {stats.distribution}, "
             f"seed {stats.seed}" + (f", {stats.rejected} redrawn" if stats.rejected else "")]  # fmt: skip
    header = "".join(f"{part:>30}" for part in stats.parts)
    lines.append(f"{'joint':<16}{'':>5}{header}")
    lines.append(f"{'':<21}" + "".join(f"{'P2.5':>10}{'P97.5':>10}{'IP95':>10}" for _ in stats.parts))
    for j, joint in enumerate(stats.joints):
        cells = "".join(f"{s['p2_5'][j]:>10.3g}{s['p97_5'][j]:>10.3g}{s['ip95'][j]:>10.3g}"
                        for s in stats.parts.values())  # fmt: skip
        lines.append(f"{joint:<16}{stats.torque_units[j]:>5}{cells}")
    return "\n".join(lines)
