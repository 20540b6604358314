"""RobotModel: the dynamics of a serial robot as a controller may know them (M, C, g, friction), by MuJoCo.

The model owns its MjModel and MjData: the plant's model, or a perturbed copy for model-mismatch studies.
It never reads or writes the plant's data. All vectors are in the controlled joints' order and units.
"""

from __future__ import annotations

import copy
from collections.abc import Sequence

import mujoco
import numpy as np

from armbench.dynamics.friction import DEFAULT_SIGN_WIDTH, JointFriction
from armbench.dynamics.perturbation import parameter_error_bound
from armbench.dynamics.regressor import BODY_PARAMETERS, FRICTION_PARAMETERS, body_parameters, body_wrench_operator


class RobotModel:
    """Dynamics M(q) qdd + C(q, qd) qd + g(q) + f(qd) = tau of a serial robot.

    f is the joint friction of the model's MJCF (viscous ``damping``, Coulomb ``frictionloss`` with a
    smooth sign, see ``armbench.dynamics.friction``). Position-dependent quantities are cached for the
    last q, so a control law that asks for M, g and C·v at the same configuration runs the kinematics once;
    each is computed when first asked for at that q (a law that needs g alone never builds M).

    Args:
        model: the compiled model this belief is built from; it is copied, so later edits of the
            caller's model do not leak in.
        joints: the controlled joints, in order; for a serial robot they are all of the model's joints.
        friction_sign_width: the smoothing width w of the Coulomb sign tanh(v / w), rad/s (m/s).
    """

    def __init__(
        self, model: mujoco.MjModel, joints: Sequence[str], friction_sign_width: float = DEFAULT_SIGN_WIDTH
    ) -> None:
        """Binds the joints; see the class docstring."""
        self.model = copy.deepcopy(model)
        self.joints = tuple(joints)
        ids = [mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_JOINT, name) for name in self.joints]
        missing = [name for name, joint_id in zip(self.joints, ids, strict=True) if joint_id < 0]
        if missing:
            raise ValueError(f"the model has no joint(s) {missing}")
        if len(ids) != self.model.nv or self.model.nq != self.model.nv:
            raise ValueError(
                f"RobotModel handles serial robots whose joints are all controlled ({len(ids)} joints "
                f"given, nq = {self.model.nq}, nv = {self.model.nv})"
            )
        self.n = len(ids)
        self.data = mujoco.MjData(self.model)
        # Platform integers: numpy's fancy indexing with MuJoCo's int32 addresses costs 8 times more.
        self._qpos_index = self.model.jnt_qposadr[ids].astype(np.intp)
        self._dof_index = self.model.jnt_dofadr[ids].astype(np.intp)
        self._joint_block = np.ix_(self._dof_index, self._dof_index)
        self.joint_friction_model = JointFriction(
            self.model.dof_damping[self._dof_index], self.model.dof_frictionloss[self._dof_index], friction_sign_width
        )
        self._cached_q: list[float] | None = None  # a list: comparing lists costs less than np.array_equal
        # Views of the MjData arrays written at every query (each attribute access builds a new numpy view).
        self._qpos, self._qvel = self.data.qpos, self.data.qvel
        # The joints in MuJoCo's own order (the usual case): slices and copies then cost less than scatters and gathers.
        self._in_model_order = np.array_equal(self._qpos_index, np.arange(self.model.nq)) and np.array_equal(
            self._dof_index, np.arange(self.model.nv)
        )
        self._mass_matrix = np.zeros((self.model.nv, self.model.nv))
        self._mass_valid = self._gravity_valid = self._jacobians_valid = False
        self._gravity = np.zeros(self.model.nv)  # MuJoCo's full gravity vector at the cached q
        self._rne_result = np.zeros(self.model.nv)
        # True while data.qvel is zero and the velocity stage (cvel, cdof_dot) was computed from it: at zero
        # velocity that stage is zero whatever q is, so gravity at a new q needs no mj_comVel. Whoever else
        # writes this data's velocities (the closed chain's solver shares it) calls ``velocities_changed``.
        self._at_rest = False
        # Bodies that move with the joints (weldid 0 = rigidly attached to the world).
        self._bodies = np.flatnonzero(self.model.body_weldid != 0)
        nb, nv = len(self._bodies), self.model.nv
        self._jac_p, self._jac_r = np.zeros((nb, 3, nv)), np.zeros((nb, 3, nv))
        self._jac_dot_p, self._jac_dot_r = np.zeros((nb, 3, nv)), np.zeros((nb, 3, nv))
        self._rotation = np.zeros((nb, 3, 3))

    @property
    def torque_limit(self) -> np.ndarray:
        """Returns |tau_max| of the actuators driving the joints, shape (n,) (inf where none), N m (N)."""
        limit = np.full(self.n, np.inf)
        for actuator in range(self.model.nu):
            joint = self.model.actuator_trnid[actuator, 0]
            drives_joint = self.model.actuator_trntype[actuator] == mujoco.mjtTrn.mjTRN_JOINT
            if drives_joint and self.model.actuator_ctrllimited[actuator]:
                matches = np.flatnonzero(self._dof_index == self.model.jnt_dofadr[joint])
                limit[matches] = np.abs(self.model.actuator_ctrlrange[actuator]).max()
        return limit

    def joint_friction(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Returns the friction levels at the joints: Coulomb F (N m) and viscous D (N m s/rad), each (n,).

        Args:
            q: joint positions, shape (n,) (a serial robot's levels do not depend on them).
        """
        return self.joint_friction_model.coulomb.copy(), self.joint_friction_model.viscous.copy()

    def friction(self, q: np.ndarray, v: np.ndarray, sign_velocity: np.ndarray | None = None) -> np.ndarray:
        """Returns f = D v + F tanh(s / w), shape (n,), N m (N): the joint friction at velocity v.

        Args:
            q: joint positions, shape (n,) (a serial robot's friction does not depend on them).
            v: the joint velocity the law evaluates friction at (measured, reference or sliding
                reference: each law states its choice), shape (n,), rad/s (m/s).
            sign_velocity: the velocity s the Coulomb sign is taken of, if not v, shape (n,).
        """
        return self.joint_friction_model.torque(v, sign_velocity)

    # -- configuration-dependent terms -----------------------------------------------------------

    def _at(self, q: np.ndarray) -> None:
        """Runs the position stage (kinematics, com positions) at q, unless it is the cached q.

        The same test as np.array_equal (element-wise ==), on lists: -0.0 equals 0.0, NaN never matches.
        """
        key = q.tolist() if isinstance(q, np.ndarray) else np.asarray(q, dtype=float).tolist()
        if key == self._cached_q:
            return
        data = self.data
        if self._in_model_order:
            self._qpos[:] = q
        else:
            self._qpos[self._qpos_index] = q
        mujoco.mj_kinematics(self.model, data)
        mujoco.mj_comPos(self.model, data)
        self._cached_q = key
        self._mass_valid = self._gravity_valid = self._jacobians_valid = False

    def velocities_changed(self) -> None:
        """Says that ``self.data.qvel`` and its velocity stage were changed by someone else (a shared MjData)."""
        self._at_rest = False

    def assume_position_stage(self, qpos: np.ndarray | None) -> None:
        """Takes ``self.data`` as holding the position stage at qpos already (kinematics, com positions).

        For a caller that shares this model's MjData and has just run those stages at exactly qpos (the
        closure solver of ``ClosedChainRobotModel``), so they are not run twice.

        Args:
            qpos: the configuration ``self.data.qpos`` holds, shape (nq,); None: the caller is about to
                change the data, whose stages are then computed again at the next query.
        """
        self._cached_q = None if qpos is None else qpos[self._qpos_index].tolist()
        self._mass_valid = self._gravity_valid = self._jacobians_valid = False
        self._at_rest = False  # the caller may have changed the velocities too

    def _mass(self) -> np.ndarray:
        """Returns the full M at the cached q (composite rigid bodies once per q), shape (nv, nv)."""
        if not self._mass_valid:
            mujoco.mj_crb(self.model, self.data)
            mujoco.mj_fullM(self.model, self.data, self._mass_matrix)
            self._mass_valid = True
        return self._mass_matrix

    def _gravity_torque(self) -> np.ndarray:
        """Returns the gravity torque of the controlled joints at the cached q (once per q), shape (n,) (new)."""
        if not self._gravity_valid:
            if not self._at_rest:
                self._qvel[:] = 0.0
                mujoco.mj_comVel(self.model, self.data)
                self._at_rest = True
            mujoco.mj_rne(self.model, self.data, 0, self._gravity)
            self._gravity_valid = True
        return self._gravity[self._dof_index]  # fancy indexing copies

    def _velocity_product(self, qvel: np.ndarray) -> np.ndarray:
        """Returns MuJoCo's bias c(q, qvel) + g(q) (RNE with zero acceleration) at the cached q."""
        data = self.data
        if self._in_model_order:
            self._qvel[:] = qvel
        else:
            self._qvel[self._dof_index] = qvel
        mujoco.mj_comVel(self.model, data)
        self._at_rest = False
        mujoco.mj_rne(self.model, data, 0, self._rne_result)
        return self._rne_result[self._dof_index]  # fancy indexing copies

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """Returns the joint-space inertia matrix M(q) (rotor armature included), shape (n, n).

        Args:
            q: joint positions, shape (n,), rad (m for prismatic joints).
        """
        self._at(q)
        return self._joint_matrix()

    def _joint_matrix(self) -> np.ndarray:
        """Returns the controlled joints' block of M at the cached q, shape (n, n) (new)."""
        if self._in_model_order:  # the block is all of M: a copy gives it at a fraction of np.ix_'s cost
            return self._mass().copy()
        return self._mass()[self._joint_block]

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """Returns the gravity torque g(q), shape (n,): the torque that holds the robot still at q."""
        self._at(q)
        return self._gravity_torque()

    def bias(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """Returns C(q, qd) qd + g(q), shape (n,): the torque for zero acceleration at (q, qd)."""
        self._at(q)
        return self._velocity_product(qd)

    def coriolis(self, q: np.ndarray, qd: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Returns C(q, qd) v with C in Christoffel form (so dM/dt - 2C is skew-symmetric), shape (n,).

        The velocity-product torque c(q, x) = C(q, x) x is a quadratic form in x whose symmetric bilinear
        form is C(q, qd) v for the Christoffel C, so the polarization identity gives it from two RNE calls:
        C(q, qd) v = [c(q, qd + v) - c(q, qd - v)] / 4 (gravity cancels in the difference).

        Args:
            q: joint positions, shape (n,).
            qd: joint velocities, shape (n,).
            v: the vector C multiplies, shape (n,) (e.g. the reference velocity of a passivity-based law).
        """
        self._at(q)
        return 0.25 * (self._velocity_product(qd + v) - self._velocity_product(qd - v))

    def coriolis_matrix(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """Returns the Christoffel matrix C(q, qd), shape (n, n), column j = C(q, qd) e_j."""
        identity = np.eye(self.n)
        return np.column_stack([self.coriolis(q, qd, identity[j]) for j in range(self.n)])

    def inverse_dynamics(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """Returns M(q) qdd + C(q, qd) qd + g(q) + f(qd), shape (n,): the torque for acceleration qdd at (q, qd)."""
        self._at(q)
        return self._joint_matrix() @ qdd + self._velocity_product(qd) + self.friction(q, qd)

    # -- linear parameterization (Slotine-Li) ---------------------------------------------------

    def parameters(self) -> np.ndarray:
        """Returns theta: per moving body (m, m c, I_O) in its frame, then per joint armature, D, F.

        The body parameters are those of ``armbench.dynamics.regressor``; then come every joint's armature, its
        viscous coefficient D and its Coulomb level F (``armbench.dynamics.friction``).
        """
        inertial = body_parameters(self.model, self._bodies).ravel()
        return np.concatenate(
            [inertial, self.model.dof_armature[self._dof_index], self.joint_friction_model.parameters()]
        )

    def parameter_names(self) -> list[str]:
        """Returns a name per entry of ``parameters()``.

        The names are ``<body>.<parameter>``, then ``<joint>.armature``, ``<joint>.viscous`` and ``<joint>.coulomb``.
        """
        names = [
            f"{mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_BODY, body)}.{parameter}"
            for body in self._bodies
            for parameter in BODY_PARAMETERS
        ]
        names += [f"{joint}.armature" for joint in self.joints]
        return names + [f"{joint}.{kind}" for kind in FRICTION_PARAMETERS for joint in self.joints]

    def parameter_error_bound(self, relative_error: float) -> np.ndarray:
        """Returns b, shape (p,), with |theta_true - theta| <= b entry by entry (absolute, parameter units).

        The bound holds when this model is the ``model_error`` perturbation of the true robot with size
        ``relative_error`` (``armbench.dynamics.perturbation.parameter_error_bound``).
        """
        return parameter_error_bound(self.model, self._bodies, self._dof_index, relative_error)

    def regressor(self, q: np.ndarray, qd: np.ndarray, qd_r: np.ndarray, qdd_r: np.ndarray) -> np.ndarray:
        """Returns Y with Y(q, qd, qd_r, qdd_r) theta = M(q) qdd_r + C(q, qd) qd_r + g(q) + f(qd_r), shape (n, p).

        C is the Christoffel form, obtained like ``coriolis`` by polarization of the velocity-product
        regressor: Y = Y_rne(q, 0, qdd_r) + [Y_rne(q, qd + qd_r, 0) - Y_rne(q, qd - qd_r, 0)] / 4. All three
        are linear in the per-body wrench operators, so those are combined before the single projection.
        The friction columns are evaluated at qd_r, so Y(q, qd, qd, qdd) theta is ``inverse_dynamics``.

        Args:
            q: joint positions, shape (n,), rad (m for prismatic joints).
            qd: joint velocities, shape (n,), rad/s (m/s).
            qd_r: reference velocity (e.g. qd_ref + Lambda e), shape (n,), rad/s (m/s).
            qdd_r: reference acceleration (e.g. qdd_ref + Lambda de), shape (n,), rad/s^2 (m/s^2).
        """
        self._at(q)
        self._ensure_jacobians()
        qdd = np.zeros(self.model.nv)
        qdd[self._dof_index] = qdd_r
        plus, minus = np.zeros(self.model.nv), np.zeros(self.model.nv)
        plus[self._dof_index], minus[self._dof_index] = qd + qd_r, qd - qd_r
        jac_p, jac_r = self._jac_p, self._jac_r
        zero = np.zeros((len(self._bodies), 3))
        bias_plus_p, bias_plus_r = self._velocity_bias(plus)
        bias_minus_p, bias_minus_r = self._velocity_bias(minus)
        omega = np.concatenate([zero, jac_r @ plus, jac_r @ minus])
        alpha = np.concatenate([jac_r @ qdd, bias_plus_r, bias_minus_r])
        accel = np.concatenate([jac_p @ qdd - self.model.opt.gravity, bias_plus_p, bias_minus_p])
        rotation = np.concatenate([self._rotation] * 3)
        to_body = lambda vectors: np.einsum("bji,bj->bi", rotation, vectors)  # noqa: E731  R^T v
        a_f, a_n = body_wrench_operator(to_body(omega), to_body(alpha), to_body(accel))
        weights = np.array([1.0, 0.25, -0.25])[:, None, None, None]
        a_f = (weights * a_f.reshape(3, -1, 3, 10)).sum(axis=0)
        a_n = (weights * a_n.reshape(3, -1, 3, 10)).sum(axis=0)
        per_body = self._jac_p_body.transpose(0, 2, 1) @ a_f + self._jac_r_body.transpose(0, 2, 1) @ a_n
        inertial = per_body.transpose(1, 0, 2).reshape(self.model.nv, -1)
        armature = np.diag(qdd)[:, self._dof_index]
        rigid_body = np.concatenate([inertial, armature], axis=1)[self._dof_index]
        return np.concatenate([rigid_body, self.joint_friction_model.regressor(qd_r)], axis=1)

    def _ensure_jacobians(self) -> None:
        """Fills the body-origin Jacobians (world and body frame) and rotations at the cached q."""
        if self._jacobians_valid:
            return
        for row, body in enumerate(self._bodies):
            mujoco.mj_jacBody(self.model, self.data, self._jac_p[row], self._jac_r[row], body)
        self._rotation[:] = self.data.xmat[self._bodies].reshape(-1, 3, 3)
        # J expressed in the body frame (R^T J): the wrenches are computed there.
        self._jac_p_body = self._rotation.transpose(0, 2, 1) @ self._jac_p
        self._jac_r_body = self._rotation.transpose(0, 2, 1) @ self._jac_r
        self._jacobians_valid = True

    def _velocity_bias(self, qvel: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Returns (dJ_p/dt qvel, dJ_r/dt qvel) of each body origin at the cached q, shapes (nb, 3)."""
        self._qvel[:] = qvel
        mujoco.mj_comVel(self.model, self.data)
        self._at_rest = False
        for row, body in enumerate(self._bodies):
            mujoco.mj_jacDot(
                self.model, self.data, self._jac_dot_p[row], self._jac_dot_r[row], self.data.xpos[body], body
            )
        return self._jac_dot_p @ qvel, self._jac_dot_r @ qvel
