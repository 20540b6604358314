"""Kinematics of the Roboturb's planar PRRR model (Weihmann 2011, sec. 7.2.1, eqs. 7.51-7.55).

Coordinates are the thesis's: the plane of motion is x-y of ``base_link`` in
``roboturb_planar.xml``, with y up (world +z); joint angles are measured about the plane's normal
(base +z), counter-clockwise positive. Joint order, which is also the MJCF's qpos and actuator
order::

    0  rail_joint  L_A      m    prismatic joint A, along the direction pi/6
    1  b_joint     theta_B  rad  absolute angle of link B-C from the x axis
    2  c_joint     theta_C  rad  relative; elbow-up is -pi < theta_C < 0
    3  d_joint     theta_D  rad  relative; theta_P = theta_B + theta_C + theta_D

Functions take one configuration, shape (4,), or a batch, shape (..., 4), unless they say otherwise.
"""

from __future__ import annotations

import numpy as np

from armbench.envs.kinematics import UnreachablePoseError

JOINT_NAMES = ("rail_joint", "b_joint", "c_joint", "d_joint")
# Direction theta_A of the prismatic joint, rad (sec. 7.2.1).
RAIL_ANGLE = np.pi / 6
RAIL_DIRECTION = np.array([np.cos(RAIL_ANGLE), np.sin(RAIL_ANGLE)])
# Start of the rail, m: 0.3 m along pi/6 from the origin. The thesis prints (0.26, 0.15); 0.2598 is
# the value that closes Table 7.12 exactly (see the model README).
RAIL_ORIGIN = 0.3 * RAIL_DIRECTION
# Links B-C, C-D and the tool D-P, m (eqs. 7.54/7.55).
LINK_LENGTHS = (0.3, 0.3, 0.05)
# Joint position limits (eq. 7.62): m for the rail, rad for B, C, D.
JOINT_LOWER_LIMITS = np.array([0.05, -np.pi, -np.pi, -np.pi])
JOINT_UPPER_LIMITS = np.array([0.3, np.pi, np.pi, np.pi])
# Actuator limits (eqs. 7.62/7.64): N for the rail, N m for B, C, D.
JOINT_FORCE_LIMITS = np.array([70.0, 10.0, 8.0, 4.0])
# Joint speed limits (Table 7.19: 0.1 m, 2.0, 2.5, 2.5 rad per 0.5 s step): m/s for the rail, rad/s
# for B, C, D.
JOINT_SPEED_LIMITS = np.array([0.2, 4.0, 5.0, 5.0])

_ELBOW_SIGNS = {"up": -1.0, "down": 1.0}


def forward_kinematics(q: np.ndarray) -> np.ndarray:
    """Returns the tool-point pose (X_P, Y_P, theta_P) of eqs. 7.51, 7.54 and 7.55, shape (..., 3).

    Args:
        q: joint positions (L_A, theta_B, theta_C, theta_D), shape (..., 4), m and rad.

    Returns:
        x and y of P in the base frame, m, and the tool angle theta_P, rad (not wrapped).
    """
    q = np.asarray(q, dtype=float)
    l1, l2, l3 = LINK_LENGTHS
    rail, a1 = q[..., 0], q[..., 1]
    a2 = a1 + q[..., 2]
    a3 = a2 + q[..., 3]
    x = (
        RAIL_ORIGIN[0]
        + rail * RAIL_DIRECTION[0]
        + l1 * np.cos(a1)
        + l2 * np.cos(a2)
        + l3 * np.cos(a3)
    )
    y = (
        RAIL_ORIGIN[1]
        + rail * RAIL_DIRECTION[1]
        + l1 * np.sin(a1)
        + l2 * np.sin(a2)
        + l3 * np.sin(a3)
    )
    return np.stack([x, y, a3], axis=-1)


def jacobian(q: np.ndarray) -> np.ndarray:
    """Returns d(X_P, Y_P, theta_P)/dq, shape (3, 4).

    Column 0 (the rail) is (cos pi/6, sin pi/6, 0); revolute column j is
    (-(Y_P - Y_j), X_P - X_j, 1), with (X_j, Y_j) the joint's position (Weihmann App. B.4). The
    transpose maps the wrench (F_x, F_y, M_z) that the tool applies to the environment to the joint
    forces that hold it: (F_A, tau_B, tau_C, tau_D) = J^T F.

    Args:
        q: joint positions, shape (4,), m and rad.
    """
    q = np.asarray(q, dtype=float)
    l1, l2, l3 = LINK_LENGTHS
    a = np.cumsum(q[1:])
    # Joint positions B, C, D and the tool point P.
    points = [RAIL_ORIGIN + q[0] * RAIL_DIRECTION]
    for length, angle in zip((l1, l2, l3), a, strict=True):
        points.append(points[-1] + length * np.array([np.cos(angle), np.sin(angle)]))
    tip = points[-1]
    columns = [np.array([RAIL_DIRECTION[0], RAIL_DIRECTION[1], 0.0])]
    for joint in points[:3]:
        columns.append(np.array([-(tip[1] - joint[1]), tip[0] - joint[0], 1.0]))
    return np.stack(columns, axis=1)


def inverse_kinematics(
    pose: np.ndarray, rail_position: float | np.ndarray, elbow: str = "up"
) -> np.ndarray:
    """Returns the joint positions that put the tool at a pose, for a given rail position.

    The method of sec. 7.2.6: with L_A fixed, B = A + L_A (cos pi/6, sin pi/6) and D = P - 0.05 (cos
    theta_P, sin theta_P); the 2R sub-chain B-C-D (0.3 m, 0.3 m) is solved on the requested elbow
    branch.

    Args:
        pose: target (X_P, Y_P, theta_P), shape (..., 3), m and rad.
        rail_position: L_A, m, a scalar or shape (...); inside the stroke [0.05, 0.3] m.
        elbow: "up" (-pi < theta_C <= 0) or "down" (0 <= theta_C < pi), sec. 7.2.1.

    Returns:
        q = (L_A, theta_B, theta_C, theta_D), shape (..., 4); the angles are wrapped to [-pi, pi).

    Raises:
        UnreachablePoseError: when the rail position is outside its stroke, or the wrist point D is
            farther than 0.6 m from B (the 2R sub-chain cannot close). The message quotes the target
            and the reason.
        ValueError: for an unknown elbow branch.
    """
    if elbow not in _ELBOW_SIGNS:
        raise ValueError(f"elbow must be one of {sorted(_ELBOW_SIGNS)}, got {elbow!r}")
    pose = np.asarray(pose, dtype=float)
    rail = np.broadcast_to(np.asarray(rail_position, dtype=float), pose.shape[:-1])
    out_of_stroke = (rail < JOINT_LOWER_LIMITS[0]) | (rail > JOINT_UPPER_LIMITS[0])
    if np.any(out_of_stroke):
        index = np.unravel_index(np.argmax(out_of_stroke), rail.shape)
        raise UnreachablePoseError(
            f"pose {pose[index].tolist()} with rail position {float(rail[index])!r} m: the rail "
            f"stroke is [{JOINT_LOWER_LIMITS[0]}, {JOINT_UPPER_LIMITS[0]}] m"
        )
    l1, l2, l3 = LINK_LENGTHS
    base = RAIL_ORIGIN + rail[..., None] * RAIL_DIRECTION
    wrist = pose[..., :2] - l3 * np.stack([np.cos(pose[..., 2]), np.sin(pose[..., 2])], axis=-1)
    delta = wrist - base
    distance_squared = np.sum(delta**2, axis=-1)
    cos_c = (distance_squared - l1**2 - l2**2) / (2 * l1 * l2)
    # The relative margin lets the stretched boundary itself (theta_C = 0) be reached.
    unreachable = np.abs(cos_c) > 1 + 1e-12
    if np.any(unreachable):
        index = np.unravel_index(np.argmax(unreachable), cos_c.shape)
        raise UnreachablePoseError(
            f"pose {pose[index].tolist()} with rail position {float(rail[index])!r} m: the wrist "
            f"point D is {np.sqrt(distance_squared[index]):.6g} m from joint B, beyond the "
            f"{l1 + l2:.3g} m reach of links B-C and C-D"
        )
    theta_c = _ELBOW_SIGNS[elbow] * np.arccos(np.clip(cos_c, -1.0, 1.0))
    theta_b = np.arctan2(delta[..., 1], delta[..., 0]) - np.arctan2(
        l2 * np.sin(theta_c), l1 + l2 * np.cos(theta_c)
    )
    theta_d = pose[..., 2] - theta_b - theta_c
    angles = np.mod(np.stack([theta_b, theta_c, theta_d], axis=-1) + np.pi, 2 * np.pi) - np.pi
    return np.concatenate([rail[..., None], angles], axis=-1)


def elbow_of(q: np.ndarray) -> str:
    """Returns the elbow branch of a configuration: "up" when theta_C < 0, else "down"."""
    return "up" if np.asarray(q, dtype=float)[2] < 0 else "down"
