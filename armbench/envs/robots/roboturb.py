"""The Roboturb of Weihmann (2011): its planar PRRR model and the 7-DOF spatial robot (a reconstruction)."""

from __future__ import annotations

import numpy as np

from armbench.envs.kinematics import roboturb as spatial
from armbench.envs.kinematics import roboturb_planar as planar
from armbench.envs.kinematics.planar_nr import PlanarChain
from armbench.envs.redundancy import PlanarSubchain
from armbench.envs.robot_spec import Payload, RobotSpec
from armbench.envs.task_space import TaskSpace, unwrap_path

_PLANAR_REVOLUTE = np.array([False, True, True, True])
_SPATIAL_REVOLUTE = np.array([False] + [True] * 6)
_SPATIAL_HOME_ROTATION = spatial.forward_kinematics(spatial.HOME)[1]


def _planar_inverse_path(poses: np.ndarray, q_start: np.ndarray) -> np.ndarray:
    """Returns the closed-form PRRR inverse kinematics along a tool path (x, y, theta_P).

    The rail is held where it starts (the redundancy resolved by fixing L_A), and the elbow mode is that of
    q_start.
    """
    q = planar.inverse_kinematics(poses, q_start[0], elbow=planar.elbow_of(q_start))
    return unwrap_path(q, q_start, _PLANAR_REVOLUTE)


def _spatial_position(q: np.ndarray) -> np.ndarray:
    """Returns the flange position in the base frame, m."""
    return spatial.forward_kinematics(q)[0]


def _spatial_inverse_path(positions: np.ndarray, q_start: np.ndarray) -> np.ndarray:
    """Returns the redundancy-resolved inverse kinematics along a flange path with the home orientation held.

    Damped least squares, warm-started sample by sample, with the null space pulled towards home (rail
    mid-stroke).
    """
    rotations = np.broadcast_to(_SPATIAL_HOME_ROTATION, (len(positions), 3, 3))
    path = spatial.joint_path(positions, rotations, q_start)
    return unwrap_path(path.q, q_start, _SPATIAL_REVOLUTE)


# The redundancy-resolution tasks drive the three parallel revolute joints (planar B, C, D = spatial C, D, F:
# links 0.3, 0.3 and the 0.05 tool) with the tool point's position as the task; the rail (and the spatial
# robot's rolls B, E, G) stay at home, the rail at mid-stroke (L_A = 0.175 m), which fixes the chain's base.
_HOME_RAIL = 0.175
_PLANAR_SUBCHAIN = PlanarSubchain(
    PlanarChain(planar.LINK_LENGTHS, base=tuple(planar.RAIL_ORIGIN + _HOME_RAIL * planar.RAIL_DIRECTION)),
    joints=(1, 2, 3),
    plane="thesis x right, y up (world z)",
)
_SPATIAL_SUBCHAIN = PlanarSubchain(
    # C sits at (0.15, -L_A, -0.089) in the base frame; C, D, F turn about base z, the plane is base x-y.
    PlanarChain(spatial.LINK_LENGTHS, base=(float(spatial.SHOULDER_OFFSET[0]), -_HOME_RAIL)),
    joints=(2, 3, 5),
    plane="base x horizontal, base y up (the rail)",
)
# Duarte's drifting case scaled to the 0.65 m chain: r = l_T / 3, rho = l_T / 6 (his r = 1, rho = 0.5 of 3 m).
_CIRCLE_OF_REDUNDANCY = {"centre_distance": 0.22, "radius": 0.11, "angular_rate": 3.0, "centre_angle": 0.0}

# Assumption (both robots): a 0.5 kg repair tool (grinder head) as a 60 mm aluminium cube, its centre 30 mm
# beyond the tool point along the tool axis; the thesis gives no payload.
_TOOL = Payload(mass=0.5, inertia=(3.0e-4, 3.0e-4, 3.0e-4), offset=(0.0, 0.0, 0.03))

ROBOTURB_PLANAR = RobotSpec(
    name="roboturb_planar",
    env_id="armbench/RoboturbPlanar-v0",
    description="Roboturb planar PRRR model, Weihmann (2011) sec. 7.2 (vertical plane, masses assumed)",
    joints=planar.JOINT_NAMES,
    payload=_TOOL,
    task_space=TaskSpace(
        coordinates=("x", "y", "theta_p"),
        units=("m", "m", "rad"),
        forward=planar.forward_kinematics,
        inverse_path=_planar_inverse_path,
        tracks_orientation=True,
        planar_subchain=_PLANAR_SUBCHAIN,
    ),
    task_defaults={
        "step": {"offset": [0.04, 0.2, -0.3, 0.3]},
        "quintic": {"offset": [0.1, 0.4, -0.5, 0.5], "move_time": 2.0, "hold_time": 1.0},
        "sinusoid": {"amplitude": [0.05, 0.3, 0.4, 0.5], "frequency": [0.3, 0.37, 0.43, 0.53], "duration": 6.0},
        "pose_step": {"offset": [-0.05, 0.05, 0.0]},
        "circle": {"radius": 0.08, "period": 3.0, "plane": (0, 1), "ramp_time": 1.0, "duration": 5.0},
        "line": {"displacement": [-0.15, 0.1, 0.0], "period": 3.0, "ramp_time": 1.0, "duration": 5.0},
        "clp_circle": _CIRCLE_OF_REDUNDANCY,
        "olm_circle": _CIRCLE_OF_REDUNDANCY,
    },
    # Joint inertias at home: 3.18 kg (rail, with the reflected rotor mass), 0.123, 0.059 and 0.010 kg m^2;
    # at 10 rad/s a PD gets kp = (318 N/m, 12.3, 5.9, 1.0 N m/rad), so the default step needs at most 45 % of
    # each limit (70 N; 10, 8, 4 N m).
    bandwidth=10.0,
    control_period=0.001,
    camera="front",
    joint_speed_limits=tuple(planar.JOINT_SPEED_LIMITS),
)

ROBOTURB = RobotSpec(
    name="roboturb",
    env_id="armbench/Roboturb-v0",
    description="Roboturb 7-DOF turbine-repair robot, Weihmann (2011) sec. 7.2.7 (geometry reconstructed)",
    joints=spatial.JOINT_NAMES,
    payload=_TOOL,
    task_space=TaskSpace(
        coordinates=("x", "y", "z"),
        units=("m", "m", "m"),
        forward=_spatial_position,
        inverse_path=_spatial_inverse_path,
        tracks_orientation=True,
        planar_subchain=_SPATIAL_SUBCHAIN,
    ),
    task_defaults={
        "step": {"offset": [0.04, 0.3, 0.2, -0.3, 0.4, 0.3, 0.4]},
        "quintic": {"offset": [0.1, 0.5, 0.4, -0.5, 0.8, 0.5, 0.8], "move_time": 2.0, "hold_time": 1.0},
        "sinusoid": {
            "amplitude": [0.05, 0.3, 0.3, 0.4, 0.5, 0.4, 0.5],
            "frequency": [0.3, 0.35, 0.41, 0.47, 0.53, 0.59, 0.67],
            "duration": 6.0,
        },
        "pose_step": {"offset": [0.0, 0.04, 0.04]},
        # In the base y-z plane, across the flange axis (base x at home): the tool sweeps a repair patch.
        "circle": {"radius": 0.05, "period": 3.0, "plane": (1, 2), "ramp_time": 1.0, "duration": 5.0},
        "line": {"displacement": [0.0, 0.0, 0.12], "period": 3.0, "ramp_time": 1.0, "duration": 5.0},
        "clp_circle": _CIRCLE_OF_REDUNDANCY,
        "olm_circle": _CIRCLE_OF_REDUNDANCY,
    },
    # Joint inertias at home: 4.20 kg (rail), 0.231, 0.152, 0.069, 0.010, 0.010, 0.010 kg m^2; at 10 rad/s a
    # PD's step torque stays within 55 % of each limit (70 N; 10, 10, 8, 4, 4, 4 N m).
    bandwidth=10.0,
    control_period=0.001,
    camera="oblique",
)
