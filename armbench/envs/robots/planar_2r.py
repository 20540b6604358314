"""The Galhano (1992) planar 2R arm: spec, task space and default gains."""

from __future__ import annotations

import numpy as np

from armbench.envs.kinematics import planar_2r as kinematics
from armbench.envs.robot_spec import Payload, RobotSpec
from armbench.envs.task_space import TaskSpace


def _inverse_path(p: np.ndarray, q_start: np.ndarray) -> np.ndarray:
    """Returns the closed-form inverse kinematics along a tip path, on the elbow branch of q_start."""
    return kinematics.inverse_kinematics(p, elbow=kinematics.elbow_of(q_start))


PLANAR_2R = RobotSpec(
    name="planar_2r",
    env_id="armbench/Planar2R-v0",
    description="Galhano (1992) planar 2R arm in a vertical plane (Table 3.1)",
    joints=("shoulder_joint", "elbow_joint"),
    # Assumption: 0.5 kg point mass at the tip (13 % of the arm's mass), the m0 of Galhano's eqs. 4.14-4.16.
    payload=Payload(mass=0.5),
    task_space=TaskSpace(
        coordinates=("p1", "p2"),
        units=("m", "m"),
        forward=kinematics.forward_kinematics,
        inverse_path=_inverse_path,
    ),
    task_defaults={
        "step": {"offset": [0.3, -0.5]},
        "quintic": {"offset": [0.6, -0.8], "move_time": 1.5, "hold_time": 1.5},
        "sinusoid": {"amplitude": [0.4, 0.5], "frequency": [0.5, 0.5 * np.sqrt(2.0)], "duration": 6.0},
        "pose_step": {"offset": [-0.05, 0.08]},
        "circle": {"radius": 0.1, "period": 2.0, "plane": (0, 1), "duration": 4.5},
        "line": {"displacement": [-0.15, 0.15], "period": 2.0, "duration": 4.5},
    },
    # The joint inertias at home are 0.268 and 0.051 kg m^2; at 15 rad/s a PD gets kp = (60.4, 11.5) N m/rad,
    # which keeps the default 0.3/0.5 rad step (plus gravity) inside the 30/10 N m limits.
    bandwidth=15.0,
    control_period=0.001,
    camera="front",
)
