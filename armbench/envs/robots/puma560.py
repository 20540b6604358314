"""The PUMA 560 (Armstrong-Khatib-Burdick / Corke-Armstrong-Helouvry parameters): spec and task space."""

from __future__ import annotations

import numpy as np

from armbench.envs.kinematics import puma560 as kinematics
from armbench.envs.robot_spec import Payload, RobotSpec
from armbench.envs.task_space import TaskSpace, unwrap_path

# The orientation held along the Cartesian paths: the tool frame at home (qn).
_HOME = np.array([0.0, np.pi / 4, -np.pi, 0.0, np.pi / 4, 0.0])
_HOME_ROTATION = kinematics.forward_kinematics(_HOME)[1]


def _position(q: np.ndarray) -> np.ndarray:
    """Returns the tool-point (wrist centre) position, m."""
    return kinematics.forward_kinematics(q)[0]


def _inverse_path(positions: np.ndarray, q_start: np.ndarray) -> np.ndarray:
    """Returns the closed-form IK along a tool path with the home orientation, on q_start's branch."""
    arm, elbow, wrist = kinematics.branch_of(q_start)
    q = np.array(
        [kinematics.inverse_kinematics(p, _HOME_ROTATION, arm=arm, elbow=elbow, wrist=wrist) for p in positions]
    )
    return unwrap_path(q, q_start)


PUMA560 = RobotSpec(
    name="puma560",
    env_id="armbench/Puma560-v0",
    description="Unimation PUMA 560, Corke & Armstrong-Helouvry (1994) consensus dynamics, AKB torque limits",
    joints=("waist_joint", "shoulder_joint", "elbow_joint", "wrist_1_joint", "wrist_2_joint", "wrist_3_joint"),
    # Assumption: the PUMA 560's rated 2.5 kg payload as a 0.1 m aluminium-cased cube (I = m a^2 / 6),
    # its centre 0.1 m out along the tool axis (z6) from the wrist centre.
    payload=Payload(mass=2.5, inertia=(0.00417, 0.00417, 0.00417), offset=(0.0, 0.0, 0.1)),
    task_space=TaskSpace(
        coordinates=("x", "y", "z"),
        units=("m", "m", "m"),
        forward=_position,
        inverse_path=_inverse_path,
        tracks_orientation=True,
    ),
    task_defaults={
        "step": {"offset": [0.15, -0.2, 0.3, 0.5, 0.5, 0.5]},
        "quintic": {"offset": [0.6, -0.4, 0.6, 1.0, 0.6, 1.0], "move_time": 2.0, "hold_time": 1.0},
        "sinusoid": {
            "amplitude": [0.3, 0.2, 0.3, 0.5, 0.4, 0.5],
            "frequency": [0.25, 0.31, 0.37, 0.43, 0.53, 0.61],
            "duration": 8.0,
        },
        "pose_step": {"offset": [0.0, 0.05, -0.05]},
        # In the vertical y-z plane in front of the robot (x points forward at home).
        "circle": {"radius": 0.1, "period": 3.0, "plane": (1, 2), "ramp_time": 1.0, "duration": 5.0},
        "line": {"displacement": [0.0, 0.3, 0.0], "period": 3.0, "ramp_time": 1.0, "duration": 5.0},
    },
    # At qn the joint inertias are (3.66, 4.41, 0.94, 0.19, 0.17, 0.19) kg m^2; at 12 rad/s a PD gets
    # kp = (527, 635, 135, 27, 25, 28) N m/rad, so the default step plus gravity at home needs at most 85 %
    # of each torque limit.
    bandwidth=12.0,
    control_period=0.001,
    camera="overview",
)
