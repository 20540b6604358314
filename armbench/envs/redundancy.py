"""Joint references for a redundant planar chain on a tool-point path: Duarte's CLP and OLM schemes.

Duarte (2002, ch. 4) compares two ways of turning a task-space path p(t) into joint references for a planar
nR arm (the task is the position, m = 2):

- **CLP** (closed-loop pseudoinverse, "PMF"): q_dot = J#(q) (p_dot + K (p - f(q))), J# = J^T (J J^T)^-1,
  integrated (explicit Euler) at the control period. The pseudoinverse is not integrable, so on a closed
  path the joints need not return where they started: they drift from cycle to cycle.
- **OLM** (open-loop manipulability optimisation, "MMA"): the n - 2 distal joints are fixed functions of the
  radial distance r = |p - base|, least-squares polynomials fitted to the configurations of largest
  manipulability mu = sqrt(det(J J^T)); joints 1 and 2 then follow from the 2R inverse kinematics. q is a
  function of p only, so a periodic path gives a periodic q.

The chain's joint angles are relative (``armbench.envs.kinematics.planar_nr``). Times in s, lengths in m,
angles in rad.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from armbench.envs.kinematics.planar_nr import PlanarChain, elbow_sign, proximal_angles, proximal_inverse_kinematics

# Step of the continuation in r between optimisations, as a fraction of the chain's reach: small enough that
# each optimum starts in the basin of the previous one.
_CONTINUATION_STEP = 0.01
# Points of the least-squares fit over the fitting interval.
_FIT_POINTS = 41
# Newton's method on log mu: difference step (its error on the optimum, ~h^2, is 1e-8 rad), a step below
# which it has converged, rad, and an iteration cap.
_DIFFERENCE_STEP = 1e-4
_NEWTON_TOLERANCE = 1e-10
_NEWTON_ITERATIONS = 50


@dataclass(frozen=True)
class DistalFit:
    """The OLM's distal joints as polynomials of the radial distance, and the 2R elbow branch.

    Attributes:
        polynomials: q_3(r) ... q_n(r), ``numpy.polynomial.Polynomial`` in r (m) giving rad.
        elbow: the branch of joints 1-2 (+1 or -1), see ``proximal_inverse_kinematics``.
        radii: the radial distances the fit was made at, shape (K,), m.
        optimal: the maximum-manipulability distal joints at ``radii``, shape (K, n - 2), rad.
    """

    polynomials: tuple[np.polynomial.Polynomial, ...]
    elbow: float
    radii: np.ndarray
    optimal: np.ndarray

    def distal(self, r: np.ndarray, order: int = 0) -> np.ndarray:
        """Returns the ``order``-th derivative in r of the fitted distal joints, shape (..., n - 2)."""
        r = np.asarray(r, dtype=float)
        columns = [poly.deriv(order)(r) if order else poly(r) for poly in self.polynomials]
        return np.stack(columns, axis=-1) if columns else np.zeros(r.shape + (0,))


def _log_manipulability(chain: PlanarChain, radius: float, distal: np.ndarray, elbow: float) -> np.ndarray:
    """Returns log mu at radial distance r for rows of distal joints, shape (K,) (-inf out of reach).

    mu does not depend on the direction of p, so the point is taken on the base's x axis.
    """
    point = np.asarray(chain.base) + np.array([radius, 0.0])
    q, reachable = proximal_angles(chain, point, distal, elbow)
    mu = chain.manipulability(np.where(reachable[..., None], q, 0.0))
    with np.errstate(divide="ignore"):
        return np.where(reachable & (mu > 0), np.log(np.maximum(mu, 1e-300)), -np.inf)


def optimal_distal_joints(chain: PlanarChain, radius: float, guess: np.ndarray, elbow: float) -> np.ndarray:
    """Returns the distal joints q_3 ... q_n of largest manipulability at radial distance r, near ``guess``.

    Newton's method on log mu, with central-difference gradient and Hessian (one batched evaluation per
    iteration) and a backtracking line search; a gradient step where the Hessian is not negative definite.

    Args:
        chain: the chain.
        radius: distance of the tool point from the base, m.
        guess: starting distal joints, shape (n - 2,), rad.
        elbow: the 2R branch of joints 1-2 (+1 or -1).

    Raises:
        ValueError: when the guess is out of reach at this radius.
    """
    x = np.asarray(guess, dtype=float).copy()
    d = x.size
    if d == 0:
        return x
    h = _DIFFERENCE_STEP
    eye = np.eye(d)
    pairs = [(i, j) for i in range(d) for j in range(i + 1, d)]
    # Stencil: x, x +- h e_i, and x + h (+-e_i +-e_j) for the mixed second derivatives.
    offsets = [np.zeros(d)] + [s * h * eye[i] for i in range(d) for s in (1, -1)]
    offsets += [h * (a * eye[i] + b * eye[j]) for i, j in pairs for a, b in ((1, 1), (1, -1), (-1, 1), (-1, -1))]
    offsets = np.array(offsets)
    value = _log_manipulability(chain, radius, x[None], elbow)[0]
    if not np.isfinite(value):
        raise ValueError(f"distal joints {x.tolist()} rad cannot reach r = {radius} m")
    for _ in range(_NEWTON_ITERATIONS):
        f = _log_manipulability(chain, radius, x + offsets, elbow)
        plus, minus = f[1 : 2 * d + 1 : 2], f[2 : 2 * d + 1 : 2]
        gradient = (plus - minus) / (2 * h)
        hessian = np.diag((plus - 2 * f[0] + minus) / h**2)
        for k, (i, j) in enumerate(pairs):
            pp, pm, mp, mm = f[2 * d + 1 + 4 * k : 2 * d + 5 + 4 * k]
            hessian[i, j] = hessian[j, i] = (pp - pm - mp + mm) / (4 * h**2)
        if not np.all(np.isfinite(hessian)) or np.linalg.eigvalsh(hessian).max() >= 0:
            step = 0.1 * gradient / max(1.0, np.linalg.norm(gradient))
        else:
            step = -np.linalg.solve(hessian, gradient)
        for _ in range(40):  # backtracking: never accept a step that lowers mu or leaves the reach
            trial = _log_manipulability(chain, radius, (x + step)[None], elbow)[0]
            if trial >= value:
                break
            step = step / 2
        else:
            break  # no ascent left at round-off level: converged
        x, value = x + step, trial
        if np.linalg.norm(step) < _NEWTON_TOLERANCE:
            break
    return x


def fit_distal_joints(
    chain: PlanarChain, r_min: float, r_max: float, start: np.ndarray, degree: int = 3
) -> DistalFit:
    """Fits the OLM's distal joints over [r_min, r_max] (Duarte sec. 4.3.1, eqs. 4.23-4.28).

    The maximum-manipulability distal joints are followed by continuation in r, starting from the
    configuration ``start`` (whose mirror-image branch and elbow are kept), then fitted by least squares.

    Args:
        chain: the chain.
        r_min: the smallest radial distance the path reaches, m.
        r_max: the largest, m.
        start: a configuration of the chain on the wanted branch, shape (n,), rad (the robot's home).
        degree: degree of the polynomials (Duarte fits cubics).

    Raises:
        ValueError: for an empty interval, or one outside the chain's reach.
    """
    if not 0 < r_min <= r_max < chain.reach:
        raise ValueError(f"fitting interval [{r_min}, {r_max}] m must lie inside (0, {chain.reach:.6g}) m")
    # Memoised: a suite builds the same circle for every controller and scenario.
    return _fit(chain, float(r_min), float(r_max), tuple(np.asarray(start, dtype=float).tolist()), int(degree))


@functools.lru_cache(maxsize=16)
def _fit(chain: PlanarChain, r_min: float, r_max: float, start_tuple: tuple[float, ...], degree: int) -> DistalFit:
    """Returns ``fit_distal_joints(chain, r_min, r_max, start, degree)``, computed."""
    start = np.asarray(start_tuple)
    elbow = elbow_sign(chain, start)
    r_start = float(np.linalg.norm(chain.forward_kinematics(start) - np.asarray(chain.base)))
    radii = np.linspace(r_min, r_max, _FIT_POINTS)
    # Walk from the start's radius to the nearer end of the interval, then across it.
    near = r_min if abs(r_start - r_min) <= abs(r_start - r_max) else r_max
    step = _CONTINUATION_STEP * chain.reach
    approach = np.linspace(r_start, near, max(2, int(np.ceil(abs(near - r_start) / step)) + 1))
    distal = start[2:]
    for radius in approach:
        distal = optimal_distal_joints(chain, radius, distal, elbow)
    sweep = radii if near == r_min else radii[::-1]
    optimal = []
    for radius in sweep:
        distal = optimal_distal_joints(chain, radius, distal, elbow)
        optimal.append(distal)
    optimal = np.array(optimal).reshape(len(sweep), chain.n - 2)
    if near != r_min:
        optimal = optimal[::-1]
    polynomials = tuple(
        np.polynomial.Polynomial.fit(radii, optimal[:, j], degree).convert() for j in range(chain.n - 2)
    )
    return DistalFit(polynomials, elbow, radii, optimal)


def olm_reference(
    chain: PlanarChain, fit: DistalFit, q1_reference: float, p: np.ndarray, p_dot: np.ndarray, p_ddot: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Returns the OLM joint path and its exact derivatives along a tool-point path.

    The distal joints are ``fit``'s polynomials of r; joints 1-2 come from the 2R inverse kinematics. With
    r_dot and r_ddot from the path, the rates follow from p_dot = J_12 qd_12 + J_d qd_d and the
    accelerations from p_ddot = J qdd + J_dot qd, both solved for joints 1-2.

    Args:
        chain: the chain.
        fit: the distal joints' fit (``fit_distal_joints``).
        q1_reference: joint 1 is taken within pi of this angle, rad (the path's start), so it never jumps by
            2 pi on a path that does not go round the base.
        p: the tool-point path, shape (N, 2), m.
        p_dot: its rate, shape (N, 2), m/s.
        p_ddot: its acceleration, shape (N, 2), m/s^2.

    Returns:
        q, qd, qdd, each shape (N, n), rad, rad/s, rad/s^2.

    Raises:
        UnreachablePoseError: when a point is out of reach with the fitted distal joints.
    """
    delta = p - np.asarray(chain.base)
    r = np.linalg.norm(delta, axis=-1)
    r_dot = np.sum(delta * p_dot, axis=-1) / r
    r_ddot = (np.sum(p_dot**2, axis=-1) + np.sum(delta * p_ddot, axis=-1) - r_dot**2) / r
    slope, curvature = fit.distal(r, 1), fit.distal(r, 2)
    distal_dot = slope * r_dot[:, None]
    distal_ddot = curvature * r_dot[:, None] ** 2 + slope * r_ddot[:, None]
    q = proximal_inverse_kinematics(chain, p, fit.distal(r), fit.elbow)
    q[:, 0] = q1_reference + np.mod(q[:, 0] - q1_reference + np.pi, 2 * np.pi) - np.pi
    jacobian = chain.jacobian(q)
    proximal, distal = jacobian[..., :2], jacobian[..., 2:]
    qd_12 = np.linalg.solve(proximal, (p_dot - np.einsum("nij,nj->ni", distal, distal_dot))[..., None])[..., 0]
    qd = np.concatenate([qd_12, distal_dot], axis=-1)
    rhs = p_ddot - np.einsum("nij,nj->ni", distal, distal_ddot) - chain.velocity_product(q, qd)
    qdd = np.concatenate([np.linalg.solve(proximal, rhs[..., None])[..., 0], distal_ddot], axis=-1)
    return q, qd, qdd


def clp_reference(
    chain: PlanarChain, q_start: np.ndarray, p: np.ndarray, p_dot: np.ndarray, period: float, feedback_gain: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Returns the CLP joint path: q_dot = J# (p_dot + K e), e = p - f(q), integrated by explicit Euler.

    q_{k+1} = q_k + T qd_k with qd_k = J#(q_k) (p_dot_k + K (p_k - f(q_k))), K = feedback_gain / T, so
    q_ref and qd_ref are consistent sample by sample. qdd_ref is the central difference of qd along the
    integrated path (one-sided at its ends).

    Args:
        chain: the chain.
        q_start: the configuration at the first sample, shape (n,), rad.
        p: the tool-point path at the N control instants, shape (N, 2), m.
        p_dot: its rate, shape (N, 2), m/s.
        period: the control period T (the spacing of the samples), s.
        feedback_gain: K T, the fraction of the task-space error removed per period; 0 < K T < 2 for the
            Euler loop to converge.

    Returns:
        q, qd, qdd, each shape (N, n), rad, rad/s, rad/s^2.
    """
    if not 0 < feedback_gain < 2:
        raise ValueError(f"feedback_gain (K T) must be in (0, 2) for the Euler loop to converge, got {feedback_gain}")
    q = _integrate_clp(chain, np.asarray(q_start, dtype=float), p, p_dot, period, feedback_gain / period)
    qd = np.diff(q, axis=0) / period
    qdd = np.gradient(qd, period, axis=0, edge_order=2) if len(qd) > 2 else np.zeros_like(qd)
    return q[:-1], qd, qdd


def _integrate_clp(
    chain: PlanarChain, q_start: np.ndarray, p: np.ndarray, p_dot: np.ndarray, period: float, gain: float
) -> np.ndarray:
    """Returns the Euler-integrated CLP configurations q_0 ... q_N, shape (N + 1, n).

    The loop is sequential and n is at most a few joints, so it runs on Python floats: numpy's per-call
    overhead would cost ten times more than the arithmetic (``tests/envs/test_redundancy.py`` checks it
    against the plain numpy J# of ``PlanarChain.jacobian``).
    """
    lengths = chain.link_lengths
    base_x, base_y = chain.base
    n = len(lengths)
    q = list(q_start)
    path = np.empty((len(p) + 1, n))
    path[0] = q
    for k, ((px, py), (vx, vy)) in enumerate(zip(p.tolist(), p_dot.tolist(), strict=True)):
        phi = chain.angle_offset
        link_x, link_y = [0.0] * n, [0.0] * n
        for i in range(n):
            phi += q[i]
            link_x[i], link_y[i] = lengths[i] * math.cos(phi), lengths[i] * math.sin(phi)
        # Jacobian columns (-sum_{i>=j} l_i sin phi_i, sum_{i>=j} l_i cos phi_i), from the distal end.
        jx, jy = [0.0] * n, [0.0] * n
        sum_x = sum_y = 0.0
        for j in range(n - 1, -1, -1):
            sum_x += link_x[j]
            sum_y += link_y[j]
            jx[j], jy[j] = -sum_y, sum_x
        ux = vx + gain * (px - base_x - sum_x)
        uy = vy + gain * (py - base_y - sum_y)
        a = sum(x * x for x in jx)
        b = sum(x * y for x, y in zip(jx, jy, strict=True))
        d = sum(y * y for y in jy)
        det = a * d - b * b
        wx, wy = (d * ux - b * uy) / det, (a * uy - b * ux) / det
        for j in range(n):
            q[j] += period * (jx[j] * wx + jy[j] * wy)
        path[k + 1] = q
    return path


@dataclass(frozen=True)
class PlanarSubchain:
    """A robot's planar revolute chain that the redundancy-resolution tasks drive; its other joints are held.

    Attributes:
        chain: the chain in its plane's coordinates (the robot's joints it is made of held at home fix its base).
        joints: indices of the chain's joints in the robot's joint vector, proximal to distal.
        plane: what the plane's x and y axes are on the robot, for documentation and listings.
    """

    chain: PlanarChain
    joints: tuple[int, ...]
    plane: str = "x right, y up"

    def chain_angles(self, q: np.ndarray) -> np.ndarray:
        """Returns the chain's joints of robot configurations q, shape (..., n_chain)."""
        return np.asarray(q, dtype=float)[..., list(self.joints)]

    def robot_configurations(self, q_chain: np.ndarray, home: np.ndarray) -> np.ndarray:
        """Returns robot configurations with the chain at q_chain, shape (..., n_robot), the rest at home."""
        q = np.broadcast_to(np.asarray(home, dtype=float), q_chain.shape[:-1] + (len(home),)).copy()
        q[..., list(self.joints)] = q_chain
        return q

    def manipulability(self, q: np.ndarray) -> np.ndarray:
        """Returns the chain's mu = sqrt(det(J J^T)) at robot configurations q, shape (...), m^2."""
        return self.chain.manipulability(self.chain_angles(q))
