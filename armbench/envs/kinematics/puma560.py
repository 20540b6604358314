"""Forward and closed-form inverse kinematics of the PUMA 560 (armbench/assets/puma560).

The geometry is the standard Denavit-Hartenberg table of the Robotics Toolbox for Python 1.5.0
`Puma560` (the same numbers as `puma560.xml`). The tool point is the `end_effector` site: the origin
of DH frame 6, which is the wrist centre (the model has no tool transform), with the orientation of
frame 6.

Branches follow the labels of the toolbox's analytic solver (`ikine_a` configurations l/r, u/d,
n/f):

- arm "right": the signed reach r of the wrist centre in the arm plane is >= 0 (see `_arm_plane`);
- elbow "up": the elbow lies above the line from the shoulder to the wrist centre;
- wrist "flip": sin(q5) > 0; "noflip": sin(q5) <= 0.

All returned angles are wrapped to (-pi, pi]. Joint limits are not applied: several PUMA ranges are
not inside (-pi, pi] (shoulder -45..225 deg, elbow -225..45 deg, wrist_3 +-266 deg; qn has q3 = -pi,
which comes back as +pi), so a caller that needs a limited solution shifts angles by 2 pi and checks
the range.
"""

from __future__ import annotations

import numpy as np

from armbench.envs.kinematics import UnreachablePoseError

# Standard DH parameters (m, rad), RTB 1.5.0 Puma560; d1 = 26.45 in.
D1 = 26.45 * 0.0254
A2 = 0.4318
A3 = 0.0203
D3 = 0.15005
D4 = 0.4318
DH_D = np.array([D1, 0.0, D3, D4, 0.0, 0.0])
DH_A = np.array([0.0, A2, A3, 0.0, 0.0, 0.0])
DH_ALPHA = np.array([np.pi / 2, 0.0, -np.pi / 2, np.pi / 2, -np.pi / 2, 0.0])

# The elbow-to-wrist-centre vector in the arm plane has length L3 and sits PSI ahead of the forearm
# angle.
L3 = float(np.hypot(A3, D4))
PSI = float(np.arctan2(D4, A3))

ARMS = ("right", "left")
ELBOWS = ("up", "down")
WRISTS = ("noflip", "flip")

# Below this |sin(q5)| the wrist is treated as singular: q4 and q6 are then only defined through
# their sum, and the pose error from the choice of q4 is at most of this size.
_WRIST_SINGULAR_TOL = 1e-10
# Rounding slack when a target sits exactly on the workspace boundary (full stretch, shoulder
# cylinder).
_BOUNDARY_TOL = 1e-12


def wrap_angle(angle: np.ndarray | float) -> np.ndarray:
    """Returns angles wrapped to (-pi, pi].

    Args:
        angle: angles of any shape, rad.
    """
    return np.pi - np.mod(np.pi - np.asarray(angle, dtype=np.float64), 2.0 * np.pi)


def _rot_x(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _rot_z(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _check_q(q: np.ndarray) -> np.ndarray:
    q = np.asarray(q, dtype=np.float64)
    if q.shape != (6,):
        raise ValueError(f"q must have shape (6,), got {q.shape}")
    return q


def frames(q: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
    """Returns the world pose of DH frames 0 to 6.

    Args:
        q: joint angles, shape (6,), rad, order waist, shoulder, elbow, wrist_1, wrist_2, wrist_3.

    Returns:
        Seven (rotation (3, 3), origin (3,) in m) pairs; entry i is DH frame i, whose z axis is the
        axis of joint i + 1.
    """
    q = _check_q(q)
    rotation, origin = np.eye(3), np.zeros(3)
    poses = [(rotation, origin)]
    for theta, d, a, alpha in zip(q, DH_D, DH_A, DH_ALPHA, strict=True):
        turned = rotation @ _rot_z(theta)
        origin = origin + rotation[:, 2] * d + turned[:, 0] * a
        rotation = turned @ _rot_x(alpha)
        poses.append((rotation, origin))
    return poses


def forward_kinematics(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Returns the world pose of the `end_effector` site (DH frame 6).

    Args:
        q: joint angles, shape (6,), rad.

    Returns:
        position: shape (3,), m, in the world (base) frame.
        rotation: shape (3, 3), columns are the frame-6 axes in world coordinates.
    """
    rotation, position = frames(q)[-1]
    return position, rotation


def jacobian(q: np.ndarray) -> np.ndarray:
    """Returns the geometric Jacobian of the `end_effector` site in the world frame.

    Args:
        q: joint angles, shape (6,), rad.

    Returns:
        Shape (6, 6): rows 0-2 map q_dot (rad/s) to the site's linear velocity (m/s), rows 3-5 to
        its angular velocity (rad/s), both in world coordinates (the layout of `mj_jacSite`).
    """
    poses = frames(q)
    tip = poses[-1][1]
    jac = np.empty((6, 6))
    for i, (rotation, origin) in enumerate(poses[:-1]):
        axis = rotation[:, 2]
        jac[:3, i] = np.cross(axis, tip - origin)
        jac[3:, i] = axis
    return jac


def _arm_plane(q2: float, q3: float) -> tuple[float, float]:
    """Returns (r, h): wrist-centre reach and height above the shoulder in the arm plane, m."""
    r = A2 * np.cos(q2) + L3 * np.cos(q2 + q3 + PSI)
    h = A2 * np.sin(q2) + L3 * np.sin(q2 + q3 + PSI)
    return float(r), float(h)


def branch_of(q: np.ndarray) -> tuple[str, str, str]:
    """Returns the (arm, elbow, wrist) branch labels of a configuration.

    Args:
        q: joint angles, shape (6,), rad.

    Returns:
        ("right" | "left", "up" | "down", "noflip" | "flip"), as defined in the module docstring.
        At a singular configuration (wrist centre on the waist axis, arm stretched, q5 = 0) both
        labels of that pair describe the same configuration; the first one is reported.
    """
    q = _check_q(q)
    r, _ = _arm_plane(q[1], q[2])
    arm_sign = 1.0 if r >= 0.0 else -1.0
    arm = "right" if arm_sign > 0 else "left"
    elbow = "up" if arm_sign * np.sin(q[2] + PSI) <= 0.0 else "down"
    wrist = "flip" if np.sin(q[4]) > 0.0 else "noflip"
    return arm, elbow, wrist


def _check_target(position: np.ndarray, rotation: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    position = np.asarray(position, dtype=np.float64)
    rotation = np.asarray(rotation, dtype=np.float64)
    if position.shape != (3,) or rotation.shape != (3, 3):
        raise ValueError(
            "position must have shape (3,) and rotation (3, 3), "
            f"got {position.shape} and {rotation.shape}"
        )
    # A loose check: it catches a transposed or non-rotation input, not rounding in a valid one.
    if not np.allclose(rotation.T @ rotation, np.eye(3), atol=1e-6) or np.linalg.det(rotation) < 0:
        raise ValueError(f"rotation is not a proper rotation matrix:\n{rotation}")
    return position, rotation


def _check_label(value: str, choices: tuple[str, ...], name: str) -> None:
    if value not in choices:
        raise ValueError(f"{name}={value!r} is not one of {choices}")


def _solve_waist(position: np.ndarray, arm_sign: float) -> tuple[float, float]:
    """Returns (q1, r) placing the arm plane through the wrist centre."""
    rho_sq = position[0] ** 2 + position[1] ** 2
    reach_sq = rho_sq - D3**2
    if reach_sq < -_BOUNDARY_TOL:
        raise UnreachablePoseError(
            f"its distance {np.sqrt(rho_sq):.6f} m from the waist axis is less than the "
            f"shoulder offset d3 = {D3} m"
        )
    r = arm_sign * np.sqrt(max(reach_sq, 0.0))
    # The wrist centre is Rz(q1) (r, -d3) in the horizontal plane.
    q1 = np.arctan2(position[1], position[0]) - np.arctan2(-D3, r)
    return float(q1), float(r)


def _solve_shoulder_elbow(
    r: float, h: float, arm_sign: float, elbow_sign: float
) -> tuple[float, float]:
    """Returns (q2, q3) putting the wrist centre at reach r and height h in the arm plane."""
    cos_elbow = (r**2 + h**2 - A2**2 - L3**2) / (2.0 * A2 * L3)
    if abs(cos_elbow) > 1.0 + _BOUNDARY_TOL:
        raise UnreachablePoseError(
            f"it is {np.hypot(r, h):.6f} m from the shoulder, outside the reach "
            f"[{abs(A2 - L3):.6f}, {A2 + L3:.6f}] m"
        )
    cos_elbow = float(np.clip(cos_elbow, -1.0, 1.0))
    # Elbow up means arm_sign * sin(q3 + psi) <= 0 (see branch_of).
    sin_elbow = -arm_sign * elbow_sign * np.sqrt(1.0 - cos_elbow**2)
    q3 = np.arctan2(sin_elbow, cos_elbow) - PSI
    k1 = A2 + L3 * cos_elbow
    k2 = L3 * sin_elbow
    q2 = np.arctan2(h, r) - np.arctan2(k2, k1)
    return float(q2), float(q3)


def _solve_wrist(
    wrist_rotation: np.ndarray, flip: bool, q4_if_singular: float
) -> tuple[float, float, float]:
    """Returns (q4, q5, q6) with Rz(q4) Ry(-q5) Rz(q6) = wrist_rotation (frame 6 in frame 3)."""
    r = wrist_rotation
    sin5 = np.hypot(r[0, 2], r[1, 2]) * (1.0 if flip else -1.0)
    if abs(sin5) < _WRIST_SINGULAR_TOL:
        q4 = q4_if_singular
        if r[2, 2] > 0.0:  # q5 = 0: only q4 + q6 is defined.
            q5 = 0.0
            q6 = np.arctan2(r[1, 0], r[0, 0]) - q4
        else:  # q5 = pi (outside the joint range, kept for completeness): only q4 - q6 is defined.
            q5 = np.pi
            q6 = q4 - np.arctan2(-r[1, 0], -r[0, 0])
        return float(q4), float(q5), float(q6)
    q5 = np.arctan2(sin5, r[2, 2])
    q4 = np.arctan2(-r[1, 2] / sin5, -r[0, 2] / sin5)
    q6 = np.arctan2(-r[2, 1] / sin5, r[2, 0] / sin5)
    return float(q4), float(q5), float(q6)


def inverse_kinematics(
    position: np.ndarray,
    rotation: np.ndarray,
    *,
    arm: str = "right",
    elbow: str = "up",
    wrist: str = "noflip",
    q4_if_singular: float = 0.0,
) -> np.ndarray:
    """Returns the joint angles that put the `end_effector` site at a pose, on one branch.

    Args:
        position: target site position, shape (3,), m, world frame.
        rotation: target site orientation, shape (3, 3), columns are the frame-6 axes in the world
            frame.
        arm: "right" or "left" (module docstring).
        elbow: "up" or "down".
        wrist: "noflip" or "flip".
        q4_if_singular: q4 in rad to use when the wrist is singular (q5 = 0, where only q4 + q6 is
            defined); pass the current q4 to avoid a jump. Both wrist branches then return the same
            q.

    Returns:
        q: shape (6,), rad, wrapped to (-pi, pi]; joint limits are not applied.

    Raises:
        UnreachablePoseError: the wrist centre is closer to the waist axis than d3, or farther from
            (or closer to) the shoulder than the arm can reach.
        ValueError: bad shapes, a matrix that is not a rotation, or an unknown branch label.
    """
    position, rotation = _check_target(position, rotation)
    _check_label(arm, ARMS, "arm")
    _check_label(elbow, ELBOWS, "elbow")
    _check_label(wrist, WRISTS, "wrist")
    arm_sign = 1.0 if arm == "right" else -1.0
    elbow_sign = 1.0 if elbow == "up" else -1.0
    try:
        q1, r = _solve_waist(position, arm_sign)
        q2, q3 = _solve_shoulder_elbow(r, position[2] - D1, arm_sign, elbow_sign)
    except UnreachablePoseError as reason:
        raise UnreachablePoseError(
            f"target position {position} m (rotation {rotation.tolist()}) is unreachable: {reason}"
        ) from None
    rotation_3 = frames(np.array([q1, q2, q3, 0.0, 0.0, 0.0]))[3][0]
    q4, q5, q6 = _solve_wrist(rotation_3.T @ rotation, wrist == "flip", q4_if_singular)
    return wrap_angle(np.array([q1, q2, q3, q4, q5, q6]))


def inverse_kinematics_all(
    position: np.ndarray, rotation: np.ndarray, *, q4_if_singular: float = 0.0
) -> dict[tuple[str, str, str], np.ndarray]:
    """Returns the solutions of all eight branches.

    Args:
        position: target site position, shape (3,), m, world frame.
        rotation: target site orientation, shape (3, 3).
        q4_if_singular: as in `inverse_kinematics`.

    Returns:
        {(arm, elbow, wrist): q of shape (6,) in rad}. Every branch exists when one does.

    Raises:
        UnreachablePoseError: the position cannot be reached.
    """
    return {
        (arm, elbow, wrist): inverse_kinematics(
            position, rotation, arm=arm, elbow=elbow, wrist=wrist, q4_if_singular=q4_if_singular
        )
        for arm in ARMS
        for elbow in ELBOWS
        for wrist in WRISTS
    }
