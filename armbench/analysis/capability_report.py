"""One capability question, answered and checked: what ``armbench capability`` prints.

The options are the command's (``armbench capability --help``); values arrive as text where the
command line gives text, and every bad value is a ValueError that names it and lists the valid ones.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from armbench.analysis.capability import CapabilityStudy, planar_direction
from armbench.analysis.capability_robots import CapabilityRobot, get_capability_robot
from armbench.analysis.polygon import capability_polygon, plot_polygon
from armbench.analysis.verification import verify
from armbench.analysis.wrench_lp import FREE, SecondaryActions

SECONDARY_FREEDOMS = ("secondary_force", "secondary_moment")
"""The secondary actions ``--free`` can release."""


def valid_freedoms(robot: CapabilityRobot) -> list[str]:
    """Returns what ``--free`` accepts on a robot."""
    pose = list(robot.pose_freedoms)
    secondary = list(SECONDARY_FREEDOMS) if robot.frame.moment_axes else ["secondary_force"]
    return [*pose, *secondary, *(coordinate.name for coordinate in robot.redundancy)]


def parse_box(text: str) -> tuple[tuple[float, float], tuple[float, float]]:
    """Returns ((x0, x1), (y0, y1)) from "x0:x1,y0:y1", m.

    Raises:
        ValueError: for any other shape or a value that is not a finite number, quoting the text.
    """
    try:
        ranges = tuple(tuple(float(v) for v in part.split(":")) for part in text.split(","))
    except ValueError:
        ranges = ()
    finite = all(math.isfinite(v) for r in ranges for v in r)
    if len(ranges) != 2 or any(len(r) != 2 for r in ranges) or not finite:
        raise ValueError(f"--box {text!r} must look like x0:x1,y0:y1 (m, finite), e.g. 0.2:0.3,0.094:0.194")
    return ranges


def force_direction(robot: CapabilityRobot, direction: float | Sequence[float] | None) -> np.ndarray:
    """Returns the unit force direction: degrees from x on a planar robot, a vector (x, y, z) on a spatial one.

    Args:
        robot: the robot.
        direction: an angle in degrees (planar) or a 3-vector (spatial, normalised here); None: along +x.

    Raises:
        ValueError: for the wrong kind of direction, or a zero or non-finite vector, naming the value.
    """
    if direction is None:
        direction = (1.0, 0.0, 0.0) if robot.spatial else 0.0
    if not robot.spatial:
        if not np.isscalar(direction) or not math.isfinite(float(direction)):
            given = direction if np.isscalar(direction) else ",".join(f"{v:g}" for v in direction)
            raise ValueError(f"--direction on {robot.label} is a finite angle in degrees, got {given}")
        return planar_direction(float(direction))
    vector = np.atleast_1d(np.asarray(direction, dtype=float))
    norm = float(np.linalg.norm(vector)) if vector.shape == (3,) else math.nan
    if not np.all(np.isfinite(vector)) or not norm > 0.0:
        text = ",".join(f"{v:g}" for v in vector)
        raise ValueError(
            f"--direction on {robot.label} must be a non-zero finite vector x,y,z (e.g. 0,0,-1), got {text}"
        )
    return vector / norm


def answer(
    robot: str,
    variant: str | None = None,
    direction: float | Sequence[float] | None = None,
    mode: str | None = None,
    free: Sequence[str] = (),
    box: str | None = None,
    pose: Sequence[float] | None = None,
    fixed: dict[str, float] | None = None,
    plot: str | None = None,
) -> dict[str, Any]:
    """Returns the capability, its posture and its MuJoCo check, as one JSON-ready dict.

    Args:
        robot: robot name.
        variant: its variant (None for the base model).
        direction: force direction: degrees from the task frame's x axis (planar robots), or a vector
            x, y, z in the world frame (spatial robots, normalised); None: along +x.
        mode: pin the working mode (None: every mode is searched).
        free: released pose variables and secondary actions (``valid_freedoms``).
        box: the position box "x0:x1,y0:y1" of a free position, m.
        pose: the task pose in the robot's task coordinates (None: its home pose).
        fixed: redundant coordinates pinned at a value (None: all searched).
        plot: write the capability polygon (every direction, 2 degree steps, same options) here.

    Raises:
        ValueError: for an unknown robot, variant, mode, freedom or coordinate, a malformed box or
            direction, or a polygon asked of a spatial robot.
    """
    capability_robot = get_capability_robot(robot, variant)
    unit = force_direction(capability_robot, direction)
    if plot and capability_robot.spatial:
        raise ValueError(f"--plot draws a planar capability polygon; {capability_robot.label} is spatial")
    valid = valid_freedoms(capability_robot)
    unknown = [what for what in free if what not in valid]
    if unknown:
        raise ValueError(f"cannot free {unknown[0]!r} on {capability_robot.label}; valid: {', '.join(valid)}")
    if box is not None and "position" not in free:
        raise ValueError("--box needs --free position")
    secondary = SecondaryActions(
        force=FREE if "secondary_force" in free else (0.0, 0.0),
        moment=FREE if "secondary_moment" in free else (0.0, 0.0),
    )
    options = {
        "pose": None if pose is None else np.asarray(pose, dtype=float),
        "modes": None if mode is None else [mode],
        "free": [what for what in free if what not in SECONDARY_FREEDOMS],
        "box": None if box is None else parse_box(box),
        "fixed": fixed or {},
        "secondary": secondary,
    }
    study = CapabilityStudy(capability_robot)
    start = time.perf_counter()
    best = study.search(unit, **options)
    seconds = time.perf_counter() - start
    check = verify(study, best) if math.isfinite(best.force) else None
    result = {
        "robot": robot,
        "variant": variant,
        "force": best.force,
        # Degrees as given on a planar robot, the unit vector on a spatial one.
        "direction": unit.tolist() if capability_robot.spatial else float(direction or 0.0),
        "mode": best.mode,
        "joint_torques": best.actuator_forces,
        "saturated": list(best.saturated),
        "configuration": dict(zip(study.statics.joint_names, best.qpos.tolist(), strict=True)),
        "pose": dict(zip(capability_robot.pose_coordinates, best.pose.tolist(), strict=True)),
        "redundancy": best.redundancy,
        "secondary_force": best.secondary_force.tolist(),
        "secondary_moment": best.secondary_moment.tolist(),
        "verified_force": None if check is None else check.force,
        "verification_error": None if check is None else check.relative_error,
        "by_mode": best.by_mode,
        "evaluations": best.evaluations,
        "seconds": seconds,
    }
    if plot:
        polygon = capability_polygon(study, **options)
        result["plot"] = str(plot_polygon(polygon, plot))
    return _finite(result)


def _finite(value: Any) -> Any:
    """Returns the value with every non-finite float as None (unbounded, unreachable): JSON has no inf."""
    if isinstance(value, dict):
        return {key: _finite(item) for key, item in value.items()}
    if isinstance(value, list):
        return [_finite(item) for item in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value
