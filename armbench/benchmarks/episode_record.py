"""EpisodeRecord: everything the metrics of one episode are computed from, whether it ran now or was logged.

``from_history`` builds it from a live episode (``ClosedLoop``'s history and the env), ``from_log`` from an
MCAP log and its attached plant; both go through the same ``EpisodeRecord`` constructor and the same tool
kinematics, so ``armbench run``, the suites and ``armbench replay`` report one set of metrics.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, NamedTuple

import mujoco
import numpy as np

from armbench.benchmarks.drift import drift_metrics
from armbench.benchmarks.loop import History
from armbench.dynamics import parameter_scale, robot_model_for
from armbench.dynamics.closure import ClosureSolver, actuated_dofs
from armbench.envs.arm_env import ArmEnv
from armbench.envs.robots import ROBOTS
from armbench.envs.tasks import TASKS, CartesianPath, RedundantCircle, make_task


class Cycle(NamedTuple):
    """The repetition of a cyclic task (Duarte's redundancy-resolution circles).

    Attributes:
        period: the path's period, s.
        start: the instant from which it repeats, s.
        manipulability: configurations, shape (N, n) -> Yoshikawa's mu, shape (N,), m^2.
    """

    period: float
    start: float
    manipulability: Callable[[np.ndarray], np.ndarray]


@dataclass(frozen=True)
class EpisodeRecord:
    """One episode's samples and the facts about the robot and the task the metrics need.

    Attributes:
        t: control instants, shape (N,), s.
        q, qd, q_ref, qd_ref: true joint state and reference, shape (N, n), joint units.
        tau: applied torque, shape (N, n), N m (N).
        act_time: wall time of each ``act``, shape (N,), s (NaN where unknown).
        loop_closure_error: shape (N,), m (NaN for serial robots).
        joint_units: ``"rad"`` or ``"m"`` per joint.
        torque_limit: shape (n,), N m (N).
        speed_limit: shape (n,), rad/s (m/s), or None.
        control_period: s.
        task: the task's name.
        tool_position, tool_position_ref: the tool site's position along the episode and along the reference,
            shape (N, 3), m.
        tool_rotation, tool_rotation_ref: the tool site's rotation, shape (N, 3, 3), or None when the task does
            not prescribe the tool's orientation.
        signals: the controller's logged signals, key -> shape (N, ...).
        true_parameters: the plant's parameter vector in the controller model's layout, or None when the
            plant has parts the model has not (a payload) or the law estimates no parameters.
        parameter_scale: the natural size of each parameter (for relative errors), same shape, or None.
        cycle: the task's repetition, for the drift metrics of cyclic tasks, or None.
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    q_ref: np.ndarray
    qd_ref: np.ndarray
    tau: np.ndarray
    act_time: np.ndarray
    loop_closure_error: np.ndarray
    joint_units: tuple[str, ...]
    torque_limit: np.ndarray
    speed_limit: np.ndarray | None
    control_period: float
    task: str
    tool_position: np.ndarray
    tool_position_ref: np.ndarray
    tool_rotation: np.ndarray | None = None
    tool_rotation_ref: np.ndarray | None = None
    signals: dict[str, np.ndarray] = field(default_factory=dict)
    true_parameters: np.ndarray | None = None
    parameter_scale: np.ndarray | None = None
    cycle: Cycle | None = None

    @cached_property
    def drift(self) -> dict[str, float]:
        """Returns the repeatability metrics of a cyclic task (``armbench.benchmarks.drift``), else {}."""
        if self.cycle is None:
            return {}
        return drift_metrics(self.t, self.q, self.qd, self.q_ref, self.qd_ref, *self.cycle)

    @property
    def revolute(self) -> np.ndarray:
        """Returns the mask of revolute joints, shape (n,)."""
        return np.array([unit == "rad" for unit in self.joint_units])

    @property
    def is_set_point(self) -> bool:
        """Returns True for tasks whose reference ends at a constant goal (step, quintic, pose_step)."""
        return bool(getattr(TASKS.get(self.task), "set_point", False))

    @property
    def is_cartesian(self) -> bool:
        """Returns True for the task-space tasks (circle, line, pose_step)."""
        cls = TASKS.get(self.task)
        return cls is not None and issubclass(cls, CartesianPath)


def from_history(history: History, env: ArmEnv, model: Any = None) -> EpisodeRecord:
    """Returns the record of a live episode.

    Args:
        history: the episode's history (``ClosedLoop.run``).
        env: the env it ran on (its plant gives the tool kinematics and the limits).
        model: the controller's dynamics model, for the parameter error of laws that estimate parameters.
    """
    plant = env.model
    qpos_ref = reference_configurations(plant, env.joint_names, env.qpos_index, history.qpos[:1], history.q_ref)
    return _record(
        history, plant, env.robot.end_effector_site, env.joint_units, env.joint_speed_limit, env.control_period,
        env.task.name, _tracks_orientation(env.robot.name), qpos_ref, model, _cycle(env.task),
    )  # fmt: skip


def from_arrays(
    history: History,
    plant: mujoco.MjModel,
    joints: tuple[str, ...],
    joint_units: tuple[str, ...],
    control_period: float,
    task: str,
    robot: str | None,
    model: Any = None,
    task_params: dict[str, Any] | None = None,
) -> EpisodeRecord:
    """Returns the record of a logged episode, rebuilt from its arrays and its attached plant.

    Args:
        history: the logged samples (q, qd, reference, tau, qpos, act_time, loop gap, signals).
        plant: the plant the log was recorded with.
        joints: the controlled joints, from the log's metadata.
        joint_units: their units, ``"rad"`` or ``"m"``.
        control_period: s.
        task: the task's name.
        robot: the robot's name; a robot armbench knows supplies its speed limits and tool site.
        model: the controller's dynamics model, if the log has it.
        task_params: the task's parameters as the run was given them (for the repetition of a cyclic task).
    """
    spec = ROBOTS.get(robot) if robot else None
    site = spec.end_effector_site if spec is not None else "end_effector"
    speed_limit = None if spec is None or spec.joint_speed_limits is None else np.asarray(spec.joint_speed_limits)
    joint_ids = [plant.joint(name).id for name in joints]
    qpos_index = plant.jnt_qposadr[joint_ids]
    qpos_ref = reference_configurations(plant, joints, qpos_index, history.qpos[:1], history.q_ref)
    cycle = None
    if spec is not None and isinstance(TASKS.get(task), type) and issubclass(TASKS[task], RedundantCircle):
        home = plant.key(spec.home_key).qpos[qpos_index]
        cycle = _cycle(make_task(task, home, spec.task_space, spec.task_defaults.get(task), task_params))
    return _record(history, plant, site, tuple(joint_units), speed_limit, control_period, task,
                   spec is not None and _tracks_orientation(robot), qpos_ref, model, cycle)  # fmt: skip


def _record(
    history: History, plant: mujoco.MjModel, site: str, joint_units: tuple[str, ...],
    speed_limit: np.ndarray | None, control_period: float, task: str, orientation: bool,
    qpos_ref: np.ndarray, model: Any, cycle: Cycle | None,
) -> EpisodeRecord:  # fmt: skip
    """Returns the record: the samples plus the tool poses along the episode and along the reference."""
    site_id = mujoco.mj_name2id(plant, mujoco.mjtObj.mjOBJ_SITE, site)
    if site_id < 0:
        raise ValueError(f"the plant has no tool site {site!r}")
    position, rotation = tool_poses(plant, history.qpos, site_id)
    position_ref, rotation_ref = tool_poses(plant, qpos_ref, site_id)
    true_parameters, scale = _parameters(plant, model, history)
    return EpisodeRecord(
        t=history.t, q=history.q, qd=history.qd, q_ref=history.q_ref, qd_ref=history.qd_ref, tau=history.tau,
        act_time=history.act_time, loop_closure_error=history.loop_closure_error, joint_units=joint_units,
        torque_limit=np.abs(plant.actuator_ctrlrange).max(axis=1), speed_limit=speed_limit,
        control_period=control_period, task=task, tool_position=position, tool_position_ref=position_ref,
        tool_rotation=rotation if orientation else None, tool_rotation_ref=rotation_ref if orientation else None,
        signals=history.signals, true_parameters=true_parameters, parameter_scale=scale, cycle=cycle,
    )  # fmt: skip


def _cycle(task: Any) -> Cycle | None:
    """Returns a cyclic task's repetition (None for the others)."""
    if not isinstance(task, RedundantCircle):
        return None
    return Cycle(task.cycle_period, task.cycle_start, task.manipulability)


def _tracks_orientation(robot: str) -> bool:
    """Returns True when the robot's path tasks prescribe the tool's orientation (see ``TaskSpace``)."""
    spec = ROBOTS.get(robot)
    return spec is not None and spec.task_space is not None and spec.task_space.tracks_orientation


def tool_poses(model: mujoco.MjModel, qpos: np.ndarray, site_id: int) -> tuple[np.ndarray, np.ndarray]:
    """Returns a site's world position (N, 3), m, and rotation (N, 3, 3) at each full configuration (N, nq)."""
    data = mujoco.MjData(model)
    position, rotation = np.zeros((len(qpos), 3)), np.zeros((len(qpos), 3, 3))
    for k, configuration in enumerate(qpos):
        data.qpos[:] = configuration
        mujoco.mj_kinematics(model, data)
        position[k] = data.site_xpos[site_id]
        rotation[k] = data.site_xmat[site_id].reshape(3, 3)
    return position, rotation


def reference_configurations(
    model: mujoco.MjModel, joints: tuple[str, ...], qpos_index: np.ndarray, start: np.ndarray, q_ref: np.ndarray
) -> np.ndarray:
    """Returns the plant's full configuration at each reference sample, shape (N, nq).

    For a serial robot that is q_ref in the joints' qpos slots; a closed chain's passive joints come from the
    closure solve, walked along the reference from the episode's first configuration (its working mode).

    Args:
        model: the plant.
        joints: the controlled joints, in the order of q_ref's columns.
        qpos_index: their qpos addresses.
        start: the episode's first full configuration, shape (1, nq) (or (0, nq) for an empty episode).
        q_ref: the reference, shape (N, n).
    """
    base = start[0] if len(start) else model.qpos0
    qpos = np.tile(base, (len(q_ref), 1))
    if model.neq == 0 or not len(q_ref):
        qpos[:, qpos_index] = q_ref
        return qpos
    solver = ClosureSolver(model, actuated_dofs(model, joints), base)
    for k, q in enumerate(q_ref):
        qpos[k] = solver.solve(q)[0]
    return qpos


def _parameters(plant: mujoco.MjModel, model: Any, history: History) -> tuple[np.ndarray | None, np.ndarray | None]:
    """Returns the plant's parameters in the controller model's layout and their natural sizes, or (None, None).

    They exist when the law logs ``theta_hat`` and the plant's parameter vector has the model's layout (same
    names: a payload adds a body the model does not have).
    """
    if model is None or "theta_hat" not in history.signals or not hasattr(model, "parameter_names"):
        return None, None
    joints = getattr(model, "joints", None)
    try:
        truth = robot_model_for(plant, joints)
    except ValueError:
        return None, None
    if truth.parameter_names() != model.parameter_names():
        return None, None
    theta = truth.parameters()
    return theta, parameter_scale(truth.parameter_names(), theta)
