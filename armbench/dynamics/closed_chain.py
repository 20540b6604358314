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
mj_jacDot along qd = G qd_a. M, C, g, the friction and the regressor of the tree are a RobotModel's of the
tree; the friction of every tree joint (passive ones too) is projected the same way, f_a = G' f(G qd).
"""

from __future__ import annotations

from collections.abc import Sequence

import mujoco
import numpy as np

from armbench.dynamics.closure import ClosureSolver, LoopClosureError, actuated_dofs
from armbench.dynamics.friction import DEFAULT_SIGN_WIDTH
from armbench.dynamics.serial import RobotModel

__all__ = ["ClosedChainRobotModel", "LoopClosureError"]


class ClosedChainRobotModel:
    """Dynamics M_a(q) qdd + C_a(q, qd) qd + g_a(q) + f_a(qd) = tau of a closed chain, in q_a.

    Same interface and semantics as ``RobotModel``, with q, qd and every other vector those of the
    actuated joints. Each new q is first completed to the tree's full configuration by a closure
    solve (``ClosureSolver``: continuation in the working mode it started in). The first solve starts
    from ``closure_guess``, else the model's ``home`` keyframe, else qpos0. Everything that depends on
    q alone (the closure solve, G, the tree's M) is computed once per q.

    Args:
        model: the compiled model, a tree closed by connect and/or weld equalities, with hinge and
            slide joints only, all named; it is copied.
        joints: the actuated (controlled) joints, in order; the other joints are passive.
        closure_guess: a full qpos, shape (nq,), near the assembly to follow (it picks the mode).
        friction_sign_width: the smoothing width of the tree joints' Coulomb sign, rad/s (m/s).

    Raises:
        ValueError: for unknown joints, ball or free joints, equalities other than connect, weld.
        LoopClosureError: if the loops cannot be closed at the guess, or are singular there.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        joints: Sequence[str],
        closure_guess: np.ndarray | None = None,
        friction_sign_width: float = DEFAULT_SIGN_WIDTH,
    ) -> None:
        """Splits the joints and closes the loops at the guess; see the class docstring."""
        if model.nq != model.nv:
            raise ValueError(
                f"ClosedChainRobotModel needs hinge and slide joints only (nq = {model.nq}, nv = {model.nv})"
            )
        names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in range(model.njnt)]
        if None in names:
            raise ValueError(f"every joint of a closed chain needs a name; #{names.index(None)} has none")
        self.joints = tuple(joints)
        # The tree's dynamics in all of its coordinates, in dof order (hinge/slide: qpos order too).
        self._tree = RobotModel(model, [names[j] for j in np.argsort(model.jnt_dofadr)], friction_sign_width)
        self.model = self._tree.model
        self.n = len(self.joints)
        # The solver works in the tree's MjData: the kinematics of its last Newton iteration are the tree's at
        # the solution (one set of kinematics per q).
        self._solver = ClosureSolver(self.model, actuated_dofs(self.model, self.joints), closure_guess,
                                     data=self._tree.data)  # fmt: skip
        self._actuated = self._solver.actuated
        self._cached_q: list[float] | None = None
        self._at(self._solver.solved_q.copy())

    @property
    def torque_limit(self) -> np.ndarray:
        """Returns |tau_max| of the actuators on the actuated joints, shape (n,), inf where none."""
        return self._tree.torque_limit[self._actuated]

    def joint_friction(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Returns the friction levels seen at the actuated joints at q, Coulomb and viscous.

        Coulomb |G|' F (N m), a bound on the Coulomb torque the tree's joints exert at the actuated ones, and
        the diagonal of G' D G (N m s/rad), F and D the tree's, each shape (n,).
        """
        self._at(q)
        coulomb, viscous = self._tree.joint_friction(self._qpos)
        return np.abs(self._map).T @ coulomb, np.einsum("ij,i,ij->j", self._map, viscous, self._map)

    # -- closing the loops -----------------------------------------------------------------------

    def _at(self, q: np.ndarray) -> None:
        """Closes the loops at q, then keeps the full qpos, G and J_p^+ there (once per q)."""
        q = np.asarray(q, dtype=float)
        if q.shape != (self.n,):
            raise ValueError(f"q must have shape ({self.n},) for joints {self.joints}, got {q.shape}")
        key = q.tolist()  # compared as lists: np.array_equal's test (element-wise ==) at less cost
        if key == self._cached_q:
            return
        self._cached_q = None  # the solver's data is about to leave the cached configuration
        self._tree.assume_position_stage(None)
        try:
            self._qpos, self._map, self._pinv = self._solver.solve(q)
        except LoopClosureError as error:
            raise LoopClosureError(f"joints {list(self.joints)}: {error}") from None
        self._tree.assume_position_stage(self._qpos)  # the solve left the shared data there
        self._reduced_mass = None
        self._rate_qd = None
        self._cached_q = key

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
        key = np.asarray(qd, dtype=float).tolist()
        if key != self._rate_qd:
            data = self._solver.data  # at the cached configuration since the last solve
            data.qvel[:] = self._map @ qd
            mujoco.mj_comVel(self.model, data)
            self._tree.velocities_changed()  # the tree model's gravity must not take this stage as at rest
            self._jacobian_rate = self._solver.closures.jacobian_rate(data)
            self._rate_qd = key
        rate = np.zeros(self.model.nv)
        rate[self._solver.passive] = -self._pinv @ (self._jacobian_rate @ (self._map @ v))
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

    def friction(self, q: np.ndarray, v: np.ndarray, sign_velocity: np.ndarray | None = None) -> np.ndarray:
        """Returns f_a = G' f(G v, G s), shape (n,): the tree joints' friction seen at the actuated joints.

        Args:
            q: actuated joint positions, shape (n,) (G depends on them).
            v: actuated joint velocity the law evaluates friction at, shape (n,), rad/s (m/s).
            sign_velocity: the actuated velocity s the Coulomb sign is taken of, if not v, shape (n,).
        """
        self._at(q)
        tree_sign = None if sign_velocity is None else self._map @ sign_velocity
        return self._map.T @ self._tree.friction(self._qpos, self._map @ v, tree_sign)

    def inverse_dynamics(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """Returns M_a(q) qdd + C_a(q, qd) qd + g_a(q) + f_a(qd), shape (n,)."""
        return self.mass_matrix(q) @ qdd + self.bias(q, qd) + self.friction(q, qd)

    # -- linear parameterization (Slotine-Li) ---------------------------------------------------

    def parameters(self) -> np.ndarray:
        """Returns theta of the whole tree: every moving body's, then every joint's armature and friction.

        The layout is ``RobotModel.parameters``'s; the passive joints' armatures and friction are included.
        """
        return self._tree.parameters()

    def parameter_error_bound(self, relative_error: float) -> np.ndarray:
        """Returns the tree's ``RobotModel.parameter_error_bound``, shape (p,)."""
        return self._tree.parameter_error_bound(relative_error)

    def parameter_names(self) -> list[str]:
        """Returns the name of each entry of ``parameters()`` (as ``RobotModel``'s)."""
        return self._tree.parameter_names()

    def regressor(
        self, q: np.ndarray, qd: np.ndarray, qd_r: np.ndarray, qdd_r: np.ndarray
    ) -> np.ndarray:
        """Returns Y_a with Y_a theta = M_a qdd_r + C_a(q, qd) qd_r + g_a + f_a(qd_r), shape (n, p).

        Y_a = G' Y(q, G qd, G qd_r, G qdd_r + dG/dt qd_r), Y the tree's regressor: the tree's
        M qdd + C(q, G qd) G qd_r + g + f(G qd_r) at qdd = G qdd_r + dG/dt qd_r, projected by G'.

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
