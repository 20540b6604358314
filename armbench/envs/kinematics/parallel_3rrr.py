"""Kinematics and statics of the 3-RRR planar parallel manipulator and its 3-RPRR variant.

The geometry is that of Weihmann (2011) §7.1 / Nokleby et al. (2005), and matches
`armbench/assets/parallel_3rrr/`. All coordinates are in the world frame of the MJCF, which is the
thesis frame: origin at joint A1, motion in the x-y plane, angles counter-clockwise about +z.

Conventions:

- A platform pose is `(x, y, phi)`: the position of P (the platform centroid, the `end_effector`
  site) in m, and the platform angle in rad (0 when edge C1-C2 is parallel to +x).
- Leg i is A_i-B_i-C_i. `theta_a[i]` is the absolute angle of link A_iB_i from +x; `theta_b[i]`
  is the angle of link B_iC_i relative to link A_iB_i; `theta_c[i]` is the platform angle relative
  to link B_iC_i, so that `phi = theta_a[i] + theta_b[i] + theta_c[i]` (mod 2 pi).
- A working mode is one sign pattern of `theta_b`, written as three letters, `p` for
  `theta_b[i] > 0` and `m` for `theta_b[i] < 0`: `"mmm"` is Weihmann's mode (d).
- The 3-RPRR has a prismatic joint D_i along link A_iB_i; its coordinate `extension[i]` (m) is the
  change of the A_iB_i distance from the nominal `L1`, so `|A_iB_i| = L1 + extension[i]`.
- Wrenches are `(Fx, Fy, Mz)` in N and N m, the wrench the platform exerts on its environment
  (e.g. on a holder), with the moment taken about P.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from armbench.envs.kinematics import UnreachablePoseError

L1 = 0.2
"""Nominal length A_iB_i of the proximal links, m (Weihmann Table 7.2)."""
L2 = 0.2
"""Length B_iC_i of the distal links, m (Weihmann Table 7.2)."""
BASE_SIDE = 0.5
"""Side of the equilateral base triangle A1A2A3, m (Weihmann Table 7.2)."""
PLATFORM_SIDE = 0.2
"""Side of the equilateral platform triangle C1C2C3, m (Weihmann Table 7.2)."""

BASE_POINTS = np.array([[0.0, 0.0], [BASE_SIDE, 0.0], [BASE_SIDE / 2, BASE_SIDE * np.sqrt(3) / 2]])
"""Base joints A1, A2, A3 in the world frame, shape (3, 2), m."""

_CIRCUMRADIUS = PLATFORM_SIDE / np.sqrt(3)
PLATFORM_POINTS = np.array(
    [
        [-PLATFORM_SIDE / 2, -_CIRCUMRADIUS / 2],
        [PLATFORM_SIDE / 2, -_CIRCUMRADIUS / 2],
        [0.0, _CIRCUMRADIUS],
    ]
)
"""Platform joints C1, C2, C3 relative to P, platform frame, shape (3, 2), m (eqs. 7.5-7.10)."""

HOME_POSE = np.array([BASE_SIDE / 2, BASE_SIDE * np.sqrt(3) / 6, 0.0])
"""Home pose (x, y, phi): P at the base centroid (0.25, 0.1443376) m, phi = 0 (Weihmann §7.1.2)."""

MODES = ("ppp", "ppm", "pmp", "pmm", "mpp", "mpm", "mmp", "mmm")
"""The eight working modes, as sign letters of (theta_b1, theta_b2, theta_b3)."""
HOME_MODE = "mmm"
"""Working mode of the `home` keyframe: Weihmann's mode (d), all theta_b < 0."""

QPOS_JOINTS = ("a1_joint", "b1_joint", "c1_joint", "a2_joint", "b2_joint", "a3_joint", "b3_joint")
"""Joint order of the 3-RRR MJCF tree (`parallel_3rrr.xml`), one qpos entry each."""
QPOS_JOINTS_3RPRR = (
    "a1_joint", "d1_joint", "b1_joint", "c1_joint",
    "a2_joint", "d2_joint", "b2_joint",
    "a3_joint", "d3_joint", "b3_joint",
)  # fmt: skip
"""Joint order of the 3-RPRR MJCF tree (`parallel_3rprr.xml`), one qpos entry each."""

_NEWTON_TOL = 1e-13  # m of closure error; about 100 ulp of a 0.2 m link
_NEWTON_MAX_ITER = 30


class LegAngles(NamedTuple):
    """Joint angles of the three legs, each of shape (3,), rad."""

    theta_a: np.ndarray
    theta_b: np.ndarray
    theta_c: np.ndarray


class Statics(NamedTuple):
    """Quasi-static forces of the mechanism (no gravity, no friction).

    Attributes:
        wrench: (Fx, Fy, Mz) the platform exerts on its environment, moment about P, shape (3,),
            N and N m.
        tip_forces: force each leg exerts on the platform at C_i, shape (3, 2), N.
        prismatic_forces: force each prismatic joint D_i must carry along A_iB_i, shape (3,), N
            (the actuator force that keeps D_i in equilibrium; meaningful for the 3-RPRR).
    """

    wrench: np.ndarray
    tip_forces: np.ndarray
    prismatic_forces: np.ndarray


def _wrap(angle: np.ndarray) -> np.ndarray:
    """Returns angles wrapped to (-pi, pi]."""
    return np.pi - np.mod(np.pi - np.asarray(angle, dtype=float), 2 * np.pi)


def _cross(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Returns the z component of u x v for arrays of 2-vectors (..., 2)."""
    return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]


def _unit(angle: np.ndarray) -> np.ndarray:
    """Returns unit vectors (cos, sin) of the given angles, shape (..., 2)."""
    return np.stack([np.cos(angle), np.sin(angle)], axis=-1)


def _proximal_lengths(extension: np.ndarray | None) -> np.ndarray:
    """Returns |A_iB_i|, shape (3,), m, for the 3-RRR (None) or the 3-RPRR extensions."""
    if extension is None:
        return np.full(3, L1)
    extension = np.asarray(extension, dtype=float)
    if extension.shape != (3,):
        raise ValueError(f"extension must have shape (3,), got {extension.shape}")
    return L1 + extension


def mode_signs(mode: str) -> np.ndarray:
    """Returns the signs of (theta_b1, theta_b2, theta_b3) of a working mode.

    Args:
        mode: three letters from {p, m}, e.g. "mmm" (see `MODES`).

    Returns:
        Array of +1.0 / -1.0, shape (3,).

    Raises:
        ValueError: if `mode` is not one of `MODES`.
    """
    if mode not in MODES:
        raise ValueError(f"Unknown working mode {mode!r}; valid modes are {MODES}")
    return np.array([1.0 if c == "p" else -1.0 for c in mode])


def mode_of(theta_b: np.ndarray) -> str:
    """Returns the working mode ("p"/"m" letters) of middle-joint angles theta_b, shape (3,), rad.

    The sign is that of sin(theta_b), so angles that have wound past +-pi are classified correctly.
    """
    return "".join("p" if s > 0 else "m" for s in np.sin(np.asarray(theta_b, dtype=float)))


def platform_points(pose: np.ndarray) -> np.ndarray:
    """Returns the platform joints C1, C2, C3 in the world frame, shape (3, 2), m.

    Args:
        pose: platform pose (x, y, phi), shape (3,), m and rad.
    """
    x, y, phi = np.asarray(pose, dtype=float)
    c, s = np.cos(phi), np.sin(phi)
    rotation = np.array([[c, -s], [s, c]])
    return np.array([x, y]) + PLATFORM_POINTS @ rotation.T


def elbow_points(theta_a: np.ndarray, extension: np.ndarray | None = None) -> np.ndarray:
    """Returns the middle joints B1, B2, B3 in the world frame, shape (3, 2), m.

    Args:
        theta_a: base joint angles, shape (3,), rad.
        extension: 3-RPRR prismatic coordinates, shape (3,), m; None for the 3-RRR.
    """
    lengths = _proximal_lengths(extension)
    return BASE_POINTS + lengths[:, None] * _unit(np.asarray(theta_a, dtype=float))


def inverse_kinematics(
    pose: np.ndarray, mode: str, extension: np.ndarray | None = None
) -> LegAngles:
    """Returns the joint angles of the three legs that place the platform at `pose` in `mode`.

    Each leg is a 2R chain A_i-B_i-C_i solved in closed form; `mode` picks the sign of each
    theta_b. For the 3-RPRR the redundancy is resolved by the caller, who gives the prismatic
    coordinates `extension`; the legs are then 2R chains with a proximal link of L1 + extension.

    Args:
        pose: platform pose (x, y, phi), shape (3,), m and rad.
        mode: working mode, one of `MODES`.
        extension: 3-RPRR prismatic coordinates, shape (3,), m; None for the 3-RRR.

    Returns:
        `LegAngles` with theta_a in (-pi, pi], theta_b with the sign of the mode, theta_c in
        (-pi, pi], each shape (3,), rad.

    Raises:
        UnreachablePoseError: if a platform joint C_i is out of reach of its leg, or a leg would
            be fully stretched or folded (theta_b = 0 or pi, where the mode is undefined).
    """
    pose = np.asarray(pose, dtype=float)
    signs = mode_signs(mode)
    lengths = _proximal_lengths(extension)
    delta = platform_points(pose) - BASE_POINTS
    cos_b = (np.sum(delta**2, axis=1) - lengths**2 - L2**2) / (2 * lengths * L2)
    if np.any(np.abs(cos_b) >= 1.0):
        bad = np.flatnonzero(np.abs(cos_b) >= 1.0) + 1
        raise UnreachablePoseError(
            f"Pose {pose.tolist()} in mode {mode!r} (extension {extension}) is unreachable: "
            f"legs {bad.tolist()} would need cos(theta_b) = {cos_b[bad - 1].tolist()}"
        )
    theta_b = signs * np.arccos(cos_b)
    theta_a = np.arctan2(delta[:, 1], delta[:, 0]) - np.arctan2(
        L2 * np.sin(theta_b), lengths + L2 * np.cos(theta_b)
    )
    theta_a = _wrap(theta_a)
    theta_c = _wrap(pose[2] - theta_a - theta_b)
    return LegAngles(theta_a, theta_b, theta_c)


def qpos_from_pose(pose: np.ndarray, mode: str) -> np.ndarray:
    """Returns the qpos of the 3-RRR MJCF tree that closes all loops at `pose` in `mode`.

    Args:
        pose: platform pose (x, y, phi), shape (3,), m and rad.
        mode: working mode, one of `MODES`.

    Returns:
        qpos in the order of `QPOS_JOINTS`, shape (7,), rad.

    Raises:
        UnreachablePoseError: as `inverse_kinematics`.
    """
    a, b, c = inverse_kinematics(pose, mode)
    return np.array([a[0], b[0], c[0], a[1], b[1], a[2], b[2]])


def qpos_from_pose_3rprr(pose: np.ndarray, mode: str, extension: np.ndarray) -> np.ndarray:
    """Returns the qpos of the 3-RPRR MJCF tree that closes all loops at `pose` in `mode`.

    Args:
        pose: platform pose (x, y, phi), shape (3,), m and rad.
        mode: working mode, one of `MODES`.
        extension: prismatic coordinates, shape (3,), m (0 is the nominal 0.2 m link).

    Returns:
        qpos in the order of `QPOS_JOINTS_3RPRR`, shape (10,), rad and m.

    Raises:
        UnreachablePoseError: as `inverse_kinematics`.
    """
    a, b, c = inverse_kinematics(pose, mode, extension)
    d = np.asarray(extension, dtype=float)
    return np.array([a[0], d[0], b[0], c[0], a[1], d[1], b[1], a[2], d[2], b[2]])


def pose_from_qpos(qpos: np.ndarray) -> np.ndarray:
    """Returns the platform pose reached through leg 1 of the 3-RRR tree (no loop closure needed).

    Args:
        qpos: 3-RRR qpos in the order of `QPOS_JOINTS`, shape (7,), rad.

    Returns:
        Platform pose (x, y, phi), shape (3,), m and rad, phi in (-pi, pi].
    """
    qpos = np.asarray(qpos, dtype=float)
    return _pose_from_leg1(qpos[0], qpos[1], qpos[2], L1)


def pose_from_qpos_3rprr(qpos: np.ndarray) -> np.ndarray:
    """Returns the platform pose reached through leg 1 of the 3-RPRR tree.

    Args:
        qpos: 3-RPRR qpos in the order of `QPOS_JOINTS_3RPRR`, shape (10,), rad and m.

    Returns:
        Platform pose (x, y, phi), shape (3,), m and rad, phi in (-pi, pi].
    """
    qpos = np.asarray(qpos, dtype=float)
    return _pose_from_leg1(qpos[0], qpos[2], qpos[3], L1 + qpos[1])


def _pose_from_leg1(theta_a: float, theta_b: float, theta_c: float, length: float) -> np.ndarray:
    """Returns the platform pose from the serial chain of leg 1."""
    c1 = BASE_POINTS[0] + length * _unit(theta_a) + L2 * _unit(theta_a + theta_b)
    phi = theta_a + theta_b + theta_c
    c, s = np.cos(phi), np.sin(phi)
    p = c1 - np.array([[c, -s], [s, c]]) @ PLATFORM_POINTS[0]
    return np.array([p[0], p[1], _wrap(phi)])


def forward_kinematics(
    theta_a: np.ndarray,
    mode: str,
    guess: np.ndarray | None = None,
    extension: np.ndarray | None = None,
) -> np.ndarray:
    """Returns the platform pose for given actuated coordinates, in the requested working mode.

    Newton's method on the three closure equations |C_i(pose) - B_i|^2 = L2^2 starts from `guess`.
    If it does not converge, or converges to a pose whose theta_b signs are not `mode`, it restarts
    from 24 poses spread over the platform angle and returns, among the solutions in `mode`, the one
    nearest to `guess`.

    The actuated angles have up to six assemblies, and more than one may share the theta_b signs
    of `mode`; near a type-II singularity two of them meet. To follow a moving platform, pass the
    previous pose as `guess` at a rate that keeps it close. (In simulation, `pose_from_qpos` gives
    the platform pose exactly from the tree's own joints.)

    Args:
        theta_a: base joint angles, shape (3,), rad.
        mode: working mode the solution must be in, one of `MODES`.
        guess: starting pose (x, y, phi), shape (3,), m and rad; `HOME_POSE` if None.
        extension: 3-RPRR prismatic coordinates, shape (3,), m; None for the 3-RRR.

    Returns:
        Platform pose (x, y, phi), shape (3,), m and rad, phi in (-pi, pi], closing every loop to
        better than 1e-13 m.

    Raises:
        UnreachablePoseError: if no pose in `mode` closes the loops for these coordinates.
    """
    theta_a = np.asarray(theta_a, dtype=float)
    signs = mode_signs(mode)
    guess = HOME_POSE if guess is None else np.asarray(guess, dtype=float)
    elbows = elbow_points(theta_a, extension)

    pose = _newton_closure(elbows, guess)
    if pose is not None and _in_mode(pose, elbows, theta_a, signs):
        return pose
    candidates = []
    for phi in np.linspace(-np.pi, np.pi, 24, endpoint=False):
        start = _start_for_angle(elbows, phi)
        pose = _newton_closure(elbows, start)
        if pose is not None and _in_mode(pose, elbows, theta_a, signs):
            candidates.append(pose)
    if not candidates:
        raise UnreachablePoseError(
            f"No platform pose in mode {mode!r} closes the loops for theta_a {theta_a.tolist()} "
            f"(extension {extension}, guess {guess.tolist()})"
        )
    distances = [
        np.linalg.norm(np.r_[c[:2] - guess[:2], _wrap(c[2] - guess[2])]) for c in candidates
    ]
    return candidates[int(np.argmin(distances))]


def _start_for_angle(elbows: np.ndarray, phi: float) -> np.ndarray:
    """Returns a start pose with angle phi that puts the platform joints near the elbows."""
    c, s = np.cos(phi), np.sin(phi)
    offsets = PLATFORM_POINTS @ np.array([[c, -s], [s, c]]).T
    p = np.mean(elbows - offsets, axis=0)
    return np.array([p[0], p[1], phi])


def _newton_closure(elbows: np.ndarray, start: np.ndarray) -> np.ndarray | None:
    """Returns the pose closing |C_i - B_i| = L2 reached by Newton from `start`, or None."""
    pose = np.array(start, dtype=float)
    for _ in range(_NEWTON_MAX_ITER):
        links = platform_points(pose) - elbows
        residual = np.sum(links**2, axis=1) - L2**2
        if np.max(np.abs(residual)) < 2 * L2 * _NEWTON_TOL:
            pose[2] = _wrap(pose[2])
            return pose
        arms = platform_points(pose) - pose[:2]
        jacobian = 2 * np.column_stack([links, _cross(arms, links)])
        try:
            pose -= np.linalg.solve(jacobian, residual)
        except np.linalg.LinAlgError:
            return None
        if not np.all(np.isfinite(pose)):
            return None
    return None


def _in_mode(pose: np.ndarray, elbows: np.ndarray, theta_a: np.ndarray, signs: np.ndarray) -> bool:
    """Returns whether the legs at `pose` bend with the theta_b signs `signs`."""
    bend = _cross(_unit(theta_a), platform_points(pose) - elbows)
    return bool(np.all(np.sign(bend) == signs))


def jacobians(
    pose: np.ndarray, theta_a: np.ndarray, extension: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Returns the parallel-manipulator Jacobians A and B, with A @ twist = B @ actuated_rates.

    Row i is the time derivative of the closure of leg i along its distal link, u_i . (dC_i/dt -
    dB_i/dt) = 0, with u_i the unit vector from B_i to C_i and r_i = C_i - P:

        A[i] = [u_ix, u_iy, r_i x u_i]
        B[i, i] = (B_i - A_i) x u_i          (theta_a rates, 3-RRR and 3-RPRR)
        B[i, 3 + i] = e_i . u_i              (prismatic rates, 3-RPRR only; e_i along A_iB_i)

    twist = (dx/dt, dy/dt, dphi/dt) of P in m/s and rad/s. The same matrices give the statics:
    the wrench (Fx, Fy, Mz) the platform applies to its environment is A^T s, where s = B^-T tau
    are the forces along the distal links (non-redundant actuation).

    Args:
        pose: platform pose (x, y, phi), shape (3,), m and rad.
        theta_a: base joint angles, shape (3,), rad (consistent with `pose`).
        extension: 3-RPRR prismatic coordinates, shape (3,), m; None for the 3-RRR.

    Returns:
        A, shape (3, 3) (columns in 1, 1, m), and B, shape (3, 3) in m for the 3-RRR or (3, 6)
        for the 3-RPRR (columns theta_a1..3 in m, then extension 1..3 dimensionless).
    """
    theta_a = np.asarray(theta_a, dtype=float)
    joints_c = platform_points(pose)
    elbows = elbow_points(theta_a, extension)
    distal = joints_c - elbows
    u = distal / np.linalg.norm(distal, axis=1, keepdims=True)
    arms = joints_c - np.asarray(pose, dtype=float)[:2]
    a = np.column_stack([u, _cross(arms, u)])
    b = np.diag(_cross(elbows - BASE_POINTS, u))
    if extension is not None:
        b = np.hstack([b, np.diag(np.sum(_unit(theta_a) * u, axis=1))])
    return a, b


def platform_jacobian(
    pose: np.ndarray, theta_a: np.ndarray, extension: np.ndarray | None = None
) -> np.ndarray:
    """Returns J = A^-1 B, which maps actuated rates to the platform twist: twist = J @ rates.

    Args:
        pose: platform pose (x, y, phi), shape (3,), m and rad.
        theta_a: base joint angles, shape (3,), rad.
        extension: 3-RPRR prismatic coordinates, shape (3,), m; None for the 3-RRR.

    Returns:
        J, shape (3, 3) for the 3-RRR (rates of theta_a, rad/s) or (3, 6) for the 3-RPRR (rates
        of theta_a then of the extensions, m/s). Rows are dx/dt, dy/dt (m/s) and dphi/dt (rad/s).

    Raises:
        numpy.linalg.LinAlgError: at a type-II (parallel) singularity, where A is singular.
    """
    a, b = jacobians(pose, theta_a, extension)
    return np.linalg.solve(a, b)


def singularity_measures(
    pose: np.ndarray, theta_a: np.ndarray, extension: np.ndarray | None = None
) -> tuple[float, float]:
    """Returns distances to the two kinds of singularity of the 3-RRR / 3-RPRR, each in [0, 1].

    - type I (serial, inverse-kinematic): some leg is stretched or folded (theta_b = 0 or pi), B
      loses rank and the platform loses a direction of motion. Measure: min_i |sin theta_bi|,
      which is the smallest singular value of the theta_a block of B divided by |A_iB_i|.
    - type II (parallel, direct-kinematic): the three distal-link lines meet in a point or are
      parallel, A loses rank and the locked mechanism gains a motion (it cannot resist some
      wrench). Measure: the inverse condition number of A with its moment column divided by the
      platform circumradius (0.1155 m), so that all columns are dimensionless.

    Args:
        pose: platform pose (x, y, phi), shape (3,), m and rad.
        theta_a: base joint angles, shape (3,), rad.
        extension: 3-RPRR prismatic coordinates, shape (3,), m; None for the 3-RRR.

    Returns:
        (type_i, type_ii): 0 at the singularity, larger is farther from it.
    """
    a, b = jacobians(pose, theta_a, extension)
    type_i = float(np.min(np.abs(np.diag(b)) / _proximal_lengths(extension)))
    scaled = a / np.array([1.0, 1.0, _CIRCUMRADIUS])
    singular_values = np.linalg.svd(scaled, compute_uv=False)
    return type_i, float(singular_values[-1] / singular_values[0])


def statics(
    pose: np.ndarray,
    theta_a: np.ndarray,
    tau_a: np.ndarray,
    tau_b: np.ndarray | None = None,
    extension: np.ndarray | None = None,
) -> Statics:
    """Returns the quasi-static wrench on the environment for given joint torques (no gravity).

    Each leg transmits a force f_i to the platform at C_i such that tau_ai = (C_i - A_i) x f_i
    and tau_bi = (C_i - B_i) x f_i (tau_b = 0 when the B joints are passive). The wrench is
    (sum f_i, sum r_i x f_i). This is the convention under which Weihmann's Tables 7.3, 7.5 and
    7.6 give their printed forces.

    Args:
        pose: platform pose (x, y, phi), shape (3,), m and rad.
        theta_a: base joint angles, shape (3,), rad.
        tau_a: torques at A1..A3, shape (3,), N m (positive counter-clockwise on link A_iB_i).
        tau_b: torques at B1..B3, shape (3,), N m (on link B_iC_i relative to A_iB_i); None for
            passive B joints.
        extension: 3-RPRR prismatic coordinates, shape (3,), m; None for the 3-RRR.

    Returns:
        `Statics` with the wrench, the leg tip forces and the forces the prismatic joints must
        hold.

    Raises:
        numpy.linalg.LinAlgError: if a leg is stretched or folded (C_i, B_i and A_i aligned).
    """
    tau_a = np.asarray(tau_a, dtype=float)
    tau_b = np.zeros(3) if tau_b is None else np.asarray(tau_b, dtype=float)
    joints_c = platform_points(pose)
    elbows = elbow_points(theta_a, extension)
    tip_forces = np.empty((3, 2))
    for i in range(3):
        from_a, from_b = joints_c[i] - BASE_POINTS[i], joints_c[i] - elbows[i]
        moment_arms = np.array([[-from_a[1], from_a[0]], [-from_b[1], from_b[0]]])
        tip_forces[i] = np.linalg.solve(moment_arms, [tau_a[i], tau_b[i]])
    arms = joints_c - np.asarray(pose, dtype=float)[:2]
    wrench = np.r_[tip_forces.sum(axis=0), np.sum(_cross(arms, tip_forces))]
    prismatic = np.sum(_unit(np.asarray(theta_a, dtype=float)) * tip_forces, axis=1)
    return Statics(wrench, tip_forces, prismatic)
