"""The Cartesian coordinates in which a robot's path tasks are written."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from armbench.envs.redundancy import PlanarSubchain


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
        tracks_orientation: True when the path tasks prescribe the tool's orientation too (an angle
            coordinate, or a spatial arm whose inverse kinematics holds the home orientation), so the tool's
            orientation error is one of the episode's metrics.
        planar_subchain: the planar revolute chain the redundancy-resolution tasks (``clp_circle``,
            ``olm_circle``) drive, or None when the robot has none.
    """

    coordinates: tuple[str, ...]
    units: tuple[str, ...]
    forward: Callable[[np.ndarray], np.ndarray]
    inverse_path: Callable[[np.ndarray, np.ndarray], np.ndarray]
    tracks_orientation: bool = False
    planar_subchain: PlanarSubchain | None = None

    @property
    def dimension(self) -> int:
        """Returns the number of task coordinates m."""
        return len(self.coordinates)


def unwrap_path(q_path: np.ndarray, q_start: np.ndarray, revolute: np.ndarray | None = None) -> np.ndarray:
    """Returns a joint path whose revolute angles move continuously from q_start (no 2 pi jumps).

    Closed-form inverse kinematics returns angles wrapped to (-pi, pi]; a path through q = -pi (the PUMA's
    qn elbow) would then jump by 2 pi. Each revolute angle is shifted by the multiple of 2 pi that puts the
    first sample nearest q_start, then unwrapped along the path.

    Args:
        q_path: shape (N, n), in time order.
        q_start: shape (n,).
        revolute: mask of the revolute joints, shape (n,) (default: all).
    """
    q_path = np.array(q_path, dtype=float)
    mask = np.ones(q_path.shape[1], dtype=bool) if revolute is None else np.asarray(revolute, dtype=bool)
    angles = np.unwrap(np.vstack([q_start[None, :], q_path])[:, mask], axis=0)
    q_path[:, mask] = angles[1:]
    return q_path
