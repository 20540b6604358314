"""The rigid-body dynamics regressor: generalized forces linear in the standard inertial parameters.

Each moving body b contributes 10 parameters, expressed in its body frame about the body frame origin O:
    theta_b = (m, m c_x, m c_y, m c_z, I_xx, I_xy, I_xz, I_yy, I_yz, I_zz)
with c the centre of mass and I_O = I_com + m (|c|^2 1 - c c^T). Each degree of freedom adds its rotor
armature, and its viscous and Coulomb friction coefficients (``armbench.dynamics.friction``). With the
body's angular velocity w, angular acceleration al and the acceleration of O, a (all in the body frame,
gravity entering as a = a_O - g), Newton-Euler gives the wrench at O:
    f = m a + al x (m c) + w x (w x (m c))
    n = I_O al + w x (I_O w) + (m c) x a
which is A(w, al, a) theta_b, and its generalized force is J_p^T R f + J_r^T R n (J_p, J_r the world-frame
Jacobians of O, R the body-to-world rotation).
"""

from __future__ import annotations

import mujoco
import numpy as np

BODY_PARAMETERS = ("m", "mcx", "mcy", "mcz", "Ixx", "Ixy", "Ixz", "Iyy", "Iyz", "Izz")
# Per joint, after the bodies and the armatures: the viscous coefficients, then the Coulomb levels.
FRICTION_PARAMETERS = ("viscous", "coulomb")

# Floors of a parameter's natural size per kind (kg, kg m, kg m^2, kg m^2, N m s/rad, N m): a parameter whose
# value is zero (a product of inertia, a frictionless joint) still has a sensible scale for adaptation rates
# and relative errors.
_SCALE_FLOORS = {"m": 1e-2, "mc": 1e-3, "I": 1e-4, "armature": 1e-3, "viscous": 1e-2, "coulomb": 1e-2}


def parameter_kind(name: str) -> str:
    """Returns the kind of a parameter named ``<body>.<parameter>`` or ``<joint>.<armature|viscous|coulomb>``."""
    parameter = name.rsplit(".", 1)[1]
    for prefix in ("armature", "viscous", "coulomb", "mc", "I"):
        if parameter.startswith(prefix):
            return prefix
    return "m"


def parameter_scale(names: list[str], theta: np.ndarray) -> np.ndarray:
    """Returns max(|theta_j|, floor of its kind), the natural size of each parameter, shape (p,)."""
    return np.maximum(np.abs(theta), [_SCALE_FLOORS[parameter_kind(name)] for name in names])


# Flat indices of [v]x and of L(w) in their row-major layouts, with the component of v (or w) and the sign
# that goes there: building them with one fancy assignment is much faster than np.stack on small arrays.
_SKEW_SLOTS = np.array([1, 2, 3, 5, 6, 7])
_SKEW_SOURCE = np.array([2, 1, 2, 0, 1, 0])
_SKEW_SIGN = np.array([-1.0, 1.0, 1.0, -1.0, -1.0, 1.0])
_INERTIA_SLOTS = np.array([0, 1, 2, 7, 9, 10, 14, 16, 17])  # rows of L(w): (x y z 0 0 0), (0 x 0 y z 0), (0 0 x 0 y z)
_INERTIA_SOURCE = np.array([0, 1, 2, 0, 1, 2, 0, 1, 2])


def _skew(v: np.ndarray) -> np.ndarray:
    """Returns the cross-product matrices [v]x of vectors v, shape (N, 3) -> (N, 3, 3)."""
    out = np.zeros((v.shape[0], 9))
    out[:, _SKEW_SLOTS] = v[:, _SKEW_SOURCE] * _SKEW_SIGN
    return out.reshape(-1, 3, 3)


def _inertia_operator(w: np.ndarray) -> np.ndarray:
    """Returns L(w) with I w = L(w) (Ixx, Ixy, Ixz, Iyy, Iyz, Izz), shape (N, 3) -> (N, 3, 6)."""
    out = np.zeros((w.shape[0], 18))
    out[:, _INERTIA_SLOTS] = w[:, _INERTIA_SOURCE]
    return out.reshape(-1, 3, 6)


def body_wrench_operator(w: np.ndarray, al: np.ndarray, a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Returns (A_f, A_n), shapes (N, 3, 10): force and moment at O as linear maps of theta_b.

    Args:
        w: angular velocity of the body, in the body frame, shape (N, 3), rad/s.
        al: angular acceleration of the body, in the body frame, shape (N, 3), rad/s^2.
        a: acceleration of O minus gravity (a_O - g), in the body frame, shape (N, 3), m/s^2.
    """
    skew_w = _skew(w)
    a_f = np.zeros((w.shape[0], 3, 10))
    a_f[:, :, 0] = a
    a_f[:, :, 1:4] = _skew(al) + skew_w @ skew_w
    a_n = np.zeros((w.shape[0], 3, 10))
    a_n[:, :, 1:4] = -_skew(a)
    a_n[:, :, 4:] = _inertia_operator(al) + skew_w @ _inertia_operator(w)
    return a_f, a_n


def body_parameters(model: mujoco.MjModel, bodies: np.ndarray) -> np.ndarray:
    """Returns theta_b of each body, shape (nb, 10), from MuJoCo's mass, centre of mass and principal inertia."""
    theta = np.zeros((len(bodies), 10))
    rotation = np.zeros(9)
    for row, body in enumerate(bodies):
        mass = model.body_mass[body]
        com = model.body_ipos[body]
        mujoco.mju_quat2Mat(rotation, model.body_iquat[body])
        frame = rotation.reshape(3, 3)
        inertia_com = frame @ np.diag(model.body_inertia[body]) @ frame.T
        inertia = inertia_com + mass * (com @ com * np.eye(3) - np.outer(com, com))
        theta[row, 0] = mass
        theta[row, 1:4] = mass * com
        theta[row, 4:] = inertia[[0, 0, 0, 1, 1, 2], [0, 1, 2, 1, 2, 2]]
    return theta
