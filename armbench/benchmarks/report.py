"""The report of a suite: markdown tables with intervals and paired comparisons, and heat maps, from its rows.

Per robot: a tracking table (moving tasks: the RMS joint error of the revolute joints in rad for joint-space
tasks, the tool's RMS position error in mm for task-space paths), the same for the prismatic joints (m) where
the robot has them, a set-point table (overshoot, settling time, steady-state error) and the paired comparison
of every law with the suite's baseline law on the same seeds. Cells with randomness show mean ± the half
width of the 95 % interval over their seeds; deterministic cells ran once and are marked so.
"""

from __future__ import annotations

import math
import warnings
from collections import defaultdict
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # reports are files; never open a window
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from armbench.benchmarks.comparison import mean_interval, paired_comparison  # noqa: E402
from armbench.benchmarks.metrics import METRICS  # noqa: E402
from armbench.benchmarks.suite import Suite  # noqa: E402
from armbench.benchmarks.table import Cell, Table, mark_best, markdown_table, transpose  # noqa: E402
from armbench.envs.tasks import TASKS, CartesianPath  # noqa: E402

SET_POINT_METRICS = (("overshoot", "overshoot %"), ("settling_time", "settling s"),
                     ("steady_state_error_rad", "steady-state rad"))  # fmt: skip


def headline_metric(task: str, prismatic: bool = False) -> str:
    """Returns the metric a task's tracking is judged by.

    That is the tool's RMS error in mm on task-space paths, else the RMS joint error (rad for the revolute
    joints; m for the prismatic ones if ``prismatic``).
    """
    if prismatic:
        return "rms_error_m"
    cls = TASKS.get(task)
    return "tool_rms_error_mm" if cls is not None and issubclass(cls, CartesianPath) else "rms_error_rad"


def _tracking_tasks(tasks: list[str]) -> list[str]:
    """Returns the tasks whose reference moves (tracking), in registry order: not the pure steps."""
    return [task for task in tasks if task != "step" and task != "pose_step"]


def _set_point_tasks(tasks: list[str]) -> list[str]:
    """Returns the set-point tasks."""
    return [task for task in tasks if getattr(TASKS.get(task), "set_point", False)]


def _value(row: dict[str, str], key: str) -> float:
    """Returns a row's metric as a float: NaN when diverged, failed or absent; inf when it was never reached.

    A metric stored as NaN (a settling time when a joint never settled) ranks below every value reached.
    """
    if row.get("error") or row.get("diverged") == "True" or row.get(key, "") in ("", None):
        return float("nan")
    value = float(row[key])
    return float("inf") if math.isnan(value) else value


class _Cells:
    """The rows of one robot grouped by (label, scenario, task), in the suite's order."""

    def __init__(self, rows: list[dict[str, str]], suite: Suite) -> None:
        self.groups: dict[tuple[str, str, str], list[dict[str, str]]] = defaultdict(list)
        for row in rows:
            self.groups[(row["label"], row["scenario"], row["task"])].append(row)
        present = {label for label, _, _ in self.groups}
        self.labels = [entry.label for entry in suite.controllers if entry.label in present]
        order = {name: i for i, name in enumerate(suite.scenarios)}
        self.columns = sorted({(scenario, task) for _, scenario, task in self.groups},
                              key=lambda c: (order.get(c[0], 99), list(TASKS).index(c[1]) if c[1] in TASKS else 99))
        self.baseline_label = next((entry.label for entry in suite.controllers if entry.name == suite.baseline), None)

    def values(self, label: str, column: tuple[str, str], key: str) -> tuple[np.ndarray, list[int]]:
        """Returns a cell's metric per seed (NaN where diverged or missing) and the seeds, in seed order."""
        rows = sorted(self.groups.get((label, *column), []), key=lambda row: int(row["seed"] or 0))
        return np.array([_value(row, key) for row in rows]), [int(row["seed"] or 0) for row in rows]


def _format(value: float) -> str:
    """Returns a number for a table: 3 significant digits, exponent notation below 0.01."""
    if not math.isfinite(value):
        return "–" if math.isnan(value) else str(value)
    return f"{value:.2e}" if 0 < abs(value) < 0.01 else f"{value:.3g}"


def _cell(values: np.ndarray) -> Cell:
    """Returns a table cell: mean ± half width (or D when any seed diverged), sorted by the mean."""
    if not len(values):
        return Cell("", float("nan"))
    if np.isnan(values).any():
        return Cell(f"D ({int(np.isnan(values).sum())}/{len(values)})", float("nan"))
    if np.isinf(values).any():  # never reached (a joint that never settled)
        unreached = int(np.isinf(values).sum())
        return Cell("–" if unreached == len(values) else f"– ({unreached}/{len(values)})", float("inf"))
    interval = mean_interval(values)
    if interval.count == 1:
        return Cell(f"{_format(interval.mean)}¹", interval.mean)
    return Cell(f"{_format(interval.mean)} ± {_format(interval.half_width)}", interval.mean)


def _table(cells: _Cells, columns: list[tuple[str, str, str]], anchor: str, title: str, note: str) -> list[Table]:
    """Returns a table (none without columns): a row per law, a column per (scenario, task, metric); best = lowest."""
    if not columns:
        return []
    values = mark_best([[_cell(cells.values(label, (s, t), key)[0]) for label in cells.labels] for s, t, key in
                          columns])  # fmt: skip
    header = [("controller",)] + [(s, t, METRICS[key].unit if key in METRICS else key) for s, t, key in columns]
    return [Table(anchor, title, note, tuple(header), transpose([[Cell(label) for label in cells.labels], *values]))]


def _ratio_cell(cells: _Cells, label: str, column: tuple[str, str, str]) -> Cell:
    """Returns the paired comparison of a law with the baseline in one column, sorted by the ratio."""
    scenario, task, key = column
    law, law_seeds = cells.values(label, (scenario, task), key)
    reference, reference_seeds = cells.values(cells.baseline_label, (scenario, task), key)
    common = sorted(set(law_seeds) & set(reference_seeds))
    if not common:
        return Cell("", float("nan"))
    law_values = np.array([law[law_seeds.index(seed)] for seed in common])
    reference_values = np.array([reference[reference_seeds.index(seed)] for seed in common])
    try:
        result = paired_comparison(law_values, reference_values)
    except ValueError:
        return Cell("D", float("nan"))
    if result.count == 1:
        return Cell(f"{_format(result.ratio)}¹", result.ratio)
    return Cell(f"{_format(result.ratio)} [{_format(result.ratio_low)}, {_format(result.ratio_high)}], wins "
                f"{result.win_rate:.0%}", result.ratio)  # fmt: skip


def _comparison_table(cells: _Cells, columns: list[tuple[str, str, str]]) -> list[Table]:
    """Returns the paired comparison of every law with the baseline on the tracking columns (none without one)."""
    base = cells.baseline_label
    if base is None or not columns:
        return []
    header = [("controller",)] + [(s, t) for s, t, _ in columns]
    rows = [(Cell(label), *(_ratio_cell(cells, label, column) for column in columns)) for label in cells.labels
            if label != base]  # fmt: skip
    return [Table("comparison", f"Against `{base}`, paired on the same seeds",
                  "Geometric mean over the seeds of the law's value / the baseline's, with its 95 % interval when "
                  "there are several seeds, and the win rate (seeds on which the law is better); below 1: better.",
                  tuple(header), tuple(rows))]  # fmt: skip


def robot_tables(rows: list[dict[str, str]], robot: str, suite: Suite) -> list[Table]:
    """Returns the tables of one robot: tracking, prismatic joints, set points, paired comparison (those that apply)."""
    robot_rows = [row for row in rows if row["robot"] == robot]
    if not robot_rows:
        return []
    cells = _Cells(robot_rows, suite)
    tasks = list(dict.fromkeys(task for _, task in cells.columns))
    tracking = [(s, t, headline_metric(t)) for s, t in cells.columns if t in _tracking_tasks(tasks)]
    units = next((row.get("joint_units", "") for row in robot_rows if row.get("joint_units")), "").split()
    tables = _table(cells, tracking, "tracking", "Tracking", "RMS joint error of the revolute joints (rad) on "
                    "joint-space tasks, the tool's RMS position error (mm) on task-space paths. Mean ± half the 95 % "
                    "interval over the seeds; ¹ a deterministic cell (one run); **bold** the lowest mean; D diverged.")
    if "m" in units:
        prismatic = [(s, t, "rms_error_m") for s, t in cells.columns if t in _tracking_tasks(tasks)]
        tables += _table(cells, prismatic, "prismatic", "Prismatic joints",
                         "RMS error of the prismatic joints (the rail), m.")  # fmt: skip
    set_points = [(s, t, key) for s, t in cells.columns if t in _set_point_tasks(tasks) for key, _ in
                  SET_POINT_METRICS]  # fmt: skip
    tables += _table(cells, set_points, "set-points", "Set points", "Worst joint's overshoot (% of its step), settling "
                     "time into 2 % of the step (s; – if a joint never settles) and steady-state error (rad).")
    return tables + _comparison_table(cells, tracking)


def preamble(rows: list[dict[str, str]], suite: Suite) -> list[str]:
    """Returns the report's opening paragraphs: the suite's description, the versions, the episodes and seeds."""
    versions = sorted({(row.get("armbench_version"), row.get("mujoco_version"), row.get("code_hash")) for row in rows})
    random_cells = [row for row in rows if int(row.get("seed") or 0) > 0]
    return [suite.description] + [f"Results of armbench {a}, MuJoCo {m}, code {c}." for a, m, c in versions] + [
        f"{len(rows)} episodes; cells with randomness ran seeds {list(suite.seeds)}"
        + ("" if random_cells else " (none in this suite)") + ", deterministic cells the first only."]  # fmt: skip


def robots(rows: list[dict[str, str]]) -> list[str]:
    """Returns the robots of the rows, in order of appearance."""
    return list(dict.fromkeys(row["robot"] for row in rows))


def write_markdown(rows: list[dict[str, str]], suite: Suite, path: Path) -> Path:
    """Writes the suite's markdown report to path and returns path."""
    lines = [f"# armbench suite `{suite.name}`", ""]
    for paragraph in preamble(rows, suite):
        lines += [paragraph, ""]
    for robot in robots(rows):
        lines += [f"### {robot}", ""]
        for table in robot_tables(rows, robot, suite):
            lines += markdown_table(table)
    lines += markdown_table(episode_table(rows), level=2)
    Path(path).write_text("\n".join(lines) + "\n")
    return Path(path)


_EPISODE_COLUMNS = [("rms_error_rad", "RMS err rad", 1.0), ("rms_error_m", "RMS err m", 1.0),
                    ("tool_rms_error_mm", "tool RMS mm", 1.0), ("settling_time", "settling s", 1.0),
                    ("saturation_ratio", "saturated", 1.0), ("chattering", "chattering 1/s", 1.0),
                    ("act_time_mean", "act µs", 1e6)]  # fmt: skip


def _number_cell(text: str | None, scale: float) -> Cell:
    """Returns a cell of a CSV number times scale (empty when absent), sorted by its value."""
    if text in ("", None):
        return Cell("", float("nan"))
    value = float(text) * scale
    return Cell(_format(value), value)


def episode_table(rows: list[dict[str, str]]) -> Table:
    """Returns the table of every episode, with the result key of each row's log."""
    header = ["robot", "scenario", "task", "controller", "seed"] + [title for _, title, _ in _EPISODE_COLUMNS]
    key = lambda row: (row["robot"], row["scenario"], row["task"], row["label"], int(row["seed"] or 0))  # noqa: E731
    table_rows = []
    ordered = sorted(rows, key=key)
    for row in ordered:
        cells = [Cell(row[name]) for name in ("robot", "scenario", "task", "label")]
        cells += [Cell(row["seed"], float(row["seed"] or 0))]
        cells += [_number_cell(row.get(name), scale) for name, _, scale in _EPISODE_COLUMNS]
        status = ("error: " + row["error"]) if row.get("error") else ("yes: " + row["reason"]
                                                                        if row.get("diverged") == "True" else "")
        table_rows.append((*cells, Cell(status)))
    return Table("episodes", "Every episode", "", tuple((title,) for title in header + ["diverged"]),
                 tuple(table_rows), tuple(row.get("result_key") or None for row in ordered))  # fmt: skip


def write_plots(rows: list[dict[str, str]], suite: Suite, output_dir: Path) -> dict[str, Path]:
    """Writes one heat map per robot of the tracking table (log10 of each law's mean over the column's best).

    Returns:
        the path of each robot's heat map, ``<output_dir>/<suite>_<robot>.png``, by robot.
    """
    paths = {}
    for robot in dict.fromkeys(row["robot"] for row in rows if not row.get("error")):
        cells = _Cells([row for row in rows if row["robot"] == robot], suite)
        tasks = list(dict.fromkeys(task for _, task in cells.columns))
        columns = [(s, t, headline_metric(t)) for s, t in cells.columns if t in _tracking_tasks(tasks)]
        if not cells.labels or not columns:
            continue
        means = np.array([[_cell(cells.values(label, (s, t), key)[0]).sort for s, t, key in columns]
                          for label in cells.labels])  # fmt: skip
        with warnings.catch_warnings():  # an all-diverged column has no best: it stays NaN
            warnings.simplefilter("ignore", RuntimeWarning)
            relative = np.log10(means / np.nanmin(means, axis=0))
        figure, axes = plt.subplots(figsize=(2.0 + 1.05 * len(columns), 1.2 + 0.36 * len(cells.labels)))
        image = axes.imshow(relative, cmap="viridis_r", aspect="auto")
        for (i, j), value in np.ndenumerate(means):
            axes.text(j, i, "D" if np.isnan(value) else f"{value:.1e}", ha="center", va="center", fontsize=7,
                      color="white" if np.isnan(value) or relative[i, j] > np.nanmean(relative) else "black")
        axes.set_xticks(range(len(columns)), [f"{t}\n{s}\n{METRICS[k].unit}" for s, t, k in columns], fontsize=8)
        axes.set_yticks(range(len(cells.labels)), cells.labels, fontsize=8)
        figure.colorbar(image, ax=axes, label="log10(mean / best in the column)")
        axes.set_title(f"{robot}: suite {suite.name} (D: diverged)", fontsize=10)
        figure.tight_layout()
        path = Path(output_dir) / f"{suite.name}_{robot}.png"
        figure.savefig(path, dpi=120, bbox_inches="tight")  # a narrow table's colour bar label would be cut
        plt.close(figure)
        paths[robot] = path
    return paths
