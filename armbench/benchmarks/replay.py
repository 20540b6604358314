"""Replay of a run log: summary, plot, offscreen video, and re-simulation against the log (--verify)."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from armbench.benchmarks.metrics import METRIC_UNITS, episode_metrics
from armbench.envs.plant import model_from_bytes
from armbench.record.errors import LogReadError
from armbench.record.reader import RunLog
from armbench.record.schemas import TOPIC_CONTROLLER as CONTROLLER
from armbench.record.schemas import TOPIC_PLANT as PLANT
from armbench.record.schemas import TOPIC_REFERENCE as REFERENCE
from armbench.record.schemas import TOPIC_STATE as STATE


def settings(log: RunLog) -> dict[str, Any]:
    """Returns the run's ``armbench`` metadata with the JSON-encoded values decoded (text stays text)."""
    decoded: dict[str, Any] = {}
    for key, value in log.run_metadata.items():
        try:
            decoded[key] = json.loads(value)
        except json.JSONDecodeError:
            decoded[key] = value
    return decoded


def _require(log: RunLog, topic: str) -> dict[str, np.ndarray]:
    """Returns a topic's arrays or raises LogReadError naming the file and the topic."""
    if topic not in log.topics or not len(log.topics[topic].get("t", [])):
        raise LogReadError(f"{log.path}: no messages on {topic}; is this an armbench run log?")
    return log.topics[topic]


def log_metrics(log: RunLog) -> dict[str, float]:
    """Returns the episode metrics recomputed from the logged arrays (works on interrupted logs too)."""
    state, reference = _require(log, STATE), _require(log, REFERENCE)
    n = min(len(state["t"]), len(reference["t"]))
    act_time = log.topics.get(CONTROLLER, {}).get("act_time")
    if act_time is None or len(act_time) < n:
        act_time = np.full(n, np.nan)
    model = plant_model(log)
    limit = np.abs(model.actuator_ctrlrange).max(axis=1)
    period = float(settings(log).get("control_period", np.nan))
    closure = log.topics.get(PLANT, {}).get("loop_closure_error")
    return episode_metrics(
        state["t"][:n], state["q"][:n], state["qd"][:n], reference["q_ref"][:n], state["tau"][:n],
        limit, act_time[:n], period, loop_closure_error=None if closure is None else closure[:n],
    )  # fmt: skip


def plant_model(log: RunLog) -> mujoco.MjModel:
    """Returns the plant the log was recorded with: the exact MJB attachment, else the XML one."""
    if "model.mjb" in log.attachments:
        try:
            return model_from_bytes(log.attachments["model.mjb"])
        except Exception as error:  # an MJB from another MuJoCo version does not load
            raise LogReadError(
                f"{log.path}: the attached binary model does not load with mujoco {mujoco.__version__} "
                f"({error}); replay it with the MuJoCo version in the log's metadata"
            ) from error
    if log.model_xml:
        return mujoco.MjModel.from_xml_string(log.model_xml)
    raise LogReadError(f"{log.path}: no model attached")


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
    units = {"rad": "joint units", "N m": "N m (N)", "s": "s", "J": "J", "-": ""}
    for key, value in log_metrics(log).items():
        lines.append(f"  {key:<18} {value:.6g} {units.get(METRIC_UNITS.get(key, ''), '')}")
    return "\n".join(lines)


def plot(log: RunLog, path: str | Path) -> Path:
    """Draws, for each joint, q against q_ref, the error and the applied torque; returns the path."""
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
    figure.savefig(path, dpi=110)
    plt.close(figure)
    return Path(path)


def video(log: RunLog, path: str | Path, fps: int = 30, width: int = 640, height: int = 480) -> Path:
    """Renders the logged motion offscreen from the attached model to an .mp4 or .gif file.

    Raises:
        ValueError: for another file extension.
    """
    import imageio.v2 as imageio

    path = Path(path)
    if path.suffix not in (".mp4", ".gif"):
        raise ValueError(f"video file must end in .mp4 or .gif, got {path.name!r}")
    state = _require(log, STATE)
    model = plant_model(log)
    model.vis.global_.offwidth = max(model.vis.global_.offwidth, width)
    model.vis.global_.offheight = max(model.vis.global_.offheight, height)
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
    """The largest differences between a log and its re-simulation."""

    steps_logged: int
    steps_simulated: int
    max_abs_difference: dict[str, float]

    @property
    def identical(self) -> bool:
        """Returns True when the re-simulation reproduced every logged number exactly."""
        return self.steps_logged == self.steps_simulated and not any(self.max_abs_difference.values())


def verify(log: RunLog) -> Verification:
    """Re-simulates the run from the attached models and configuration and compares it with the log."""
    from armbench.benchmarks.episode import RunConfig, run_episode
    from armbench.dynamics import robot_model_for, simplified_model_for
    from armbench.envs.scenarios import get_scenario

    state = _require(log, STATE)
    config = RunConfig.from_dict(log.config)
    if "controller_model.mjb" not in log.attachments:
        raise LogReadError(f"{log.path}: no controller model attached; cannot re-simulate")
    joints = settings(log).get("joints") or []
    belief = model_from_bytes(log.attachments["controller_model.mjb"])
    simplified = get_scenario(config.scenario).simplified_model  # the attachment is the MJCF it was built on
    controller_model = (simplified_model_for(simplified, config.robot, belief, joints) if simplified
                        else robot_model_for(belief, joints))  # fmt: skip
    result = run_episode(config, plant_model=plant_model(log), controller_model=controller_model)
    history = result.history
    n = min(len(state["t"]), result.steps)
    differences: dict[str, Any] = {}
    for key in ("t", "qpos", "qvel", "tau"):
        logged, simulated = state[key][:n], getattr(history, key)[:n]
        differences[key] = float(np.max(np.abs(logged - simulated))) if n else 0.0
    return Verification(len(state["t"]), result.steps, differences)
