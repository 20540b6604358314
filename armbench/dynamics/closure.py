"""Closing the loops of a closed chain: the passive joints that satisfy the closures, given the actuated ones.

The closures phi(q) = 0 (``LoopClosures``) fix the passive coordinates q_p given the actuated q_a in one
assembly (working) mode. ``ClosureSolver`` finds them by Newton on the closure residuals over the passive
joints (least squares, so redundant rows do no harm), warm-started from the previous solution with a
first-order predictor and walked there in small steps, so the mechanism stays in the mode it started in.
It also returns the velocity map G = [I; -J_p^+ J_a] (rows in the tree's dof order): qd = G qd_a keeps the
closures closed. ``close_loops`` is the one-call form the env uses at reset.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import mujoco
import numpy as np

from armbench.dynamics.loop_closures import LoopClosures

# The tolerance (m, or rad for weld rows) is 1e4 ulp of a metre-sized loop and far below the gap
# MuJoCo's soft closures leave. A Newton correction of the predicted q_p larger than _MAX_CORRECTION
# (rad, m) means Newton jumped to another assembly mode.
_CLOSURE_TOLERANCE = 1e-12
_NEWTON_ITERATIONS = 20
_MAX_STEP = 0.1  # largest change of an actuated coordinate per continuation step, rad (m)
_MAX_CORRECTION = 0.1
_SMALLEST_STEP = 2.0**-12  # fraction of the way; below it the closure solve gives up
_RANK_TOLERANCE = 1e-8  # singular values of J_p below this fraction of the largest count as zero


class LoopClosureError(ValueError):
    """The loops cannot be closed at the requested actuated coordinates (or are singular there)."""


class ClosureSolver:
    """Closes a model's loops at given actuated coordinates, following one assembly mode.

    Args:
        model: a tree closed by connect and/or weld equalities, hinge and slide joints only (it is not
            copied: the solver only reads it).
        actuated_dofs: the dofs of the actuated joints, in order.
        start: a full qpos, shape (nq,), near the assembly to follow (it picks the mode); None: the
            model's ``home`` keyframe, else qpos0.
        data: the MjData of ``model`` to solve in (None: a new one); a caller that shares it finds the
            position stage (kinematics, com positions) of the last solution there.

    Raises:
        ValueError: for equalities other than connect and weld, or a start of the wrong shape.
        LoopClosureError: if the loops cannot be closed at the start, or are singular there.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        actuated_dofs: np.ndarray,
        start: np.ndarray | None = None,
        data: mujoco.MjData | None = None,
    ) -> None:
        """Closes the loops at the start; see the class docstring."""
        self.model = model
        self.data = data if data is not None else mujoco.MjData(model)
        self.closures = LoopClosures(model)
        self.actuated = np.asarray(actuated_dofs, dtype=np.intp)
        self.passive = np.setdiff1d(np.arange(model.nv), self.actuated)
        # G's actuated rows are the identity whatever q: G is this template with its passive rows filled.
        self._map_template = np.zeros((model.nv, len(self.actuated)))
        self._map_template[self.actuated] = np.eye(len(self.actuated))
        self._qpos = self._start(start)
        self.solved_q = self._qpos[self.actuated].copy()
        self._map: np.ndarray | None = None
        self.solve(self.solved_q.copy())

    def _start(self, start: np.ndarray | None) -> np.ndarray:
        """Returns the full qpos the first solve starts from."""
        if start is not None:
            guess = np.array(start, dtype=float)
            if guess.shape != (self.model.nq,):
                raise ValueError(f"the closure start needs shape ({self.model.nq},), got {guess.shape}")
            return guess
        home = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_KEY, "home")
        return (self.model.key_qpos[home] if home >= 0 else self.model.qpos0).copy()

    def solve(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Returns (qpos, G, J_p^+) at actuated coordinates q, walking from the last solution.

        ``self.data`` is left at the solution (kinematics and com positions computed).
        The way from the last solved q_a to q is walked in steps of at most _MAX_STEP; each step predicts
        q_p with the last G and corrects it by Newton. A step whose Newton fails, or corrects the prediction
        by more than _MAX_CORRECTION (a jump to another mode), is halved.

        Raises:
            LoopClosureError: when the walk cannot be completed or ends at a singularity.
        """
        start_q, qpos, velocity_map = self.solved_q, self._qpos.copy(), self._map
        distance = _largest_magnitude(q - start_q)
        largest = min(1.0, _MAX_STEP / distance) if distance > 0 else 1.0
        done, step = 0.0, largest
        while True:
            step = min(step, 1.0 - done)
            final = done + step >= 1.0 - 1e-12
            target = q if final else start_q + (done + step) * (q - start_q)
            predicted = qpos.copy()
            if velocity_map is not None:
                predicted += velocity_map @ (target - qpos[self.actuated])
            predicted[self.actuated] = target
            solved = self._newton(predicted, check_mode=velocity_map is not None)
            if solved is None:
                step /= 2
                if step < _SMALLEST_STEP:
                    reached = start_q + done * (q - start_q)
                    raise LoopClosureError(
                        f"cannot close the loops at q_a = {q.tolist()}: walking from the last solution "
                        f"q_a = {start_q.tolist()}, the closure solve fails beyond q_a = {reached.tolist()}"
                    )
                continue
            qpos, jacobian = solved
            try:
                velocity_map, pinv = self._velocity_map(jacobian)
            except LoopClosureError as error:
                where = "" if final else f" (reached on the way, at q_a = {target.tolist()})"
                raise LoopClosureError(f"at q_a = {q.tolist()}{where}: {error}") from None
            if final:
                self.solved_q, self._qpos, self._map = np.array(q, dtype=float), qpos.copy(), velocity_map
                return qpos, velocity_map, pinv
            done, step = done + step, min(2 * step, largest)

    def _newton(self, qpos: np.ndarray, check_mode: bool) -> tuple[np.ndarray, np.ndarray] | None:
        """Returns (qpos, J at qpos) with the passive joints moved to close the loops, or None."""
        predicted = qpos[self.passive]  # fancy indexing copies
        for _ in range(_NEWTON_ITERATIONS):
            self.data.qpos[:] = qpos
            mujoco.mj_kinematics(self.model, self.data)
            mujoco.mj_comPos(self.model, self.data)
            residual, jacobian = self.closures.residual_and_jacobian(self.data)
            values = residual.tolist()  # a few numbers: Python's reductions cost less than numpy's
            if not all(map(math.isfinite, values)):
                return None
            if max(map(abs, values), default=0.0) < _CLOSURE_TOLERANCE:
                correction = _largest_magnitude(qpos[self.passive] - predicted)
                return None if check_mode and correction > _MAX_CORRECTION else (qpos, jacobian)
            qpos[self.passive] -= np.linalg.lstsq(jacobian[:, self.passive], residual)[0]
        return None

    def _velocity_map(self, jacobian: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Returns G, shape (nv, n), and J_p^+, shape (m, rows), from the closure Jacobian J."""
        j_a, j_p = jacobian[:, self.actuated], jacobian[:, self.passive]
        m = len(self.passive)
        u, s, vt = np.linalg.svd(j_p, full_matrices=False)
        if m and (len(s) < m or s[m - 1] <= _RANK_TOLERANCE * s[0]):
            raise LoopClosureError(
                "the passive joints are not determined by the actuated ones (a parallel "
                f"singularity, or too few closures): J_p has singular values {s.tolist()}"
            )
        pinv = (vt[:m].T / s[:m]) @ u[:, :m].T
        velocity_map = self._map_template.copy()
        velocity_map[self.passive] = -pinv @ j_a
        if _frobenius(jacobian @ velocity_map) > 1e-9 * max(1.0, _frobenius(j_a)):
            raise LoopClosureError(
                "the closures constrain the actuated joints themselves: they are not independent "
                "coordinates of the mechanism (redundant actuation?)"
            )
        return velocity_map, pinv


def _largest_magnitude(values: np.ndarray) -> float:
    """Returns max |v| over the entries (0 for none): np.max(np.abs(values), initial=0) for a few numbers."""
    return max(map(abs, values.tolist()), default=0.0)


def _frobenius(matrix: np.ndarray) -> float:
    """Returns the Frobenius norm, as np.linalg.norm computes it (the flattened dot product's root)."""
    flat = matrix.ravel()
    return math.sqrt(flat.dot(flat))


def actuated_dofs(model: mujoco.MjModel, joints: Sequence[str]) -> np.ndarray:
    """Returns the dof addresses of the named joints, in order.

    Raises:
        ValueError: for unknown or repeated joint names (the message lists the model's joints).
    """
    names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in range(model.njnt)]
    unknown = [name for name in joints if name not in names]
    if unknown or len(set(joints)) != len(joints):
        raise ValueError(f"actuated joints {list(joints)}: unknown {unknown} or repeated; the model has {names}")
    return np.array([model.jnt_dofadr[names.index(name)] for name in joints])


def close_loops(
    model: mujoco.MjModel, joints: Sequence[str], q: np.ndarray, start: np.ndarray | None = None
) -> np.ndarray:
    """Returns the full qpos that closes the loops at actuated coordinates q, in the start's assembly mode.

    Args:
        model: the closed chain.
        joints: the actuated joints, in the order of q.
        q: actuated joint positions, shape (n,), rad (m for prismatic joints).
        start: a full qpos in the mode to follow (None: the ``home`` keyframe, else qpos0).

    Raises:
        LoopClosureError: if the loops cannot be closed at q from the start.
    """
    return ClosureSolver(model, actuated_dofs(model, joints), start).solve(np.asarray(q, dtype=float))[0]
