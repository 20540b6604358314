"""The capability polygon: the capability of a planar robot in every direction (Weihmann Fig. 7.5).

For each direction theta_F the search of ``CapabilityStudy.search`` runs with the same options
(mode, free variables, secondary actions); the polar curve of F_dir(theta_F) is the polygon. The
thesis sweeps theta_F over [0, 2 pi) in steps of pi/90 (2 degrees, L2702) in mode (d).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from armbench.analysis.capability import Capability, CapabilityStudy, planar_direction


@dataclass(frozen=True)
class CapabilityPolygon:
    """The capability in each of a set of planar directions.

    Attributes:
        robot: the robot label.
        directions: the directions, shape (N,), degrees from the task frame's x axis.
        forces: the capability along each, shape (N,), N.
        results: the full answer of each direction.
    """

    robot: str
    directions: np.ndarray
    forces: np.ndarray
    results: tuple[Capability, ...]


def capability_polygon(study: CapabilityStudy, step: float = 2.0, **search_options) -> CapabilityPolygon:
    """Returns the capability in the directions 0, step, 2 step, ... < 360 degrees.

    Args:
        study: a planar robot.
        step: direction step, degrees (the thesis's 2).
        **search_options: passed to ``CapabilityStudy.search`` (modes, free, box, fixed,
            secondary, pose, method).

    Raises:
        ValueError: for a robot whose task frame is not planar, or a step outside (0, 360].
    """
    if study.robot.frame.n_forces != 2:
        raise ValueError(f"a capability polygon needs a planar robot; {study.robot.label} has a spatial frame")
    if not 0.0 < step <= 360.0:
        raise ValueError(f"step must be in (0, 360] degrees, got {step}")
    directions = np.arange(0.0, 360.0, step)
    results = tuple(study.search(planar_direction(angle), **search_options) for angle in directions)
    return CapabilityPolygon(study.robot.label, directions, np.array([r.force for r in results]), results)


def plot_polygon(polygon: CapabilityPolygon, path: str | os.PathLike, title: str | None = None) -> Path:
    """Writes the polygon as a polar plot (PNG, or any format matplotlib knows by the suffix).

    The force in direction theta_F is drawn at angle theta_F and radius F_dir, closed into a curve,
    with its largest and smallest values marked.

    Returns:
        The path written.
    """
    import matplotlib

    matplotlib.use("Agg")  # no display needed; must precede pyplot
    import matplotlib.pyplot as plt

    angles = np.radians(np.r_[polygon.directions, polygon.directions[:1]])
    forces = np.r_[polygon.forces, polygon.forces[:1]]
    figure, axes = plt.subplots(subplot_kw={"projection": "polar"}, figsize=(6, 6))
    axes.plot(angles, forces, color="tab:blue", linewidth=1.5)
    axes.fill(angles, forces, color="tab:blue", alpha=0.15)
    for index, label in ((int(np.argmax(polygon.forces)), "max"), (int(np.argmin(polygon.forces)), "min")):
        angle, force = polygon.directions[index], polygon.forces[index]
        axes.plot(np.radians(angle), force, "o", color="tab:red")
        axes.annotate(f"{label} {force:.2f} N at {angle:.0f}°", (np.radians(angle), force), fontsize=8)
    axes.set_title(title or f"{polygon.robot}: force capability F_dir (N) by direction")
    path = Path(path)
    figure.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(figure)
    return path
