"""Runs a suite: episodes in parallel processes, a progress bar, one CSV row per episode as it finishes.

Rows are appended and flushed one by one, so an interrupted suite keeps what it finished, and a re-run skips
the episodes whose configuration (``config_id``) is already in the CSV.
"""

from __future__ import annotations

import csv
import json
import traceback
from collections.abc import Iterator
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Any

from tqdm import tqdm

from armbench.benchmarks.episode import RunConfig, run_episode
from armbench.benchmarks.metrics import METRIC_UNITS, rms_error_per_joint
from armbench.benchmarks.suite import Episode, Suite

ID_COLUMNS = ["robot", "controller", "label", "task", "scenario", "seed"]
COLUMNS = ID_COLUMNS + list(METRIC_UNITS) + ["rms_error_per_joint", "joint_units", "diverged", "reason", "steps",
                                              "error", "config_id"]  # fmt: skip


def results_path(output_dir: Path, suite: Suite) -> Path:
    """Returns the CSV path of a suite's results."""
    return output_dir / f"{suite.name}.csv"


def read_rows(path: Path) -> list[dict[str, str]]:
    """Returns the rows of a results CSV (empty if it does not exist)."""
    if not path.exists():
        return []
    with path.open(newline="") as handle:
        return list(csv.DictReader(handle))


def run_one(config: dict[str, Any], label: str, log_path: str | None) -> dict[str, Any]:
    """Runs one episode in a worker and returns its CSV row; an unexpected error becomes the row's error."""
    run_config = RunConfig.from_dict(config)
    row: dict[str, Any] = {key: config[key] for key in ID_COLUMNS if key in config}
    row.update(label=label, config_id=run_config.config_id)
    try:
        result = run_episode(run_config, log_path=log_path)
    except Exception as error:  # one broken episode must not take the suite down; the row says why
        row.update(error=f"{type(error).__name__}: {error}", diverged="")
        row["reason"] = traceback.format_exc(limit=-3).strip().splitlines()[-1]
        return row
    row.update(result.metrics, diverged=result.diverged, reason=result.reason, steps=result.steps, error="")
    if result.steps:
        history = result.history
        per_joint = rms_error_per_joint(history.q, history.q_ref)
        row["rms_error_per_joint"] = json.dumps([float(f"{v:.6g}") for v in per_joint])
    row["joint_units"] = " ".join(result.joint_units)
    return row


def run_suite(
    suite: Suite, output_dir: Path, jobs: int = 1, log_dir: Path | None = None, progress: bool = True
) -> Path:
    """Runs the suite's unfinished episodes and returns the path of the results CSV.

    Args:
        suite: the suite.
        output_dir: where ``<suite>.csv`` goes (created if needed).
        jobs: worker processes (1 runs in this process).
        log_dir: if given, each episode is logged to ``<log_dir>/<config_id>.mcap``.
        progress: show a progress bar.
    """
    output_dir.mkdir(parents=True, exist_ok=True)
    path = results_path(output_dir, suite)
    done = {row["config_id"] for row in read_rows(path) if not row.get("error")}
    todo = [episode for episode in suite.episodes() if episode.config.config_id not in done]
    if log_dir is not None:
        log_dir.mkdir(parents=True, exist_ok=True)
    _rewrite_for_appending(path)
    with path.open("a", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=COLUMNS)
        if handle.tell() == 0:
            writer.writeheader()
        bar = tqdm(total=len(todo), desc=f"suite {suite.name}", unit="episode", disable=not progress)
        for row in _results(todo, jobs, log_dir):
            writer.writerow({key: row.get(key, "") for key in COLUMNS})
            handle.flush()
            bar.update()
        bar.close()
    return path


def _rewrite_for_appending(path: Path) -> None:
    """Rewrites the results CSV, if needed, so that new rows can be appended to it.

    Rows of episodes that raised are dropped (a re-run tries them again), and a CSV written with other
    columns (an older armbench) is rewritten under the current header, so appended rows line up.
    """
    if not path.exists():
        return
    with path.open(newline="") as handle:
        header = next(csv.reader(handle), [])
    rows = read_rows(path)
    if header == COLUMNS and not any(row.get("error") for row in rows):
        return
    with path.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=COLUMNS, extrasaction="ignore")
        writer.writeheader()
        writer.writerows({key: row.get(key, "") for key in COLUMNS} for row in rows if not row.get("error"))


def _results(todo: list[Episode], jobs: int, log_dir: Path | None) -> Iterator[dict[str, Any]]:
    """Yields the rows of the episodes as they finish."""

    def log_path(episode: Episode) -> str | None:
        return str(log_dir / f"{episode.config.config_id}.mcap") if log_dir is not None else None

    if jobs <= 1:
        for episode in todo:
            yield run_one(episode.config.to_dict(), episode.label, log_path(episode))
        return
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        futures = [pool.submit(run_one, e.config.to_dict(), e.label, log_path(e)) for e in todo]
        for future in as_completed(futures):
            yield future.result()
