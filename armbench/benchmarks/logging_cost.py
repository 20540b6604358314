"""The cost of MCAP logging per control step, against the cost of an episode step, same run.

Three figures per robot, in CPU time (``time.process_time``, so that other processes on the machine
disturb them less; each is the fastest of the repeats, which are interleaved):

- ``episode`` and ``episode+log``: ``run_episode`` of the law without and with a log (a fresh file each
  time), per control step; their ratio is what logging adds to an episode, all costs included (opening
  the log with its attachments, the signal dicts, closing);
- ``log_step``: ``Recorder.log_step`` alone, replayed on the exact values a real episode passed it (the
  episode is logged once and read back with ``read_log``). It runs hot in the caches, so it is a lower
  bound of what the same calls cost between physics steps.

Run ``python -m armbench.benchmarks.logging_cost [ROBOT ...] [--controller LAW]``.
"""

from __future__ import annotations

import argparse
import itertools
import tempfile
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
from mcap.reader import make_reader

from armbench.benchmarks.episode import RunConfig, make_env, run_episode
from armbench.envs.robots import ROBOTS
from armbench.record import TOPIC_CONTROLLER, TOPIC_PLANT, TOPIC_REFERENCE, TOPIC_STATE, Recorder, read_log


@dataclass
class Step:
    """The arguments of one ``log_step`` call."""

    t: float
    qpos: np.ndarray
    qvel: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    tau: np.ndarray
    q_ref: np.ndarray
    qd_ref: np.ndarray
    qdd_ref: np.ndarray
    signals: dict[str, Any]
    plant: dict[str, Any]


def _row(fields: dict[str, np.ndarray], k: int) -> dict[str, Any]:
    """Returns row k of every field but ``t`` (numpy scalars for scalars, as the episode passes them)."""
    return {name: column[k] for name, column in fields.items() if name != "t"}


def capture_steps(config: RunConfig) -> tuple[mujoco.MjModel, list[Step]]:
    """Returns the plant model and the log_step arguments of every step of the episode of config."""
    with tempfile.TemporaryDirectory() as directory:
        path = Path(directory) / "capture.mcap"
        run_episode(config, log_path=path)
        log = read_log(path)
    state, ref = log.topics[TOPIC_STATE], log.topics[TOPIC_REFERENCE]
    controller, plant = log.topics[TOPIC_CONTROLLER], log.topics[TOPIC_PLANT]
    steps = [
        Step(
            t=float(state["t"][k]), qpos=state["qpos"][k], qvel=state["qvel"][k], q=state["q"][k], qd=state["qd"][k],
            tau=state["tau"][k], q_ref=ref["q_ref"][k], qd_ref=ref["qd_ref"][k], qdd_ref=ref["qdd_ref"][k],
            signals=_row(controller, k), plant=_row(plant, k),
        )  # fmt: skip
        for k in range(len(state["t"]))
    ]
    env = make_env(config)
    model = env.model
    env.close()
    return model, steps


def replay(path: Path, model: mujoco.MjModel, steps: list[Step]) -> float:
    """Logs steps into a new file at path; returns the CPU time spent in the log_step calls, s."""
    recorder = Recorder(path, model, model_xml="", config={}, metadata={})
    start = time.process_time()
    for s in steps:  # keyword arguments spelt out, as the episode loop does (a ** dict costs more)
        recorder.log_step(s.t, s.qpos, s.qvel, q=s.q, qd=s.qd, tau=s.tau, q_ref=s.q_ref, qd_ref=s.qd_ref,
                          qdd_ref=s.qdd_ref, signals=s.signals, plant=s.plant)  # fmt: skip
    elapsed = time.process_time() - start
    recorder.close()
    return elapsed


def chunk_figures(path: Path, period: float) -> dict[str, float]:
    """Returns the median control steps per full chunk (the loss window), bytes per step and zstd ratio."""
    with open(path, "rb") as f:
        chunks = make_reader(f).get_summary().chunk_indexes[:-1]  # the last one is not full
    if not chunks:
        return {"steps_per_chunk": float("nan"), "bytes_per_step": float("nan"), "compression": float("nan")}
    steps = np.array([(c.message_end_time - c.message_start_time) / 1e9 / period + 1 for c in chunks])
    raw = np.array([c.uncompressed_size for c in chunks])
    packed = np.array([c.compressed_size for c in chunks])
    return {"steps_per_chunk": float(np.median(steps)), "bytes_per_step": float(np.median(raw / steps)),
            "compression": float(raw.sum() / packed.sum())}  # fmt: skip


def _cpu_time(function: Callable[[], Any]) -> float:
    start = time.process_time()
    function()
    return time.process_time() - start


def measure_logging(robot: str, controller: str = "pd_gravity", steps: int = 5000, repeats: int = 3,
                    ) -> dict[str, float]:  # fmt: skip
    """Returns, for one robot and law, CPU s per step: the episode without and with a log, log_step alone.

    Also the chunk figures of :func:`chunk_figures`.
    """
    period = ROBOTS[robot].control_period
    config = RunConfig(robot=robot, controller=controller, task="sinusoid", duration=steps * period)
    model, captured = capture_steps(config)
    n = len(captured)
    best = {"episode": np.inf, "episode+log": np.inf, "log_step": np.inf}
    names = itertools.count()
    with tempfile.TemporaryDirectory() as directory:
        fresh = lambda: Path(directory) / f"log{next(names)}.mcap"  # noqa: E731 - a new file, as a suite writes
        for _ in range(repeats):
            best["episode"] = min(best["episode"], _cpu_time(lambda: run_episode(config)) / n)
            logged = _cpu_time(lambda: run_episode(config, log_path=fresh()))
            best["episode+log"] = min(best["episode+log"], logged / n)
            path = fresh()
            best["log_step"] = min(best["log_step"], replay(path, model, captured) / n)
        return {**best, **chunk_figures(path, period)}


def format_logging(results: dict[str, dict[str, float]], controller: str) -> str:
    """Returns a table of the logging cost per robot, µs per control step."""
    lines = [f"CPU µs per control step, {controller} law, fastest of the repeats",
             f"  {'robot':<16} {'episode':>8} {'ep+log':>8} {'ratio':>6} {'log_step':>9} {'share':>6} "
             f"{'steps/chunk':>11} {'B/step':>7} {'zstd':>5}"]  # fmt: skip
    for robot, r in results.items():
        lines.append(
            f"  {robot:<16} {r['episode'] * 1e6:8.1f} {r['episode+log'] * 1e6:8.1f}"
            f" {r['episode+log'] / r['episode']:6.3f} {r['log_step'] * 1e6:9.2f} {r['log_step'] / r['episode']:6.1%}"
            f" {r['steps_per_chunk']:11.0f}"
            f" {r['bytes_per_step']:7.0f} {r['compression']:5.2f}"
        )
    lines.append("ratio = episode with log / without (all costs); share = log_step replayed hot / episode step;")
    lines.append("B/step = uncompressed bytes per step in a chunk; zstd = compression ratio of the chunks")
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> None:
    """Prints the logging cost of the robots given on the command line (default: all)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("robots", nargs="*", help="robots to measure (default: all)")
    parser.add_argument("--controller", default="pd_gravity", help="the law whose signals are logged")
    parser.add_argument("--steps", type=int, default=5000, help="control steps per episode")
    parser.add_argument("--repeats", type=int, default=3, help="runs of each figure; the fastest counts")
    args = parser.parse_args(argv)
    results = {robot: measure_logging(robot, args.controller, args.steps, args.repeats)
               for robot in (args.robots or list(ROBOTS))}  # fmt: skip
    print(format_logging(results, args.controller))


if __name__ == "__main__":
    main()
