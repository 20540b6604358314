"""Kinematics of the Galhano (1992) planar 2R arm (Table 2.3, eqs. 4.8-4.13).

Coordinates are those of the thesis: p = (p1, p2) in the plane of motion, relative to the shoulder axis,
p1 horizontal (world +x) and p2 vertical (world +z, against gravity); q1 is measured from the horizontal and
q2 is relative to link 1. All functions accept a single configuration, shape (2,), or a batch, shape (N, 2).
"""

from __future__ import annotations

import numpy as np

from armbench.envs.kinematics import UnreachablePoseError

# Table 3.1 link lengths, m; they match planar_2r.xml.
LINK_LENGTHS = (0.3, 0.3)


def forward_kinematics(q: np.ndarray) -> np.ndarray:
    """Returns the tip position p = (l1 C1 + l2 C12, l1 S1 + l2 S12), shape (..., 2), m.

    Args:
        q: joint angles (q1, q2), shape (..., 2), rad.
    """
    q = np.asarray(q, dtype=float)
    l1, l2 = LINK_LENGTHS
    q1, q12 = q[..., 0], q[..., 0] + q[..., 1]
    return np.stack([l1 * np.cos(q1) + l2 * np.cos(q12), l1 * np.sin(q1) + l2 * np.sin(q12)], axis=-1)


def jacobian(q: np.ndarray) -> np.ndarray:
    """Returns the tip Jacobian dp/dq, shape (2, 2) (eq. 4.10b with the sign of entry (1, 2) corrected).

    Args:
        q: joint angles, shape (2,), rad.
    """
    l1, l2 = LINK_LENGTHS
    q1, q12 = q[0], q[0] + q[1]
    return np.array(
        [
            [-l1 * np.sin(q1) - l2 * np.sin(q12), -l2 * np.sin(q12)],
            [l1 * np.cos(q1) + l2 * np.cos(q12), l2 * np.cos(q12)],
        ]
    )


def inverse_kinematics(
    p: np.ndarray, elbow: str = "up", link_lengths: tuple[float, float] = LINK_LENGTHS
) -> np.ndarray:
    """Returns the joint angles that put the tip at p (eq. 4.11a), shape (..., 2), rad.

    Args:
        p: tip position(s) (p1, p2), shape (..., 2), m.
        elbow: "up" (q2 < 0, elbow above the line shoulder-tip) or "down" (q2 > 0).
        link_lengths: (l1, l2), m (another arm of the same family, e.g. Galhano's link-ratio sweep).

    Raises:
        UnreachablePoseError: when a target lies outside the annulus (l1 - l2)^2 <= |p|^2 <= (l1 + l2)^2
            (eq. 4.12), or on the shoulder axis where q1 is undefined for l1 = l2.
        ValueError: for an unknown elbow branch.
    """
    if elbow not in ("up", "down"):
        raise ValueError(f"elbow must be 'up' or 'down', got {elbow!r}")
    p = np.asarray(p, dtype=float)
    l1, l2 = link_lengths
    radius_squared = p[..., 0] ** 2 + p[..., 1] ** 2
    cos_q2 = (radius_squared - l1**2 - l2**2) / (2 * l1 * l2)
    # A relative tolerance lets the boundary of the workspace itself be reached.
    bad = (np.abs(cos_q2) > 1 + 1e-12) | (radius_squared < 1e-24)
    if np.any(bad):
        worst = p.reshape(-1, 2)[np.argmax(bad.reshape(-1))]
        raise UnreachablePoseError(
            f"tip position {worst.tolist()} m is outside the 2R workspace "
            f"{abs(l1 - l2):.3g} m < |p| <= {l1 + l2:.3g} m"
        )
    sign = -1.0 if elbow == "up" else 1.0
    q2 = sign * np.arccos(np.clip(cos_q2, -1.0, 1.0))
    q1 = np.arctan2(p[..., 1], p[..., 0]) - np.arctan2(l2 * np.sin(q2), l1 + l2 * np.cos(q2))
    q1 = np.mod(q1 + np.pi, 2 * np.pi) - np.pi
    return np.stack([q1, q2], axis=-1)


def inverse_rates(
    q: np.ndarray, pd: np.ndarray, pdd: np.ndarray, link_lengths: tuple[float, float] = LINK_LENGTHS
) -> tuple[np.ndarray, np.ndarray]:
    """Returns the joint velocities and accelerations (qd, qdd) for tip velocity pd and acceleration pdd at q.

    Eqs. 4.11b-c with q12 = q1 + q2: qd = J^-1 pd, and
    (qdd1, qdd12) = [[l2 C12, l2 S12], [-l1 C1, -l1 S1]] pdd / (l1 l2 S2)
    + [[l1 l2 C2, l2^2], [-l1^2, -l1 l2 C2]] (qd1^2, qd12^2) / (l1 l2 S2); qdd2 = qdd12 - qdd1. Singular at
    S2 = 0 (eq. 4.13).

    Args:
        q: joint angles, shape (..., 2), rad.
        pd: tip velocity, shape (..., 2), m/s.
        pdd: tip acceleration, shape (..., 2), m/s^2.
        link_lengths: (l1, l2), m.
    """
    l1, l2 = link_lengths
    q, pd, pdd = (np.asarray(a, dtype=float) for a in (q, pd, pdd))
    c1, s1 = np.cos(q[..., 0]), np.sin(q[..., 0])
    c12, s12 = np.cos(q[..., 0] + q[..., 1]), np.sin(q[..., 0] + q[..., 1])
    c2, det = np.cos(q[..., 1]), l1 * l2 * np.sin(q[..., 1])
    qd1 = (l2 * c12 * pd[..., 0] + l2 * s12 * pd[..., 1]) / det
    qd12 = (-l1 * c1 * pd[..., 0] - l1 * s1 * pd[..., 1]) / det
    squares = (qd1**2, qd12**2)
    qdd1 = (l2 * c12 * pdd[..., 0] + l2 * s12 * pdd[..., 1] + l1 * l2 * c2 * squares[0] + l2**2 * squares[1]) / det
    qdd12 = (-l1 * c1 * pdd[..., 0] - l1 * s1 * pdd[..., 1] - l1**2 * squares[0] - l1 * l2 * c2 * squares[1]) / det
    return np.stack([qd1, qd12 - qd1], axis=-1), np.stack([qdd1, qdd12 - qdd1], axis=-1)


def elbow_of(q: np.ndarray) -> str:
    """Returns the elbow branch ("up" or "down") of a configuration, so a path can stay on it."""
    return "up" if q[1] < 0 else "down"
