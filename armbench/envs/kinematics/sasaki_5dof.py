"""Kinematics of Sasaki's (1997) EPUSP 5-DOF teaching arm (armbench/assets/sasaki_5dof).

Standard Denavit-Hartenberg table A.1 (Fu et al.; the numbers of ``sasaki_5dof.xml``)::

    joint  theta  alpha  a (m)  d (m)
    1      q1     pi/2   0      d1 (0.10, an assumption)
    2      q2     0      0.26   0.005
    3      q3     0      0.22   0
    4      q4     pi/2   0      0
    5      q5     0      0      0

Joint 1 is a vertical waist, joints 2-4 are parallel horizontal axes (shoulder, elbow, wrist pitch) and
joint 5 rolls the gripper. Frames 3, 4 and 5 share their origin, the wrist centre, which only joints 1-3
move; it is the tool point (the ``end_effector`` site) and the task-space position. As on the DSP of the
thesis ("inverse kinematics of the first 3 joints", Table 6.1), the inverse kinematics solves joints 1-3
for the wrist centre and leaves the wrist joints as they are. Coordinates are those of DH frame 0 (the
``base_link`` body), z up. Functions take one configuration, shape (5,), or a batch, shape (..., 5).
"""

from __future__ import annotations

import numpy as np

from armbench.envs.kinematics import UnreachablePoseError

# Table A.1 (cm in the thesis), m; d1 is not in the thesis (model README, step 2).
D1 = 0.10
A2 = 0.26
D2 = 0.005
A3 = 0.22
DH_A = np.array([0.0, A2, A3, 0.0, 0.0])
DH_D = np.array([D1, D2, 0.0, 0.0, 0.0])
DH_ALPHA = np.array([np.pi / 2, 0.0, 0.0, np.pi / 2, 0.0])
JOINT_NAMES = ("waist_joint", "shoulder_joint", "elbow_joint", "wrist_pitch_joint", "wrist_roll_joint")
# The ``home`` keyframe: upper arm vertical, forearm horizontal, gripper pointing down.
HOME = np.array([0.0, np.pi / 2, -np.pi / 2, 0.0, 0.0])
ELBOWS = ("up", "down")
_BOUNDARY_TOL = 1e-12


def link_transforms(q: np.ndarray) -> np.ndarray:
    """Returns the DH link transforms A_1 ... A_5 (eqs. A.1-A.5), shape (..., 5, 4, 4).

    Args:
        q: joint angles, shape (..., 5), rad.
    """
    q = np.asarray(q, dtype=float)
    c, s = np.cos(q), np.sin(q)
    ca, sa = np.cos(DH_ALPHA), np.sin(DH_ALPHA)
    transforms = np.zeros(q.shape + (4, 4))
    transforms[..., 0, 0], transforms[..., 0, 1], transforms[..., 0, 2] = c, -s * ca, s * sa
    transforms[..., 1, 0], transforms[..., 1, 1], transforms[..., 1, 2] = s, c * ca, -c * sa
    transforms[..., 2, 1], transforms[..., 2, 2] = sa, ca
    transforms[..., 0, 3], transforms[..., 1, 3], transforms[..., 2, 3] = DH_A * c, DH_A * s, DH_D
    transforms[..., 3, 3] = 1.0
    return transforms


def forward_kinematics(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Returns the pose of DH frame 5 (the ``end_effector`` site) in frame 0.

    Args:
        q: joint angles, shape (..., 5), rad.

    Returns:
        position of the wrist centre, shape (..., 3), m; rotation, shape (..., 3, 3), whose columns are
        x5, y5, z5 (z5 is the gripper's roll axis) in frame 0.
    """
    transforms = link_transforms(q)
    pose = transforms[..., 0, :, :]
    for i in range(1, 5):
        pose = pose @ transforms[..., i, :, :]
    return pose[..., :3, 3], pose[..., :3, :3]


def wrist_position(q: np.ndarray) -> np.ndarray:
    """Returns the wrist centre p = (X c1 + d2 s1, X s1 - d2 c1, d1 + Y), shape (..., 3), m.

    X = a2 c2 + a3 c23 and Y = a2 s2 + a3 s23 are the wrist's coordinates in the arm plane (frame 1).

    Args:
        q: joint angles, shape (..., 5) (only q1-q3 matter), rad.
    """
    q = np.asarray(q, dtype=float)
    q1, q2, q23 = q[..., 0], q[..., 1], q[..., 1] + q[..., 2]
    x = A2 * np.cos(q2) + A3 * np.cos(q23)
    y = A2 * np.sin(q2) + A3 * np.sin(q23)
    return np.stack(
        [x * np.cos(q1) + D2 * np.sin(q1), x * np.sin(q1) - D2 * np.cos(q1), D1 + y], axis=-1
    )


def wrist_jacobian(q: np.ndarray) -> np.ndarray:
    """Returns d(wrist centre)/dq, shape (3, 5), m/rad (columns 4 and 5 are zero).

    Args:
        q: joint angles, shape (5,), rad.
    """
    q1, q2, q23 = q[0], q[1], q[1] + q[2]
    c1, s1 = np.cos(q1), np.sin(q1)
    x = A2 * np.cos(q2) + A3 * np.cos(q23)
    dx = np.array([-A2 * np.sin(q2) - A3 * np.sin(q23), -A3 * np.sin(q23)])
    dy = np.array([A2 * np.cos(q2) + A3 * np.cos(q23), A3 * np.cos(q23)])
    jacobian = np.zeros((3, 5))
    jacobian[:, 0] = [-x * s1 + D2 * c1, x * c1 + D2 * s1, 0.0]
    jacobian[0, 1:3] = dx * c1
    jacobian[1, 1:3] = dx * s1
    jacobian[2, 1:3] = dy
    return jacobian


def inverse_kinematics(p: np.ndarray, wrist: np.ndarray, elbow: str = "up") -> np.ndarray:
    """Returns the joint angles that put the wrist centre at p, joints 4-5 as given.

    px^2 + py^2 = X^2 + d2^2 fixes the reach X >= 0 in the arm plane (the arm in front of the waist) and
    q1 = atan2(py, px) + atan2(d2, X); (X, pz - d1) is then a 2R problem with links a2, a3.

    Args:
        p: wrist-centre position(s), shape (..., 3), m.
        wrist: (q4, q5), shape (2,) or (..., 2), rad.
        elbow: "up" (q3 < 0: the elbow above the line shoulder-wrist when X > 0) or "down" (q3 > 0).

    Returns:
        q, shape (..., 5), rad; q1-q3 wrapped to (-pi, pi].

    Raises:
        UnreachablePoseError: when p is within d2 of the waist axis or out of the 2R reach.
        ValueError: for an unknown elbow branch.
    """
    if elbow not in ELBOWS:
        raise ValueError(f"elbow must be one of {ELBOWS}, got {elbow!r}")
    p = np.asarray(p, dtype=float)
    horizontal_squared = p[..., 0] ** 2 + p[..., 1] ** 2 - D2**2
    x = np.sqrt(np.maximum(horizontal_squared, 0.0))
    y = p[..., 2] - D1
    cos_q3 = (x**2 + y**2 - A2**2 - A3**2) / (2 * A2 * A3)
    bad = (horizontal_squared < 0) | (np.abs(cos_q3) > 1 + _BOUNDARY_TOL)
    if np.any(bad):
        worst = p.reshape(-1, 3)[np.argmax(bad.reshape(-1))]
        raise UnreachablePoseError(
            f"wrist centre {worst.tolist()} m is out of reach: it must lie more than d2 = {D2} m from the waist "
            f"axis and within {abs(A2 - A3):.3g}-{A2 + A3:.3g} m of the shoulder"
        )
    q3 = (-1.0 if elbow == "up" else 1.0) * np.arccos(np.clip(cos_q3, -1.0, 1.0))
    q2 = np.arctan2(y, x) - np.arctan2(A3 * np.sin(q3), A2 + A3 * np.cos(q3))
    q1 = np.arctan2(p[..., 1], p[..., 0]) + np.arctan2(D2, x)
    angles = np.pi - np.mod(np.pi - np.stack([q1, q2, q3], axis=-1), 2 * np.pi)
    wrist = np.broadcast_to(np.asarray(wrist, dtype=float), angles.shape[:-1] + (2,))
    return np.concatenate([angles, wrist], axis=-1)


def elbow_of(q: np.ndarray) -> str:
    """Returns the elbow branch ("up" when q3 < 0, else "down") of a configuration."""
    return "up" if np.asarray(q, dtype=float)[2] < 0 else "down"
