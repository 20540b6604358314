"""RobotModel: what a model-based controller may know about the robot (M, C, g), computed by MuJoCo.

The model owns its MjModel and MjData: the plant's model, or a perturbed copy for model-mismatch studies.
It never reads or writes the plant's data. All vectors are in the controlled joints' order and units.
"""

from __future__ import annotations

import copy
from collections.abc import Sequence

import mujoco
import numpy as np


class RobotModel:
    """Rigid-body dynamics M(q) qdd + C(q, qd) qd + g(q) = tau of a serial robot.

    Position-dependent quantities are cached for the last q, so a control law that asks for M, g and C·v
    at the same configuration runs the kinematics once.

    Args:
        model: the compiled model this belief is built from; it is copied, so later edits of the
            caller's model do not leak in.
        joints: the controlled joints, in order; for a serial robot they are all of the model's joints.
    """

    def __init__(self, model: mujoco.MjModel, joints: Sequence[str]) -> None:
        """Binds the joints; see the class docstring."""
        self.model = copy.deepcopy(model)
        self.joints = tuple(joints)
        ids = [mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_JOINT, name) for name in self.joints]
        missing = [name for name, joint_id in zip(self.joints, ids) if joint_id < 0]
        if missing:
            raise ValueError(f"the model has no joint(s) {missing}")
        if len(ids) != self.model.nv or self.model.nq != self.model.nv:
            raise ValueError(
                f"RobotModel handles serial robots whose joints are all controlled ({len(ids)} joints "
                f"given, nq = {self.model.nq}, nv = {self.model.nv})"
            )
        self.n = len(ids)
        self.data = mujoco.MjData(self.model)
        self._qpos_index = self.model.jnt_qposadr[ids].copy()
        self._dof_index = self.model.jnt_dofadr[ids].copy()
        self._cached_q: np.ndarray | None = None
        self._mass_matrix = np.zeros((self.model.nv, self.model.nv))
        self._gravity = np.zeros(self.model.nv)
        self._rne_result = np.zeros(self.model.nv)
        self._qvel = np.zeros(self.model.nv)

    # -- configuration-dependent terms -----------------------------------------------------------

    def _at(self, q: np.ndarray) -> None:
        """Runs the position stage (kinematics, com positions, composite inertia, gravity) at q once."""
        if self._cached_q is not None and np.array_equal(q, self._cached_q):
            return
        data = self.data
        data.qpos[self._qpos_index] = q
        mujoco.mj_kinematics(self.model, data)
        mujoco.mj_comPos(self.model, data)
        mujoco.mj_crb(self.model, data)
        mujoco.mj_fullM(self.model, data, self._mass_matrix)
        self._gravity[:] = self._velocity_product(np.zeros(self.model.nv))
        self._cached_q = np.array(q, dtype=float)

    def _velocity_product(self, qvel: np.ndarray) -> np.ndarray:
        """Returns MuJoCo's bias c(q, qvel) + g(q) (RNE with zero acceleration) at the cached q."""
        data = self.data
        data.qvel[self._dof_index] = qvel
        mujoco.mj_comVel(self.model, data)
        mujoco.mj_rne(self.model, data, 0, self._rne_result)
        return self._rne_result[self._dof_index].copy()

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """Returns the joint-space inertia matrix M(q) (rotor armature included), shape (n, n).

        Args:
            q: joint positions, shape (n,), rad (m for prismatic joints).
        """
        self._at(q)
        return self._mass_matrix[np.ix_(self._dof_index, self._dof_index)]

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """Returns the gravity torque g(q), shape (n,): the torque that holds the robot still at q."""
        self._at(q)
        return self._gravity.copy()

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
        """Returns M(q) qdd + C(q, qd) qd + g(q), shape (n,)."""
        self._at(q)
        return self._mass_matrix[np.ix_(self._dof_index, self._dof_index)] @ qdd + self._velocity_product(qd)

    # -- mismatch studies ------------------------------------------------------------------------

    @classmethod
    def perturbed(
        cls, model: mujoco.MjModel, joints: Sequence[str], relative_error: float, rng: np.random.Generator
    ) -> RobotModel:
        """Returns a model whose inertial parameters are wrong by up to ``relative_error``.

        Every moving body's mass, principal inertias (one common factor, so the inertia stays physical)
        and centre-of-mass offset, and every joint's armature, are multiplied by independent factors
        1 + U(-e, e) drawn from ``rng``.
        """
        if not 0 <= relative_error < 1:
            raise ValueError(f"relative_error must be in [0, 1), got {relative_error}")
        wrong = copy.deepcopy(model)
        e = relative_error
        moving = np.arange(1, wrong.nbody)
        wrong.body_mass[moving] *= 1 + rng.uniform(-e, e, size=moving.size)
        wrong.body_inertia[moving] *= (1 + rng.uniform(-e, e, size=moving.size))[:, None]
        wrong.body_ipos[moving] *= (1 + rng.uniform(-e, e, size=moving.size))[:, None]
        wrong.dof_armature[:] *= 1 + rng.uniform(-e, e, size=wrong.nv)
        mujoco.mj_setConst(wrong, mujoco.MjData(wrong))
        return cls(wrong, joints)
