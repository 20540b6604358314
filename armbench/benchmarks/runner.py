"""Runs a list of episodes (a suite's, a sweep's): parallel processes, a progress bar, one CSV row per episode.

Each finished episode is appended to the results file at once (see ``armbench.benchmarks.results`` for what
that file guarantees), so an interrupted run keeps what it finished and a re-run does only the rest. The
workers watch their parent: if it dies, even by SIGKILL, they exit within a second instead of running on.
"""

from __future__ import annotations

import json
import multiprocessing
import os
import signal
import threading
import time
import traceback
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from tqdm import tqdm

from armbench.benchmarks.episode import RunConfig, run_episode
from armbench.benchmarks.results import ID_COLUMNS, ResultsFile, check_name, model_hash, provenance, result_key
from armbench.benchmarks.suite import Episode


def results_path(output_dir: Path, name: str) -> Path:
    """Returns the CSV path of a suite's or sweep's results (the name must be a plain file name)."""
    return Path(output_dir) / f"{check_name(name)}.csv"


def run_one(config: dict[str, Any], label: str, log_path: str | None) -> dict[str, Any]:
    """Runs one episode in a worker and returns its CSV row; an unexpected error becomes the row's error."""
    run_config = RunConfig.from_dict(config)
    row: dict[str, Any] = {key: config[key] for key in ID_COLUMNS if key in config}
    row.update(label=label, result_key=result_key(run_config.to_dict()), **provenance())
    try:
        result = run_episode(run_config, log_path=log_path)
    except Exception as error:  # one broken episode must not take the run down; the row says why
        row.update(error=f"{type(error).__name__}: {error}", diverged="")
        row["reason"] = traceback.format_exc(limit=-3).strip().splitlines()[-1]
        return row
    row.update(result.metrics, diverged=result.diverged, reason=result.reason, steps=result.steps, error="")
    row.update(joint_units=" ".join(result.joint_units), plant_hash=model_hash(result.plant_model),
               gains=json.dumps(result.gains, sort_keys=True))  # fmt: skip
    return row


def run_episodes(
    episodes: list[Episode],
    path: Path,
    jobs: int = 1,
    log_dir: Path | None = None,
    progress: bool = True,
    description: str = "episodes",
) -> list[dict[str, str]]:
    """Runs the episodes whose results are not in the file yet and returns the file's rows for all of them.

    Args:
        episodes: what to run.
        path: the results CSV (created, resumed, or moved aside when stale: ``ResultsFile``).
        jobs: worker processes (1 runs in this process).
        log_dir: if given, each episode is logged to ``<log_dir>/<result_key>.mcap``.
        progress: show a progress bar.
        description: the progress bar's label.

    Raises:
        ResultsFileError: when another run holds the file, or it is not armbench's.
    """
    if jobs < 1:
        raise ValueError(f"jobs must be >= 1, got {jobs}")
    keyed = [(result_key(episode.config.to_dict()), episode) for episode in episodes]
    with ResultsFile(path) as results:
        done = results.done_keys()
        todo = [(key, episode) for key, episode in keyed if key not in done]
        if log_dir is not None:
            log_dir.mkdir(parents=True, exist_ok=True)
        with tqdm(total=len(todo), desc=description, unit="episode", disable=not progress) as bar:
            for row in _results(todo, jobs, log_dir):
                results.append(row)
                bar.update()
        latest = {row["result_key"]: row for row in results.rows}
    return [latest[key] for key, _ in keyed if key in latest]


def _results(todo: list[tuple[str, Episode]], jobs: int, log_dir: Path | None) -> Iterator[dict[str, Any]]:
    """Yields the rows of the episodes as they finish."""
    tasks = [(episode.config.to_dict(), episode.label, str(log_dir / f"{key}.mcap") if log_dir else None)
             for key, episode in todo]  # fmt: skip
    if jobs <= 1:
        for task in tasks:
            yield run_one(*task)
        return
    pool = multiprocessing.Pool(jobs, initializer=_watch_parent, initargs=(os.getpid(),))
    try:
        yield from pool.imap_unordered(_run_task, tasks)
    except BaseException:  # an error, Ctrl-C, or the consumer stopped: the episodes in flight are dropped
        pool.terminate()
        pool.join()
        raise
    pool.close()
    pool.join()


def _run_task(task: tuple[dict[str, Any], str, str | None]) -> dict[str, Any]:
    """Runs ``run_one`` on a (config, label, log path) tuple (the form a process pool passes)."""
    return run_one(*task)


def _watch_parent(parent: int) -> None:
    """Makes a worker exit when its parent process is gone (polled once a second).

    A forked worker inherits the command line's signal handlers: SIGTERM (how ``Pool.terminate`` stops it) must
    end it at once, not raise SystemExit inside the pool's machinery, and Ctrl-C is the parent's to handle.
    """
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.signal(signal.SIGINT, signal.SIG_IGN)

    def watch() -> None:
        while True:
            time.sleep(1.0)
            if os.getppid() != parent:
                os._exit(1)

    threading.Thread(target=watch, daemon=True).start()
