"""The histogram figure of a robot's torque statistics (``armbench statistics ROBOT --plot FILE``)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # a file, never a window
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from armbench.analysis.statistics import TorqueStatistics  # noqa: E402

_COLOURS = {"inertial": "tab:blue", "coriolis": "tab:orange", "gravity": "tab:green", "friction": "tab:purple",
            "total": "black"}  # fmt: skip


def plot_torque_statistics(stats: TorqueStatistics, path: str | Path) -> Path:
    """Writes one histogram per joint (rows) and torque part (columns), P2.5 and P97.5 marked; returns the path.

    Each histogram spans the part's [P0.5, P99.5] (the tails are counted in the JSON, not drawn), as a density.
    """
    parts = list(stats.histograms)
    rows, columns = len(stats.joints), len(parts)
    figure, axes = plt.subplots(rows, columns, figsize=(2.6 * columns, 1.7 * rows + 0.8), squeeze=False)
    for j, joint in enumerate(stats.joints):
        for c, part in enumerate(parts):
            axis, table = axes[j, c], stats.histograms[part]
            edges, counts = np.array(table["edges"][j]), np.array(table["counts"][j], dtype=float)
            density = counts / max(counts.sum(), 1.0) / np.diff(edges)
            axis.stairs(density, edges, fill=True, color=_COLOURS.get(part, "grey"), alpha=0.6)
            summary = stats.parts[part]
            for value in (summary["p2_5"][j], summary["p97_5"][j]):
                axis.axvline(value, color="black", linewidth=0.8, linestyle="--")
            axis.set_yticks([])
            axis.tick_params(labelsize=7)
            axis.set_title(f"{part}: IP95 {summary['ip95'][j]:.3g}", fontsize=8)
            if c == 0:
                axis.set_ylabel(f"{joint}\n({stats.torque_units[j]})", fontsize=8)
    figure.suptitle(f"{stats.robot}, {stats.model} model: torque parts over {stats.samples} {stats.space}-space "
                    f"{stats.distribution} draws (dashed: P2.5, P97.5)", fontsize=10)  # fmt: skip
    figure.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=110)
    plt.close(figure)
    return path
