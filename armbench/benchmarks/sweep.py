"""Graded robustness sweeps: one scenario parameter varied over levels, every law and seed, a success fraction.

A sweep (double_pendulum's robustness benchmark, for arms) runs a robot, a task and several laws at each
level of one scenario parameter (``model_error.size``, ``delay.periods``, ``sensor_noise.velocity``, ...), on
several seeds. An episode succeeds when it did not diverge and its metric is at most the sweep's threshold;
a law's success fraction over the sweep's levels and seeds is its score for that sweep, and a sweep set (a
TOML file like the suites) gives each law a robustness score, the mean of its success fractions over the
sweeps. The default metric is the task's headline (the tool's RMS error in mm on task-space paths, the
revolute joints' RMS error in rad otherwise) with the threshold ``DEFAULT_THRESHOLDS`` gives it.

A sweep set file:

```toml
name = "robustness"
robot = "puma560"
task = "circle"
controllers = ["pd_gravity", "computed_torque", "adaptive"]
seeds = [0, 1, 2, 3, 4]
[[sweeps]]
vary = "model_error.size"
levels = "0:0.5:6"       # start:stop:count, or a list of numbers
metric = "tool_rms_error_mm"   # optional (default: the task's headline)
threshold = 1.0                # optional (default: DEFAULT_THRESHOLDS[metric])
```
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from armbench import checks  # noqa: E402
from armbench.benchmarks.comparison import mean_interval  # noqa: E402
from armbench.benchmarks.episode import RunConfig  # noqa: E402
from armbench.benchmarks.metrics import METRICS  # noqa: E402
from armbench.benchmarks.report import headline_metric  # noqa: E402
from armbench.benchmarks.results import check_name  # noqa: E402
from armbench.benchmarks.suite import (  # noqa: E402
    SUITES_DIR,
    Episode,
    cell_is_random,
    check_episode_length,
    read_toml,
)
from armbench.benchmarks.table import Cell, Table, mark_best, transpose  # noqa: E402
from armbench.controllers import get_controller_class  # noqa: E402
from armbench.envs.robots import get_robot  # noqa: E402
from armbench.envs.scenarios import get_scenario, scenario_parameters, with_level  # noqa: E402
from armbench.envs.tasks import TASKS  # noqa: E402

SWEEPS_DIR = SUITES_DIR.parent / "sweeps"
# The most levels of one sweep: far beyond use (the shipped set has 6), small enough that a typo in a count
# does not build millions of episodes.
MAX_LEVELS = 1000
# What success means by default, per metric: the tool within 5 mm RMS of its path (a tenth of the default
# circles' radius), the revolute joints within 0.02 rad (about 1 degree) RMS.
DEFAULT_THRESHOLDS = {"tool_rms_error_mm": 5.0, "rms_error_rad": 0.02, "rms_error_m": 0.005}


def parse_levels(text: str | Sequence[float]) -> tuple[float, ...]:
    """Returns the levels of ``start:stop:count`` (inclusive, evenly spaced) or of a list of numbers.

    Raises:
        ValueError: for a malformed text, a count outside [1, MAX_LEVELS], or a level that is not a finite number.
    """
    if isinstance(text, str):
        parts = text.split(":")
        try:
            if len(parts) != 3:
                raise ValueError
            start, stop, count = float(parts[0]), float(parts[1]), int(parts[2])
        except ValueError:
            raise ValueError(f"levels {text!r} must look like START:STOP:COUNT, e.g. 0:0.5:6") from None
        if not 1 <= count <= MAX_LEVELS:
            raise ValueError(f"levels {text!r}: the count must be in [1, {MAX_LEVELS}]")
        if not (math.isfinite(start) and math.isfinite(stop)):
            raise ValueError(f"levels {text!r} must be finite numbers")
        levels = np.linspace(start, stop, count) if count > 1 else np.array([start])
    elif isinstance(text, (list, tuple, np.ndarray)) and 1 <= len(text) <= MAX_LEVELS:
        levels = checks.numbers(text, "levels")
    else:
        raise ValueError(f"levels must be START:STOP:COUNT or a list of 1 to {MAX_LEVELS} numbers, got {text!r}")
    return tuple(float(f"{level:.12g}") for level in levels)


@dataclass(frozen=True)
class Sweep:
    """One graded sweep.

    Attributes:
        robot, task: what runs.
        controllers: the laws compared.
        vary: ``kind.parameter`` of the scenario parameter that takes the levels.
        levels: its values.
        seeds: seeds per level and law.
        base_scenario: the condition the varied parameter is added to (``nominal``: only the sweep's).
        metric: the metric judged (a registered metric name).
        threshold: an episode succeeds when it did not diverge and its metric is <= this, in the metric's unit.
        duration: episode length, s (None: the task's).
    """

    robot: str
    task: str
    controllers: tuple[str, ...]
    vary: str
    levels: tuple[float, ...]
    seeds: tuple[int, ...] = (0, 1, 2, 3, 4)
    base_scenario: str = "nominal"
    metric: str | None = None
    threshold: float | None = None
    duration: float | None = None

    def __post_init__(self) -> None:
        """Checks every name and value and fills the metric and threshold defaults.

        Raises:
            ValueError: naming the bad value.
        """
        for key in ("robot", "task", "vary", "base_scenario"):
            checks.text(getattr(self, key), f"sweep {key}")
        object.__setattr__(self, "controllers", checks.names(list(self.controllers), "sweep controllers"))
        object.__setattr__(self, "seeds", tuple(checks.seed(seed, "a sweep seed") for seed in self.seeds))
        object.__setattr__(self, "levels", tuple(checks.number(level, "a sweep level") for level in self.levels))
        object.__setattr__(self, "duration", checks.optional_number(self.duration, "sweep duration", checks.POSITIVE,
                                                                    "s"))  # fmt: skip
        if self.metric is not None:
            checks.text(self.metric, "sweep metric")
        if self.threshold is not None:
            checks.number(self.threshold, "sweep threshold")
        if len(set(self.seeds)) != len(self.seeds):
            raise ValueError(f"sweep seeds repeat a seed: {list(self.seeds)}")
        get_robot(self.robot)
        if self.task not in TASKS:
            raise ValueError(f"unknown task {self.task!r}; valid tasks: {', '.join(TASKS)}")
        for name in self.controllers:
            get_controller_class(name)
        kind, _, parameter = self.vary.partition(".")
        parameters = scenario_parameters()
        if kind not in parameters or parameter not in parameters[kind]:
            valid = [f"{k}.{p}" for k, entries in parameters.items() for p in entries]
            raise ValueError(f"cannot vary {self.vary!r}; valid scenario parameters: {', '.join(valid)}")
        for level in self.levels:
            get_scenario(with_level(self.base_scenario, self.vary, level))  # every level must be valid
        check_episode_length(self.duration, (self.robot,), tuple(self.scenario(level) for level in self.levels))
        metric = self.metric or headline_metric(self.task)
        if metric not in METRICS:
            raise ValueError(f"unknown metric {metric!r}; valid metrics: {', '.join(METRICS)}")
        threshold = self.threshold if self.threshold is not None else DEFAULT_THRESHOLDS.get(metric)
        if threshold is None or not np.isfinite(threshold):
            raise ValueError(f"metric {metric!r} has no default success threshold; give one (a finite number)")
        object.__setattr__(self, "metric", metric)
        object.__setattr__(self, "threshold", float(threshold))
        if not self.seeds or not self.controllers or not self.levels:
            raise ValueError("a sweep needs at least one controller, level and seed")

    @property
    def name(self) -> str:
        """Returns the results name: sweep_<robot>_<task>_<kind.parameter>."""
        return check_name(f"sweep_{self.robot}_{self.task}_{self.vary}")

    def scenario(self, level: float) -> str:
        """Returns the scenario text of a level."""
        return with_level(self.base_scenario, self.vary, level)

    def episodes(self) -> list[Episode]:
        """Returns every level x law x seed episode; a deterministic level runs its first seed only."""
        return [
            Episode(RunConfig(self.robot, law, self.task, scenario=self.scenario(level), seed=seed,
                              duration=self.duration), law)  # fmt: skip
            for level in self.levels
            for law in self.controllers
            for seed in (self.seeds if cell_is_random(self.scenario(level)) else self.seeds[:1])
        ]


@dataclass(frozen=True)
class SweepSummary:
    """A sweep's outcome per law.

    Attributes:
        sweep: the sweep.
        means, half_widths: the metric's mean and 95 % half width per law and level, shape (laws, levels)
            (NaN where every seed diverged).
        success: the success fraction per law and level, shape (laws, levels).
        score: the success fraction per law over all levels and seeds, shape (laws,).
    """

    sweep: Sweep
    means: np.ndarray
    half_widths: np.ndarray
    success: np.ndarray
    score: np.ndarray


def summarize(sweep: Sweep, rows: list[Mapping[str, str]]) -> SweepSummary:
    """Returns the sweep's summary from its result rows."""
    shape = (len(sweep.controllers), len(sweep.levels))
    means, half, success = np.full(shape, np.nan), np.full(shape, np.nan), np.zeros(shape)
    by_cell: dict[tuple[str, str], list[Mapping[str, str]]] = {}
    for row in rows:
        by_cell.setdefault((row["controller"], row["scenario"]), []).append(row)
    for i, law in enumerate(sweep.controllers):
        for j, level in enumerate(sweep.levels):
            cell = by_cell.get((law, get_scenario(sweep.scenario(level)).name), [])
            values = np.array([_metric(row, sweep.metric) for row in cell])
            ok = np.isfinite(values) & (values <= sweep.threshold)
            success[i, j] = ok.mean() if len(values) else np.nan
            if np.isfinite(values).any():
                interval = mean_interval(values)
                means[i, j], half[i, j] = interval.mean, interval.half_width
    return SweepSummary(sweep, means, half, success, np.nanmean(success, axis=1))


def _metric(row: Mapping[str, str], metric: str) -> float:
    """Returns a row's metric, NaN for a diverged or failed episode."""
    if row.get("error") or row.get("diverged") == "True" or row.get(metric, "") == "":
        return float("nan")
    return float(row[metric])


def describe(summary: SweepSummary) -> list[str]:
    """Returns what a sweep ran and what success means, one line each."""
    sweep = summary.sweep
    return [f"sweep {sweep.robot} / {sweep.task}: {sweep.vary} over {list(sweep.levels)}, {len(sweep.seeds)} seeds",
            f"success: not diverged and {sweep.metric} <= {sweep.threshold:g} {METRICS[sweep.metric].unit}"]


def sweep_table(summary: SweepSummary) -> Table:
    """Returns the per-law table: the score, then per level the metric (mean ± half width) and the success."""
    sweep = summary.sweep
    columns = [[Cell(law) for law in sweep.controllers], [Cell(f"{score:.2f}", score) for score in summary.score]]
    for j in range(len(sweep.levels)):
        column = []
        for i in range(len(sweep.controllers)):
            mean, half = summary.means[i, j], summary.half_widths[i, j]
            text = "diverged" if np.isnan(mean) else f"{mean:.3g}" + ("" if np.isnan(half) else f"±{half:.2g}")
            column.append(Cell(f"{text} ({summary.success[i, j]:.0%})", mean))
        columns.append(column)
    columns = columns[:1] + mark_best(columns[1:2], highest=True) + mark_best(columns[2:])
    header = [("controller",), ("score",)] + [(sweep.vary, f"{level:g}") for level in sweep.levels]
    return Table(f"sweep-{sweep.vary}", f"{sweep.vary}: {sweep.metric} [{METRICS[sweep.metric].unit}] per level",
                 "Per level the mean ± half the 95 % interval over the seeds and, in brackets, the fraction of "
                 "successful episodes; the score is the success fraction over all levels and seeds.",
                 tuple(header), transpose(columns))  # fmt: skip


def format_summary(summary: SweepSummary) -> str:
    """Returns a text table: per law the metric at each level (mean ± half width) and the success fraction."""
    table = sweep_table(summary)
    lines = describe(summary)
    for row in table.rows:
        cells = [f"{header[-1]}: {cell.text}" for header, cell in zip(table.header[2:], row[2:], strict=True)]
        lines.append(f"  {row[0].text:<22} score {row[1].text} | " + " | ".join(cells))
    return "\n".join(lines)


def plot_summary(summary: SweepSummary, path: Path) -> Path:
    """Plots the metric against the level per law with its 95 % interval (log scale); returns the path."""
    sweep = summary.sweep
    figure, axes = plt.subplots(figsize=(7, 4.5))
    levels = np.array(sweep.levels)
    for i, law in enumerate(sweep.controllers):
        mean, half = summary.means[i], np.nan_to_num(summary.half_widths[i])
        line = axes.plot(levels, mean, marker="o", label=f"{law} (score {summary.score[i]:.2f})")[0]
        axes.fill_between(levels, np.maximum(mean - half, 1e-12), mean + half, color=line.get_color(), alpha=0.2)
    axes.axhline(sweep.threshold, color="k", ls="--", lw=1, label=f"success threshold {sweep.threshold:g}")
    axes.set_yscale("log")
    # An interval reaching below zero runs off the bottom of the log axis, which is set by the means.
    means = summary.means[np.isfinite(summary.means) & (summary.means > 0)]
    if means.size:
        upper = np.nanmax(summary.means + np.nan_to_num(summary.half_widths))
        axes.set_ylim(0.3 * min(means.min(), sweep.threshold), 3 * max(upper, sweep.threshold))
    axes.set_xlabel(sweep.vary)
    axes.set_ylabel(f"{sweep.metric} [{METRICS[sweep.metric].unit}]")
    axes.set_title(f"{sweep.robot} / {sweep.task}: mean and 95 % interval over {len(sweep.seeds)} seeds", fontsize=10)
    axes.grid(alpha=0.3, which="both")
    axes.legend(fontsize=7)
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    plt.close(figure)
    return Path(path)


@dataclass(frozen=True)
class SweepSet:
    """Named sweeps over the same robot, task, laws and seeds; each law's robustness score is its mean success."""

    name: str
    sweeps: tuple[Sweep, ...]


def load_sweep_set(name_or_path: str) -> SweepSet:
    """Returns a shipped sweep set by name (``armbench/benchmarks/sweeps/<name>.toml``) or a file by path.

    Raises:
        ValueError: for an unknown set, a malformed file or an invalid entry (the message says which).
    """
    path = Path(name_or_path)
    if not path.suffix:
        path = SWEEPS_DIR / f"{name_or_path}.toml"
        if not path.exists():
            shipped = ", ".join(sorted(p.stem for p in SWEEPS_DIR.glob("*.toml")))
            raise ValueError(f"unknown sweep set {name_or_path!r}; shipped sets: {shipped}")
    return parse_sweep_set(read_toml(path, "sweep set file"), path.stem)


_SET_KEYS = {"name", "robot", "task", "controllers", "seeds", "scenario", "duration", "sweeps"}
_SWEEP_KEYS = {"vary", "levels", "metric", "threshold"}


def parse_sweep_set(raw: Mapping[str, Any], default_name: str = "sweeps") -> SweepSet:
    """Returns the sweep set a parsed TOML table describes (see the module docstring).

    Raises:
        ValueError: naming the key and the bad value.
    """
    checks.table(raw, "a sweep set")
    unknown = sorted(set(raw) - _SET_KEYS)
    if unknown:
        raise ValueError(f"unknown sweep set key(s) {unknown}; valid keys: {sorted(_SET_KEYS)}")
    missing = [key for key in ("robot", "task", "controllers", "sweeps") if key not in raw]
    if missing:
        raise ValueError(f"sweep set lacks {missing}")
    controllers = checks.names(raw["controllers"], "sweep set key 'controllers'")
    seeds = raw.get("seeds", [0, 1, 2, 3, 4])
    if not isinstance(seeds, list) or not seeds:
        raise ValueError(f"sweep set key 'seeds' must be a non-empty list of integers >= 0, got {seeds!r}")
    entries = raw["sweeps"]
    if not isinstance(entries, list) or not entries:
        raise ValueError(f"sweep set key 'sweeps' must be a non-empty list of tables ([[sweeps]]), got {entries!r}")
    sweeps = []
    for number, entry in enumerate(entries, start=1):
        checks.table(entry, f"sweep entry {number}")
        unknown = sorted(set(entry) - _SWEEP_KEYS)
        if unknown or "vary" not in entry or "levels" not in entry:
            raise ValueError(f"sweep entry {number}: needs 'vary' and 'levels'; valid keys: {sorted(_SWEEP_KEYS)}")
        sweeps.append(Sweep(
            robot=raw["robot"], task=raw["task"], controllers=controllers, vary=entry["vary"],
            levels=parse_levels(entry["levels"]), seeds=tuple(seeds), base_scenario=raw.get("scenario", "nominal"),
            metric=entry.get("metric"), threshold=entry.get("threshold"), duration=raw.get("duration"),
        ))  # fmt: skip
    return SweepSet(check_name(checks.text(raw.get("name", default_name), "sweep set key 'name'")), tuple(sweeps))


def robustness_scores(summaries: Sequence[SweepSummary]) -> dict[str, float]:
    """Returns each law's robustness score: the mean of its success fractions over the sweeps."""
    laws = summaries[0].sweep.controllers
    return {law: float(np.mean([summary.score[i] for summary in summaries])) for i, law in enumerate(laws)}


def robustness_table(name: str, summaries: Sequence[SweepSummary]) -> Table:
    """Returns each law's robustness score over the sweeps and its score in each sweep (best: the highest)."""
    scores = robustness_scores(summaries)
    laws = list(summaries[0].sweep.controllers)
    columns = [[Cell(f"{scores[law]:.2f}", scores[law]) for law in laws]]
    columns += [[Cell(f"{summary.score[i]:.2f}", summary.score[i]) for i in range(len(laws))] for summary in summaries]
    header = [("controller",), ("robustness score",)] + [("score", summary.sweep.vary) for summary in summaries]
    return Table("robustness", f"Robustness scores of {name}",
                 f"A law's score in a sweep is its success fraction over the levels and seeds; its robustness score "
                 f"is the mean over the {len(summaries)} sweeps. **Bold**: the highest.",
                 tuple(header), transpose([[Cell(law) for law in laws], *mark_best(columns, highest=True)]))
