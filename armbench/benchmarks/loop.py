"""The closed loop: env + controller, one control step at a time, with the history (and the log) of each step.

This is the only episode loop in armbench: ``armbench run``, the benchmark suites, ``replay --verify``, the
``perf`` benchmark and the control-theory tests all step ``ClosedLoop``, so what the tests check is what
users run.

Sample k of the history is the state at control instant t_k (before the step), the reference there, the
torque applied from t_k to t_k+1 (after the env's clipping), the controller's signals after its ``act`` at
t_k and the wall time of that call.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from armbench.envs.arm_env import ArmEnv


@dataclass
class History:
    """The sampled episode, one row per control instant (before the step).

    Attributes:
        t: control instants, shape (N,), s.
        q, qd: the plant's true controlled joint positions and velocities, shape (N, n), rad (m), rad/s (m/s).
        q_ref, qd_ref, qdd_ref: the reference, shape (N, n).
        tau: the torque applied over the following control period (clipped), shape (N, n), N m (N).
        clipped: number of joints whose command was clipped, shape (N,).
        qpos, qvel: the plant's full state, shapes (N, nq), (N, nv).
        act_time: wall time of each ``controller.act`` call, shape (N,), s.
        loop_closure_error: the closed chain's largest loop gap, shape (N,), m (NaN for serial robots).
        signals: the controller's ``signals()`` after each call, key -> shape (N, ...).
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    q_ref: np.ndarray
    qd_ref: np.ndarray
    qdd_ref: np.ndarray
    tau: np.ndarray
    clipped: np.ndarray
    qpos: np.ndarray
    qvel: np.ndarray
    act_time: np.ndarray
    loop_closure_error: np.ndarray
    signals: dict[str, np.ndarray] = field(default_factory=dict)

    @classmethod
    def empty(cls, n_steps: int, n: int, nq: int, nv: int) -> History:
        """Returns a history with room for n_steps samples (the signals' arrays come with the first step)."""
        joint = lambda: np.zeros((n_steps, n))  # noqa: E731
        return cls(
            np.zeros(n_steps), joint(), joint(), joint(), joint(), joint(), joint(), np.zeros(n_steps, dtype=int),
            np.zeros((n_steps, nq)), np.zeros((n_steps, nv)), np.zeros(n_steps), np.full(n_steps, np.nan),
        )  # fmt: skip

    def truncated(self, n: int) -> History:
        """Returns the first n samples."""
        arrays = {f.name: getattr(self, f.name)[:n] for f in fields(self) if f.name != "signals"}
        return History(**arrays, signals={key: value[:n] for key, value in self.signals.items()})

    def store_signals(self, k: int, signals: Mapping[str, Any]) -> None:
        """Stores the controller's signals of step k (the keys and shapes are fixed by the first step).

        Raises:
            ValueError: when the keys or a shape differ from the first step's.
        """
        if not self.signals:
            n_steps = len(self.t)
            self.signals = {key: np.zeros((n_steps, *np.shape(value))) for key, value in signals.items()}
        if signals.keys() != self.signals.keys():
            raise ValueError(f"controller signals changed keys: {sorted(signals)} after {sorted(self.signals)}")
        for key, value in signals.items():
            self.signals[key][k] = value


class ClosedLoop:
    """Runs a controller on an env, one control step at a time, and keeps the history.

    A controller that returns a torque of the wrong shape or a non-finite one, and a plant that diverges,
    end the episode with ``diverged`` and the reason; neither raises.

    Args:
        env: the plant.
        controller: a reset controller (``armbench.controllers.make_controller``).
        recorder: an open ``armbench.record.Recorder`` to log each step to, or None.
    """

    def __init__(self, env: ArmEnv, controller: Any, recorder: Any = None) -> None:
        """Keeps the parts; call ``reset`` before stepping."""
        self.env = env
        self.controller = controller
        self.recorder = recorder
        # The controller saw noisy or quantised readings: then the log keeps them next to the true state.
        self._log_measured = env.scenario.changes_measurement
        self._action_shape = (env.n_joints,)

    def reset(self, seed: int | None = None) -> None:
        """Resets the env (seeded) and empties the history."""
        env = self.env
        self.obs, self._info = env.reset(seed=seed)
        self.history = History.empty(env.n_steps, env.n_joints, env.model.nq, env.model.nv)
        self.steps = 0
        self.diverged, self.reason = False, ""
        self.done = False

    def step(self) -> bool:
        """Runs one control step (act, env.step, history, log) and returns True when the episode is over."""
        env, obs, history, k = self.env, self.obs, self.history, self.steps
        data = env.data
        start = time.perf_counter()
        tau = np.asarray(self.controller.act(obs), dtype=float)
        act_time = time.perf_counter() - start
        if tau.shape != self._action_shape or not _finite(tau):
            return self._end(f"controller returned {tau.tolist()} at t = {data.time:.6g} s")
        history.t[k] = data.time
        history.q[k], history.qd[k] = data.qpos[env.qpos_index], data.qvel[env.dof_index]  # the true state
        history.q_ref[k], history.qd_ref[k], history.qdd_ref[k] = obs["q_ref"], obs["qd_ref"], obs["qdd_ref"]
        history.qpos[k], history.qvel[k] = data.qpos, data.qvel
        history.act_time[k] = act_time
        history.loop_closure_error[k] = self._info.get("loop_closure_error", np.nan)
        history.store_signals(k, self.controller.signals())
        pre_step_info = self._info
        self.obs, _, terminated, truncated, self._info = env.step(tau)
        history.tau[k] = data.ctrl  # what the actuators applied: the env clipped (and counted) it
        history.clipped[k] = self._info["clipped"]
        self.steps = k + 1
        if self.recorder is not None:
            self._log(k, obs, pre_step_info)
        if terminated:
            return self._end(f"simulation diverged at t = {data.time:.6g} s")
        self.done = bool(truncated) or self.steps >= env.n_steps
        return self.done

    def run(self, seed: int | None = None) -> History:
        """Resets, steps to the end of the episode and returns the history of the steps taken."""
        self.reset(seed)
        while not self.step():
            pass
        return self.history.truncated(self.steps)

    def _end(self, reason: str) -> bool:
        """Ends the episode as diverged, for the given reason."""
        self.diverged, self.reason, self.done = True, reason, True
        return True

    def _log(self, k: int, obs: Mapping[str, np.ndarray], info: Mapping[str, Any]) -> None:
        """Logs sample k; ``info`` belongs to the state before the step, ``obs`` is what the law saw."""
        history = self.history
        signals = {"act_time": history.act_time[k], **{key: value[k] for key, value in history.signals.items()}}
        plant = {"end_effector_position": info["end_effector_position"], "clipped": float(history.clipped[k])}
        if self._log_measured:
            plant["q_measured"], plant["qd_measured"] = obs["q"], obs["qd"]
        for key in _LOGGED_INFO:
            if key in info:
                plant[key] = np.asarray(info[key], dtype=float)
        self.recorder.log_step(
            history.t[k], history.qpos[k], history.qvel[k], q=history.q[k], qd=history.qd[k], tau=history.tau[k],
            q_ref=history.q_ref[k], qd_ref=history.qd_ref[k], qdd_ref=history.qdd_ref[k], signals=signals,
            plant=plant,
        )  # fmt: skip


def _finite(tau: np.ndarray) -> bool:
    """Returns True when every entry of a torque is finite (a sum first: cheaper, and decisive unless huge)."""
    return math.isfinite(sum(tau.tolist())) or bool(np.isfinite(tau).all())


# Robot- and scenario-specific info entries worth logging when present (joint speed limits, closed chains, the
# actuator force of a lagging drive).
_LOGGED_INFO = ("speed_limit_exceeded", "platform_pose", "loop_closure_error", "actuator_force")
