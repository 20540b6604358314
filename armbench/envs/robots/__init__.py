"""The registry of robot specs, one module per robot."""

from __future__ import annotations

from armbench.envs.robot_spec import RobotSpec
from armbench.envs.robots.parallel_3rrr import PARALLEL_3RRR
from armbench.envs.robots.planar_2r import PLANAR_2R
from armbench.envs.robots.planar_nr import PLANAR_2R_DUARTE, PLANAR_3R, PLANAR_4R, PLANAR_5R
from armbench.envs.robots.puma560 import PUMA560
from armbench.envs.robots.roboturb import ROBOTURB, ROBOTURB_PLANAR
from armbench.envs.robots.sasaki_5dof import SASAKI_5DOF

ROBOTS: dict[str, RobotSpec] = {
    spec.name: spec
    for spec in (PLANAR_2R, PUMA560, PARALLEL_3RRR, ROBOTURB_PLANAR, ROBOTURB, SASAKI_5DOF, PLANAR_2R_DUARTE,
                 PLANAR_3R, PLANAR_4R, PLANAR_5R)
}


def get_robot(name: str) -> RobotSpec:
    """Returns the spec of robot ``name``.

    Raises:
        ValueError: for an unknown name; the message lists the valid ones.
    """
    if not isinstance(name, str) or name not in ROBOTS:
        raise ValueError(f"unknown robot {name!r}; valid robots: {', '.join(ROBOTS)}")
    return ROBOTS[name]
