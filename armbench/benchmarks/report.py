"""The report of a suite: a markdown table and one plot per robot, from the results CSV."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # reports are files; never open a window
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from armbench.benchmarks.suite import Suite  # noqa: E402
from armbench.envs.tasks import TASKS  # noqa: E402

_TABLE_COLUMNS = [
    ("rms_error", "RMS error", 1.0),
    ("max_error", "max error", 1.0),
    ("final_error", "final error", 1.0),
    ("rms_torque", "RMS torque", 1.0),
    ("peak_torque", "peak torque", 1.0),
    ("saturation_ratio", "saturated", 1.0),
    ("act_time_mean", "act µs", 1e6),
    ("drift", "drift/cycle", 1.0),
]


def _number(text: str, scale: float = 1.0) -> str:
    """Formats a CSV number for the table (blank when absent)."""
    if text in ("", None):
        return ""
    value = float(text) * scale
    return f"{value:.3g}" if math.isfinite(value) else str(value)


def _sort_key(row: dict[str, str]) -> tuple:
    return (row["robot"], row["scenario"], row["task"], row["label"], int(row["seed"] or 0))


def _pivot(rows: list[dict[str, str]], robot: str, suite: Suite) -> list[str]:
    """Returns a markdown table of one robot: a row per controller, a column per scenario/task, RMS error."""
    labels, columns, values = _mean_errors(rows, robot, suite)
    units = next((row.get("joint_units") for row in rows if row["robot"] == robot and row.get("joint_units")), "rad")
    units = " and ".join(dict.fromkeys(units.split()))
    lines = [f"### {robot}", "", f"RMS joint error over the episode, {units}; mean over seeds; **bold** = lowest in "
             "the column; D = diverged (or missing).", ""]  # fmt: skip
    lines.append("| controller | " + " | ".join(f"{scenario}<br>{task}" for scenario, task in columns) + " |")
    lines.append("|---|" + "---|" * len(columns))
    best = [np.nanargmin(column) if not np.isnan(column).all() else -1 for column in values.T]
    for i, label in enumerate(labels):
        cells = []
        for j, value in enumerate(values[i]):
            text = "D" if np.isnan(value) else f"{value:.2g}"
            cells.append(f"**{text}**" if best[j] == i else text)
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return lines + [""]


def write_markdown(rows: list[dict[str, str]], suite: Suite, path: Path) -> Path:
    """Writes the suite's Markdown report to path and returns path.

    Per robot a controller x (scenario, task) table of RMS errors, then one row per episode with every metric.
    """
    lines = [f"# armbench suite `{suite.name}`", "", suite.description, ""]
    for robot in dict.fromkeys(row["robot"] for row in rows):
        lines += _pivot(rows, robot, suite)
    lines += [
        "## Every episode",
        "",
        "Errors in joint units (rad, m for prismatic joints), torques in N m (N), over the whole episode.",
        "",
    ]
    header = ["robot", "scenario", "task", "controller", "seed"] + [title for _, title, _ in _TABLE_COLUMNS]
    lines += ["| " + " | ".join(header + ["diverged"]) + " |", "|" + "---|" * (len(header) + 1)]
    for row in sorted(rows, key=_sort_key):
        cells = [row["robot"], row["scenario"], row["task"], row["label"], row["seed"]]
        cells += [_number(row.get(key, ""), scale) for key, _, scale in _TABLE_COLUMNS]
        if row.get("error"):
            status = "error: " + row["error"]
        elif row.get("diverged") == "True":
            status = "yes: " + row["reason"]
        else:
            status = ""
        lines.append("| " + " | ".join(cells + [status]) + " |")
    path.write_text("\n".join(lines) + "\n")
    return path


def _mean_errors(rows: list[dict[str, str]], robot: str, suite: Suite) -> tuple[list[str], list[tuple], np.ndarray]:
    """Returns one robot's controller labels, (scenario, task) columns and mean RMS errors, in the suite's order.

    The mean RMS error matrix, shape (labels, columns), holds NaN where an episode is missing or diverged.
    """
    robot_rows = [row for row in rows if row["robot"] == robot and not row.get("error")]
    scenario_order, task_order = list(suite.scenarios), list(TASKS)
    columns = sorted(
        {(row["scenario"], row["task"]) for row in robot_rows},
        key=lambda c: (scenario_order.index(c[0]) if c[0] in scenario_order else 99, task_order.index(c[1])),
    )
    present = {row["label"] for row in robot_rows}
    labels = [entry.label for entry in suite.controllers if entry.label in present]
    values = np.full((len(labels), len(columns)), np.nan)
    for i, label in enumerate(labels):
        for j, column in enumerate(columns):
            errors = [
                float(r["rms_error"])
                for r in robot_rows
                if r["label"] == label
                and (r["scenario"], r["task"]) == column
                and r.get("diverged") != "True"
                and r.get("rms_error")
            ]
            if errors:
                values[i, j] = np.mean(errors)
    return labels, columns, values


def write_plots(rows: list[dict[str, str]], suite: Suite, output_dir: Path) -> list[Path]:
    """Writes one heat map per robot: log10 of the RMS error, controllers x (scenario, task), values printed."""
    paths = []
    for robot in dict.fromkeys(row["robot"] for row in rows if not row.get("error")):
        labels, columns, values = _mean_errors(rows, robot, suite)
        if not labels:
            continue
        figure, axes = plt.subplots(figsize=(2.0 + 1.05 * len(columns), 1.2 + 0.36 * len(labels)))
        image = axes.imshow(np.log10(values), cmap="viridis_r", aspect="auto")
        for (i, j), value in np.ndenumerate(values):
            text = "D" if np.isnan(value) else f"{value:.1e}"
            axes.text(j, i, text, ha="center", va="center", fontsize=7, color="white" if np.isnan(value) or
                      np.log10(value) > np.nanmean(np.log10(values)) else "black")  # fmt: skip
        axes.set_xticks(range(len(columns)), [f"{task}\n{scenario}" for scenario, task in columns], fontsize=8)
        axes.set_yticks(range(len(labels)), labels, fontsize=8)
        figure.colorbar(image, ax=axes, label="log10 RMS joint error")
        axes.set_title(f"{robot}: suite {suite.name} (D: diverged or missing)", fontsize=10)
        figure.tight_layout()
        path = output_dir / f"{suite.name}_{robot}.png"
        figure.savefig(path, dpi=120)
        plt.close(figure)
        paths.append(path)
    return paths
