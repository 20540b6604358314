"""The Cartesian coordinates in which a robot's path tasks are written."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class TaskSpace:
    """A robot's task-space coordinates and the kinematics that map them to joints.

    Attributes:
        coordinates: names of the task coordinates, in order (e.g. ``("p1", "p2")``).
        units: unit of each coordinate (e.g. ``("m", "m")``, or ``"rad"`` for an angle).
        forward: q, shape (n,) -> task coordinates x, shape (m,).
        inverse_path: (x samples, shape (N, m), in time order; q_start, shape (n,)) -> joint
            configurations, shape (N, n), continuous along the path and on the branch (or, for a redundant
            robot, in the null-space neighbourhood) of q_start.
    """

    coordinates: tuple[str, ...]
    units: tuple[str, ...]
    forward: Callable[[np.ndarray], np.ndarray]
    inverse_path: Callable[[np.ndarray, np.ndarray], np.ndarray]

    @property
    def dimension(self) -> int:
        """Returns the number of task coordinates m."""
        return len(self.coordinates)
