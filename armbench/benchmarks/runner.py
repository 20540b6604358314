"""Runs a list of episodes (a suite's, a sweep's): parallel workers, a progress bar, one CSV row per episode.

Each finished episode is appended to the results file at once (see ``armbench.benchmarks.results`` for what
that file guarantees), so an interrupted run keeps what it finished and a re-run does only the rest.

Executors (``EXECUTORS``), one function each, all yielding the rows of ``run_one`` as episodes finish:

- ``process``: this process for one job, else a pool of worker processes on this machine. The workers watch
  their parent: if it dies, even by SIGKILL, they exit within a second instead of running on.
- ``ray``: Ray tasks (``pip install "armbench[ray]"``) on the cluster at ``address``, or on a local Ray
  instance started for the run (``jobs`` CPUs) when there is none. Every node needs the same armbench (a row
  computed by other code would carry another ``code_hash``: the run stops with an error saying so). Ray leaves
  native threads in the calling process: fork no process pool from it afterwards (the command line exits).

An episode that raises becomes a row with its ``error``; a worker that dies (killed, out of memory) costs its
episode only, whose row says so.
"""

from __future__ import annotations

import json
import multiprocessing
import os
import signal
import threading
import time
import traceback
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from tqdm import tqdm

from armbench.benchmarks.episode import RunConfig, run_episode
from armbench.benchmarks.results import ID_COLUMNS, ResultsFile, check_name, model_hash, provenance, result_key
from armbench.benchmarks.suite import Episode


class ExecutorError(ValueError):
    """An executor that cannot run here: Ray not installed, or a cluster that runs other armbench code."""


def results_path(output_dir: Path, name: str) -> Path:
    """Returns the CSV path of a suite's or sweep's results (the name must be a plain file name)."""
    return Path(output_dir) / f"{check_name(name)}.csv"


def _row_of(config: dict[str, Any], label: str) -> dict[str, Any]:
    """Returns the identity and provenance columns of an episode's row (as this process computes them)."""
    row: dict[str, Any] = {key: config[key] for key in ID_COLUMNS if key in config}
    row.update(label=label, result_key=result_key(RunConfig.from_dict(config).to_dict()), **provenance())
    return row


def run_one(config: dict[str, Any], label: str, log_path: str | None) -> dict[str, Any]:
    """Runs one episode in a worker and returns its CSV row; an unexpected error becomes the row's error."""
    run_config = RunConfig.from_dict(config)
    row = _row_of(config, label)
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
    executor: str = "process",
    address: str | None = None,
) -> list[dict[str, str]]:
    """Runs the episodes whose results are not in the file yet and returns the file's rows for all of them.

    Args:
        episodes: what to run.
        path: the results CSV (created, resumed, or moved aside when stale: ``ResultsFile``).
        jobs: worker processes (1 runs in this process); with ``ray`` and no cluster, the local instance's CPUs.
        log_dir: if given, each episode is logged to ``<log_dir>/<result_key>.mcap`` (with ``ray``, a folder
            every node can write to).
        progress: show a progress bar.
        description: the progress bar's label.
        executor: one of ``EXECUTORS`` (see the module docstring).
        address: the Ray cluster's address (``ray`` only; None: ``RAY_ADDRESS``, else a local instance).

    Raises:
        ResultsFileError: when another run holds the file, or it is not armbench's.
        ValueError: for jobs below 1, an unknown executor (the message lists them), or an address without ray.
        ExecutorError: when the ``ray`` executor is asked for and Ray is not installed, or the cluster runs other
            armbench code.
    """
    if jobs < 1:
        raise ValueError(f"jobs must be >= 1, got {jobs}")
    if executor not in EXECUTORS:
        raise ValueError(f"unknown executor {executor!r}; valid executors: {', '.join(EXECUTORS)}")
    if address is not None and executor != "ray":
        raise ValueError(f"an address ({address!r}) is for the ray executor, not {executor!r}")
    keyed = [(result_key(episode.config.to_dict()), episode) for episode in episodes]
    with ResultsFile(path) as results:
        done = results.done_keys()
        todo = [(key, episode) for key, episode in keyed if key not in done]
        if log_dir is not None:
            log_dir.mkdir(parents=True, exist_ok=True)
        with tqdm(total=len(todo), desc=description, unit="episode", disable=not progress) as bar:
            for row in _results(todo, jobs, log_dir, executor, address):
                results.append(row)
                bar.update()
        latest = {row["result_key"]: row for row in results.rows}
    return [latest[key] for key, _ in keyed if key in latest]


Task = tuple[dict[str, Any], str, str | None]  # (configuration, label, log path): what a worker gets


def _results(
    todo: list[tuple[str, Episode]],
    jobs: int,
    log_dir: Path | None,
    executor: str = "process",
    address: str | None = None,
) -> Iterator[dict[str, Any]]:
    """Yields the rows of the episodes as they finish, from the executor's function."""
    tasks = [(episode.config.to_dict(), episode.label, str(log_dir / f"{key}.mcap") if log_dir else None)
             for key, episode in todo]  # fmt: skip
    if not tasks:  # nothing to do: no executor to start (a resumed run that is complete starts no Ray)
        return
    yield from EXECUTORS[executor](tasks, jobs, address)


def _process_results(tasks: list[Task], jobs: int, address: str | None = None) -> Iterator[dict[str, Any]]:
    """Runs the tasks here (one job) or in a pool of ``jobs`` worker processes that watch this one."""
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


def _ray_results(tasks: list[Task], jobs: int, address: str | None = None) -> Iterator[dict[str, Any]]:
    """Runs each task as a Ray task (one CPU each) on the cluster at ``address``, or on a local instance."""
    try:
        import ray
    except ImportError:
        raise ExecutorError('the ray executor needs Ray: pip install "armbench[ray]"') from None
    started = not ray.is_initialized()
    if started:
        # A local instance gets `jobs` CPUs; a cluster schedules the tasks on all of its own.
        local = address is None and not os.environ.get("RAY_ADDRESS")
        ray.init(address=address, num_cpus=jobs if local else None, include_dashboard=False if local else None,
                 logging_level="ERROR", log_to_driver=False)  # fmt: skip
    remote = ray.remote(num_cpus=1, max_retries=0)(_run_task)  # a crashed episode is reported, not rerun
    pending = {remote.remote(task): task for task in tasks}
    code = provenance()["code_hash"]
    try:
        while pending:
            done, _ = ray.wait(list(pending), num_returns=1)
            task = pending.pop(done[0])
            try:
                row = ray.get(done[0])
            except Exception as error:  # the worker died (killed, out of memory) or Ray lost the task
                row = _row_of(task[0], task[1])
                first_line = (str(error).strip().splitlines() or [""])[0]
                row.update(error=f"{type(error).__name__}: {first_line}", diverged="")
                row["reason"] = "the Ray task failed before the episode returned a row"
            if row.get("code_hash") != code:
                raise ExecutorError(
                    f"a Ray worker runs armbench code {row.get('code_hash')}, this machine {code}: install the "
                    "same armbench on every node"
                )
            yield row
    finally:  # after an error or Ctrl-C the episodes in flight are dropped, as with the process pool
        for ref in pending:
            ray.cancel(ref, force=True)
        if started:
            ray.shutdown()


EXECUTORS: dict[str, Callable[[list[Task], int, str | None], Iterator[dict[str, Any]]]] = {
    "process": _process_results,
    "ray": _ray_results,
}


def _run_task(task: Task) -> dict[str, Any]:
    """Runs ``run_one`` on a (config, label, log path) tuple (the form a process pool or Ray passes)."""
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
