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


class _LoopClosures:
    """The active connect and weld equalities of a model: residual phi, Jacobian J and dJ/dt.

    Each closure has 3 rows for its points (point 1 minus point 2, world frame, m) and a weld 3
    more for the orientation (rotation vector of frame 1 relative to frame 2, world frame, rad),
    zero when MuJoCo's equality is satisfied. The points and frames are MuJoCo's
    (mj_instantiateEquality): the two sites, or the body anchors stored in eq_data, each held as an
    offset and a rotation in its body's frame. The velocity rows are J_p(body 1, point 1) -
    J_p(body 2, point 2) and J_r(body 1) - J_r(body 2).
    """

    def __init__(self, model: mujoco.MjModel) -> None:
        """Collects the active equalities; raises ValueError for kinds other than connect, weld."""
        self.model = model
        equalities = np.flatnonzero(model.eq_active0)
        connect, weld = int(mujoco.mjtEq.mjEQ_CONNECT), int(mujoco.mjtEq.mjEQ_WELD)
        for i in equalities:
            if model.eq_type[i] not in (connect, weld):
                name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_EQUALITY, i) or f"#{i}"
                raise ValueError(
                    f"equality {name!r} is a {mujoco.mjtEq(model.eq_type[i]).name}; "
                    "ClosedChainRobotModel closes loops with connect and weld equalities only"
                )
        sides = [self._sides(i) for i in equalities]
        self._bodies = np.array([[side[0] for side in pair] for pair in sides], dtype=int)
        self._bodies = self._bodies.reshape(-1, 2)
        self._offsets = np.array([[side[1] for side in pair] for pair in sides]).reshape(-1, 2, 3)
        # A weld with torquescale 0 leaves the orientation free, as in MuJoCo.
        self._welds = [
            (row, sides[row][0][2], sides[row][1][2])
            for row, i in enumerate(equalities)
            if model.eq_type[i] == weld and model.eq_data[i, 10] != 0
        ]
        self.rows = 3 * len(sides) + 3 * len(self._welds)
        self._jac_p = np.zeros((len(sides), 2, 3, model.nv))
        self._jac_r = np.zeros((len(sides), 2, 3, model.nv))
        # (point index, body, Jacobian buffers) per side, for the per-point MuJoCo calls.
        self._calls = [
            (2 * closure + side, int(body), self._jac_p[closure, side], self._jac_r[closure, side])
            for (closure, side), body in np.ndenumerate(self._bodies)
        ]

    def _sides(self, i: int) -> list[tuple[int, np.ndarray, np.ndarray]]:
        """Returns (body, offset, rotation) of both sides of equality i, in the body frames."""
        model = self.model
        if model.eq_objtype[i] == mujoco.mjtObj.mjOBJ_SITE:
            sites = model.eq_obj1id[i], model.eq_obj2id[i]
            return [
                (model.site_bodyid[s], model.site_pos[s].copy(), _matrix(model.site_quat[s]))
                for s in sites
            ]
        anchors = [model.eq_data[i, 0:3].copy(), model.eq_data[i, 3:6].copy()]
        rotations = [np.eye(3), np.eye(3)]
        if model.eq_type[i] == mujoco.mjtEq.mjEQ_WELD:
            anchors.reverse()  # a weld stores body 2's anchor first, then body 1's (relpose)
            rotations[0] = _matrix(model.eq_data[i, 6:10])
        bodies = model.eq_obj1id[i], model.eq_obj2id[i]
        return list(zip(bodies, anchors, rotations, strict=True))

    def _points(self, data: mujoco.MjData) -> np.ndarray:
        """Returns both points of every closure, world frame, shape (2k, 3), side 1 first."""
        bodies = self._bodies.ravel()
        rotations = data.xmat[bodies].reshape(-1, 3, 3)
        return data.xpos[bodies] + (rotations @ self._offsets.reshape(-1, 3, 1))[:, :, 0]

    def residual_and_jacobian(self, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
        """Returns phi, shape (rows,), and J, shape (rows, nv); needs mj_kinematics, mj_comPos."""
        points = self._points(data)
        for point, body, jac_p, jac_r in self._calls:
            mujoco.mj_jac(self.model, data, jac_p, jac_r, points[point], body)
        residual = [(points[0::2] - points[1::2]).ravel()]
        jacobian = [(self._jac_p[:, 0] - self._jac_p[:, 1]).reshape(-1, self.model.nv)]
        for closure, rotation_1, rotation_2 in self._welds:
            frames = data.xmat[self._bodies[closure]].reshape(2, 3, 3)
            residual.append(_rotation_vector(frames[0] @ rotation_1, frames[1] @ rotation_2))
            jacobian.append(self._jac_r[closure, 0] - self._jac_r[closure, 1])
        return np.concatenate(residual), np.concatenate(jacobian)

    def jacobian_rate(self, data: mujoco.MjData) -> np.ndarray:
        """Returns dJ/dt, shape (rows, nv), along data.qvel; needs mj_comVel after mj_comPos."""
        points = self._points(data)
        for point, body, jac_p, jac_r in self._calls:
            mujoco.mj_jacDot(self.model, data, jac_p, jac_r, points[point], body)
        rate = [(self._jac_p[:, 0] - self._jac_p[:, 1]).reshape(-1, self.model.nv)]
        rate += [self._jac_r[closure, 0] - self._jac_r[closure, 1] for closure, _, _ in self._welds]
        return np.concatenate(rate)


def _matrix(quaternion: np.ndarray) -> np.ndarray:
    """Returns the rotation matrix of a unit quaternion (w, x, y, z), shape (3, 3)."""
    rotation = np.zeros(9)
    mujoco.mju_quat2Mat(rotation, quaternion)
    return rotation.reshape(3, 3)


def _rotation_vector(rotation_1: np.ndarray, rotation_2: np.ndarray) -> np.ndarray:
    """Returns the rotation vector of frame 1 relative to frame 2, in the world frame, rad."""
    quaternion, relative = np.zeros(4), np.zeros(3)
    mujoco.mju_mat2Quat(quaternion, (rotation_2.T @ rotation_1).ravel())
    mujoco.mju_quat2Vel(relative, quaternion, 1.0)
    return rotation_2 @ relative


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
        self._closures = _LoopClosures(self.model)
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
