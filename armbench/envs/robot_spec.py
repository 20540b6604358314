"""RobotSpec: everything that differs between robots, as data (asset, joints, limits, task defaults, gains)."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from armbench.envs.task_space import TaskSpace

ASSETS_DIR = Path(__file__).resolve().parent.parent / "assets"


@dataclass(frozen=True)
class Payload:
    """A rigid payload attached at the end-effector site.

    Attributes:
        mass: kg.
        inertia: principal moments of inertia about its centre of mass, along the site axes, kg m^2
            (zeros for a point mass).
        offset: its centre of mass in the end-effector site frame, m.
    """

    mass: float
    inertia: tuple[float, float, float] = (0.0, 0.0, 0.0)
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class RobotSpec:
    """The data that makes ArmEnv a particular robot.

    Attributes:
        name: registry key, also the folder under ``armbench/assets``.
        env_id: the Gymnasium id, ``armbench/<Name>-v<N>``.
        description: one line for listings.
        joints: the controlled joints in action order; actuator i drives joints[i].
        payload: the rated payload used by the ``payload`` scenario.
        task_space: the Cartesian coordinates of path tasks (None if the robot has none).
        task_defaults: per task name, the robot's default task parameters.
        default_gains: per controller name, gains that override the designed defaults.
        bandwidth: natural frequency of the joint loops the default gains are designed for, rad/s
            (see ``armbench.controllers.gains``).
        control_period: default control period, s (an integer multiple of the MJCF timestep).
        camera: the scene camera used for rendering.
        end_effector_site: the tool-point site.
        home_key: the keyframe each episode starts from.
        scene_file: the scene MJCF inside the asset folder.
        joint_speed_limits: per controlled joint, rad/s or m/s (None if the source gives none).
        platform_pose: full qpos -> the pose reported as ``info["platform_pose"]`` (closed chains, whose
            controlled joints do not give the end effector's pose by a closed form).
    """

    name: str
    env_id: str
    description: str
    joints: tuple[str, ...]
    payload: Payload
    task_space: TaskSpace | None = None
    task_defaults: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    default_gains: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    bandwidth: float = 10.0
    control_period: float = 0.001
    camera: str | None = None
    end_effector_site: str = "end_effector"
    home_key: str = "home"
    scene_file: str = "scene.xml"
    joint_speed_limits: tuple[float, ...] | None = None
    platform_pose: Callable[[np.ndarray], np.ndarray] | None = None

    @property
    def scene_path(self) -> Path:
        """Returns the path of the scene MJCF."""
        return ASSETS_DIR / self.name / self.scene_file
