"""Wrong models for mismatch studies, and the bounds on how wrong they are.

``perturbed_model`` makes the belief of the ``model_error`` scenario from the true robot; a robust law
knows only that belief and the scenario's size e, and ``parameter_error_bound`` turns them into a bound on
each parameter's error that holds for every draw.
"""

from __future__ import annotations

import copy

import mujoco
import numpy as np

from armbench.dynamics.regressor import body_parameters


def _check_relative_error(relative_error: float) -> float:
    """Returns the relative error as a float, or raises ValueError if it is not in [0, 1)."""
    if not (np.isfinite(relative_error) and 0 <= relative_error < 1):
        raise ValueError(f"relative_error must be in [0, 1), got {relative_error!r}")
    return float(relative_error)


def perturbed_model(model: mujoco.MjModel, relative_error: float, rng: np.random.Generator) -> mujoco.MjModel:
    """Returns a copy of ``model`` whose dynamic parameters are wrong by up to ``relative_error`` = e.

    Independent factors 1 + U(-e, e), drawn from ``rng`` in this order, multiply: every moving body's mass,
    its principal inertias (one common factor, so the inertia stays physical), its centre-of-mass offset
    (one factor on the vector), then every joint's armature, viscous damping and Coulomb friction
    (frictionloss). The kinematics (body frames, sites, joints) are untouched.

    Raises:
        ValueError: if ``relative_error`` is not in [0, 1).
    """
    e = _check_relative_error(relative_error)
    wrong = copy.deepcopy(model)
    moving = np.arange(1, wrong.nbody)
    wrong.body_mass[moving] *= 1 + rng.uniform(-e, e, size=moving.size)
    wrong.body_inertia[moving] *= (1 + rng.uniform(-e, e, size=moving.size))[:, None]
    wrong.body_ipos[moving] *= (1 + rng.uniform(-e, e, size=moving.size))[:, None]
    wrong.dof_armature[:] *= 1 + rng.uniform(-e, e, size=wrong.nv)
    wrong.dof_damping[:] *= 1 + rng.uniform(-e, e, size=wrong.nv)
    wrong.dof_frictionloss[:] *= 1 + rng.uniform(-e, e, size=wrong.nv)
    mujoco.mj_setConst(wrong, mujoco.MjData(wrong))
    return wrong


def parameter_error_bound(
    belief: mujoco.MjModel, bodies: np.ndarray, dofs: np.ndarray, relative_error: float
) -> np.ndarray:
    """Returns b with |theta_true - theta_belief| <= b entry by entry, for a belief made by ``perturbed_model``.

    The layout is a ``RobotModel``'s parameter vector: per body (m, m c, I_O), then per dof armature, viscous,
    Coulomb. Only the belief is known, so each true quantity is the belief's divided by its factor 1 + u,
    |u| <= e, and the bound is the worst factor times the belief's value:

    - a mass, an armature, a friction coefficient: one factor, |1/(1+u) - 1| <= e/(1-e);
    - a first moment m c: two factors (mass, offset), 1/(1-e)^2 - 1;
    - the inertia about the body origin, I_O = I_com + m S(c) with S(c) = |c|^2 1 - c c': I_com has one factor
      and m S(c) three (mass and the offset twice), so |dI_O| <= e/(1-e) |I_com| + (1/(1-e)^3 - 1) |m S(c)| entry
      by entry. The two terms can cancel in a product of inertia, whose belief can be near zero while its
      error is not, so the bound is absolute, not relative to theta.

    Args:
        belief: the (perturbed) model the controller has.
        bodies: the moving bodies in parameter order.
        dofs: the dofs in parameter order.
        relative_error: e, the scenario's bound on each factor, in [0, 1).

    Raises:
        ValueError: if ``relative_error`` is not in [0, 1).
    """
    e = _check_relative_error(relative_error)
    one, two, three = e / (1 - e), 1 / (1 - e) ** 2 - 1, 1 / (1 - e) ** 3 - 1
    bound = np.zeros((len(bodies), 10))
    theta = body_parameters(belief, bodies)
    mass, first_moment = theta[:, 0], theta[:, 1:4]
    offset = np.divide(first_moment, mass[:, None], out=np.zeros_like(first_moment), where=mass[:, None] > 0)
    upper = [0, 0, 0, 1, 1, 2], [0, 1, 2, 1, 2, 2]  # Ixx, Ixy, Ixz, Iyy, Iyz, Izz
    for row, (m, c) in enumerate(zip(mass, offset, strict=True)):
        parallel_axis = m * (c @ c * np.eye(3) - np.outer(c, c))
        inertia_com = _inertia_matrix(theta[row, 4:]) - parallel_axis
        bound[row, 4:] = one * np.abs(inertia_com[upper]) + three * np.abs(parallel_axis[upper])
    bound[:, 0] = one * mass
    bound[:, 1:4] = two * np.abs(first_moment)
    per_dof = [belief.dof_armature[dofs], belief.dof_damping[dofs], belief.dof_frictionloss[dofs]]
    return np.concatenate([bound.ravel(), one * np.abs(np.concatenate(per_dof))])


def _inertia_matrix(entries: np.ndarray) -> np.ndarray:
    """Returns the symmetric 3x3 matrix of (Ixx, Ixy, Ixz, Iyy, Iyz, Izz)."""
    xx, xy, xz, yy, yz, zz = entries
    return np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
