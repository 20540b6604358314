"""The cost of a control step, as ratios against a bare ``mj_step`` loop on the same model, same run."""

from __future__ import annotations

import tempfile
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import mujoco
import numpy as np

from armbench.benchmarks.episode import RunConfig, run_episode
from armbench.controllers import make_controller
from armbench.envs.arm_env import ArmEnv
from armbench.envs.robots import ROBOTS


def _best_per_step(loop: Callable[[], None], steps: int, repeats: int) -> float:
    """Returns the fastest of ``repeats`` timings of ``loop`` divided by ``steps``, s (least disturbed)."""
    timings = []
    for _ in range(repeats):
        start = time.perf_counter()
        loop()
        timings.append(time.perf_counter() - start)
    return min(timings) / steps


def measure_robot(robot: str, steps: int = 5000, repeats: int = 3, controller: str = "pd_gravity") -> dict[str, float]:
    """Returns seconds per control step for: bare mj_step, env.step, env.step + act, and a logged episode."""
    env = ArmEnv(robot, task="sinusoid", duration=steps * ROBOTS[robot].control_period)
    model = env.model
    bare_data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, bare_data, model.key(env.robot.home_key).id)
    frame_skip = env.frame_skip

    def bare() -> None:
        for _ in range(steps):
            mujoco.mj_step(model, bare_data, nstep=frame_skip)

    zero = np.zeros(env.n_joints)

    def env_only() -> None:
        env.reset(seed=0)
        for _ in range(steps):
            env.step(zero)

    law = make_controller(controller, env)

    def env_and_controller() -> None:
        obs, _ = env.reset(seed=0)
        for _ in range(steps):
            obs, *_ = env.step(law.act(obs))

    config = RunConfig(robot=robot, controller=controller, task="sinusoid", duration=env.duration)
    with tempfile.TemporaryDirectory() as directory:
        log = Path(directory) / "overhead.mcap"
        results = {
            "mj_step": _best_per_step(bare, steps, repeats),
            "env.step": _best_per_step(env_only, steps, repeats),
            "env.step+act": _best_per_step(env_and_controller, steps, repeats),
            "episode": _best_per_step(lambda: run_episode(config), steps, repeats),
            "episode+log": _best_per_step(lambda: run_episode(config, log_path=log), steps, repeats),
        }
    env.close()
    return results


def measure_overhead(robots: Sequence[str] | None = None, steps: int = 5000) -> dict[str, dict[str, float]]:
    """Returns ``measure_robot`` for each robot (default: all)."""
    return {robot: measure_robot(robot, steps) for robot in (robots or list(ROBOTS))}


def format_overhead(results: dict[str, dict[str, float]]) -> str:
    """Returns a table of µs per control step and the ratio to the bare mj_step loop."""
    lines = ["µs per control step (ratio to the bare mj_step loop on the same model, same run)"]
    for robot, timings in results.items():
        base = timings["mj_step"]
        cells = [f"{name} {value * 1e6:.1f} ({value / base:.1f}x)" for name, value in timings.items()]
        lines.append(f"  {robot:<16} " + " | ".join(cells))
    lines.append("episode = env.step + act + history, as in `armbench run`; +log adds the MCAP recorder")
    return "\n".join(lines)
