"""ClosedChainRobotModel: the dynamics of a closed-chain mechanism in its actuated coordinates.

MuJoCo models a closed chain as a kinematic tree whose loops are closed by equality constraints
(``connect``, ``weld``). Split the tree's coordinates into the actuated (controlled) joints q_a and
the passive ones q_p. The closures phi(q) = 0 fix q_p given q_a (in one assembly mode), and their
Jacobian J = [J_a J_p] gives the motions that keep them closed:

    qd = G(q) qd_a,  G = [I; -J_p^+ J_a]  (rows in the tree's dof order).

A planar mechanism's connects have out-of-plane rows that are identically zero, so J has more rows
than there are passive coordinates. The velocity equations stay consistent, and the pseudo-inverse
J_p^+ solves them exactly while J_p has full column rank (away from a parallel singularity).
Projecting the tree's M qdd + C qd + g = tau + J^T lambda onto these motions (G^T J^T = 0 removes
the constraint forces) gives

    M_a = G^T M G,  C_a = G^T C G + G^T M dG/dt,  g_a = G^T g,  tau_a = G^T tau,

where tau_a is the torque of the actuators on the actuated joints. C_a keeps the Christoffel form:
dM_a/dt - 2 C_a = G^T (dM/dt - 2C) G + (dG/dt^T M G - G^T M dG/dt) is skew, and C_a(q, x) y is
symmetric in x and y. The passive rows of dG/dt v are -J_p^+ (dJ/dt) G v, with dJ/dt from
mj_jacDot along qd = G qd_a. M, C, g and the regressor of the tree are a RobotModel's of the tree.
"""

from __future__ import annotations

from collections.abc import Sequence

import mujoco
import numpy as np

from armbench.controllers.loop_closures import LoopClosures
from armbench.controllers.robot_model import RobotModel, perturbed_model

# Closure solve. The tolerance (m, or rad for weld rows) is 1e4 ulp of a metre-sized loop and far
# below the gap MuJoCo's soft closures leave. A Newton correction of the predicted q_p larger than
# _MAX_CORRECTION (rad, m) means Newton jumped to another assembly mode.
_CLOSURE_TOLERANCE = 1e-12
_NEWTON_ITERATIONS = 20
_MAX_STEP = 0.1  # largest change of an actuated coordinate per continuation step, rad (m)
_MAX_CORRECTION = 0.1
_SMALLEST_STEP = 2.0**-12  # fraction of the way; below it the closure solve gives up
_RANK_TOLERANCE = 1e-8  # singular values of J_p below this fraction of the largest count as zero


class LoopClosureError(ValueError):
    """The loops cannot be closed at the requested actuated coordinates (or are singular there)."""


class ClosedChainRobotModel:
    """Rigid-body dynamics M_a(q) qdd + C_a(q, qd) qd + g_a(q) = tau of a closed chain, in q_a.

    Same interface and semantics as ``RobotModel``, with q, qd and every other vector those of the
    actuated joints. Each new q is first completed to the tree's full configuration by a closure
    solve: Newton on the closure residuals over the passive joints (least squares, so redundant
    rows do no harm), warm-started from the previous solution with a first-order predictor and
    walked there in small steps, so the mechanism stays in the working mode it started in. The
    first solve starts from ``closure_guess``, else the model's ``home`` keyframe, else qpos0.
    Position-dependent quantities are cached for the last q.

    Args:
        model: the compiled model, a tree closed by connect and/or weld equalities, with hinge and
            slide joints only, all named; it is copied.
        joints: the actuated (controlled) joints, in order; the other joints are passive.
        closure_guess: a full qpos, shape (nq,), near the assembly to follow (it picks the mode).

    Raises:
        ValueError: for unknown joints, ball or free joints, equalities other than connect, weld.
        LoopClosureError: if the loops cannot be closed at the guess, or are singular there.
    """

    def __init__(
        self, model: mujoco.MjModel, joints: Sequence[str], closure_guess: np.ndarray | None = None
    ) -> None:
        """Splits the joints and closes the loops at the guess; see the class docstring."""
        if model.nq != model.nv:
            raise ValueError(
                f"ClosedChainRobotModel needs hinge and slide joints only "
                f"(nq = {model.nq}, nv = {model.nv})"
            )
        names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in range(model.njnt)]
        if None in names:
            raise ValueError(
                f"every joint of a closed chain needs a name; #{names.index(None)} has none"
            )
        self.joints = tuple(joints)
        unknown = [name for name in self.joints if name not in names]
        if unknown or len(set(self.joints)) != len(self.joints):
            raise ValueError(f"actuated joints {list(self.joints)}: unknown {unknown} or repeated")
        # The tree's dynamics in all of its coordinates, in dof order (hinge/slide: qpos order too).
        self._tree = RobotModel(model, [names[j] for j in np.argsort(model.jnt_dofadr)])
        self.model = self._tree.model
        self.data = mujoco.MjData(self.model)
        self.n = len(self.joints)
        self._actuated = np.array([self.model.joint(name).dofadr[0] for name in self.joints])
        self._passive = np.setdiff1d(np.arange(self.model.nv), self._actuated)
        self._closures = LoopClosures(self.model)
        self._cached_q: np.ndarray | None = None
        self._rate_qd: np.ndarray | None = None
        self._solved_qpos = self._initial_guess(closure_guess)
        self._solved_q = self._solved_qpos[self._actuated].copy()
        self._solved_map: np.ndarray | None = None
        self._at(self._solved_q.copy())

    def _initial_guess(self, closure_guess: np.ndarray | None) -> np.ndarray:
        """Returns the full qpos the first closure solve starts from."""
        if closure_guess is not None:
            guess = np.array(closure_guess, dtype=float)
            if guess.shape != (self.model.nq,):
                raise ValueError(f"closure_guess needs shape ({self.model.nq},), got {guess.shape}")
            return guess
        home = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_KEY, "home")
        return (self.model.key_qpos[home] if home >= 0 else self.model.qpos0).copy()

    @property
    def torque_limit(self) -> np.ndarray:
        """Returns |tau_max| of the actuators on the actuated joints, shape (n,), inf where none."""
        return self._tree.torque_limit[self._actuated]

    def joint_friction(self) -> tuple[np.ndarray, np.ndarray]:
        """Returns the joint friction seen at the actuated joints at the last q, dry and viscous.

        Dry |G|' F (N m) and the diagonal of G' D G (N m s/rad), F and D the tree's frictionloss and damping,
        each shape (n,).
        """
        dry, viscous = self._tree.joint_friction()
        return np.abs(self._map).T @ dry, np.einsum("ij,i,ij->j", self._map, viscous, self._map)

    # -- closing the loops -----------------------------------------------------------------------

    def _at(self, q: np.ndarray) -> None:
        """Closes the loops at q, then keeps the full qpos, G and J_p^+ there (once per q)."""
        q = np.asarray(q, dtype=float)
        if q.shape != (self.n,):
            raise ValueError(
                f"q must have shape ({self.n},) for joints {self.joints}, got {q.shape}"
            )
        if self._cached_q is not None and np.array_equal(q, self._cached_q):
            return
        self._cached_q = None  # self.data is about to leave the cached configuration
        self._qpos, self._map, self._pinv = self._close_loops(q)
        self._solved_q, self._solved_qpos, self._solved_map = q.copy(), self._qpos.copy(), self._map
        self._reduced_mass = None
        self._rate_qd = None
        self._cached_q = q.copy()

    def _close_loops(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Returns (qpos, G, J_p^+) at q by continuation from the last solution.

        The way from the last solved q_a to q is walked in steps of at most _MAX_STEP; each step
        predicts q_p with the last G and corrects it by Newton. A step whose Newton fails, or
        corrects the prediction by more than _MAX_CORRECTION (a jump to another mode), is halved.
        """
        start_q, qpos, velocity_map = self._solved_q, self._solved_qpos.copy(), self._solved_map
        distance = np.max(np.abs(q - start_q))
        largest = min(1.0, _MAX_STEP / distance) if distance > 0 else 1.0
        done, step = 0.0, largest
        while True:
            step = min(step, 1.0 - done)
            final = done + step >= 1.0 - 1e-12
            target = q if final else start_q + (done + step) * (q - start_q)
            predicted = qpos.copy()
            if velocity_map is not None:
                predicted += velocity_map @ (target - qpos[self._actuated])
            predicted[self._actuated] = target
            solved = self._newton(predicted, check_mode=velocity_map is not None)
            if solved is None:
                step /= 2
                if step < _SMALLEST_STEP:
                    reached = start_q + done * (q - start_q)
                    raise LoopClosureError(
                        f"cannot close the loops at q_a = {q.tolist()}"
                        f" (joints {list(self.joints)}):"
                        f" walking from the last solution q_a = {start_q.tolist()}, the closure"
                        f" solve fails beyond q_a = {reached.tolist()}"
                    )
                continue
            qpos, jacobian = solved
            try:
                velocity_map, pinv = self._velocity_map(jacobian)
            except LoopClosureError as error:
                where = "" if final else f" (reached on the way, at q_a = {target.tolist()})"
                raise LoopClosureError(
                    f"at q_a = {q.tolist()} (joints {list(self.joints)}){where}: {error}"
                ) from None
            if final:
                return qpos, velocity_map, pinv
            done, step = done + step, min(2 * step, largest)

    def _newton(self, qpos: np.ndarray, check_mode: bool) -> tuple[np.ndarray, np.ndarray] | None:
        """Returns (qpos, J at qpos) with the passive joints moved to close the loops, or None."""
        predicted = qpos[self._passive].copy()
        for _ in range(_NEWTON_ITERATIONS):
            self.data.qpos[:] = qpos
            mujoco.mj_kinematics(self.model, self.data)
            mujoco.mj_comPos(self.model, self.data)
            residual, jacobian = self._closures.residual_and_jacobian(self.data)
            if not np.all(np.isfinite(residual)):
                return None
            if np.max(np.abs(residual), initial=0.0) < _CLOSURE_TOLERANCE:
                correction = np.max(np.abs(qpos[self._passive] - predicted), initial=0.0)
                return None if check_mode and correction > _MAX_CORRECTION else (qpos, jacobian)
            qpos[self._passive] -= np.linalg.lstsq(jacobian[:, self._passive], residual)[0]
        return None

    def _velocity_map(self, jacobian: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Returns G, shape (nv, n), and J_p^+, shape (m, rows), from the closure Jacobian J."""
        j_a, j_p = jacobian[:, self._actuated], jacobian[:, self._passive]
        m = len(self._passive)
        u, s, vt = np.linalg.svd(j_p, full_matrices=False)
        if m and (len(s) < m or s[m - 1] <= _RANK_TOLERANCE * s[0]):
            raise LoopClosureError(
                "the passive joints are not determined by the actuated ones (a parallel "
                f"singularity, or too few closures): J_p has singular values {s.tolist()}"
            )
        pinv = (vt[:m].T / s[:m]) @ u[:, :m].T
        velocity_map = np.zeros((self.model.nv, self.n))
        velocity_map[self._actuated] = np.eye(self.n)
        velocity_map[self._passive] = -pinv @ j_a
        if np.linalg.norm(jacobian @ velocity_map) > 1e-9 * max(1.0, np.linalg.norm(j_a)):
            raise LoopClosureError(
                "the closures constrain the actuated joints themselves: they are not independent "
                "coordinates of the mechanism (redundant actuation?)"
            )
        return velocity_map, pinv

    def full_configuration(self, q: np.ndarray) -> np.ndarray:
        """Returns the tree's qpos that closes the loops at q, shape (nq,), in the current mode.

        Args:
            q: actuated joint positions, shape (n,), rad (m for prismatic joints).

        Raises:
            LoopClosureError: if the loops cannot be closed at q from the last solution.
        """
        self._at(q)
        return self._qpos.copy()

    def velocity_map(self, q: np.ndarray) -> np.ndarray:
        """Returns G(q), shape (nv, n): the tree's qvel is G qd for actuated velocities qd."""
        self._at(q)
        return self._map.copy()

    def _map_rate(self, qd: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Returns dG/dt v, shape (nv,), along the motion qd = G qd_a at the cached q."""
        if self._rate_qd is None or not np.array_equal(qd, self._rate_qd):
            self.data.qvel[:] = self._map @ qd
            mujoco.mj_comVel(self.model, self.data)
            self._jacobian_rate = self._closures.jacobian_rate(self.data)
            self._rate_qd = np.array(qd, dtype=float)
        rate = np.zeros(self.model.nv)
        rate[self._passive] = -self._pinv @ (self._jacobian_rate @ (self._map @ v))
        return rate

    # -- the reduced dynamics --------------------------------------------------------------------

    def _tree_mass(self) -> np.ndarray:
        """Returns the tree's M at the cached q (computing it and M_a once per q)."""
        if self._reduced_mass is None:
            self._full_mass = self._tree.mass_matrix(self._qpos)
            self._reduced_mass = self._map.T @ self._full_mass @ self._map
        return self._full_mass

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """Returns M_a(q) = G' M G (rotor armature included), shape (n, n).

        Args:
            q: actuated joint positions, shape (n,), rad (m for prismatic joints).
        """
        self._at(q)
        self._tree_mass()
        return self._reduced_mass.copy()

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """Returns g_a(q) = G' g, shape (n,): the actuated torque that holds the mechanism at q."""
        self._at(q)
        return self._map.T @ self._tree.gravity(self._qpos)

    def bias(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """Returns C_a(q, qd) qd + g_a(q), shape (n,): the torque for zero acceleration."""
        self._at(q)
        tree_bias = self._tree.bias(self._qpos, self._map @ qd)
        return self._map.T @ (tree_bias + self._tree_mass() @ self._map_rate(qd, qd))

    def coriolis(self, q: np.ndarray, qd: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Returns C_a(q, qd) v = G' [C(q, G qd) G v + M dG/dt v], Christoffel form, shape (n,).

        Args:
            q: actuated joint positions, shape (n,).
            qd: actuated joint velocities, shape (n,).
            v: the vector C_a multiplies, shape (n,).
        """
        self._at(q)
        tree_coriolis = self._tree.coriolis(self._qpos, self._map @ qd, self._map @ v)
        return self._map.T @ (tree_coriolis + self._tree_mass() @ self._map_rate(qd, v))

    def coriolis_matrix(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """Returns the Christoffel matrix C_a(q, qd), shape (n, n), column j = C_a(q, qd) e_j."""
        identity = np.eye(self.n)
        return np.column_stack([self.coriolis(q, qd, identity[j]) for j in range(self.n)])

    def inverse_dynamics(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """Returns M_a(q) qdd + C_a(q, qd) qd + g_a(q), shape (n,)."""
        return self.mass_matrix(q) @ qdd + self.bias(q, qd)

    # -- linear parameterization (Slotine-Li) ---------------------------------------------------

    def parameters(self) -> np.ndarray:
        """Returns theta of the whole tree: every moving body's, then every joint's armature.

        The layout is ``RobotModel.parameters``'s; the passive joints' armatures are included.
        """
        return self._tree.parameters()

    def parameter_names(self) -> list[str]:
        """Returns the name of each entry of ``parameters()`` (as ``RobotModel``'s)."""
        return self._tree.parameter_names()

    def regressor(
        self, q: np.ndarray, qd: np.ndarray, qd_r: np.ndarray, qdd_r: np.ndarray
    ) -> np.ndarray:
        """Returns Y_a with Y_a theta = M_a qdd_r + C_a(q, qd) qd_r + g_a, shape (n, p).

        Y_a = G' Y(q, G qd, G qd_r, G qdd_r + dG/dt qd_r), Y the tree's regressor: the tree's
        M qdd + C(q, G qd) G qd_r + g at qdd = G qdd_r + dG/dt qd_r, projected by G'.

        Args:
            q: actuated joint positions, shape (n,).
            qd: actuated joint velocities, shape (n,).
            qd_r: reference velocity (e.g. qd_ref + Lambda e), shape (n,).
            qdd_r: reference acceleration, shape (n,).
        """
        self._at(q)
        qdd_tree = self._map @ qdd_r + self._map_rate(qd, qd_r)
        tree = self._tree.regressor(self._qpos, self._map @ qd, self._map @ qd_r, qdd_tree)
        return self._map.T @ tree

    # -- mismatch studies ------------------------------------------------------------------------

    @classmethod
    def perturbed(
        cls,
        model: mujoco.MjModel,
        joints: Sequence[str],
        relative_error: float,
        rng: np.random.Generator,
        closure_guess: np.ndarray | None = None,
    ) -> ClosedChainRobotModel:
        """Returns a model whose inertial parameters are wrong by up to ``relative_error``.

        The wrong parameters are those of ``perturbed_model``; the kinematics, hence the closures,
        are exact.
        """
        return cls(perturbed_model(model, relative_error, rng), joints, closure_guess)


def robot_model_for(
    model: mujoco.MjModel, joints: Sequence[str]
) -> RobotModel | ClosedChainRobotModel:
    """Returns a RobotModel for a model without equalities, else a ClosedChainRobotModel."""
    return _model_class(model)(model, joints)


def perturbed_robot_model_for(
    model: mujoco.MjModel, joints: Sequence[str], relative_error: float, rng: np.random.Generator
) -> RobotModel | ClosedChainRobotModel:
    """Returns the ``perturbed`` model of the class that ``robot_model_for`` picks."""
    return _model_class(model).perturbed(model, joints, relative_error, rng)


def _model_class(model: mujoco.MjModel) -> type[RobotModel] | type[ClosedChainRobotModel]:
    """Returns the model class for a serial model (no equalities) or a closed chain."""
    return ClosedChainRobotModel if model.neq > 0 else RobotModel
