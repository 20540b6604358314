"""``armbench perf``: the cost of a control step, as ratios to a bare ``mj_step`` loop on the same model, same run.

Per robot, in µs per control step (``frame_skip`` physics steps) and as a ratio to the bare loop:

- ``mj_step``: ``mujoco.mj_step(model, data, frame_skip)`` in a Python loop, zero torque from the home keyframe;
- ``rollout``: the same physics open loop in ``mujoco.rollout`` (C++, no Python per step; a floor, not a goal);
- ``env.step``: ``ArmEnv.step`` with zero torque (the same physics as the bare loop);
- ``env.step+<law>``: ``env.step(law.act(obs))`` for every registered law, on the sinusoid;
- ``loop``: ``ClosedLoop.run`` with ``pd_gravity`` on the sinusoid (the episode loop with its history);
- ``episode`` and ``episode+log``: ``run_episode`` as ``armbench run`` calls it (env and controller built,
  the loop, the metrics), without and with the MCAP log; their ratio is the cost of logging (issue 12's target:
  at most 1.15), reported with the µs it adds per step (per-episode costs such as the attached models included).

References: Gymnasium's ``Reacher-v5`` (``env.step`` against its own bare loop), and the throughput of a small
fixed suite (``SUITE_ROBOTS`` x ``SUITE_LAWS`` on the sinusoid) through ``run_episodes`` at 1 and 2 jobs,
episodes per second, worker start-up included.

Each figure is the fastest of ``repeats`` runs of ``steps`` control steps; the runs go round-robin over the
figures, so a change of machine load between them touches every figure alike.
"""

from __future__ import annotations

import os
import platform
import tempfile
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
from mujoco import rollout

from armbench.benchmarks.episode import RunConfig, run_episode, versions
from armbench.benchmarks.loop import ClosedLoop
from armbench.benchmarks.runner import run_episodes
from armbench.benchmarks.suite import Episode
from armbench.controllers import controller_names, make_controller
from armbench.envs.arm_env import ArmEnv
from armbench.envs.robots import ROBOTS

# The law of the episode figures (the one the table used).
EPISODE_LAW = "pd_gravity"
# The throughput suite: small, fixed, every kind of model query (none, gravity, full model, regressor).
SUITE_ROBOTS = ("planar_2r", "puma560")
SUITE_LAWS = ("pd", "pd_gravity", "computed_torque", "adaptive")
SUITE_JOBS = (1, 2)


def _timed(loop: Callable[[], Any]) -> float:
    """Returns the wall time of one call, s."""
    start = time.perf_counter()
    loop()
    return time.perf_counter() - start


def _round_robin(loops: dict[str, Callable[[], Any]], repeats: int) -> dict[str, float]:
    """Returns the fastest wall time of each loop over ``repeats`` rounds, s."""
    best = dict.fromkeys(loops, float("inf"))
    for _ in range(repeats):
        for name, loop in loops.items():
            best[name] = min(best[name], _timed(loop))
    return best


def _home_data(model: mujoco.MjModel, key: str) -> mujoco.MjData:
    """Returns a new MjData at the keyframe ``key``."""
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key(key).id)
    return data


def _bare_loop(model: mujoco.MjModel, key: str, frame_skip: int, steps: int) -> Callable[[], None]:
    """Returns a loop of ``steps`` control periods of bare ``mj_step`` with zero torque from the keyframe."""

    def loop() -> None:
        data = _home_data(model, key)
        for _ in range(steps):
            mujoco.mj_step(model, data, frame_skip)

    return loop


def _rollout_loop(model: mujoco.MjModel, key: str, frame_skip: int, steps: int) -> Callable[[], None]:
    """Returns ``mujoco.rollout`` of the same physics (zero control, ``steps * frame_skip`` physics steps)."""
    data = _home_data(model, key)
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state = np.zeros(mujoco.mj_stateSize(model, spec))
    mujoco.mj_getState(model, data, state, spec)
    control = np.zeros((1, 1, model.nu))
    return lambda: rollout.rollout(model, data, state[None], control, nstep=steps * frame_skip)


def _env_loop(env: Any, steps: int, law: Any = None, model: Any = None) -> Callable[[], None]:
    """Returns a loop of ``steps`` env steps from a seeded reset, with zero torque or the law's."""
    zero = np.zeros(env.action_space.shape, dtype=env.action_space.dtype)

    def loop() -> None:
        obs, _ = env.reset(seed=0)
        if law is None:
            for _ in range(steps):
                env.step(zero)
            return
        law.reset(model, env.control_period)
        for _ in range(steps):
            obs, *_ = env.step(law.act(obs))

    return loop


def measure_robot(robot: str, steps: int = 5000, repeats: int = 3) -> dict[str, Any]:
    """Returns the figures of one robot: ``frame_skip`` and, per figure, seconds per control step.

    Args:
        robot: a robot name (``armbench list``).
        steps: control steps per run.
        repeats: runs per figure (the fastest counts).
    """
    spec = ROBOTS[robot]
    duration = steps * spec.control_period
    env = ArmEnv(robot, task="sinusoid", duration=duration)
    model, key, frame_skip = env.model, spec.home_key, env.frame_skip
    belief = env.robot_model()
    loops: dict[str, Callable[[], Any]] = {
        "mj_step": _bare_loop(model, key, frame_skip, steps),
        "rollout": _rollout_loop(model, key, frame_skip, steps),
        "env.step": _env_loop(ArmEnv(robot, task="sinusoid", duration=duration), steps),
    }
    for name in controller_names():
        loops[f"env.step+{name}"] = _env_loop(env, steps, make_controller(name, env, model=belief), belief)
    loop_env = ArmEnv(robot, task="sinusoid", duration=duration)
    closed_loop = ClosedLoop(loop_env, make_controller(EPISODE_LAW, loop_env))
    loops["loop"] = lambda: closed_loop.run(seed=0)
    config = RunConfig(robot=robot, controller=EPISODE_LAW, task="sinusoid", duration=duration)
    with tempfile.TemporaryDirectory() as directory:
        log = Path(directory) / "perf.mcap"
        loops["episode"] = lambda: run_episode(config)
        loops["episode+log"] = lambda: run_episode(config, log_path=log)
        seconds = _round_robin(loops, repeats)
    return {"frame_skip": frame_skip, "seconds": {name: value / steps for name, value in seconds.items()}}


def measure_reacher(steps: int = 5000, repeats: int = 3) -> dict[str, Any]:
    """Returns Gymnasium's ``Reacher-v5``: ``frame_skip`` and seconds per step of the bare loop and env.step."""
    import gymnasium

    env = gymnasium.make("Reacher-v5").unwrapped
    model, frame_skip = env.model, env.frame_skip

    def bare() -> None:
        data = mujoco.MjData(model)
        for _ in range(steps):
            mujoco.mj_step(model, data, frame_skip)

    seconds = _round_robin({"mj_step": bare, "env.step": _env_loop(env, steps)}, repeats)
    env.close()
    return {"frame_skip": frame_skip, "seconds": {name: value / steps for name, value in seconds.items()}}


def measure_suite(steps: int = 5000, jobs: Sequence[int] = SUITE_JOBS) -> dict[str, Any]:
    """Returns the throughput of the fixed suite (episodes of ``steps`` control steps), episodes/s per job count."""
    episodes = [
        Episode(RunConfig(robot=robot, controller=law, task="sinusoid", duration=steps * ROBOTS[robot].control_period),
                law)
        for robot in SUITE_ROBOTS
        for law in SUITE_LAWS
    ]  # fmt: skip
    throughput = {}
    for count in jobs:
        with tempfile.TemporaryDirectory() as directory:
            start = time.perf_counter()
            run_episodes(episodes, Path(directory) / "perf.csv", jobs=count, progress=False)
            throughput[str(count)] = len(episodes) / (time.perf_counter() - start)
    return {"episodes": len(episodes), "steps": steps, "episodes_per_second": throughput}


def measure(robots: Sequence[str] | None = None, steps: int = 5000, repeats: int = 3) -> dict[str, Any]:
    """Returns every figure of ``armbench perf`` as plain data (seconds; see the module docstring).

    Raises:
        ValueError: for an unknown robot (the message lists the valid ones), or steps / repeats below 1.
    """
    robots = list(robots or ROBOTS)
    unknown = [robot for robot in robots if robot not in ROBOTS]
    if unknown:
        raise ValueError(f"unknown robot(s) {unknown}; valid robots: {', '.join(ROBOTS)}")
    if steps < 1 or repeats < 1:
        raise ValueError(f"--steps and --repeats must be >= 1, got {steps} and {repeats}")
    load_before = os.getloadavg()
    results = {robot: measure_robot(robot, steps, repeats) for robot in robots}
    reacher = measure_reacher(steps, repeats)
    suite = measure_suite(steps)
    machine = {
        "cpus": os.cpu_count(),
        "processor": platform.processor() or platform.machine(),
        "load_average": [list(load_before), list(os.getloadavg())],
        **versions(),
    }
    return {"steps": steps, "repeats": repeats, "machine": machine, "robots": results, "reacher": reacher,
            "suite": suite}  # fmt: skip


def as_report(results: dict[str, Any]) -> dict[str, Any]:
    """Returns the results with each figure as {"us": µs per control step, "ratio": to the bare loop} (for --json)."""

    def figures(entry: dict[str, Any]) -> dict[str, Any]:
        base = entry["seconds"]["mj_step"]
        per_step = {name: {"us": value * 1e6, "ratio": value / base} for name, value in entry["seconds"].items()}
        return {"frame_skip": entry["frame_skip"], "figures": per_step}

    def robot_figures(entry: dict[str, Any]) -> dict[str, Any]:
        seconds = entry["seconds"]
        logged, plain = seconds["episode+log"], seconds["episode"]
        return {**figures(entry), "logging": {"us": (logged - plain) * 1e6, "ratio": logged / plain}}

    return {
        **{key: results[key] for key in ("steps", "repeats", "machine", "suite")},
        "robots": {robot: robot_figures(entry) for robot, entry in results["robots"].items()},
        "reacher": figures(results["reacher"]),
    }


def format_report(results: dict[str, Any]) -> str:
    """Returns the figures as text: per robot, µs per control step (ratio to the bare loop)."""
    report = as_report(results)
    lines = [
        f"µs per control step (ratio to the bare mj_step loop: same model, same physics steps, same run); "
        f"fastest of {report['repeats']} x {report['steps']} steps",
    ]
    for robot, entry in {**report["robots"], "Reacher-v5 (Gymnasium)": report["reacher"]}.items():
        lines.append(f"{robot} (frame_skip {entry['frame_skip']}):")
        for name, figure in entry["figures"].items():
            lines.append(f"  {name:<34} {figure['us']:9.1f}  ({figure['ratio']:.2f}x)")
        if "logging" in entry:
            logging = entry["logging"]
            lines.append(f"  {'logging: episode+log / episode':<34} {logging['ratio']:9.3f}  "
                         f"(+{logging['us']:.1f} µs per step)")  # fmt: skip
    suite = report["suite"]
    rates = ", ".join(f"--jobs {jobs}: {rate:.2f}" for jobs, rate in suite["episodes_per_second"].items())
    lines.append(f"suite throughput ({suite['episodes']} episodes of {suite['steps']} steps), episodes/s: {rates}")
    load = report["machine"]["load_average"]
    lines.append(f"load average (1, 5, 15 min) before {load[0]}, after {load[1]} on {report['machine']['cpus']} CPUs")
    return "\n".join(lines)
