"""Kinematics of planar revolute chains: Duarte's nR arms and the planar sub-chains of the Roboturbs.

A chain of n revolute joints with parallel axes moves its tool point p in a plane. Angles are relative
(q_i is link i's angle from link i-1, counter-clockwise positive); link i's absolute angle is
phi_i = angle_offset + q_1 + ... + q_i, so (Duarte 2002, eq. 3.6)

    p = base + sum_i l_i (cos phi_i, sin phi_i).

The task is the position p only (m = 2), so a chain with n > 2 is redundant by n - 2. Yoshikawa's
manipulability mu = sqrt(det(J J^T)) (Duarte eq. 3.28) has units m^2 and does not depend on q_1.
Functions take one configuration, shape (n,), or a batch, shape (..., n).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from armbench.envs.kinematics import UnreachablePoseError

# Relative slack on the 2R reach condition |cos| <= 1, so the stretched boundary itself is reachable.
_REACH_TOL = 1e-12


@dataclass(frozen=True)
class PlanarChain:
    """A planar revolute chain in its own plane coordinates.

    Attributes:
        link_lengths: l_1 ... l_n, m (joint i to joint i+1; the last one to the tool point).
        base: position of joint 1 in the plane, m.
        angle_offset: absolute angle of link 1 when q_1 = 0, rad.
    """

    link_lengths: tuple[float, ...]
    base: tuple[float, float] = (0.0, 0.0)
    angle_offset: float = 0.0

    @property
    def n(self) -> int:
        """Returns the number of joints."""
        return len(self.link_lengths)

    @property
    def reach(self) -> float:
        """Returns the largest distance from the base the tool point can reach, m."""
        return float(sum(self.link_lengths))

    def absolute_angles(self, q: np.ndarray) -> np.ndarray:
        """Returns phi_i = angle_offset + q_1 + ... + q_i, shape (..., n), rad."""
        return self.angle_offset + np.cumsum(np.asarray(q, dtype=float), axis=-1)

    def forward_kinematics(self, q: np.ndarray) -> np.ndarray:
        """Returns the tool point p, shape (..., 2), m.

        Args:
            q: relative joint angles, shape (..., n), rad.
        """
        phi = self.absolute_angles(q)
        lengths = np.asarray(self.link_lengths)
        return np.asarray(self.base) + np.stack(
            [np.sum(lengths * np.cos(phi), axis=-1), np.sum(lengths * np.sin(phi), axis=-1)], axis=-1
        )

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """Returns dp/dq, shape (..., 2, n) (Duarte eq. 3.12).

        Column j is (-sum_{i>=j} l_i sin phi_i, sum_{i>=j} l_i cos phi_i): the tool point's velocity when
        joint j alone turns at 1 rad/s.

        Args:
            q: relative joint angles, shape (..., n), rad.
        """
        phi = self.absolute_angles(q)
        lengths = np.asarray(self.link_lengths)
        # Suffix sums over i >= j of the link vectors.
        x = np.flip(np.cumsum(np.flip(lengths * np.cos(phi), axis=-1), axis=-1), axis=-1)
        y = np.flip(np.cumsum(np.flip(lengths * np.sin(phi), axis=-1), axis=-1), axis=-1)
        return np.stack([-y, x], axis=-2)

    def manipulability(self, q: np.ndarray) -> np.ndarray:
        """Returns Yoshikawa's mu = sqrt(det(J J^T)), shape (...), m^2 (Duarte eq. 3.28).

        Args:
            q: relative joint angles, shape (..., n), rad.
        """
        jacobian = self.jacobian(q)
        jjt = jacobian @ np.swapaxes(jacobian, -1, -2)
        determinant = jjt[..., 0, 0] * jjt[..., 1, 1] - jjt[..., 0, 1] * jjt[..., 1, 0]
        return np.sqrt(np.maximum(determinant, 0.0))

    def velocity_product(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """Returns J_dot(q, qd) qd = -sum_i l_i phi_dot_i^2 (cos phi_i, sin phi_i), shape (..., 2), m/s^2.

        The tool point's acceleration is J qdd + J_dot qd; this is its part at zero joint acceleration.

        Args:
            q: relative joint angles, shape (..., n), rad.
            qd: relative joint rates, shape (..., n), rad/s.
        """
        phi = self.absolute_angles(q)
        phi_dot_squared = np.cumsum(np.asarray(qd, dtype=float), axis=-1) ** 2
        lengths = np.asarray(self.link_lengths)
        return -np.stack(
            [np.sum(lengths * phi_dot_squared * np.cos(phi), axis=-1),
             np.sum(lengths * phi_dot_squared * np.sin(phi), axis=-1)], axis=-1,
        )  # fmt: skip


def proximal_inverse_kinematics(
    chain: PlanarChain, p: np.ndarray, distal: np.ndarray, elbow: float
) -> np.ndarray:
    """Returns the whole chain's angles that put the tool point at p with the distal joints given.

    With q_3 ... q_n fixed, everything past joint 2 is one rigid link of length L' at the angle beta from
    link 2, so (q_1, q_2) solve a 2R arm (l_1, L') in closed form (Duarte eqs. 3.8-3.9).

    Args:
        chain: the chain.
        p: tool point(s), shape (..., 2), m.
        distal: q_3 ... q_n, shape (..., n - 2), rad (shape (..., 0) for a 2R chain).
        elbow: +1 or -1, the sign of sin(q_2 + beta) (the 2R elbow branch).

    Returns:
        q, shape (..., n), rad; q_1 wrapped to (-pi, pi].

    Raises:
        UnreachablePoseError: when p is out of the 2R reach |l_1 - L'| <= |p - base| <= l_1 + L'.
    """
    q, reachable = proximal_angles(chain, p, distal, elbow)
    if not np.all(reachable):
        index = np.unravel_index(np.argmin(reachable), reachable.shape) if reachable.ndim else ()
        p = np.broadcast_to(np.asarray(p, dtype=float), q.shape[:-1] + (2,))
        distance = np.linalg.norm(p[index] - np.asarray(chain.base))
        raise UnreachablePoseError(
            f"tool point {p[index].tolist()} m, {distance:.6g} m from the chain's base, is out of the reach of "
            f"links 1-2 with the distal joints at {np.asarray(distal, dtype=float)[index].tolist()} rad"
        )
    return q


def proximal_angles(
    chain: PlanarChain, p: np.ndarray, distal: np.ndarray, elbow: float
) -> tuple[np.ndarray, np.ndarray]:
    """Returns ``proximal_inverse_kinematics``'s q and a mask of the reachable points, without raising.

    Unreachable points get NaN angles; q and the mask have shapes (..., n) and (...).
    """
    p = np.asarray(p, dtype=float)
    distal = np.asarray(distal, dtype=float)
    lengths = chain.link_lengths
    # The vector from joint 2 to the tool point, in link 2's frame.
    psi = np.cumsum(distal, axis=-1)
    far_x = lengths[1] + np.sum(np.asarray(lengths[2:]) * np.cos(psi), axis=-1)
    far_y = np.sum(np.asarray(lengths[2:]) * np.sin(psi), axis=-1)
    virtual_length, beta = np.hypot(far_x, far_y), np.arctan2(far_y, far_x)
    delta = p - np.asarray(chain.base)
    l1 = lengths[0]
    cos_gamma = (np.sum(delta**2, axis=-1) - l1**2 - virtual_length**2) / (2 * l1 * virtual_length)
    reachable = np.abs(cos_gamma) <= 1 + _REACH_TOL
    gamma = elbow * np.arccos(np.where(reachable, np.clip(cos_gamma, -1.0, 1.0), np.nan))
    phi1 = np.arctan2(delta[..., 1], delta[..., 0]) - np.arctan2(
        virtual_length * np.sin(gamma), l1 + virtual_length * np.cos(gamma)
    )
    q1 = np.pi - np.mod(np.pi - (phi1 - chain.angle_offset), 2 * np.pi)
    q12 = np.stack(np.broadcast_arrays(q1, gamma - beta), axis=-1)
    distal = np.broadcast_to(distal, q12.shape[:-1] + distal.shape[-1:])
    return np.concatenate([q12, distal], axis=-1), reachable


def elbow_sign(chain: PlanarChain, q: np.ndarray) -> float:
    """Returns the 2R elbow branch (+1 or -1) of a configuration, as ``proximal_inverse_kinematics`` takes it."""
    q = np.asarray(q, dtype=float)
    psi = np.cumsum(q[2:])
    lengths = chain.link_lengths
    far_x = lengths[1] + np.sum(np.asarray(lengths[2:]) * np.cos(psi))
    far_y = np.sum(np.asarray(lengths[2:]) * np.sin(psi))
    return 1.0 if np.sin(q[1] + np.arctan2(far_y, far_x)) >= 0 else -1.0
