"""The statics of a robot at one posture, from its MJCF: actuator forces against the tool wrench.

At rest, with gravity and friction left out (as Weihmann 2011 does, L1812), a robot whose tool site
pushes the wrench w on its environment is in equilibrium when

    B u + G^T lambda = J^T w,

where u are the actuator forces (ctrl, in actuator units), B (nv, nu) maps them to generalized forces
(MuJoCo's transmission: gear, joint and gain), J (k, nv) is the Jacobian of the k task components of
the tool site (forces along the task frame's force axes, moments about its moment axes, about the
site point), and G (n_c, nv) is the Jacobian of the loop-closure equalities, whose forces lambda
are unknown. Passive joints are rows of the balance with no actuator. Projecting onto the
constraint-consistent motions N (G N = 0) removes lambda, which is the principle of virtual work:

    (N^T B) u = (N^T J^T) w.

This is the Jacobian-transpose map tau = J^T F of a serial arm (N = I) and the closed-chain
statics of the thesis's Davies method alike, for any model that MuJoCo compiles.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

# Singular values of G below this fraction of the largest are treated as zero: the out-of-plane
# rows of a planar connect are exactly zero, the others are O(1).
_RANK_TOLERANCE = 1e-9


@dataclass(frozen=True)
class TaskFrame:
    """The task coordinates of a wrench: force and moment axes fixed in a body's frame.

    Attributes:
        body: the body whose frame holds the axes ("world" for the world frame).
        force_axes: unit vectors of the force components, shape (k_f, 3), in the body's frame.
        moment_axes: unit vectors of the moment components (about the tool site), shape (k_m, 3).
    """

    body: str
    force_axes: tuple[tuple[float, float, float], ...]
    moment_axes: tuple[tuple[float, float, float], ...]

    @classmethod
    def planar(cls, body: str = "world", x_axis: tuple = (1.0, 0.0, 0.0), y_axis: tuple = (0.0, 1.0, 0.0)) -> TaskFrame:
        """Returns the frame of a planar robot: forces along x_axis, y_axis; the moment about x × y."""
        normal = tuple(float(v) for v in np.cross(x_axis, y_axis))
        return cls(body, (tuple(x_axis), tuple(y_axis)), (normal,))

    @classmethod
    def spatial(cls, body: str = "world") -> TaskFrame:
        """Returns the six-component frame (Fx, Fy, Fz, Mx, My, Mz) of a spatial robot."""
        axes = tuple(tuple(row) for row in np.eye(3))
        return cls(body, axes, axes)

    @property
    def n_forces(self) -> int:
        """Returns k_f, the number of force components."""
        return len(self.force_axes)

    @property
    def size(self) -> int:
        """Returns k = k_f + k_m, the number of task wrench components."""
        return len(self.force_axes) + len(self.moment_axes)


@dataclass(frozen=True)
class PostureStatics:
    """The reduced statics (N^T B) u = (N^T J^T) w at one posture (module docstring).

    Attributes:
        actuation: N^T B, shape (m, nu), m the mobility of the tree with its loops closed.
        task: N^T J^T, shape (m, k), columns in the order of the task frame's force then moment axes.
    """

    actuation: np.ndarray
    task: np.ndarray


class StaticsModel:
    """Builds ``PostureStatics`` of one MJCF model at any posture.

    Args:
        model: the compiled robot model (copied; its options are changed on the copy only). Its
            actuators must be motors (force = gain * ctrl, no bias), as armbench's are.
        frame: the task frame of the wrench.
        site: the tool site.

    Raises:
        ValueError: for an unknown site or body, or an actuator that is not a plain motor.
    """

    def __init__(self, model: mujoco.MjModel, frame: TaskFrame, site: str = "end_effector") -> None:
        """Copies the model and checks the names; see the class docstring."""
        self.model = _statics_copy(model)
        self.data = mujoco.MjData(self.model)
        self.frame = frame
        sites = [self.model.site(i).name for i in range(self.model.nsite)]
        bodies = [self.model.body(i).name for i in range(self.model.nbody)]
        if site not in sites:
            raise ValueError(f"site {site!r} not in the model, which has {sites}")
        if frame.body not in bodies:
            raise ValueError(f"body {frame.body!r} not in the model, which has {bodies}")
        if np.any(self.model.actuator_biastype != 0) or np.any(self.model.actuator_gaintype != 0):
            raise ValueError("capability needs plain motor actuators (fixed gain, no bias)")
        self._site = self.model.site(site).id
        self._body = self.model.body(frame.body).id
        self.actuator_names = tuple(self.model.actuator(i).name for i in range(self.model.nu))
        self.actuator_joints = tuple(
            self.model.joint(self.model.actuator_trnid[i, 0]).name for i in range(self.model.nu)
        )
        self.joint_names = tuple(self.model.joint(i).name for i in range(self.model.njnt))
        # Actuator force limits in ctrl units (ctrl is what tool_wrench and the envs take).
        self.limits = np.array(self.model.actuator_ctrlrange, dtype=float)
        self._axes = np.array(frame.force_axes + frame.moment_axes, dtype=float)

    def at(self, qpos: np.ndarray) -> PostureStatics:
        """Returns the reduced statics at a posture.

        Args:
            qpos: the posture, shape (nq,), rad and m; for closed chains one that closes the loops.
        """
        model, data = self.model, self.data
        data.qpos[:] = qpos
        mujoco.mj_fwdPosition(model, data)
        moment = np.zeros((model.nu, model.nv))
        mujoco.mju_sparse2dense(
            moment, data.actuator_moment, data.moment_rownnz, data.moment_rowadr, data.moment_colind
        )
        actuation = moment.T * model.actuator_gainprm[:, 0]
        translation, rotation = np.zeros((3, model.nv)), np.zeros((3, model.nv))
        mujoco.mj_jacSite(model, data, translation, rotation, self._site)
        world_axes = self._axes @ data.xmat[self._body].reshape(3, 3).T
        n_forces = self.frame.n_forces
        task = np.vstack([world_axes[:n_forces] @ translation, world_axes[n_forces:] @ rotation])
        motions = self._consistent_motions()
        return PostureStatics(actuation=motions.T @ actuation, task=motions.T @ task.T)

    def generalized_forces(self, qpos: np.ndarray, actuator_forces: np.ndarray) -> np.ndarray:
        """Returns B u, the generalized forces of the actuators at a posture, shape (nv,), N m or N.

        Args:
            qpos: the posture, shape (nq,).
            actuator_forces: u, shape (nu,), actuator units.
        """
        model, data = self.model, self.data
        data.qpos[:] = qpos
        mujoco.mj_fwdPosition(model, data)
        moment = np.zeros((model.nu, model.nv))
        mujoco.mju_sparse2dense(
            moment, data.actuator_moment, data.moment_rownnz, data.moment_rowadr, data.moment_colind
        )
        return moment.T @ (model.actuator_gainprm[:, 0] * np.asarray(actuator_forces, dtype=float))

    def _consistent_motions(self) -> np.ndarray:
        """Returns N, an orthonormal basis of the motions that keep the loops closed, shape (nv, m)."""
        data, nv = self.data, self.model.nv
        rows = data.efc_type == mujoco.mjtConstraint.mjCNSTR_EQUALITY
        if not np.any(rows):
            return np.eye(nv)
        closure = data.efc_J.reshape(data.nefc, nv)[rows]
        _, values, vectors_t = np.linalg.svd(closure)
        rank = int(np.sum(values > _RANK_TOLERANCE * values[0]))
        return vectors_t[rank:].T


def _statics_copy(model: mujoco.MjModel) -> mujoco.MjModel:
    """Returns a copy of the model whose efc_J is dense and holds only the equality constraints."""
    copy = model.__copy__()
    copy.opt.jacobian = mujoco.mjtJacobian.mjJAC_DENSE
    disabled = mujoco.mjtDisableBit
    # Limits and contacts are not part of the thesis's statics (a posture may sit on a stop).
    copy.opt.disableflags |= disabled.mjDSBL_LIMIT | disabled.mjDSBL_CONTACT
    return copy
