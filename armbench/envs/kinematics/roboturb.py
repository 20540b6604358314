"""Kinematics of the 7-DOF spatial Roboturb of ``armbench/assets/roboturb/roboturb.xml``.

The geometry is a reconstruction (the thesis printed no link offsets; see the model README): the
rail slides along base -y, B turns about the rail axis, C, D and F are parallel pitch axes (base z
at theta_B = 0), E and G roll about the forearm and the flange, and E, F, G meet at the wrist
centre W. Everything is in the frame of ``base_link`` (the thesis's base frame; the rail is
world-vertical). Joint order, which is also the MJCF's qpos and actuator order::

    0  rail_joint  L_A      m    along base -y, stroke [0.05, 0.3]
    1  b_joint     theta_B  rad  about base -y (the rail axis)
    2  c_joint     theta_C  rad  pitch (base z when theta_B = 0)
    3  d_joint     theta_D  rad  pitch
    4  e_joint     theta_E  rad  roll about the forearm
    5  f_joint     theta_F  rad  pitch
    6  g_joint     theta_G  rad  roll about the flange

Inverse kinematics is numerical: damped least squares on the 6-D pose error, with the
one-dimensional null space used to keep the configuration near ``HOME`` (rail mid-stroke). Paths
are converted sample by sample, each solve warm-started from the previous one, so the solution
never jumps branch.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from armbench.envs.kinematics import UnreachablePoseError

JOINT_NAMES = ("rail_joint", "b_joint", "c_joint", "d_joint", "e_joint", "f_joint", "g_joint")
# Offset of the pitch axis C from the rail axis, in the b_link frame, m (the reconstruction, read
# from Table 7.18; model README, step 4).
SHOULDER_OFFSET = np.array([0.15, 0.0, -0.089])
# C-D, D-W (wrist centre) and W-flange lengths, m (the planar model's 0.3, 0.3 and 0.05).
LINK_LENGTHS = (0.3, 0.3, 0.05)
# Joint position limits (eq. 7.49): m for the rail, rad for B...G.
JOINT_LOWER_LIMITS = np.array([0.05] + [-np.pi] * 6)
JOINT_UPPER_LIMITS = np.array([0.3] + [np.pi] * 6)
# Actuator limits (eq. 7.50): N for the rail, N m for B...G.
JOINT_FORCE_LIMITS = np.array([70.0, 10.0, 10.0, 8.0, 4.0, 4.0, 4.0])
# The ``home`` keyframe of roboturb.xml.
HOME = np.array([0.175, 0.0, np.pi / 3, -np.pi / 2, 0.0, np.pi / 6, 0.0])

# Null-space objective: squared distance to HOME, each joint scaled by half its range (the rail's
# 0.125 m counts as much as a revolute's pi rad).
_NULLSPACE_SCALE = (JOINT_UPPER_LIMITS - JOINT_LOWER_LIMITS) / 2


def _rotation(axis: str, angle: np.ndarray) -> np.ndarray:
    """Returns rotation matrices about "x", "-y" or "z" by the given angles, shape (..., 3, 3)."""
    angle = np.asarray(angle, dtype=float)
    c, s = np.cos(angle), np.sin(angle)
    # (row, column) of the cos, cos, -sin, sin entries and of the 1, per axis.
    i, j, k = {"x": (1, 2, 0), "-y": (0, 2, 1), "z": (0, 1, 2)}[axis]
    rotation = np.zeros(angle.shape + (3, 3))
    rotation[..., i, i] = c
    rotation[..., j, j] = c
    rotation[..., i, j] = -s
    rotation[..., j, i] = s
    rotation[..., k, k] = 1.0
    return rotation


# Each joint's axis in its body frame and the body's offset from its parent body, as in
# roboturb.xml.
_AXES = ("-y", "-y", "z", "z", "x", "z", "x")
_OFFSETS = (
    np.zeros(3),
    np.zeros(3),
    SHOULDER_OFFSET,
    np.array([LINK_LENGTHS[0], 0.0, 0.0]),
    np.array([LINK_LENGTHS[1], 0.0, 0.0]),
    np.zeros(3),
    np.zeros(3),
)
_AXIS_VECTORS = {
    "x": np.array([1.0, 0.0, 0.0]),
    "-y": np.array([0.0, -1.0, 0.0]),
    "z": np.array([0.0, 0.0, 1.0]),
}
_SITE_OFFSET = np.array([LINK_LENGTHS[2], 0.0, 0.0])


def _joint_frames(
    q: np.ndarray,
) -> tuple[list[np.ndarray], list[np.ndarray], np.ndarray, np.ndarray]:
    """Returns the joint origins and axes, and the site position and rotation, in the base frame."""
    q = np.asarray(q, dtype=float)
    batch = q.shape[:-1]
    position = np.zeros(batch + (3,))
    rotation = np.broadcast_to(np.eye(3), batch + (3, 3)).copy()
    origins, axes = [], []
    for index, (axis, offset) in enumerate(zip(_AXES, _OFFSETS, strict=True)):
        position = position + rotation @ offset
        axis_vector = rotation @ _AXIS_VECTORS[axis]
        origins.append(position)
        axes.append(axis_vector)
        if index == 0:
            position = position + q[..., :1] * axis_vector
        else:
            rotation = rotation @ _rotation(axis, q[..., index])
    return origins, axes, position + rotation @ _SITE_OFFSET, rotation


def forward_kinematics(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Returns the pose of the ``end_effector`` site (flange point) in the base frame.

    Args:
        q: joint positions, shape (..., 7), m for the rail, rad for the rest.

    Returns:
        position, shape (..., 3), m; rotation, shape (..., 3, 3), whose columns are the site's x
        (along the flange, the approach direction), y and z axes in the base frame.
    """
    _, _, position, rotation = _joint_frames(q)
    return position, rotation


def jacobian(q: np.ndarray) -> np.ndarray:
    """Returns the geometric Jacobian of the site, shape (6, 7): rows (v; omega) in the base frame.

    Args:
        q: joint positions, shape (7,), m and rad.
    """
    origins, axes, position, _ = _joint_frames(np.asarray(q, dtype=float))
    return _jacobian_from_frames(origins, axes, position)


def _jacobian_from_frames(
    origins: list[np.ndarray], axes: list[np.ndarray], position: np.ndarray
) -> np.ndarray:
    """Returns J, (6, 7): (axis; 0) for the rail, (axis x (p - origin); axis) for the hinges."""
    hinge_axes = np.array(axes[1:])
    lever = position - np.array(origins[1:])
    # The cross products written out: np.cross on 3-vectors costs more than the rest of the IK step.
    linear = hinge_axes[:, [1, 2, 0]] * lever[:, [2, 0, 1]] - hinge_axes[:, [2, 0, 1]] * lever[:, [1, 2, 0]]
    jacobian = np.zeros((6, 7))
    jacobian[:3, 0] = axes[0]
    jacobian[:3, 1:] = linear.T
    jacobian[3:, 1:] = hinge_axes.T
    return jacobian


def rotation_error(target: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """Returns the rotation vector w, shape (3,), with exp([w]) rotation = target and |w| <= pi.

    Args:
        target: rotation matrix to reach, shape (3, 3).
        rotation: current rotation matrix, shape (3, 3), in the same frame as ``target``.
    """
    relative = target @ rotation.T
    cos_angle = np.clip((np.trace(relative) - 1) / 2, -1.0, 1.0)
    skew = np.array(
        [
            relative[2, 1] - relative[1, 2],
            relative[0, 2] - relative[2, 0],
            relative[1, 0] - relative[0, 1],
        ]
    )
    angle = np.arccos(cos_angle)
    if angle < 1e-6:
        # First order: relative = I + [w] + O(w^2).
        return skew / 2
    if np.pi - angle > 1e-6:
        return angle / (2 * np.sin(angle)) * skew
    # Near a half turn the axis is the eigenvector of the symmetric part with eigenvalue 1.
    values, vectors = np.linalg.eigh((relative + relative.T) / 2)
    axis = vectors[:, np.argmax(values)]
    if axis @ skew < 0:
        axis = -axis
    return angle * axis


def _pose_error_and_jacobian(
    q: np.ndarray, position: np.ndarray, rotation: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Returns the pose error (position; rotation vector) to the target, (6,), and J, (6, 7)."""
    origins, axes, current_position, current_rotation = _joint_frames(q)
    error = np.concatenate(
        [position - current_position, rotation_error(rotation, current_rotation)]
    )
    return error, _jacobian_from_frames(origins, axes, current_position)


def _step(
    q: np.ndarray, error: np.ndarray, full_jacobian: np.ndarray, damping: float, use_nullspace: bool
) -> tuple[np.ndarray, np.ndarray]:
    """Returns the pose step and the null-space step towards HOME, each shape (7,).

    Near the target (``use_nullspace``) the pose step is undamped Gauss-Newton; far from it, damped
    least squares.
    """
    free = np.ones(7)
    null_step = np.zeros(7)
    for _ in range(2):
        u, s, vt = np.linalg.svd(full_jacobian * free)
        # Damping fades in only near a singularity (smallest singular value below 0.05) and while
        # the pose is far (> 1e-4); elsewhere the step is Gauss-Newton and converges quadratically.
        lam2 = 0.0 if use_nullspace else damping**2 * max(0.0, 1 - (s[-1] / 0.05) ** 2)
        kept = s > 1e-9 * s[0]
        step = vt[:6][kept].T @ ((s[kept] / (s[kept] ** 2 + lam2)) * (u.T @ error)[kept])
        if use_nullspace:
            # Half the Newton step of h within the null space (the right singular vectors beyond the
            # rank), at most 0.05 long: the self-motion manifold is curved, and a full step
            # oscillates across it.
            rank = int(np.sum(s > 1e-9 * s[0]))
            null = vt[rank:] * free
            null = null[np.linalg.norm(null, axis=1) > 0.5]
            if len(null):
                hessian = 1 / _NULLSPACE_SCALE**2
                reduced = np.linalg.solve((null * hessian) @ null.T, null @ ((q - HOME) * hessian))
                null_step = -0.5 * null.T @ reduced
                null_step *= min(1.0, 0.05 / max(np.linalg.norm(null_step), 1e-300))
        # The rail stops are hard: a rail at a stop that the step would push further is frozen.
        total = step[0] + null_step[0]
        blocked = (q[0] <= JOINT_LOWER_LIMITS[0] and total < 0) or (
            q[0] >= JOINT_UPPER_LIMITS[0] and total > 0
        )
        if not blocked:
            break
        free[0] = 0.0
        null_step = np.zeros(7)
    return step, null_step


def _solve(
    q: np.ndarray,
    position: np.ndarray,
    rotation: np.ndarray,
    tolerance: float,
    max_iterations: int,
    damping: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Returns the last iterate and its pose error (shape (6,)) of one warm-started solve."""
    # Stages: reach the pose; then also walk the self-motion towards HOME; then polish the pose.
    use_nullspace = False
    polishing = False
    last_objective = np.inf
    for _ in range(max_iterations):
        error, full_jacobian = _pose_error_and_jacobian(q, position, rotation)
        size = max(np.linalg.norm(error[:3]), np.linalg.norm(error[3:]))
        if polishing and size < tolerance:
            break
        use_nullspace = use_nullspace or size < 1e-4
        step, null_step = _step(q, error, full_jacobian, damping, use_nullspace)
        if use_nullspace and not polishing:
            objective = np.sum(((q - HOME) / _NULLSPACE_SCALE) ** 2)
            # The redundancy resolution is settled when its step is below 1e-7 (m, rad), or stalls
            # (h stops decreasing: the self-motion ran into a singular fold or a rail stop); then
            # polish the pose.
            polishing = np.linalg.norm(null_step) < 1e-7 or objective >= last_objective
            last_objective = objective
        if not polishing:
            step = step + null_step
        # A bounded step keeps the iteration on the branch it started from; a step that would cross
        # a rail stop is shortened to end on it.
        scale = min(1.0, 0.2 / max(np.linalg.norm(step), 1e-300))
        rail = q[0] + scale * step[0]
        if rail < JOINT_LOWER_LIMITS[0] or rail > JOINT_UPPER_LIMITS[0]:
            stop = JOINT_LOWER_LIMITS[0] if rail < JOINT_LOWER_LIMITS[0] else JOINT_UPPER_LIMITS[0]
            scale = (stop - q[0]) / step[0]
        q = q + scale * step
        q[0] = np.clip(q[0], JOINT_LOWER_LIMITS[0], JOINT_UPPER_LIMITS[0])
    error, _ = _pose_error_and_jacobian(q, position, rotation)
    return q, error


def _settle_redundancy(
    q: np.ndarray, error: np.ndarray, position: np.ndarray, rotation: np.ndarray, iterations: int = 60
) -> tuple[np.ndarray, np.ndarray]:
    """Returns the exact minimiser of h on the self-motion manifold near q (and its pose error).

    ``_solve`` stops the null-space walk once its steps are small, which leaves q a little off the
    minimiser, by an amount that varies from sample to sample; differentiating a path of such solutions
    (the joint rates and accelerations of a task) would amplify that scatter. Sequential quadratic steps
    of min 1/2 (q - HOME)' S^-2 (q - HOME) subject to the linearised pose error,
    dq = S^2 J' (J S^2 J')^-1 (e + J (q - HOME)) - (q - HOME), converge to the KKT point, which is a smooth
    function of the pose. Kept only if it converges with the rail inside its stroke (else q is returned).
    """
    weights = _NULLSPACE_SCALE**2
    candidate = q.copy()
    for _ in range(iterations):
        candidate_error, jacobian = _pose_error_and_jacobian(candidate, position, rotation)
        offset = candidate - HOME
        scaled = jacobian * weights
        step = scaled.T @ np.linalg.solve(scaled @ jacobian.T, candidate_error + jacobian @ offset) - offset
        step *= min(1.0, 0.05 / max(np.linalg.norm(step), 1e-300))
        candidate = candidate + step
        if np.linalg.norm(step) < 1e-13:
            break
    else:
        return q, error
    if not JOINT_LOWER_LIMITS[0] <= candidate[0] <= JOINT_UPPER_LIMITS[0]:
        return q, error
    return candidate, _pose_error_and_jacobian(candidate, position, rotation)[0]


def _follow(q: np.ndarray, position: np.ndarray, rotation: np.ndarray, tolerance: float) -> np.ndarray | None:
    """Returns the self-motion minimiser at a pose next to the one q solves, or None if it does not settle.

    Along a finely sampled path the previous solution is within a few 1e-4 of the next one, where the
    quadratic iteration of ``_settle_redundancy`` converges in a handful of steps on its own.
    """
    error = _pose_error_and_jacobian(q, position, rotation)[0]
    candidate, candidate_error = _settle_redundancy(q, error, position, rotation, iterations=20)
    if candidate is q or max(np.linalg.norm(candidate_error[:3]), np.linalg.norm(candidate_error[3:])) >= tolerance:
        return None
    candidate[1:] = _wrap(candidate[1:])
    return candidate


def _wrap(angles: np.ndarray) -> np.ndarray:
    """Returns angles wrapped to [-pi, pi)."""
    return np.mod(angles + np.pi, 2 * np.pi) - np.pi


def _closed_form_candidates(
    position: np.ndarray, rotation: np.ndarray, rail: float
) -> list[np.ndarray]:
    """Returns the closed-form solutions (up to 8) for a fixed rail position, angles wrapped.

    The wrist is spherical, so the wrist centre W = P - 0.05 x_site fixes the arm: theta_B turns the
    arm plane (0.089 m from the rail axis) through W (two shoulder branches), the 2R chain C-D-W
    gives theta_C, theta_D (two elbows), and the wrist rotation R_x(theta_E) R_z(theta_F)
    R_x(theta_G) gives E, F, G (two wrists).
    """
    upper, forearm, flange = LINK_LENGTHS
    wrist = position - flange * rotation[:, 0] - np.array([0.0, -rail, 0.0])
    radius = np.hypot(wrist[0], wrist[2])
    offset = -SHOULDER_OFFSET[2]
    if radius < offset:
        return []
    candidates = []
    phi = np.arctan2(wrist[2], wrist[0])
    # In the b_link frame the wrist centre's z is radius sin(phi - theta_B) and must equal -0.089 m.
    for theta_b in (phi + np.arcsin(offset / radius), phi - np.pi - np.arcsin(offset / radius)):
        u = radius * np.cos(phi - theta_b) - SHOULDER_OFFSET[0]
        v = wrist[1]
        cos_d = (u**2 + v**2 - upper**2 - forearm**2) / (2 * upper * forearm)
        if abs(cos_d) > 1:
            continue
        for theta_d in (-np.arccos(cos_d), np.arccos(cos_d)):
            theta_c = np.arctan2(v, u) - np.arctan2(
                forearm * np.sin(theta_d), upper + forearm * np.cos(theta_d)
            )
            arm = _rotation("-y", np.array(theta_b)) @ _rotation("z", np.array(theta_c + theta_d))
            wrist_rotation = arm.T @ rotation
            theta_f = np.arccos(np.clip(wrist_rotation[0, 0], -1.0, 1.0))
            theta_e = np.arctan2(wrist_rotation[2, 0], wrist_rotation[1, 0])
            theta_g = np.arctan2(wrist_rotation[0, 2], -wrist_rotation[0, 1])
            for wrist_angles in (
                (theta_e, theta_f, theta_g),
                (theta_e + np.pi, -theta_f, theta_g + np.pi),
            ):
                angles = _wrap(np.array([theta_b, theta_c, theta_d, *wrist_angles]))
                candidates.append(np.concatenate([[rail], angles]))
    return candidates


def _cold_start(position: np.ndarray, rotation: np.ndarray) -> np.ndarray | None:
    """Returns the closed-form solution nearest HOME over rail positions 0.01 m apart, or None."""
    best, best_cost = None, np.inf
    for rail in np.linspace(JOINT_LOWER_LIMITS[0], JOINT_UPPER_LIMITS[0], 26):
        for candidate in _closed_form_candidates(position, rotation, rail):
            cost = np.sum(((candidate - HOME) / _NULLSPACE_SCALE) ** 2)
            if cost < best_cost:
                best, best_cost = candidate, cost
    return best


def inverse_kinematics(
    position: np.ndarray,
    rotation: np.ndarray,
    q_init: np.ndarray | None = None,
    *,
    tolerance: float = 1e-9,
    max_iterations: int = 100,
    damping: float = 0.05,
) -> np.ndarray:
    """Returns joint positions that put the site at a pose, resolving the redundancy towards HOME.

    Damped least squares on the pose error (damping only near singularities, so it converges like
    Gauss-Newton), warm-started at ``q_init``. Once the pose is within 1e-4 (m, rad), each iteration
    adds the Newton step, inside the null space of J, of h(q) = sum_i ((q_i - HOME_i) / s_i)^2 / 2
    (s_i: half range), so the rail stays near mid-stroke and the joints near home. The rail stops
    are enforced.

    Args:
        position: target site position in the base frame, shape (3,), m.
        rotation: target site rotation in the base frame, shape (3, 3).
        q_init: start of the iteration, shape (7,). When None (a cold start), the iteration starts
            from the closed-form solution (spherical wrist; all shoulder, elbow and wrist branches;
            rail positions every 0.01 m) with the smallest h.
        tolerance: required |position error| (m) and |rotation error| (rad).
        max_iterations: bound on the iterations.
        damping: largest damping factor, applied only near singular configurations.

    Returns:
        q, shape (7,): the rail inside its stroke, the angles wrapped to [-pi, pi).

    Raises:
        UnreachablePoseError: when the iteration ends farther than ``tolerance`` from the target
            (target outside the workspace or blocked by the rail stroke).
    """
    position = np.asarray(position, dtype=float)
    rotation = np.asarray(rotation, dtype=float)
    start = _cold_start(position, rotation) if q_init is None else np.array(q_init, dtype=float)
    if start is None:
        raise UnreachablePoseError(
            f"site pose (position {position.tolist()} m, rotation {rotation.tolist()}): the wrist "
            "centre is out of reach of the arm for every rail position in the stroke"
        )
    q, error = _solve(start, position, rotation, tolerance, max_iterations, damping)
    q, error = _settle_redundancy(q, error, position, rotation)
    size = max(np.linalg.norm(error[:3]), np.linalg.norm(error[3:]))
    if size >= tolerance:
        raise UnreachablePoseError(
            f"site pose (position {position.tolist()} m, rotation {rotation.tolist()}) not "
            f"reached: pose error {size:.3g} (m or rad) after {max_iterations} iterations from "
            f"{start.tolist()}"
        )
    # The revolute joints stop at +-pi; the 2 pi-equivalent angle gives the same pose.
    q[1:] = _wrap(q[1:])
    return q


@dataclass(frozen=True)
class JointPath:
    """Joint positions along a sampled Cartesian path, with the pose error achieved at each sample.

    Attributes:
        q: joint positions at the sample times, shape (N, 7), m and rad.
        position_error: |target - achieved| site position per sample, shape (N,), m.
        orientation_error: angle between target and achieved site rotation per sample, shape (N,),
            rad.
    """

    q: np.ndarray
    position_error: np.ndarray
    orientation_error: np.ndarray


def joint_path(
    positions: np.ndarray,
    rotations: np.ndarray,
    q_start: np.ndarray | None = None,
    *,
    tolerance: float = 1e-9,
    max_joint_step: float = 0.2,
) -> JointPath:
    """Returns a continuous joint trajectory through a sampled site path, one IK solve per sample.

    Each sample is solved from the previous sample's solution (the first from ``q_start``), so the
    solution follows one branch and the redundancy resolution moves smoothly along the path.

    Args:
        positions: site positions at the sample times, base frame, shape (N, 3), m.
        rotations: site rotations at the sample times, base frame, shape (N, 3, 3).
        q_start: configuration the path starts from, shape (7,); ``HOME`` when None.
        tolerance: pose tolerance of every solve, m and rad.
        max_joint_step: largest allowed change of any joint between consecutive samples, rad or m; a
            larger jump means the path is sampled too coarsely or crosses a singularity.

    Raises:
        UnreachablePoseError: when a sample cannot be reached, or the solution would jump by more
            than ``max_joint_step`` between samples (the message names the sample).
    """
    positions = np.asarray(positions, dtype=float)
    rotations = np.asarray(rotations, dtype=float)
    q_previous = np.array(HOME if q_start is None else q_start, dtype=float)
    solutions = []
    for index, (position, rotation) in enumerate(zip(positions, rotations, strict=True)):
        q = _follow(q_previous, position, rotation, tolerance) if index > 0 else None
        if q is None:  # the first sample, or a step the quadratic iteration alone does not settle
            try:
                q = inverse_kinematics(position, rotation, q_previous, tolerance=tolerance)
            except UnreachablePoseError as error:
                raise UnreachablePoseError(f"path sample {index}: {error}") from error
        jump = np.max(np.abs(q - q_previous))
        if index > 0 and jump > max_joint_step:
            raise UnreachablePoseError(
                f"path sample {index} (position {position.tolist()} m): the joints would jump by "
                f"{jump:.3g}, more than max_joint_step = {max_joint_step} (the path crosses a "
                "singularity or a revolute joint's +-pi stop, or is sampled too coarsely)"
            )
        solutions.append(q)
        q_previous = q
    q_path = np.array(solutions).reshape(-1, 7)
    achieved_positions, achieved_rotations = forward_kinematics(q_path)
    position_error = np.linalg.norm(positions - achieved_positions, axis=-1)
    orientation_error = np.array(
        [
            np.linalg.norm(rotation_error(target, achieved))
            for target, achieved in zip(rotations, achieved_rotations, strict=True)
        ]
    )
    return JointPath(q=q_path, position_error=position_error, orientation_error=orientation_error)
