"""ArmEnv: one Gymnasium MuJoCo environment for every armbench robot."""

from __future__ import annotations

import copy
import math
import operator
from collections import deque
from collections.abc import Mapping
from typing import Any

import mujoco
import numpy as np
from gymnasium import spaces
from gymnasium.envs.mujoco import MujocoEnv

from armbench.dynamics import DynamicsModel, LoopClosures, close_loops, robot_model_for
from armbench.envs.arguments import MAX_FRAME_SKIP, check_arguments, check_reference, episode_steps
from armbench.envs.plant import build_plant_spec
from armbench.envs.robot_spec import RobotSpec
from armbench.envs.robots import get_robot
from armbench.envs.scenarios import PRISMATIC_NOISE_RATIO, STANDARD_GRAVITY, Scenario, get_scenario
from armbench.envs.tasks import Reference, Task, make_task

# MuJoCo's own divergence checks (|value| > 1e10 or NaN). They are consecutive codes of mjtWarning, so a slice
# of data.warning.number is a view of them. Automatic reset is disabled in the plant (armbench.envs.plant), so a
# diverged state also stays visible as non-finite numbers.
_DIVERGENCE_CODES = [int(mujoco.mjtWarning.mjWARN_BADQPOS), int(mujoco.mjtWarning.mjWARN_BADQVEL),
                     int(mujoco.mjtWarning.mjWARN_BADQACC)]  # fmt: skip
_DIVERGENCE_WARNINGS = slice(min(_DIVERGENCE_CODES), max(_DIVERGENCE_CODES) + 1)


def frame_skip_for(control_period: float, timestep: float) -> int:
    """Returns the number of physics steps per control period.

    Raises:
        ValueError: when the control period is shorter than the timestep, not an integer multiple of it, or
            more than ``MAX_FRAME_SKIP`` of them (the message quotes both).
    """
    ratio = control_period / timestep
    if not math.isfinite(ratio) or ratio > MAX_FRAME_SKIP + 0.5:
        raise ValueError(f"control_period ({control_period} s) is {ratio:.3g} physics timesteps ({timestep} s), more "
                         f"than {MAX_FRAME_SKIP:,}; use a longer timestep or a shorter control period")  # fmt: skip
    frame_skip = int(round(ratio))
    if frame_skip < 1 or abs(ratio - frame_skip) > 1e-9 * max(1.0, ratio):
        raise ValueError(
            f"control_period ({control_period} s) must be a positive integer multiple of the physics "
            f"timestep ({timestep} s)"
        )
    return frame_skip


class ArmEnv(MujocoEnv):
    """A torque-controlled arm following a reference trajectory.

    ## Description
    The plant is a validated MJCF model of one of armbench's robots (``armbench list`` shows them), driven
    by torque (or force) motors in physical units. Each episode follows the reference of a *task* (set-point
    step, quintic point-to-point, joint sinusoid, task-space set point, circle or line; on robots with a planar
    revolute chain also Duarte's redundancy-resolution circles) on a plant condition given by a *scenario*
    (nominal, payload, sensor noise, delay, ...; see Plant Conditions). The env is the plant only: the
    controller is yours, or one of ``armbench.controllers``.

    ## Action Space
    ``Box(low=-tau_max, high=tau_max, shape=(n,), float64)``: the generalized force on each controlled joint,
    N m (N for a prismatic joint), in the order of ``RobotSpec.joints``; the bounds are the actuators' real
    limits (``ctrlrange``). Out-of-range values are clipped and counted (``info["clipped"]``); a non-finite
    value raises ``ValueError``. The action is held constant over the control period (zero-order hold).
    The torque the actuators are commanded (``data.ctrl``, the ``tau`` of ``armbench.benchmarks.loop``) is the
    action after the scenario's delay and torque noise, clipped; ``info["clipped"]`` counts the joints clipped.

    ## Observation Space
    ``Dict`` of float64 arrays of shape (n,), in joint units (rad, rad/s, rad/s^2; m for prismatic joints):
    ``q`` and ``qd`` (measured: the scenario may add noise and quantise q), ``q_ref``, ``qd_ref`` and
    ``qdd_ref`` (the task's reference at the current time). Passive joints of closed chains are not observed.
    Every array that ``reset`` and ``step`` return (in the observation and in ``info``) is new: a kept one keeps its
    values, consecutive observations share no memory, and writing into one changes nothing in the env.

    ## Rewards
    ``reward = -(w_tracking * |q_ref - q|^2 + w_effort * |tau / tau_max|^2)`` with the true q and the
    commanded (clipped) torque; defaults ``w_tracking = 1`` (1/rad^2) and ``w_effort = 1e-3``. Both terms are
    in ``info`` as ``reward_tracking`` and ``reward_effort``.

    ## Starting State
    The task's start configuration (the robot's ``home`` keyframe) at rest, plus a uniform perturbation of
    +-``initial_noise`` (joint units) drawn from the seeded ``np_random``.

    Robots whose source gives joint speed limits (``RobotSpec.joint_speed_limits``) count the joints above
    their limit after each step in ``info["speed_limit_exceeded"]`` (and ``..._total``); the limit is not
    enforced, as on a robot whose drives only report an overspeed.

    ## Plant Conditions
    A scenario (``armbench.envs.scenarios``; ``armbench list`` shows every kind, parameter, unit and default)
    acts here; a condition that is off costs nothing per step. Random draws come from the seeded
    ``np_random`` in a fixed order (start perturbation and disturbance direction at reset; torque noise in
    ``step``, sensor noise in the observation), so equal seeds give identical episodes.
    - ``payload``, ``friction``, ``actuator_lag``: edit the plant's MJCF (``armbench.envs.plant``).
    - ``delay(periods=k)``: the action of step i is applied at step i + k (a FIFO); during the first k periods
      the first action is applied, as if the controller had been holding the start before t = 0 (zero torque
      would drop the arm under gravity, a start transient that is not the delay's effect).
    - ``torque_noise(std=s)``: Gaussian noise of standard deviation s * tau_max per joint, drawn once per
      control period (held with the torque), added after the delay and before clipping.
    - ``actuator_lag(time_constant=T)``: MuJoCo's actuator dynamics (``filter`` under RK4), integrated in the
      physics steps: the actuator force f follows the commanded torque u by df/dt = (u - f) / T. The command
      is still what ``data.ctrl`` and the loop's ``tau`` hold; the force is ``info["actuator_force"]`` at
      the returned instant (0 at reset). The first command sets f, as the delay's first periods do.
    - ``disturbance(force=F, start=t0, duration=d)``: a force of F rated-payload weights
      (``RobotSpec.payload.mass`` x 9.80665 N) at the tool site, through ``xfrc_applied`` of the tool's body
      with the moment of its offset, on during the physics steps that begin in [t0, t0 + d) (rounded to the
      timestep). Its direction is drawn at reset, uniform over the directions the tool can move in at the
      start (the plane of motion for a planar robot); ``disturbance_force`` holds the vector, N, world frame.
    - ``sensor_noise``, ``quantization(counts=N)``: the measured q, qd get Gaussian noise, then q is rounded
      to the nearest multiple of 2 pi / N rad (a prismatic joint: 0.1 m per rad, so 2 pi 0.1 / N m); qd is not
      quantised. ``true_state`` gives the plant's q, qd.
    - ``sampling(period=T)``: the control period (unless the ``control_period`` argument is given).
    - ``model_error`` changes the controller's model only (``armbench.benchmarks.episode``).

    ## Episode End
    - Termination: the simulation diverged (non-finite state or a MuJoCo bad-qacc/qpos/qvel warning);
      ``info["diverged"]`` is True.
    - Truncation: ``duration`` seconds of simulated time have passed.

    ## Arguments
    | Parameter | Type | Default | Description |
    |---|---|---|---|
    | `robot` | str or RobotSpec | | robot name (`armbench list`) |
    | `task` | str | `"step"` | `step`, `quintic`, `sinusoid`, `pose_step`, `circle`, `line`, `clp_circle`, ... |
    | `scenario` | str or Scenario | `"nominal"` | plant condition |
    | `task_params` | dict | `None` | overrides of the task's parameters |
    | `duration` | float | `None` | episode length, s, > 0 (None: the task's default) |
    | `timestep` | float | `None` | physics timestep, s, > 0 (None: the MJCF's) |
    | `control_period` | float | `None` | s, a multiple of the timestep (None: the scenario's, else the robot's) |
    | `initial_noise` | float | `0.0` | half-width of the uniform start perturbation, joint units, >= 0 |
    | `reward_tracking_weight` | float | `1.0` | weight of the squared tracking error, >= 0 |
    | `reward_effort_weight` | float | `0.001` | weight of the squared normalised torque, >= 0 |
    | `plant_model` | MjModel | `None` | simulate this compiled model instead of building one (replay) |
    | `render_mode` | str | `None` | `"rgb_array"`, `"depth_array"` or `"human"` |
    | `width`, `height` | int | `640`, `480` | render size, pixels (1 to 8192) |
    | `max_steps` | int | `None` | most control steps per episode (None: `ARMBENCH_LIMIT_MAX_STEPS`, else 1,000,000) |

    Every argument is checked on construction (``armbench.envs.arguments``): a wrong type, a non-finite value or
    one out of range raises ``ValueError`` naming it, and so does an episode of more than ``max_steps`` steps,
    before its reference is sampled.

    ``gymnasium.make("armbench/Planar2R-v0", task="circle", control_period=0.002)``

    ## Version History
    - v0: initial release.
    """

    metadata = {"render_modes": ["human", "rgb_array", "depth_array"]}

    def __init__(
        self,
        robot: str | RobotSpec,
        task: str = "step",
        scenario: str | Scenario = "nominal",
        task_params: Mapping[str, Any] | None = None,
        duration: float | None = None,
        timestep: float | None = None,
        control_period: float | None = None,
        initial_noise: float = 0.0,
        reward_tracking_weight: float = 1.0,
        reward_effort_weight: float = 1e-3,
        plant_model: mujoco.MjModel | None = None,
        render_mode: str | None = None,
        width: int = 640,
        height: int = 480,
        max_steps: int | None = None,
    ) -> None:
        """Builds the plant, the task reference and the spaces; see the class docstring.

        Raises:
            ValueError: for an argument of the wrong type or out of range (the message names it), or an
                episode longer than ``max_steps`` control steps.
        """
        check_arguments(robot, task, scenario, task_params, duration, timestep, control_period, initial_noise,
                        (reward_tracking_weight, reward_effort_weight), plant_model, render_mode,
                        ArmEnv.metadata["render_modes"], (width, height))  # fmt: skip
        self.robot = get_robot(robot) if isinstance(robot, str) else robot
        self.scenario = get_scenario(scenario) if isinstance(scenario, str) else scenario
        self._plant_spec = build_plant_spec(self.robot, self.scenario, timestep)
        self.nominal_model = build_plant_spec(self.robot, get_scenario("nominal"), timestep).compile()
        if plant_model is not None:
            self._plant_model = plant_model
        elif self.scenario.changes_plant:
            self._plant_model = self._plant_spec.compile()
        else:  # the plant is the nominal robot: compiling it twice would only cost time
            self._plant_model = copy.deepcopy(self.nominal_model)
        periods = (control_period, self.scenario.control_period, self.robot.control_period)
        self.control_period = float(next(period for period in periods if period is not None))
        frame_skip = frame_skip_for(self.control_period, self._plant_model.opt.timestep)
        self.metadata = {**ArmEnv.metadata, "render_fps": int(round(1.0 / self.control_period))}
        super().__init__(
            str(self.robot.scene_path),
            frame_skip,
            observation_space=None,
            render_mode=render_mode,
            width=width,
            height=height,
            camera_name=self.robot.camera if render_mode != "human" else None,
        )
        self._bind_joints()
        self._bind_scenario()
        self.initial_noise = float(initial_noise)
        self._reward_weights = (float(reward_tracking_weight), float(reward_effort_weight))
        home = self._home_configuration()
        self.task: Task = make_task(
            task, home, self.robot.task_space, self.robot.task_defaults.get(task), task_params
        )
        self.duration = float(duration if duration is not None else self.task.default_duration)
        self.n_steps = episode_steps(self.duration, self.control_period, max_steps)  # before anything per step
        self.times = self.control_period * np.arange(self.n_steps + 1)
        with np.errstate(all="ignore"):  # parameters in range can still overflow (a 1e-300 s move): refused below
            self.reference: Reference = self.task.reference(self.times)
        check_reference(self.reference, self.times, task)
        # (q_ref, qd_ref, qdd_ref) of each instant side by side, shape (N + 1, 3, n): one copy per observation.
        self._reference_rows = np.stack(self.reference, axis=1)
        box = spaces.Box(-np.inf, np.inf, shape=(self.n_joints,), dtype=np.float64)
        self.observation_space = spaces.Dict({key: box for key in ("q", "qd", "q_ref", "qd_ref", "qdd_ref")})
        self._step_index = 0
        self._clipped_total = 0

    # -- construction helpers ------------------------------------------------------------------------

    def _initialize_simulation(self) -> tuple[mujoco.MjModel, mujoco.MjData]:
        """Returns the plant built in __init__ (MujocoEnv would load the bare XML file instead)."""
        model = self._plant_model
        model.vis.global_.offwidth = max(model.vis.global_.offwidth, self.width)
        model.vis.global_.offheight = max(model.vis.global_.offheight, self.height)
        return model, mujoco.MjData(model)

    def _set_action_space(self) -> spaces.Box:
        """Returns float64 bounds from the actuators' ctrlrange (the plant computes in float64)."""
        low, high = self.model.actuator_ctrlrange.copy().T
        self.action_space = spaces.Box(low=low, high=high, dtype=np.float64)
        self._action_low, self._action_high = low, high
        self._action_shape = low.shape
        return self.action_space

    def _bind_joints(self) -> None:
        """Finds the controlled joints' addresses and checks that actuator i drives joint i."""
        model = self.model
        names = self.robot.joints
        self.n_joints = len(names)
        if model.nu != self.n_joints:
            raise ValueError(f"{self.robot.name}: {model.nu} actuators for {self.n_joints} controlled joints")
        joint_ids = []
        for i, name in enumerate(names):
            joint_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
            if joint_id < 0:
                raise ValueError(f"{self.robot.name}: the model has no joint {name!r}")
            if model.actuator_trntype[i] != mujoco.mjtTrn.mjTRN_JOINT or model.actuator_trnid[i, 0] != joint_id:
                raise ValueError(f"{self.robot.name}: actuator {i} does not drive joint {name!r}")
            joint_ids.append(joint_id)
        joint_ids = np.array(joint_ids)
        # Platform integers: numpy's fancy indexing with MuJoCo's int32 addresses costs 8 times more.
        self.qpos_index = model.jnt_qposadr[joint_ids].astype(np.intp)
        self.dof_index = model.jnt_dofadr[joint_ids].astype(np.intp)
        is_slide = model.jnt_type[joint_ids] == mujoco.mjtJoint.mjJNT_SLIDE
        self.joint_units = tuple("m" if slide else "rad" for slide in is_slide)
        self._noise_scale = np.where(is_slide, PRISMATIC_NOISE_RATIO, 1.0)
        self._measures = self.scenario.changes_measurement
        self._torque_limit = np.abs(model.actuator_ctrlrange).max(axis=1)
        limits = self.robot.joint_speed_limits
        if limits is not None and len(limits) != self.n_joints:
            raise ValueError(f"{self.robot.name}: {len(limits)} joint speed limits for {self.n_joints} joints {names}")
        self.joint_speed_limit = None if limits is None else np.asarray(limits, dtype=float)
        self._speed_limits = None if limits is None else self.joint_speed_limit.tolist()
        self._platform_pose = self.robot.platform_pose
        self._site_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, self.robot.end_effector_site)
        self._closures = LoopClosures(model) if model.neq else None
        self._bind_data()

    def _bind_data(self) -> None:
        """Keeps views of the MjData arrays read or written at every step (MujocoEnv resets them in place)."""
        data = self.data
        self._qpos, self._qvel, self._ctrl = data.qpos, data.qvel, data.ctrl
        self._end_effector = data.site_xpos[self._site_id]
        self._divergence_warnings = data.warning.number[_DIVERGENCE_WARNINGS]

    def _bind_scenario(self) -> None:
        """Prepares the scenario's actuator-side effects; each is None (nothing to do per step) when off."""
        scenario, model = self.scenario, self.model
        self._delay_line = deque() if scenario.delay_periods else None
        self._torque_noise_std = scenario.torque_noise * self._torque_limit if scenario.torque_noise else None
        self._actuator_gain = None
        if scenario.actuator_lag:
            filters = (mujoco.mjtDyn.mjDYN_FILTER, mujoco.mjtDyn.mjDYN_FILTEREXACT)
            if model.na != model.nu or not np.isin(model.actuator_dyntype, filters).all():
                raise ValueError(f"scenario {scenario.name!r} needs actuator dynamics the plant model lacks")
            self._actuator_gain = model.actuator_gainprm[:, 0].copy()
        self._disturbance_window = None
        self.disturbance_force = np.zeros(3)
        if scenario.disturbance_force:
            timestep = model.opt.timestep
            start, end = scenario.disturbance_start, scenario.disturbance_start + scenario.disturbance_duration
            self._disturbance_window = (int(round(start / timestep)), int(round(end / timestep)))
            self._disturbance_magnitude = scenario.disturbance_force * self.robot.payload.mass * STANDARD_GRAVITY
            self._tool_body = int(model.site_bodyid[self._site_id])

    def _home_configuration(self) -> np.ndarray:
        """Returns the controlled joints' positions in the home keyframe, shape (n,)."""
        key = self.model.key(self.robot.home_key)
        return key.qpos[self.qpos_index].copy()

    # -- episode -----------------------------------------------------------------------------------

    def reset_model(self) -> dict[str, np.ndarray]:
        """Puts the robot at rest at the task's start (plus the seeded perturbation)."""
        qpos = self.model.key(self.robot.home_key).qpos.copy()
        start = self.task.start
        if self.initial_noise:
            start = start + self.np_random.uniform(-self.initial_noise, self.initial_noise, size=start.shape)
        if self._closures is not None and not np.array_equal(start, qpos[self.qpos_index]):
            qpos = close_loops(self.model, self.joint_names, start, qpos)  # the passive joints, home's mode
        qpos[self.qpos_index] = start
        self.set_state(qpos, np.zeros(self.model.nv))
        if self._disturbance_window is not None:
            self.disturbance_force = self._disturbance_magnitude * self._disturbance_direction()
        self._step_index = 0
        self._clipped_total = 0
        return self._get_obs()

    def _get_reset_info(self) -> dict[str, Any]:
        """Returns the info of the start state."""
        self._speed_violations_total = 0
        return self._info(clipped=0, diverged=False)

    def step(self, action: np.ndarray) -> tuple[dict[str, np.ndarray], float, bool, bool, dict[str, Any]]:
        """Applies the torque over one control period and returns (obs, reward, terminated, truncated, info).

        Raises:
            ValueError: when the action has the wrong shape or a non-finite entry.
        """
        tau = np.asarray(action, dtype=np.float64)
        if tau.shape != self._action_shape:
            raise ValueError(f"action must have shape ({self.n_joints},), got {tau.shape}")
        # A sum is non-finite when an entry is (or when the entries are huge: then the elementwise test decides).
        if not math.isfinite(sum(tau.tolist())) and not np.isfinite(tau).all():
            raise ValueError(f"action must be finite, got {tau.tolist()} (joints {list(self.robot.joints)})")
        command = tau if self._delay_line is None else self._delayed(tau)
        if self._torque_noise_std is not None:
            command = command + self._torque_noise_std * self.np_random.standard_normal(self.n_joints)
        applied = self._ctrl  # clipped in place: data.ctrl holds what the actuators apply
        self._clip_into(command, applied)
        clipped = 0 if applied.tolist() == command.tolist() else int(np.count_nonzero(applied != command))
        self._clipped_total += clipped
        if self._actuator_gain is not None and self._step_index == 0:
            self.data.act[:] = applied  # the drive was holding the first command before t = 0 (see the manual)
        if self._disturbance_window is None:
            mujoco.mj_step(self.model, self.data, self.frame_skip)
        else:
            self._simulate_disturbed()
        # mj_step leaves the poses (site_xpos, ...) at the state before its last integration; refresh them
        # so info and the task-space quantities belong to the returned state.
        mujoco.mj_kinematics(self.model, self.data)
        self._step_index += 1
        diverged = self._diverged()
        obs = self._get_obs()
        # The reward takes the true q: without sensor noise it is the observed one (no second gather).
        error = obs["q_ref"] - (self._qpos[self.qpos_index] if self._measures else obs["q"])
        tracking = float(error.dot(error))  # the method: the same BLAS product as @ with half the overhead
        normalized = applied / self._torque_limit
        effort = float(normalized.dot(normalized))
        w_tracking, w_effort = self._reward_weights
        reward = -(w_tracking * tracking + w_effort * effort)
        info = self._info(clipped, diverged)
        info["reward_tracking"] = -w_tracking * tracking
        info["reward_effort"] = -w_effort * effort
        truncated = self._step_index >= self.n_steps
        if self.render_mode == "human":
            self.render()
        return obs, reward, diverged, truncated, info

    def _delayed(self, tau: np.ndarray) -> np.ndarray:
        """Returns the command of ``delay_periods`` steps ago (the first command during the first periods)."""
        line = self._delay_line
        if self._step_index == 0:
            line.clear()
            line.extend([tau.copy()] * self.scenario.delay_periods)
        line.append(tau.copy())  # copied: the caller may reuse its array
        return line.popleft()

    def _disturbance_direction(self) -> np.ndarray:
        """Returns a seeded random unit vector, uniform over the directions the tool can move in at the start.

        That is the range of the tool's translational Jacobian (all of space for a spatial arm, the plane of
        motion for a planar one), so the whole force acts on the joints on every robot.
        """
        jacobian = np.zeros((3, self.model.nv))
        mujoco.mj_jacSite(self.model, self.data, jacobian, None, self._site_id)
        basis, singular, _ = np.linalg.svd(jacobian)
        rank = int(np.count_nonzero(singular > 1e-9 * singular[0])) if singular[0] > 0 else 3
        direction = basis[:, :rank] @ self.np_random.standard_normal(rank)
        return direction / np.linalg.norm(direction)

    def _simulate_disturbed(self) -> None:
        """Runs the control period's physics steps with the disturbance on in the steps of its window.

        ``xfrc_applied`` acts at the tool body's centre of mass; the force at the tool site adds the moment
        (p_site - p_com) x F, refreshed at every physics step the force is on (the site moves). Until the
        window ends, ``xfrc_applied`` keeps the wrench of the last physics step.
        """
        model, data = self.model, self.data
        first = self._step_index * self.frame_skip
        last = first + self.frame_skip
        on, off = self._disturbance_window
        begin, end = max(first, on), min(last, off)
        if begin >= end:
            mujoco.mj_step(model, data, nstep=self.frame_skip)
            return
        if begin > first:
            mujoco.mj_step(model, data, nstep=begin - first)
        wrench = data.xfrc_applied[self._tool_body]
        force, moment = self.disturbance_force, np.zeros(3)
        for _ in range(end - begin):
            mujoco.mj_kinematics(model, data)  # mj_step leaves the poses one step behind the state
            mujoco.mju_cross(moment, data.site_xpos[self._site_id] - data.xipos[self._tool_body], force)
            wrench[:3], wrench[3:] = force, moment
            mujoco.mj_step(model, data)
        if end == off:  # the window is over; inside it, the last step's wrench stays visible in xfrc_applied
            wrench[:] = 0.0
        if last > end:
            mujoco.mj_step(model, data, nstep=last - end)

    def _diverged(self) -> bool:
        """Returns True when the state is non-finite or MuJoCo flagged bad accelerations or state."""
        if any(self._divergence_warnings.tolist()):
            return True
        # One sum per array: a sum is non-finite exactly when an entry is (or the state is huge). Python's sum of
        # a short list costs less than numpy's reduction.
        return not (math.isfinite(sum(self._qpos.tolist())) and math.isfinite(sum(self._qvel.tolist())))

    def _get_obs(self) -> dict[str, np.ndarray]:
        """Returns the measured state and the reference at the current control instant.

        Every array is new (consecutive observations share no memory, with each other or with the env), so a
        caller may keep or modify them.
        """
        q = self._qpos[self.qpos_index]  # fancy indexing copies
        qd = self._qvel[self.dof_index]
        if self._measures:
            self.scenario.measure(q, qd, self.np_random, self._noise_scale)
        index = self._step_index if self._step_index < self.n_steps else self.n_steps  # a test costs less than min()
        reference = self._reference_rows[index].copy()
        return {"q": q, "qd": qd, "q_ref": reference[0], "qd_ref": reference[1], "qdd_ref": reference[2]}

    def _info(self, clipped: int, diverged: bool) -> dict[str, Any]:
        """Returns the per-step info shared by reset and step."""
        info = {
            "time": self.data.time,
            "clipped": clipped,
            "clipped_total": self._clipped_total,
            "diverged": diverged,
            "end_effector_position": self._end_effector.copy(),
        }
        if self.joint_speed_limit is not None:
            speeds = self._qvel[self.dof_index].tolist()  # a few joints: Python compares them at less cost
            # limit < |speed| (as abs(speed) > limit) by map: no generator frame per joint. The lengths match (checked).
            exceeded = sum(map(operator.lt, self._speed_limits, map(abs, speeds)))
            self._speed_violations_total += exceeded
            info["speed_limit_exceeded"] = exceeded
            info["speed_limit_exceeded_total"] = self._speed_violations_total
        if self._closures is not None:
            info["loop_closure_error"] = self._closures.gap(self.data)
        if self._platform_pose is not None:
            info["platform_pose"] = self._platform_pose(self._qpos)
        if self._actuator_gain is not None:
            info["actuator_force"] = self._actuator_gain * self.data.act
        return info

    # -- conveniences for controllers, runners and recorders ----------------------------------------

    @property
    def plant_xml(self) -> str:
        """Returns the plant's MJCF as MuJoCo writes it (for logs; numbers are rounded to 6 digits there)."""
        return self._plant_spec.to_xml()

    def clip_action(self, tau: np.ndarray) -> np.ndarray:
        """Returns the torque the actuators apply for a command: clipped to their limits."""
        return np.minimum(np.maximum(tau, self._action_low), self._action_high)

    def _clip_into(self, tau: np.ndarray, out: np.ndarray) -> None:
        """Writes ``clip_action(tau)`` into ``out`` (the same numbers, without the temporaries)."""
        np.maximum(tau, self._action_low, out=out)
        np.minimum(out, self._action_high, out=out)

    @property
    def torque_limit(self) -> np.ndarray:
        """Returns |tau_max| of each controlled joint, shape (n,), N m (N)."""
        return self._torque_limit.copy()

    @property
    def home_configuration(self) -> np.ndarray:
        """Returns the controlled joints at the home keyframe, shape (n,)."""
        return self._home_configuration()

    def robot_model(self) -> DynamicsModel:
        """Returns the exact model of the robot a controller may use (the nominal plant, no scenario).

        It has the plant's joint friction; for a closed chain, its dynamics are reduced to the actuated joints.
        """
        return robot_model_for(self.nominal_model, self.joint_names)

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Returns the controlled joints in action order."""
        return self.robot.joints

    def true_state(self) -> tuple[np.ndarray, np.ndarray]:
        """Returns the plant's true (q, qd) of the controlled joints, without sensor noise."""
        return self.data.qpos[self.qpos_index], self.data.qvel[self.dof_index]
