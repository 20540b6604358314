"""One closed-loop episode: env + controller (+ MCAP log) -> metrics. Used by run, bench and replay."""

from __future__ import annotations

import dataclasses
import json
import platform
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gymnasium
import mujoco
import numpy as np

import armbench
from armbench import checks
from armbench.benchmarks.episode_record import from_history
from armbench.benchmarks.loop import ClosedLoop, History
from armbench.benchmarks.metrics import episode_metrics
from armbench.controllers import make_controller
from armbench.dynamics import DynamicsModel, perturbed_robot_model_for, simplified_model_for
from armbench.envs.arm_env import ArmEnv
from armbench.envs.plant import model_to_bytes
from armbench.envs.scenarios import get_scenario
from armbench.record.fanout import fan_out

# Stream of the seed that perturbs the controller's model, kept apart from the env's own stream.
_MODEL_ERROR_STREAM = 1


@dataclass(frozen=True)
class RunConfig:
    """Everything that defines an episode; JSON-serialisable, attached to every log.

    Attributes:
        robot, controller, task, scenario: registry names.
        seed: seeds the env (initial perturbation, sensor noise) and the model perturbation.
        gains: the user's gain overrides (the robot's defaults fill the rest).
        task_params: the user's task parameter overrides.
        duration, timestep, control_period: s; None takes the task's, the MJCF's and the robot's default.
        initial_noise: half-width of the uniform start perturbation, joint units.
    """

    robot: str
    controller: str
    task: str = "step"
    scenario: str = "nominal"
    seed: int = 0
    gains: Mapping[str, Any] = field(default_factory=dict)
    task_params: Mapping[str, Any] = field(default_factory=dict)
    duration: float | None = None
    timestep: float | None = None
    control_period: float | None = None
    initial_noise: float = 0.0

    def __post_init__(self) -> None:
        """Checks the values' types and ranges, and writes the scenario in its canonical form.

        The canonical scenario gives one condition one configuration (and one key). The names, gains and task
        parameters are checked further when the episode is built (``make_env``, ``make_controller``).

        Raises:
            ValueError: for a value of the wrong type or out of range (the message names it), or an unknown or
                malformed scenario (the message lists the valid ones).
        """
        for key in ("robot", "controller", "task", "scenario"):
            checks.text(getattr(self, key), key)
        object.__setattr__(self, "seed", checks.seed(self.seed))
        object.__setattr__(self, "gains", checks.table(self.gains, "gains"))
        object.__setattr__(self, "task_params", checks.table(self.task_params, "task_params"))
        for key in ("duration", "timestep", "control_period"):
            object.__setattr__(self, key, checks.optional_number(getattr(self, key), key, checks.POSITIVE, "s"))
        initial_noise = checks.number(self.initial_noise, "initial_noise", checks.NON_NEGATIVE, "joint units")
        object.__setattr__(self, "initial_noise", initial_noise)
        object.__setattr__(self, "scenario", get_scenario(self.scenario).name)

    def to_dict(self) -> dict[str, Any]:
        """Returns the configuration as plain JSON-compatible data."""
        return json.loads(json.dumps(dataclasses.asdict(self), default=_to_json))

    @classmethod
    def from_dict(cls, values: Mapping[str, Any]) -> RunConfig:
        """Returns the configuration stored by ``to_dict``.

        Raises:
            ValueError: for unknown keys (the message lists the valid ones) or missing required ones.
        """
        valid = [f.name for f in dataclasses.fields(cls)]
        unknown = sorted(set(values) - set(valid))
        if unknown:
            raise ValueError(f"unknown run configuration key(s) {unknown}; valid keys: {valid}")
        missing = [key for key in ("robot", "controller") if key not in values]
        if missing:
            raise ValueError(f"run configuration lacks {missing}")
        return cls(**values)



def _to_json(value: Any) -> Any:
    """Converts numpy values for json.dumps."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"cannot store {value!r} in a run configuration")


@dataclass
class EpisodeResult:
    """What an episode produced."""

    config: RunConfig
    metrics: dict[str, float | list[float]]
    diverged: bool
    reason: str
    steps: int
    history: History
    joint_units: tuple[str, ...] = ()
    gains: dict[str, Any] = field(default_factory=dict)
    plant_model: mujoco.MjModel | None = None


def versions() -> dict[str, str]:
    """Returns the versions that determine a run's numbers."""
    return {
        "armbench": armbench.__version__,
        "mujoco": mujoco.__version__,
        "gymnasium": gymnasium.__version__,
        "numpy": np.__version__,
        "python": platform.python_version(),
    }


def make_env(config: RunConfig, plant_model: mujoco.MjModel | None = None, max_steps: int | None = None) -> ArmEnv:
    """Returns the env of an episode (max_steps: the episode length limit, None for ArmEnv's default)."""
    return ArmEnv(
        config.robot,
        task=config.task,
        scenario=config.scenario,
        task_params=dict(config.task_params),
        duration=config.duration,
        timestep=config.timestep,
        control_period=config.control_period,
        initial_noise=config.initial_noise,
        plant_model=plant_model,
        max_steps=max_steps,
    )


def controller_model_for(env: ArmEnv, config: RunConfig) -> DynamicsModel:
    """Returns the controller's belief: the nominal robot, perturbed or simplified when the scenario says so."""
    error = env.scenario.model_error
    if env.scenario.simplified_model:
        if error:
            raise ValueError(f"scenario {env.scenario.name!r}: a simplified model cannot also be perturbed")
        return simplified_model_for(env.scenario.simplified_model, env.robot.name, env.nominal_model, env.joint_names)
    if not error:
        return env.robot_model()
    rng = np.random.default_rng([config.seed, _MODEL_ERROR_STREAM])
    return perturbed_robot_model_for(env.nominal_model, env.joint_names, error, rng)


def run_episode(
    config: RunConfig,
    log_path: str | Path | None = None,
    plant_model: mujoco.MjModel | None = None,
    controller_model: DynamicsModel | None = None,
    sinks: Sequence[Callable[[ArmEnv], Any]] = (),
    max_steps: int | None = None,
) -> EpisodeResult:
    """Runs one episode and returns its metrics and history; optionally logs it to MCAP.

    A diverging plant or a controller that returns a non-finite torque ends the episode early with
    ``diverged=True`` and the reason; it never raises. A log is closed (and readable) whatever happens.

    Args:
        config: the episode.
        log_path: where to write the MCAP log (None: no log).
        plant_model: the compiled plant to simulate instead of building it from the config (``--verify``
            replays the logged one); None: build it.
        controller_model: the controller's model to use instead of ``controller_model_for`` (``--verify``
            replays the logged one); None: build it.
        sinks: further sinks for the steps, each built from the env (``lambda env: LiveStream(env.model)``);
            they get what the log gets, and are closed like it.
        max_steps: the most control steps the episode may have (None: ``ArmEnv``'s limit,
            ``ARMBENCH_LIMIT_MAX_STEPS`` or 1,000,000).
    """
    env = make_env(config, plant_model, max_steps)
    model = controller_model if controller_model is not None else controller_model_for(env, config)
    controller = make_controller(config.controller, env, config.gains, model=model)
    extra = [make(env) for make in sinks]
    recorder = fan_out(_open_recorder(log_path, env, config, controller, model) if log_path else None, *extra)
    loop = ClosedLoop(env, controller, recorder)
    try:
        history = loop.run(seed=config.seed)
    except BaseException as error:
        if recorder is not None:
            recorder.close(status="interrupted", error=f"{type(error).__name__}: {error}")
        raise
    metrics = episode_metrics(from_history(history, env, model))
    summary = {"metrics": metrics, "diverged": loop.diverged, "reason": loop.reason, "steps": loop.steps}
    if recorder is not None:
        recorder.close(summary=summary)
    env.close()
    return EpisodeResult(config, metrics, loop.diverged, loop.reason, loop.steps, history, env.joint_units,
                         resolved_gains(controller), env.model)  # fmt: skip


def resolved_gains(controller: Any) -> dict[str, Any]:
    """Returns the controller's gains as they ran (defaults and overrides resolved), as JSON data."""
    return {key: _to_json(value) if isinstance(value, (np.ndarray, np.generic)) else value
            for key, value in dataclasses.asdict(controller).items()}  # fmt: skip


def _open_recorder(log_path, env: ArmEnv, config: RunConfig, controller: Any, model: DynamicsModel):
    """Returns a Recorder for the episode, with the plant, the controller's model and the configuration attached.

    The controller's model is attached as an MJB when it is built from an MjModel (``model.model``).
    """
    from armbench.record import Recorder

    metadata = {
        **versions(),
        "robot": config.robot,
        "controller": config.controller,
        "gains": resolved_gains(controller),
        "task": config.task,
        "task_params": dict(config.task_params),
        "scenario": config.scenario,
        "seed": config.seed,
        "timestep": env.model.opt.timestep,
        "control_period": env.control_period,
        "duration": env.duration,
        "joints": list(env.joint_names),
        "joint_units": list(env.joint_units),
        "camera": env.robot.camera,
    }
    binary = "application/x-mujoco-mjb"
    attachments = {"model.mjb": (binary, model_to_bytes(env.model))}
    belief = getattr(model, "model", None)
    if isinstance(belief, mujoco.MjModel):
        attachments["controller_model.mjb"] = (binary, model_to_bytes(belief))
    return Recorder(
        log_path,
        env.model,
        model_xml=env.plant_xml,
        config=config.to_dict(),
        metadata=metadata,
        attachments=attachments,
        library=f"armbench {armbench.__version__}",
    )
