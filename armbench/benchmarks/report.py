"""The report of a suite: a markdown table and one plot per robot, from the results CSV."""

from __future__ import annotations

import math
from collections import defaultdict
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # reports are files; never open a window
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from armbench.benchmarks.suite import Suite  # noqa: E402

_TABLE_COLUMNS = [
    ("rms_error", "RMS error", 1.0),
    ("max_error", "max error", 1.0),
    ("final_error", "final error", 1.0),
    ("rms_torque", "RMS torque", 1.0),
    ("peak_torque", "peak torque", 1.0),
    ("saturation_ratio", "saturated", 1.0),
    ("act_time_mean", "act µs", 1e6),
]


def _number(text: str, scale: float = 1.0) -> str:
    """Formats a CSV number for the table (blank when absent)."""
    if text in ("", None):
        return ""
    value = float(text) * scale
    return f"{value:.3g}" if math.isfinite(value) else str(value)


def _sort_key(row: dict[str, str]) -> tuple:
    return (row["robot"], row["scenario"], row["task"], row["label"], int(row["seed"] or 0))


def write_markdown(rows: list[dict[str, str]], suite: Suite, path: Path) -> Path:
    """Writes the suite's table, one row per episode, plus the best controller per robot/scenario/task."""
    lines = [f"# armbench suite `{suite.name}`", "", suite.description, ""]
    lines += ["Errors in rad (m for prismatic joints), torques in N m (N), over the whole episode.", ""]
    header = ["robot", "scenario", "task", "controller", "seed"] + [title for _, title, _ in _TABLE_COLUMNS]
    lines += ["| " + " | ".join(header + ["diverged"]) + " |", "|" + "---|" * (len(header) + 1)]
    for row in sorted(rows, key=_sort_key):
        cells = [row["robot"], row["scenario"], row["task"], row["label"], row["seed"]]
        cells += [_number(row.get(key, ""), scale) for key, _, scale in _TABLE_COLUMNS]
        status = "error: " + row["error"] if row.get("error") else ("yes" if row.get("diverged") == "True" else "")
        lines.append("| " + " | ".join(cells + [status]) + " |")
    lines += ["", "## Lowest RMS error per robot, scenario and task", ""]
    lines += ["| robot | scenario | task | best controller | RMS error |", "|---|---|---|---|---|"]
    best: dict[tuple, tuple[float, str]] = {}
    for row in rows:
        if row.get("error") or row.get("diverged") == "True" or not row.get("rms_error"):
            continue
        key = (row["robot"], row["scenario"], row["task"])
        value = float(row["rms_error"])
        if key not in best or value < best[key][0]:
            best[key] = (value, row["label"])
    for key in sorted(best):
        lines.append(f"| {' | '.join(key)} | {best[key][1]} | {best[key][0]:.3g} |")
    path.write_text("\n".join(lines) + "\n")
    return path


def write_plots(rows: list[dict[str, str]], suite: Suite, output_dir: Path) -> list[Path]:
    """Writes one bar chart per robot: RMS error (log scale) per task, one bar per controller."""
    by_robot: dict[str, list[dict[str, str]]] = defaultdict(list)
    for row in rows:
        if row.get("rms_error") and not row.get("error"):
            by_robot[row["robot"]].append(row)
    paths = []
    for robot, robot_rows in sorted(by_robot.items()):
        groups = sorted({(row["task"], row["scenario"]) for row in robot_rows})
        labels = sorted({row["label"] for row in robot_rows})
        values = np.full((len(labels), len(groups)), np.nan)
        for i, label in enumerate(labels):
            for j, group in enumerate(groups):
                errors = [float(r["rms_error"]) for r in robot_rows if r["label"] == label
                          and (r["task"], r["scenario"]) == group and r.get("diverged") != "True"]  # fmt: skip
                if errors:
                    values[i, j] = np.mean(errors)
        figure, axes = plt.subplots(figsize=(max(6.0, 1.2 * len(groups) * max(1, len(labels)) / 2), 4))
        width = 0.8 / max(1, len(labels))
        for i, label in enumerate(labels):
            axes.bar(np.arange(len(groups)) + i * width, values[i], width, label=label)
        axes.set_xticks(np.arange(len(groups)) + 0.4 - width / 2)
        axes.set_xticklabels([f"{task}\n{scenario}" for task, scenario in groups], fontsize=8)
        axes.set_yscale("log")
        axes.set_ylabel("RMS joint error")
        axes.set_title(f"{robot}: suite {suite.name} (mean over seeds; diverged runs omitted)")
        axes.legend(fontsize=8, ncol=2)
        axes.grid(axis="y", which="both", alpha=0.3)
        figure.tight_layout()
        path = output_dir / f"{suite.name}_{robot}.png"
        figure.savefig(path, dpi=120)
        plt.close(figure)
        paths.append(path)
    return paths
