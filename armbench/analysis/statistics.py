"""Torque statistics (Galhano 1992): draw states, split the inverse-dynamics torque, condense each part by IP95.

Galhano's statistical model of a manipulator ignores time: positions, velocities and accelerations are
independent random variables drawn from chosen distributions, in joint space or in task space (then mapped
through the inverse kinematics), and pushed through the inverse dynamics. Each joint's torque is split into

    inertial M(q) qdd,  Coriolis/centripetal C(q, qd) qd,  gravity g(q),  friction f(qd)

through the robot's dynamics model (the friction part is not in the thesis: armbench's models carry the
plant's joint friction, f = D qd + F tanh(qd / w)), and each part, and their sum, is condensed by its 95 %
inter-percentile range IP95 = P97.5 - P2.5 (3.92 sigma for a Gaussian; percentiles by linear interpolation).

The states are drawn as ``armbench.analysis.sampling`` documents (ranges from the joint limits and speed
limits, or task-space draws through the inverse kinematics; uniform or normal).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from armbench import checks
from armbench.analysis.sampling import (
    SPACES,
    StateRanges,
    draw_states,
    joint_ranges,
    joint_states_from_task,
    task_ranges,
)
from armbench.dynamics import DynamicsModel, GalhanoPuma560, RobotModel, robot_model_for, simplified_model_for
from armbench.envs.plant import build_plant_spec
from armbench.envs.robot_spec import RobotSpec
from armbench.envs.robots import get_robot
from armbench.envs.scenarios import get_scenario

PARTS = ("inertial", "coriolis", "gravity", "friction")
# Give up when fewer than this share of the draws is usable (e.g. joint-space draws of a closed chain).
MIN_ACCEPTANCE = 0.01
# The most draws of one study: every draw's states and torque parts are kept until the percentiles, about 1 kB
# per draw on the 7-joint Roboturb (1.0 GB and 25 s for 10^6 draws, measured), so this bounds it near 2 GB.
MAX_SAMPLES = 2_000_000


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
            or samples outside [1, MAX_SAMPLES].
    """
    if space not in (*SPACES, None):
        raise ValueError(f"unknown space {space!r}; valid: {', '.join(SPACES)}")
    if not (isinstance(samples, int) and 1 <= samples <= MAX_SAMPLES):
        raise ValueError(f"samples must be an integer in [1, {MAX_SAMPLES:,}] (about 1 kB of memory each), got "
                         f"{samples!r}")
    seed = checks.seed(seed)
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
