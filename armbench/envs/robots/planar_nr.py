"""Duarte's (2002) planar redundant arms: nR, total length 3 m and mass 3 kg split equally (n = 2 ... 5)."""

from __future__ import annotations

import numpy as np

from armbench.envs.kinematics.planar_nr import PlanarChain, elbow_sign, proximal_inverse_kinematics
from armbench.envs.redundancy import PlanarSubchain
from armbench.envs.robot_spec import Payload, RobotSpec
from armbench.envs.task_space import TaskSpace, unwrap_path

# Duarte L2335: l_T = 3 m and m_T = 3 kg, split equally.
TOTAL_LENGTH = 3.0
# Per-joint defaults, truncated to n: the step keeps PD's kp e plus gravity below the torque limits.
_STEP_OFFSETS = (0.1, 0.1, 0.1, 0.15, 0.2)
_QUINTIC_OFFSETS = (0.4, -0.4, 0.4, -0.4, 0.4)
_FREQUENCIES = (0.3, 0.37, 0.43, 0.53, 0.61)


def chain(n: int) -> PlanarChain:
    """Returns the chain of Duarte's nR arm: l_i = 3 / n m from joint 1 at the origin of the plane."""
    return PlanarChain(tuple([TOTAL_LENGTH / n] * n))


def _spec(n: int, name: str, env_id: str, description: str) -> RobotSpec:
    """Returns the spec of the nR arm of MJCF ``name``."""
    planar_chain = chain(n)

    def inverse_path(points: np.ndarray, q_start: np.ndarray) -> np.ndarray:
        # The redundancy resolved by holding the distal joints where they start; joints 1-2 in closed form.
        q = proximal_inverse_kinematics(planar_chain, points, np.broadcast_to(q_start[2:], (len(points), n - 2)),
                                        elbow_sign(planar_chain, q_start))  # fmt: skip
        return unwrap_path(q, q_start)

    return RobotSpec(
        name=name,
        env_id=env_id,
        description=description,
        joints=tuple(f"q{i}_joint" for i in range(1, n + 1)),
        # Assumption: a 0.3 kg point mass at the tip (10 % of the arm's mass); the thesis has no payload.
        payload=Payload(mass=0.3),
        task_space=TaskSpace(
            coordinates=("x", "y"),
            units=("m", "m"),
            forward=planar_chain.forward_kinematics,
            inverse_path=inverse_path,
            planar_subchain=PlanarSubchain(planar_chain, tuple(range(n)), plane="world x right, world z up"),
        ),
        task_defaults={
            "step": {"offset": list(_STEP_OFFSETS[:n])},
            "quintic": {"offset": list(_QUINTIC_OFFSETS[:n]), "move_time": 2.0, "hold_time": 1.0},
            "sinusoid": {"amplitude": 0.2, "frequency": list(_FREQUENCIES[:n]), "duration": 6.0},
            "pose_step": {"offset": [0.1, -0.1]},
            "circle": {"radius": 0.2, "period": 3.0, "plane": (0, 1), "ramp_time": 1.0, "duration": 5.0},
            "line": {"displacement": [-0.3, 0.3], "period": 3.0, "ramp_time": 1.0, "duration": 5.0},
            # Duarte's case with CLP drift and the OLM run (3R-1, sec. 4.5): r = 1 m, rho = 0.5 m, omega0 = 3.
            "clp_circle": {"centre_distance": 1.0, "radius": 0.5, "angular_rate": 3.0},
            "olm_circle": {"centre_distance": 1.0, "radius": 0.5, "angular_rate": 3.0},
        },
        # The joint inertias at home (armature included) fall from about 7 to 0.09 kg m^2 along the arm; at
        # 8 rad/s a PD's kp e for the default step plus gravity at home stays within 80 % of each limit.
        bandwidth=8.0,
        control_period=0.001,
        camera="front",
    )


PLANAR_2R_DUARTE = _spec(2, "planar_2r_duarte", "armbench/Planar2RDuarte-v0",
                         "Duarte (2002) planar 2R, 2 x 1.5 m, 2 x 1.5 kg: the non-redundant reference of the nR family")
PLANAR_3R = _spec(3, "planar_3r", "armbench/Planar3R-v0", "Duarte (2002) planar redundant 3R, 3 x 1 m, 3 x 1 kg")
PLANAR_4R = _spec(4, "planar_4r", "armbench/Planar4R-v0", "Duarte (2002) planar redundant 4R, 4 x 0.75 m, 4 x 0.75 kg")
PLANAR_5R = _spec(5, "planar_5r", "armbench/Planar5R-v0", "Duarte (2002) planar redundant 5R, 5 x 0.6 m, 5 x 0.6 kg")
