"""Sasaki's (1997) EPUSP 5-DOF teaching arm: spec, task space (wrist centre) and the 22 ms control period."""

from __future__ import annotations

import numpy as np

from armbench.envs.kinematics import sasaki_5dof as kinematics
from armbench.envs.robot_spec import Payload, RobotSpec
from armbench.envs.task_space import TaskSpace, unwrap_path


def _inverse_path(positions: np.ndarray, q_start: np.ndarray) -> np.ndarray:
    """Returns the closed-form IK of joints 1-3 along a wrist-centre path, the wrist joints held, q_start's elbow."""
    q = kinematics.inverse_kinematics(positions, q_start[3:], elbow=kinematics.elbow_of(q_start))
    return unwrap_path(q, q_start)


SASAKI_5DOF = RobotSpec(
    name="sasaki_5dof",
    env_id="armbench/Sasaki5DOF-v0",
    description="Sasaki (1997) EPUSP 5-DOF teaching arm, DH Table A.1 and Appendix B (drives assumed), 22 ms DSP",
    joints=kinematics.JOINT_NAMES,
    # Assumption: a 0.15 kg object in the gripper, a 40 mm aluminium-cased cube (I = m a^2 / 6), its centre
    # 0.06 m out along the roll axis z5 (Appendix B.34's m_c, J_c, z_c, which the thesis leaves symbolic).
    payload=Payload(mass=0.15, inertia=(4.0e-5, 4.0e-5, 4.0e-5), offset=(0.0, 0.0, 0.06)),
    task_space=TaskSpace(
        coordinates=("x", "y", "z"),
        units=("m", "m", "m"),
        forward=kinematics.wrist_position,
        inverse_path=_inverse_path,
    ),
    task_defaults={
        "step": {"offset": [0.2, -0.2, 0.2, 0.3, 0.3]},
        "quintic": {"offset": [0.6, -0.4, 0.5, 0.6, 0.8], "move_time": 2.0, "hold_time": 1.0},
        "sinusoid": {"amplitude": [0.3, 0.2, 0.3, 0.4, 0.5], "frequency": [0.25, 0.31, 0.37, 0.43, 0.53],
                     "duration": 8.0},  # fmt: skip
        "pose_step": {"offset": [0.0, 0.03, -0.03]},
        # In the vertical x-z plane in front of the arm (x points forward at home).
        "circle": {"radius": 0.05, "period": 3.0, "plane": (0, 2), "ramp_time": 1.0, "duration": 5.0},
        "line": {"displacement": [-0.08, 0.0, 0.06], "period": 3.0, "ramp_time": 1.0, "duration": 5.0},
    },
    # Joint inertias at home, armature included: 0.155, 0.443, 0.113, 0.0026, 0.0025 kg m^2. At 8 rad/s
    # (w T = 0.18 at the 22 ms period) a PD gets kp = (9.9, 28.4, 7.2, 0.17, 0.16) N m/rad: the default step
    # plus gravity stays within 60 % of each limit. The elbow's kp happens to be Sasaki's Kp = 7 (README).
    bandwidth=8.0,
    # Sasaki's DSP sampled every 22 ms [L1081]; the scenario sampling_1ms runs it at 1 ms.
    control_period=0.022,
    camera="overview",
)
