"""MuJoCo quantities the tests compare with, computed the plain way (independent of armbench's models)."""

import mujoco
import numpy as np


def inverse_dynamics(model: mujoco.MjModel, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
    """Returns M(q) qdd + C(q, qd) qd + g(q), N m, from `mj_rne`.

    `mj_rne` runs the recursion over the bodies only; MuJoCo keeps the armature (the reflected rotor inertia
    G^2 Jm) as a joint property that `mj_fullM` adds to M, so it is added here.
    """
    data = mujoco.MjData(model)
    data.qpos[:], data.qvel[:] = q, qd
    mujoco.mj_forward(model, data)
    data.qacc[:] = qdd
    torque = np.zeros(model.nv)
    mujoco.mj_rne(model, data, 1, torque)
    return torque + model.dof_armature * qdd


def joint_friction(model: mujoco.MjModel, qd: np.ndarray, sign_width: float) -> np.ndarray:
    """Returns D qd + F tanh(qd / w) with MuJoCo's per-dof damping D and frictionloss F, N m.

    The smooth Coulomb sign of armbench's model friction, written out here from the MJCF numbers.
    """
    return model.dof_damping * qd + model.dof_frictionloss * np.tanh(qd / sign_width)
