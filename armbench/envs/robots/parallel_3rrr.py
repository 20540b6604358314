"""The 3-RRR planar parallel manipulator of Weihmann (2011) sec. 7.1 / Nokleby et al. (2005)."""

from __future__ import annotations

import numpy as np

from armbench.envs.kinematics import parallel_3rrr as kinematics
from armbench.envs.robot_spec import Payload, RobotSpec
from armbench.envs.task_space import TaskSpace, unwrap_path

# Every task keeps the working mode of home (mode (d): all elbows theta_B < 0).
_MODE = kinematics.HOME_MODE


def _platform_pose(theta_a: np.ndarray) -> np.ndarray:
    """Returns the platform pose (x, y, phi) reached in the home working mode, by the numerical FK."""
    return kinematics.forward_kinematics(theta_a, _MODE)


def _inverse_path(poses: np.ndarray, q_start: np.ndarray) -> np.ndarray:
    """Returns the actuated angles along a platform path, leg by leg in closed form, in the home mode."""
    theta_a = np.array([kinematics.inverse_kinematics(pose, _MODE).theta_a for pose in poses])
    return unwrap_path(theta_a, q_start)


PARALLEL_3RRR = RobotSpec(
    name="parallel_3rrr",
    env_id="armbench/Parallel3RRR-v0",
    description="3-RRR planar parallel manipulator, Weihmann (2011) sec. 7.1 (horizontal; masses assumed)",
    joints=("a1_joint", "a2_joint", "a3_joint"),
    # Assumption: a 0.1 kg instrument at the platform centre (a third of the platform's mass), 5 mm above it.
    payload=Payload(mass=0.1, inertia=(2.0e-5, 2.0e-5, 3.0e-5), offset=(0.0, 0.0, 0.005)),
    task_space=TaskSpace(
        coordinates=("x", "y", "phi"),
        units=("m", "m", "rad"),
        forward=_platform_pose,
        inverse_path=_inverse_path,
        tracks_orientation=True,
    ),
    task_defaults={
        "step": {"offset": [0.15, 0.15, 0.15]},
        "quintic": {"offset": [0.3, -0.3, 0.3], "move_time": 1.5, "hold_time": 1.0},
        "sinusoid": {"amplitude": [0.15, 0.12, 0.15], "frequency": [0.5, 0.61, 0.73], "duration": 5.0},
        "pose_step": {"offset": [0.02, -0.02, 0.1]},
        # Platform paths (x, y, phi) around the home pose P = (0.25, 0.1443) m, phi = 0.
        "circle": {"radius": 0.03, "period": 2.0, "plane": (0, 1), "ramp_time": 0.5, "duration": 4.0},
        "line": {"displacement": [0.04, 0.03, 0.1], "period": 2.0, "ramp_time": 0.5, "duration": 4.0},
    },
    bandwidth=15.0,
    control_period=0.001,
    camera="top",
    platform_pose=kinematics.pose_from_qpos,
)
