"""Replay of a run log: summary, plot, offscreen video, and re-simulation against the log (--verify)."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from armbench import checks
from armbench.benchmarks.episode import RunConfig, run_episode
from armbench.benchmarks.episode_record import EpisodeRecord, from_arrays
from armbench.benchmarks.loop import History
from armbench.benchmarks.metrics import episode_metrics, format_metrics
from armbench.dynamics import robot_model_for
from armbench.envs.scenarios import get_scenario
from armbench.record.errors import LogReadError
from armbench.record.limits import Limits, resolve
from armbench.record.model import load_model, model_from_mjb
from armbench.record.reader import RunLog
from armbench.record.schemas import TOPIC_CONTROLLER as CONTROLLER
from armbench.record.schemas import TOPIC_PLANT as PLANT
from armbench.record.schemas import TOPIC_REFERENCE as REFERENCE
from armbench.record.schemas import TOPIC_STATE as STATE


def settings(log: RunLog) -> dict[str, Any]:
    """Returns the run's ``armbench`` metadata with the JSON-encoded values decoded (text stays text).

    Raises:
        LogReadError: when a value replay relies on has the wrong type (see ``_SETTING_CHECKS``).
    """
    decoded: dict[str, Any] = {}
    for key, value in log.run_metadata.items():
        try:
            decoded[key] = json.loads(value)
        except (ValueError, RecursionError):
            decoded[key] = value
    for key, (check, expected) in _SETTING_CHECKS.items():
        if key in decoded and not check(decoded[key]):
            raise LogReadError(f"{log.path}: the metadata {key!r} is {str(decoded[key])[:100]!r}, not {expected}")
    units = decoded.get("joint_units")
    if units is not None and len(units) != len(decoded.get("joints") or units):
        raise LogReadError(f"{log.path}: the metadata has {len(units)} joint_units for "
                           f"{len(decoded['joints'])} joints")
    return decoded


def _positive(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value) and value > 0


def _strings(value: Any) -> bool:
    return isinstance(value, list) and all(isinstance(v, str) for v in value)


# What replay reads from the run metadata, checked before use: key -> (test, what it must be).
_SETTING_CHECKS = {
    "joints": (lambda v: _strings(v) and len(v) > 0, "a non-empty list of joint names"),
    "joint_units": (lambda v: _strings(v) and set(v) <= {"rad", "m"}, "a list of 'rad' or 'm'"),
    "camera": (lambda v: v is None or isinstance(v, str), "a camera name or null"),
    "timestep": (_positive, "a finite time > 0 s"),
    "control_period": (_positive, "a finite time > 0 s"),
    "duration": (_positive, "a finite time > 0 s"),
}


def _require(log: RunLog, topic: str) -> dict[str, np.ndarray]:
    """Returns a topic's arrays or raises LogReadError naming the file and the topic."""
    if topic not in log.topics or not len(log.topics[topic].get("t", [])):
        raise LogReadError(f"{log.path}: no messages on {topic}; is this an armbench run log?")
    arrays = log.topics[topic]
    t = arrays["t"]
    if t.ndim != 1 or not np.isfinite(t).all() or np.any(np.diff(t) < 0):
        raise LogReadError(f"{log.path}: the times t of {topic} are not finite and non-decreasing")
    for key in _STEP_FIELDS.get(topic, ()):
        if key not in arrays or arrays[key].ndim != 2 or len(arrays[key]) != len(t):
            raise LogReadError(f"{log.path}: {topic} has no per-step vector {key!r}")
    return arrays


_STEP_FIELDS = {STATE: ("q", "qd", "tau", "qpos", "qvel"), REFERENCE: ("q_ref",)}


def log_history(log: RunLog) -> History:
    """Returns the logged samples as an episode History (the prefix both state and reference topics hold)."""
    state, reference = _require(log, STATE), _require(log, REFERENCE)
    n = min(len(state["t"]), len(reference["t"]))
    controller, plant = log.topics.get(CONTROLLER, {}), log.topics.get(PLANT, {})

    def per_step(arrays: dict[str, np.ndarray], key: str, fill: float) -> np.ndarray:
        values = arrays.get(key)
        return values[:n] if values is not None and len(values) >= n else np.full(n, fill)

    signals = {key: value[:n] for key, value in controller.items()
               if key not in ("t", "act_time") and len(value) >= n}  # fmt: skip
    return History(
        t=state["t"][:n], q=state["q"][:n], qd=state["qd"][:n], q_ref=reference["q_ref"][:n],
        qd_ref=reference.get("qd_ref", np.zeros_like(reference["q_ref"]))[:n],
        qdd_ref=reference.get("qdd_ref", np.zeros_like(reference["q_ref"]))[:n], tau=state["tau"][:n],
        clipped=per_step(plant, "clipped", 0.0), qpos=state["qpos"][:n], qvel=state["qvel"][:n],
        act_time=per_step(controller, "act_time", np.nan),
        loop_closure_error=per_step(plant, "loop_closure_error", np.nan), signals=signals,
    )  # fmt: skip


def log_record(log: RunLog, limits: Limits | None = None) -> EpisodeRecord:
    """Returns the episode record of a log: its samples, its plant and, if attached, the controller's model."""
    meta = settings(log)
    history = log_history(log)
    plant = plant_model(log, limits)
    joints = tuple(meta.get("joints") or ())
    units = tuple(meta.get("joint_units") or ("rad",) * history.q.shape[1])
    if len(joints) != history.q.shape[1] or len(units) != history.q.shape[1]:
        raise LogReadError(f"{log.path}: the metadata names {len(joints)} joints, the state has {history.q.shape[1]}")
    controller_model = None
    if "controller_model.mjb" in log.attachments and "theta_hat" in history.signals:
        mjb = model_from_mjb(log.attachments["controller_model.mjb"],
                             f"{log.path}: the attachment 'controller_model.mjb'", limits)
        controller_model = robot_model_for(mjb, joints)
    try:
        task_params = meta.get("task_params") if isinstance(meta.get("task_params"), dict) else {}
        return from_arrays(history, plant, joints, units, float(meta.get("control_period", np.nan)),
                           str(meta.get("task", "")), meta.get("robot"), controller_model, task_params)  # fmt: skip
    except (KeyError, ValueError) as error:  # a joint or site the attached plant does not have
        raise LogReadError(f"{log.path}: the log's arrays do not fit its plant: {error}") from error


def log_metrics(log: RunLog) -> dict[str, float | list[float]]:
    """Returns the episode metrics recomputed from the log, as ``armbench run`` computes them (prefix too)."""
    return episode_metrics(log_record(log))


def plant_model(log: RunLog, limits: Limits | None = None) -> mujoco.MjModel:
    """Returns the plant the log was recorded with: the exact MJB attachment, else the XML one.

    Nothing but the log is read: see :mod:`armbench.record.model` (an XML that refers to any file
    outside the log is refused, and every size is checked against the limits before allocation).
    """
    return load_model(log.attachments, source=str(log.path), limits=limits)


def summary(log: RunLog) -> str:
    """Returns a human-readable summary: robot, controller, task, duration, outcome and metrics."""
    meta = settings(log)
    state = _require(log, STATE)
    outcome = log.outcome or {}
    result = outcome.get("summary", {})
    lines = [
        f"log        {log.path}",
        f"robot      {meta.get('robot')}   joints {', '.join(meta.get('joints', []))}",
        f"controller {meta.get('controller')}   gains {meta.get('gains')}",
        f"task       {meta.get('task')}   scenario {meta.get('scenario')}   seed {meta.get('seed')}",
        f"timing     timestep {meta.get('timestep')} s, control period {meta.get('control_period')} s",
        f"duration   {state['t'][-1]:.4g} s logged ({len(state['t'])} steps) of {meta.get('duration')} s",
        f"outcome    {outcome.get('status', 'unknown (no outcome record)')}"
        + (f": {outcome['error']}" if outcome.get("error") else "")
        + (f"; diverged: {result.get('reason')}" if result.get("diverged") else ""),
    ]
    if log.truncated:
        lines.append("warning    the file was cut short (no footer); this is the readable prefix")
    lines += format_metrics(log_metrics(log))
    return "\n".join(lines)


def plot(log: RunLog, path: str | Path) -> Path:
    """Draws, for each joint, q against q_ref, the error and the applied torque; returns the path.

    The file is exactly ``path``, in the format its suffix names (PNG without a suffix).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    state, reference = _require(log, STATE), _require(log, REFERENCE)
    n_samples = min(len(state["t"]), len(reference["t"]))
    t = state["t"][:n_samples]
    q, q_ref, tau = state["q"][:n_samples], reference["q_ref"][:n_samples], state["tau"][:n_samples]
    meta = settings(log)
    joints = meta.get("joints") or [f"joint {i}" for i in range(q.shape[1])]
    units = meta.get("joint_units") or ["rad"] * q.shape[1]
    figure, axes = plt.subplots(3, q.shape[1], figsize=(4 * q.shape[1], 7), sharex=True, squeeze=False)
    for j, joint in enumerate(joints):
        torque_unit = "N" if units[j] == "m" else "N m"
        axes[0, j].plot(t, q_ref[:, j], "k--", lw=1, label="q_ref")
        axes[0, j].plot(t, q[:, j], lw=1.2, label="q")
        axes[0, j].set_title(joint)
        axes[0, j].set_ylabel(f"position [{units[j]}]")
        axes[1, j].plot(t, q_ref[:, j] - q[:, j], lw=1.2, color="tab:red")
        axes[1, j].set_ylabel(f"error q_ref - q [{units[j]}]")
        axes[2, j].plot(t, tau[:, j], lw=1.2, color="tab:green")
        axes[2, j].set_ylabel(f"torque [{torque_unit}]")
        axes[2, j].set_xlabel("t [s]")
        for row in axes[:, j]:
            row.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    figure.suptitle(f"{meta.get('robot')} / {meta.get('controller')} / {meta.get('task')} / {meta.get('scenario')}")
    figure.tight_layout()
    figure.savefig(path, dpi=110, format=Path(path).suffix[1:].lower() or "png")  # no suffix: no ".png" added
    plt.close(figure)
    return Path(path)


def video(log: RunLog, path: str | Path, fps: int = 30, width: int = 640, height: int = 480) -> Path:
    """Renders the logged motion offscreen from the attached model to an .mp4 or .gif file.

    Raises:
        ValueError: for another file extension, or a frame rate or size that is not a positive integer.
    """
    import imageio.v2 as imageio

    fps = checks.integer(fps, "fps", checks.Range(1), "frames/s")
    width, height = (checks.integer(size, name, checks.Range(1, 8192), "pixels")
                     for size, name in ((width, "width"), (height, "height")))  # fmt: skip
    path = Path(path)
    if path.suffix not in (".mp4", ".gif"):
        raise ValueError(f"video file must end in .mp4 or .gif, got {path.name!r}")
    state = _require(log, STATE)
    model = plant_model(log)
    model.vis.global_.offwidth = max(model.vis.global_.offwidth, width)
    model.vis.global_.offheight = max(model.vis.global_.offheight, height)
    if state["qpos"].shape[1] != model.nq or state["qvel"].shape[1] != model.nv:
        raise LogReadError(f"{log.path}: the logged qpos/qvel do not fit the attached model (nq {model.nq}, "
                           f"nv {model.nv})")
    resolve(None).check("max_steps", int((state["t"][-1] - state["t"][0]) * fps) + 1, f"{log.path}: the video's frames")
    data = mujoco.MjData(model)
    frame_times = np.arange(state["t"][0], state["t"][-1] + 1e-12, 1.0 / fps)
    samples = np.searchsorted(state["t"], frame_times).clip(0, len(state["t"]) - 1)
    camera = settings(log).get("camera") or (0 if model.ncam else -1)
    frames = []
    with mujoco.Renderer(model, height, width) as renderer:
        for k in samples:
            data.qpos[:], data.qvel[:] = state["qpos"][k], state["qvel"][k]
            mujoco.mj_forward(model, data)
            renderer.update_scene(data, camera=camera)
            frames.append(renderer.render().copy())
    if path.suffix == ".gif":
        imageio.mimsave(path, frames, duration=1000.0 / fps, loop=0)
    else:
        imageio.mimsave(path, frames, fps=fps, macro_block_size=1)
    return path


@dataclass
class Verification:
    """The largest differences between a log and its re-simulation.

    ``complete`` is False for a log cut short (a killed run): then only the steps it holds are compared,
    and ``identical`` means that this prefix matches the re-simulation's first steps.
    """

    steps_logged: int
    steps_simulated: int
    max_abs_difference: dict[str, float]
    complete: bool = True

    @property
    def identical(self) -> bool:
        """Returns True when the re-simulation reproduced every logged number exactly."""
        steps_match = (self.steps_logged == self.steps_simulated if self.complete
                       else self.steps_logged <= self.steps_simulated)  # fmt: skip
        return steps_match and not any(self.max_abs_difference.values())


def checked_config(log: RunLog, limits: Limits | None = None):
    """Returns the log's run configuration (``config.json``), checked like user input before it is run.

    Its values must have the right types and be finite and in range, agree with the run metadata, and
    the episode (duration / control period) must have at most ``limits.max_steps`` steps.

    Raises:
        LogReadError: naming the bad key and value; LogLimitError for too many steps.
    """
    limits = resolve(limits)
    raw, where = log.config, f"{log.path}: config.json"
    problems = [f"{key} = {str(raw.get(key))[:80]!r} is not {what}" for key, (check, what) in _CONFIG_CHECKS.items()
                if key in raw and not check(raw[key])]
    if problems:
        raise LogReadError(f"{where}: {'; '.join(problems)}")
    try:
        config = RunConfig.from_dict(raw)
    except (TypeError, ValueError) as error:
        raise LogReadError(f"{where}: {error}") from error
    meta = settings(log)
    for key in ("duration", "timestep", "control_period"):
        if _positive(raw.get(key)) and key in meta and not math.isclose(raw[key], meta[key], rel_tol=1e-9):
            problems.append(f"{key} = {raw[key]!r} differs from the metadata's {meta[key]!r}")
    if problems:
        raise LogReadError(f"{where}: {'; '.join(problems)}")
    missing = [key for key in ("duration", "control_period", "joints") if key not in meta]
    if missing:
        raise LogReadError(f"{log.path}: the run metadata lacks {missing}; cannot re-simulate")
    limits.check("max_steps", round(meta["duration"] / meta["control_period"]),
                 f"{log.path}: the episode to re-simulate (duration / control_period)")
    return config


def _gains(value: Any) -> bool:
    return isinstance(value, dict) and all(isinstance(k, str) and (_finite(v) or (
        isinstance(v, list) and all(_finite(x) for x in v))) for k, v in value.items())


def _finite(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _task_params(value: Any) -> bool:
    return isinstance(value, dict) and all(isinstance(k, str) and (_finite(v) or isinstance(v, str) or (
        isinstance(v, list) and all(_finite(x) for x in v))) for k, v in value.items())


_CONFIG_CHECKS = {
    "robot": (lambda v: isinstance(v, str), "a robot name"),
    "controller": (lambda v: isinstance(v, str), "a controller name"),
    "task": (lambda v: isinstance(v, str), "a task name"),
    "scenario": (lambda v: isinstance(v, str), "a scenario name"),
    "seed": (lambda v: isinstance(v, int) and not isinstance(v, bool) and 0 <= v < 2**63, "an integer in [0, 2^63)"),
    "gains": (_gains, "a map of gain names to finite numbers or lists of them"),
    "task_params": (_task_params, "a map of parameter names to finite numbers, lists of them, or text"),
    "duration": (lambda v: v is None or _positive(v), "null or a finite time > 0 s"),
    "timestep": (lambda v: v is None or _positive(v), "null or a finite time > 0 s"),
    "control_period": (lambda v: v is None or _positive(v), "null or a finite time > 0 s"),
    "initial_noise": (lambda v: _finite(v) and v >= 0, "a finite half-width >= 0"),
}


def verify(log: RunLog, limits: Limits | None = None) -> Verification:
    """Re-simulates the run from the attached models and configuration and compares it with the log.

    The configuration is checked first (``checked_config``). The plant is the attached one; the controller's
    model is the attached one when the log has it, else it is rebuilt from the configuration as the run built
    it. A log cut short is compared over the steps it holds; the result says so (``complete`` False).
    """
    state = _require(log, STATE)
    limits = resolve(limits)
    config = checked_config(log, limits)
    controller_model = None  # a simplified belief is rebuilt from the configuration, as the run built it
    if "controller_model.mjb" in log.attachments and not get_scenario(config.scenario).simplified_model:
        controller_mjb = model_from_mjb(log.attachments["controller_model.mjb"],
                                        f"{log.path}: the attachment 'controller_model.mjb'", limits)
        controller_model = robot_model_for(controller_mjb, settings(log)["joints"])
    result = run_episode(config, plant_model=plant_model(log, limits), controller_model=controller_model,
                         max_steps=limits.max_steps)
    history = result.history
    n = min(len(state["t"]), result.steps)
    differences: dict[str, Any] = {}
    for key in ("t", "qpos", "qvel", "tau"):
        logged, simulated = state[key][:n], getattr(history, key)[:n]
        if logged.shape[1:] != simulated.shape[1:]:
            raise LogReadError(f"{log.path}: the logged {key} has shape {logged.shape[1:]} per step, the "
                               f"re-simulation {simulated.shape[1:]}; the log does not match its models")
        differences[key] = float(np.max(np.abs(logged - simulated))) if n else 0.0
    return Verification(len(state["t"]), result.steps, differences, complete=not log.truncated)
