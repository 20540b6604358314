"""The largest force along a direction at one posture: a linear program on the statics.

Unknowns: the actuator forces u (within their limits) and the task wrench, written in a basis that
starts with the direction d: w = (F d + sum_i s_i e_i, M), with e_i orthonormal to d. F is the force
along d (maximised); the perpendicular forces s_i and the moments M are the secondary actions,
held at zero or free within bounds. The constraint is the statics (N^T B) u = (N^T J^T) w of
``posture_statics``. This is Weihmann's F_dir family (2011, Table 4.2): F_dir with both secondary
actions at zero, ^F F_dir with the perpendicular force free, ^M F_dir with the moment free, ^FM F_dir
with both free. The LP is solved by scipy's HiGHS.

When the secondary actions are held at zero and N^T B is square and regular (every actuator is
needed and none is redundant), the feasible set is a segment u = F h, and the optimum is the ratio
test F = min_j (limit_j / h_j). ``max_force(..., exact_lp=False)`` takes that closed form, which is
what makes the posture searches fast; ``exact_lp=True`` always solves the LP (the two are tested
against each other).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linprog

from armbench.analysis.posture_statics import PostureStatics

FREE = (-math.inf, math.inf)
"""Bounds of a secondary action left free."""
HELD = (0.0, 0.0)
"""Bounds of a secondary action held at zero."""

# An actuator within this fraction of its range from a limit is reported as saturated (HiGHS puts
# a vertex on the bound to ~1e-9 of it).
_SATURATION_TOLERANCE = 1e-7
# The closed form needs a regular N^T B: |det| over the product of its column norms (1 for
# orthogonal columns, 0 when singular) must exceed this, else the LP decides. Cheaper than a
# condition number, and scale-free like one.
_MIN_HADAMARD_RATIO = 1e-8


@dataclass(frozen=True)
class SecondaryActions:
    """Bounds of the secondary actions, each applied to every component.

    Attributes:
        force: (low, high) of each force component perpendicular to the direction, N.
        moment: (low, high) of each moment component, N m.
    """

    force: tuple[float, float] = HELD
    moment: tuple[float, float] = HELD

    @property
    def held(self) -> bool:
        """Returns whether every secondary action is held at zero."""
        return tuple(self.force) == HELD and tuple(self.moment) == HELD


HELD_SECONDARY = SecondaryActions()
"""Both secondary actions held at zero: Weihmann's plain F_dir."""


@dataclass(frozen=True)
class ForceAtPosture:
    """The optimum at one posture.

    Attributes:
        force: the largest force along the direction, N (math.inf where the structure alone can
            carry it: a singular posture).
        actuator_forces: the actuator forces that apply it, shape (nu,), actuator units (N m, N).
        wrench: the wrench on the environment in task coordinates, shape (k,), N and N m.
        secondary_force: the force components perpendicular to the direction, shape (k_f - 1,), N.
        secondary_moment: the moment components, shape (k_m,), N m.
        saturated: indices of the actuators at a limit.
    """

    force: float
    actuator_forces: np.ndarray
    wrench: np.ndarray
    secondary_force: np.ndarray
    secondary_moment: np.ndarray
    saturated: tuple[int, ...]


def direction_basis(direction: np.ndarray) -> np.ndarray:
    """Returns an orthonormal basis [d, e_1, ...] of the force space, columns, shape (k_f, k_f).

    In the plane, e_1 is d turned by +90 degrees, so s_1 is Weihmann's F_para = -Fx sin + Fy cos
    (eq. 7.20).

    Raises:
        ValueError: for a zero or non-finite direction.
    """
    direction = np.asarray(direction, dtype=float)
    norm = float(np.linalg.norm(direction))
    if not np.isfinite(norm) or norm == 0.0:
        raise ValueError(f"direction must be a non-zero finite vector, got {direction.tolist()}")
    d = direction / norm
    if d.size == 2:
        return np.column_stack([d, [-d[1], d[0]]])
    _, _, vectors_t = np.linalg.svd(d[None, :])
    return np.column_stack([d, vectors_t[1:].T])


def max_force(
    statics: PostureStatics,
    limits: np.ndarray,
    direction: np.ndarray,
    secondary: SecondaryActions = HELD_SECONDARY,
    exact_lp: bool = True,
) -> ForceAtPosture:
    """Returns the largest force along ``direction`` that the actuators can apply at this posture.

    Args:
        statics: the reduced statics at the posture.
        limits: (low, high) of each actuator, shape (nu, 2), actuator units.
        direction: the force direction in task coordinates, shape (k_f,) (normalised here).
        secondary: bounds of the secondary actions.
        exact_lp: solve the LP even where the closed-form ratio test applies.

    Raises:
        ValueError: if the direction does not fit the task frame, or HiGHS fails.
    """
    k = statics.task.shape[1]
    basis = direction_basis(direction)
    n_forces = basis.shape[0]
    if n_forces > k:
        raise ValueError(f"direction has {n_forces} components; the task frame has {k} wrench components")
    change = np.eye(k)
    change[:n_forces, :n_forces] = basis
    # Statics in the unknowns z = (F, s, M): actuation u = task_z z.
    task_z = statics.task @ change
    if secondary.held and not exact_lp:
        result = _ratio_test(statics.actuation, task_z[:, 0], limits)
        if result is not None:
            force, forces = result
            z = np.zeros(k)
            z[0] = force
            return _result(force, forces, change @ z, z, n_forces, limits)
    return _linear_program(statics.actuation, task_z, limits, secondary, change, n_forces)


def _ratio_test(actuation: np.ndarray, push: np.ndarray, limits: np.ndarray) -> tuple[float, np.ndarray] | None:
    """Returns (F, u) for u = F h, h = actuation^-1 push; None where the closed form does not apply."""
    if actuation.shape[0] != actuation.shape[1]:
        return None
    column_norms = np.prod(np.linalg.norm(actuation, axis=0))
    if column_norms == 0.0 or abs(np.linalg.det(actuation)) < _MIN_HADAMARD_RATIO * column_norms:
        return None
    per_unit = np.linalg.solve(actuation, push)
    scale = np.max(np.abs(per_unit), initial=0.0)
    ratios = [
        (high if h > 0 else low) / h
        for h, (low, high) in zip(per_unit, limits, strict=True)
        if abs(h) > 1e-12 * max(scale, 1e-300)
    ]
    force = min(ratios, default=math.inf)
    return force, (per_unit * force if math.isfinite(force) else np.full_like(per_unit, np.nan))


def _linear_program(
    actuation: np.ndarray,
    task_z: np.ndarray,
    limits: np.ndarray,
    secondary: SecondaryActions,
    change: np.ndarray,
    n_forces: int,
) -> ForceAtPosture:
    """Solves max F s.t. actuation u - task_z z = 0 and the bounds, with HiGHS."""
    nu, k = actuation.shape[1], task_z.shape[1]
    cost = np.zeros(nu + k)
    cost[nu] = -1.0
    bounds = [tuple(bound) for bound in limits] + [(None, None)]
    bounds += [_bound(secondary.force)] * (n_forces - 1) + [_bound(secondary.moment)] * (k - n_forces)
    solution = linprog(
        cost, A_eq=np.hstack([actuation, -task_z]), b_eq=np.zeros(actuation.shape[0]), bounds=bounds, method="highs"
    )
    if solution.status == 3:
        return _result(math.inf, np.full(nu, np.nan), np.full(k, np.nan), np.full(k, np.nan), n_forces, limits)
    if solution.status != 0:
        raise ValueError(f"HiGHS failed on the capability LP: {solution.message}")
    forces, z = solution.x[:nu], solution.x[nu:]
    return _result(float(z[0]), forces, change @ z, z, n_forces, limits)


def _bound(bound: tuple[float, float]) -> tuple[float | None, float | None]:
    """Returns a (low, high) bound with infinities as None, as linprog takes them."""
    low, high = bound
    return (None if math.isinf(low) else low, None if math.isinf(high) else high)


def _result(
    force: float, forces: np.ndarray, wrench: np.ndarray, z: np.ndarray, n_forces: int, limits: np.ndarray
) -> ForceAtPosture:
    """Packs the optimum, with the saturated actuators."""
    span = limits[:, 1] - limits[:, 0]
    at_limit = (np.abs(forces - limits[:, 0]) <= _SATURATION_TOLERANCE * span) | (
        np.abs(forces - limits[:, 1]) <= _SATURATION_TOLERANCE * span
    )
    return ForceAtPosture(
        force=float(force),
        actuator_forces=forces,
        wrench=wrench,
        secondary_force=z[1:n_forces],
        secondary_moment=z[n_forces:],
        saturated=tuple(int(i) for i in np.flatnonzero(at_limit)),
    )
