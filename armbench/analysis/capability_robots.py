"""What the capability study needs to know about each robot: its task pose, modes and redundancy.

A ``CapabilityRobot`` ties a robot's MJCF to its kinematics module: the task frame of the wrench,
the task pose coordinates (the thesis's plane: x, y in m, an angle in rad), the working modes, the
redundant coordinates (a rail, prismatic legs, a joint angle) and the inverse kinematics that gives
the posture (qpos) for a pose, a mode and those coordinates. The search in ``capability`` is generic over these.

The 3-RRR's working modes are named (a)-(h) as Weihmann (2011) Table 7.4 does. The thesis labels
them only in a figure (Fig. 7.2) that its text does not reproduce; Table 7.4 pairs them by their
force along +x, which identifies each pair's sign patterns of (theta_B1, theta_B2, theta_B3)
(``armbench/assets/parallel_3rrr/README.md``). Within a pair the letter is this module's convention
(the first sign pattern of the pair gets the first letter); (d) = all theta_B < 0 is the thesis's
own statement (L2647). The sign patterns ("mmm") are accepted as names too.

The PUMA 560 is the spatial case: six wrench components at its tool site (the wrist centre), no
redundancy, and the eight branches of its closed-form inverse kinematics as the working modes.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from armbench.analysis.posture_statics import TaskFrame
from armbench.envs.kinematics import UnreachablePoseError, parallel_3rrr, planar_2r, puma560, roboturb_planar
from armbench.envs.robot_spec import ASSETS_DIR

THESIS_MODE_LETTERS = {
    "a": "mpp", "b": "mpm", "c": "ppm", "d": "mmm", "e": "ppp", "f": "mmp", "g": "pmp", "h": "pmm",
}  # fmt: skip
"""Weihmann's working-mode letters (Table 7.4) -> sign patterns of theta_B (module docstring)."""

_ELBOWS = ("up", "down")


@dataclass(frozen=True)
class Redundancy:
    """A redundant coordinate the search may vary (a rail, a prismatic leg, a joint angle).

    Attributes:
        name: the name used by ``--fix`` / ``--free`` (the joint's name without ``_joint``).
        joint: the MJCF joint; it is held still when the answer is checked in MuJoCo.
        bounds: (low, high), m or rad (a stroke, a range).
    """

    name: str
    joint: str
    bounds: tuple[float, float]


@dataclass(frozen=True)
class CapabilityRobot:
    """A robot as the capability study sees it.

    Attributes:
        name: robot name (``armbench list``).
        variant: the model variant, or None for the base model.
        model_path: the robot MJCF.
        frame: the task frame of the wrench (the thesis's plane, or six components for a spatial robot).
        pose_coordinates: names of the task pose coordinates, e.g. ("x", "y", "phi").
        home_pose: the pose studied when none is given, shape (len(pose_coordinates),).
        orientation_index: index of the angle in the pose, or None when the pose has none.
        modes: the working-mode names, in search order.
        redundancy: the redundant coordinates.
        posture: (pose, mode, values of the redundant coordinates, shape (len(redundancy),)) -> qpos;
            raises UnreachablePoseError.
        mode_aliases: other accepted names of the modes, alias -> mode.
        self_motion: the joints to hold when the answer is checked in MuJoCo with the tool welded:
            those of the self-motion the weld leaves (None: the redundant coordinates' joints, as for
            a rail or prismatic legs; () when the redundancy is only relative to a position task).
    """

    name: str
    variant: str | None
    model_path: Path
    frame: TaskFrame
    pose_coordinates: tuple[str, ...]
    home_pose: np.ndarray
    orientation_index: int | None
    modes: tuple[str, ...]
    redundancy: tuple[Redundancy, ...]
    posture: Callable[[np.ndarray, str, np.ndarray], np.ndarray]
    mode_aliases: dict[str, str]
    self_motion: tuple[str, ...] | None = None

    @property
    def spatial(self) -> bool:
        """Returns whether the force is a 3-vector (a spatial robot) rather than a planar 2-vector."""
        return self.frame.n_forces == 3

    @property
    def pose_freedoms(self) -> tuple[str, ...]:
        """Returns the pose variables the search can free: none on a spatial robot (not searched yet)."""
        if self.spatial:
            return ()
        return ("orientation", "position") if self.orientation_index is not None else ("position",)

    @property
    def held_joints(self) -> tuple[str, ...]:
        """Returns the joints of the self-motion, held still when the answer is checked in MuJoCo."""
        if self.self_motion is not None:
            return self.self_motion
        return tuple(coordinate.joint for coordinate in self.redundancy)

    def resolve_mode(self, mode: str) -> str:
        """Returns the mode called ``mode`` (a name or an alias).

        Raises:
            ValueError: for an unknown mode; the message lists the valid names.
        """
        if mode in self.modes:
            return mode
        if mode in self.mode_aliases:
            return self.mode_aliases[mode]
        valid = ", ".join([*self.modes, *self.mode_aliases])
        raise ValueError(f"unknown mode {mode!r} for {self.label}; valid modes: {valid}")

    @property
    def label(self) -> str:
        """Returns "robot" or "robot/variant"."""
        return self.name if self.variant is None else f"{self.name}/{self.variant}"


def _3rrr_posture(pose: np.ndarray, mode: str, lengths: np.ndarray) -> np.ndarray:
    return parallel_3rrr.qpos_from_pose(pose, THESIS_MODE_LETTERS[mode])


def _3rprr_posture(pose: np.ndarray, mode: str, lengths: np.ndarray) -> np.ndarray:
    return parallel_3rrr.qpos_from_pose_3rprr(pose, THESIS_MODE_LETTERS[mode], lengths)


def _prrr_posture(pose: np.ndarray, mode: str, lengths: np.ndarray) -> np.ndarray:
    return roboturb_planar.inverse_kinematics(pose, lengths[0], elbow=mode)


def _2r_posture(pose: np.ndarray, mode: str, lengths: np.ndarray) -> np.ndarray:
    return planar_2r.inverse_kinematics(pose, elbow=mode)


def _parallel_3rrr(variant: str | None) -> CapabilityRobot:
    files = {
        None: "parallel_3rrr.xml",
        "b_actuated": "parallel_3rrr_b_actuated.xml",
        "3rprr": "parallel_3rprr.xml",
        "3rprr_b_actuated": "parallel_3rprr_b_actuated.xml",
    }
    prismatic = variant is not None and variant.startswith("3rprr")
    # Stroke of the prismatic legs, Weihmann eq. 7.38.
    legs = tuple(Redundancy(f"d{i}", f"d{i}_joint", (-0.05, 0.05)) for i in (1, 2, 3)) if prismatic else ()
    return CapabilityRobot(
        name="parallel_3rrr",
        variant=variant,
        model_path=ASSETS_DIR / "parallel_3rrr" / files[variant],
        frame=TaskFrame.planar(),
        pose_coordinates=("x", "y", "phi"),
        home_pose=parallel_3rrr.HOME_POSE.copy(),
        orientation_index=2,
        modes=tuple(THESIS_MODE_LETTERS),
        redundancy=legs,
        posture=_3rprr_posture if prismatic else _3rrr_posture,
        mode_aliases={signs: letter for letter, signs in THESIS_MODE_LETTERS.items()},
    )


def _roboturb_planar(variant: str | None) -> CapabilityRobot:
    low, high = roboturb_planar.JOINT_LOWER_LIMITS[0], roboturb_planar.JOINT_UPPER_LIMITS[0]
    return CapabilityRobot(
        name="roboturb_planar",
        variant=variant,
        model_path=ASSETS_DIR / "roboturb_planar" / "roboturb_planar.xml",
        # base_link is the thesis's plane (x, y; y up), its z the plane normal.
        frame=TaskFrame.planar("base_link"),
        pose_coordinates=("x", "y", "theta"),
        # The contact point of the thesis's cases (sec. 7.2.2): P = (0.7, 0.1) m, theta_P = 0.
        home_pose=np.array([0.7, 0.1, 0.0]),
        orientation_index=2,
        modes=_ELBOWS,
        redundancy=(Redundancy("rail", "rail_joint", (float(low), float(high))),),
        posture=_prrr_posture,
        mode_aliases={},
    )


def _planar_2r(variant: str | None) -> CapabilityRobot:
    home = planar_2r.forward_kinematics(np.array([-np.pi / 4, np.pi / 2]))  # the MJCF's home key
    return CapabilityRobot(
        name="planar_2r",
        variant=variant,
        model_path=ASSETS_DIR / "planar_2r" / "planar_2r.xml",
        # The arm moves in the base's x-z plane, its hinges about -y (planar_2r.xml).
        # Two joints balance two wrench components: the tip is a point contact (no moment).
        frame=TaskFrame("base_link", ((1.0, 0.0, 0.0), (0.0, 0.0, 1.0)), ()),
        pose_coordinates=("p1", "p2"),
        home_pose=home,
        orientation_index=None,
        modes=_ELBOWS,
        redundancy=(),
        posture=_2r_posture,
        mode_aliases={},
    )


PUMA_MODES = tuple(
    f"{arm}-{elbow}-{wrist}" for arm in puma560.ARMS for elbow in puma560.ELBOWS for wrist in puma560.WRISTS
)
"""The PUMA 560's working modes: the (arm, elbow, wrist) branches of ``puma560.inverse_kinematics``."""
PUMA_POSE = ("x", "y", "z", "r11", "r12", "r13", "r21", "r22", "r23", "r31", "r32", "r33")
"""The PUMA 560's pose coordinates: the tool-site position (m) and its rotation matrix, row by row
(columns: the frame-6 axes in the world frame), as ``puma560.inverse_kinematics`` takes them."""


def _in_joint_ranges(q: np.ndarray, low: np.ndarray, high: np.ndarray, what: str) -> np.ndarray:
    """Returns q with each angle moved by whole turns into its joint range, shape (n,).

    Raises:
        UnreachablePoseError: when a joint's angle has no turn inside its range (the branch exists only
            beyond the robot's joint limits, so it is not a working mode of the real robot).
    """
    turns = np.ceil((low - q) / (2 * np.pi))  # the fewest whole turns that lift q to the low limit or above
    shifted = q + 2 * np.pi * turns
    outside = shifted > high + 1e-12
    if outside.any():
        raise UnreachablePoseError(f"{what} needs joint(s) {np.flatnonzero(outside).tolist()} outside their ranges "
                                   f"(angles {np.round(q[outside], 4).tolist()} rad)")  # fmt: skip
    return shifted


def _puma_posture(pose: np.ndarray, mode: str, lengths: np.ndarray, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    arm, elbow, wrist = mode.split("-")
    q = puma560.inverse_kinematics(pose[:3], pose[3:].reshape(3, 3), arm=arm, elbow=elbow, wrist=wrist)
    return _in_joint_ranges(q, low, high, f"puma560 mode {mode!r}")


def _puma560(variant: str | None) -> CapabilityRobot:
    path = ASSETS_DIR / "puma560" / "puma560.xml"
    model = mujoco.MjModel.from_xml_path(str(path))
    home_q = model.key("home").qpos
    low, high = model.jnt_range[:, 0].copy(), model.jnt_range[:, 1].copy()  # every joint is limited (MJCF)
    position, rotation = puma560.forward_kinematics(home_q)
    return CapabilityRobot(
        name="puma560",
        variant=variant,
        model_path=path,
        frame=TaskFrame.spatial(),
        pose_coordinates=PUMA_POSE,
        home_pose=np.r_[position, rotation.ravel()],
        orientation_index=None,
        modes=PUMA_MODES,
        redundancy=(),
        posture=lambda pose, mode, lengths: _puma_posture(pose, mode, lengths, low, high),
        mode_aliases={},
    )


_FACTORIES: dict[str, tuple[Callable[[str | None], CapabilityRobot], tuple[str | None, ...]]] = {
    "parallel_3rrr": (_parallel_3rrr, (None, "b_actuated", "3rprr", "3rprr_b_actuated")),
    "roboturb_planar": (_roboturb_planar, (None,)),
    "planar_2r": (_planar_2r, (None,)),
    "puma560": (_puma560, (None,)),
}
CAPABILITY_ROBOTS = tuple(_FACTORIES)
"""The robots the capability command knows, by name."""


def get_capability_robot(name: str, variant: str | None = None) -> CapabilityRobot:
    """Returns the capability description of a robot (and variant).

    Raises:
        ValueError: for an unknown robot or variant; the message lists the valid ones.
    """
    if name not in _FACTORIES:
        raise ValueError(f"unknown robot {name!r} for capability; valid robots: {', '.join(CAPABILITY_ROBOTS)}")
    factory, variants = _FACTORIES[name]
    if variant not in variants:
        valid = ", ".join(v for v in variants if v is not None) or "none"
        raise ValueError(f"unknown variant {variant!r} of {name}; valid variants: {valid}")
    return factory(variant)
