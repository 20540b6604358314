"""GalhanoPuma560: the simplified PUMA 560 dynamics of Galhano (1992), Table 2.2, as a controller's belief.

Table 2.2 prints the PUMA's inverse dynamics (from Armstrong, Khatib & Burdick 1986) with every term below
1 % of the significant value dropped: 5 sines, 6 cosines, 89 additions and 151 multiplications. It gives
D(q) (D11 ... D66, the wrist couplings D14, D15, D24, D25 pruned), the velocity products as Christoffel-type
coefficients times q̇_i q̇_j, and G2 ... G5 (no G1, no G6). Conventions (``armbench/assets/puma560/README.md``,
"Galhano's Table 2.2"): the table's angles are ours + (0, pi, pi, 0, 0, 0), its torques have our signs.

What the table gives and how this model answers the ``DynamicsModel`` questions:

- M(q) = D(q) as printed (symmetric).
- C(q, q̇) v: the table gives only the velocity products c(q, q̇) = C(q, q̇) q̇, a quadratic form in q̇. Its
  symmetric bilinear form B(q; x, y), built by replacing each q̇_i q̇_j with (x_i y_j + x_j y_i) / 2, is what
  the polarization identity [c(q, x + y) - c(q, x - y)] / 4 gives, and equals C(q, x) y for the Christoffel C
  of any D. Here it is the Christoffel form of the table's own D only up to the pruning, since D and the
  velocity coefficients were pruned separately (e.g. 2C1[1,2] keeps a -0.0213 (1 - 2 S23^2) whose D11 term
  was dropped), so dM/dt - 2C is skew-symmetric only to that level (``tests/dynamics``).
- g(q) = (0, G2, G3, G4, G5, 0).
- friction: Table 2.2 has none. Friction is compensated the same way as with the full model: the viscous
  and Coulomb levels of the full model's MJCF, f = D v + F tanh(s / w) (``armbench.dynamics.friction``).
- the regressor is linear in the table's own constants: theta = the 34 distinct numbers Table 2.2 prints
  (a number printed in several places, such as 0.744 or 8.4, is one constant; numbers printed as different
  values, such as 1.38 in D11 and 2.76 in 2C1[1,2], are different constants), then the viscous and the
  Coulomb coefficients of the six joints. At theta = the printed values the model is Table 2.2 exactly.

Every method also accepts batches: q, q̇, ... of shape (..., 6) give results of shape (..., 6) (and
(..., 6, 6), (..., 6, p)), which the torque statistics use.

The two readings of the table that ``tests/assets/test_puma560_dynamics.py`` documents are used: "2C2[2,5]"
(used, never defined) is the coefficient of the 2C2[2,5] v2v5 + 2C2[3,5] v3v5 line, and tau[5] subtracts
2C4[2,5] (v2v4 + v3v4) once (a literal double minus would make these terms do work).
"""

from __future__ import annotations

import copy
import math
from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from armbench.dynamics.friction import DEFAULT_SIGN_WIDTH, JointFriction
from armbench.dynamics.perturbation import _check_relative_error
from armbench.dynamics.serial import RobotModel

# Table 2.2's angles minus ours (rad).
TABLE_ANGLE_OFFSET = np.array([0.0, np.pi, np.pi, 0.0, 0.0, 0.0])

# The distinct constants Table 2.2 prints, named after where they first appear. Prefix I: inertia-type
# coefficients of D and the velocity products (kg m^2); G: gravity coefficients (N m).
TABLE_2_2_CONSTANTS: dict[str, float] = {
    "I_D11": 2.57, "I_D11_C2C2": 1.38, "I_D11_SS23": 0.3, "I_D11_C2S23": 0.744,
    "I_D12_S2": 0.69, "I_D12_C23": 0.134, "I_D12_C2": 0.0238, "I_D13_S23": 0.00397,
    "I_D22": 6.79, "I_D23": 0.333, "I_D23_S3": 0.372, "I_D23_C3": 0.011, "I_D33": 1.16,
    "I_D34_S4S5": 0.00125, "I_D44": 0.2, "I_D55": 0.18, "I_D66": 0.19,
    "I_C112_S2C2": 2.76, "I_zeta6_SC23": 0.6, "I_zeta6_C2SS23": 0.0213, "I_C113_C2S23": 0.022,
    "I_zeta3_S5": 0.0025, "I_C114_C4S5": 0.00086, "I_C114_C2C23S4S5": 0.00248,
    "I_C123_S23": 0.267, "I_C123_C23": 0.00758, "I_zeta4_S23": 0.00164, "I_zeta4_S4S4S23": 0.0003,
    "I_zeta5_C23S4": 0.000642,
    "G_G2_C2": 37.2, "G_zeta1_S23": 8.4, "G_G2_S2": 1.02, "G_G3_C23": 0.25, "G_G4_S23S4S5": 0.028,
}  # fmt: skip
_NAMES = tuple(TABLE_2_2_CONSTANTS)


@dataclass(frozen=True)
class _Trig:
    """The table's trigonometric auxiliaries at its angles: floats for one configuration, else arrays (...).

    For the regressor of a batch the arrays get a trailing axis, shape (..., 1), that broadcasts over theta.
    """

    s2: np.ndarray
    c2: np.ndarray
    s3: np.ndarray
    c3: np.ndarray
    s4: np.ndarray
    c4: np.ndarray
    s5: np.ndarray
    c5: np.ndarray
    s23: np.ndarray
    c23: np.ndarray
    c223: np.ndarray

    @classmethod
    def at(cls, q: np.ndarray, trailing_axis: bool) -> _Trig:
        """Returns the auxiliaries at our joint angles q, shape (6,) or (..., 6) (see the class docstring)."""
        t = np.asarray(q, dtype=float) + TABLE_ANGLE_OFFSET
        if t.ndim == 1:  # one configuration: Python floats, whose arithmetic is ~10x cheaper than numpy scalars'
            q2, q3, q4, q5 = (float(angle) for angle in t[1:5])
            sin, cos = math.sin, math.cos
            return cls(sin(q2), cos(q2), sin(q3), cos(q3), sin(q4), cos(q4), sin(q5), cos(q5), sin(q2 + q3),
                       cos(q2 + q3), cos(2 * q2 + q3))  # fmt: skip
        if trailing_axis:
            t = t[..., None, :]
        q2, q3, q23 = t[..., 1], t[..., 2], t[..., 1] + t[..., 2]
        return cls(np.sin(q2), np.cos(q2), np.sin(q3), np.cos(q3), np.sin(t[..., 3]), np.cos(t[..., 3]),
                   np.sin(t[..., 4]), np.cos(t[..., 4]), np.sin(q23), np.cos(q23), np.cos(q2 + q23))  # fmt: skip


class _Constants:
    """Table 2.2's constants as attributes: numbers (evaluation) or unit vectors over theta (columns)."""

    def __init__(self, values: np.ndarray) -> None:
        """Binds row k of ``values`` (shape (p,) or (p, p)) to the k-th name."""
        for name, value in zip(_NAMES, values, strict=True):
            setattr(self, name, float(value) if np.ndim(value) == 0 else value)


def _mass(t: _Trig, k: _Constants) -> np.ndarray:
    """Returns D(q), shape (..., 6, 6) (or (..., 6, 6, p) for unit-vector constants)."""
    zeta2 = -k.I_D12_C23 * t.c23
    ones = 1.0 if isinstance(t.s2, float) else np.ones_like(t.s2)
    d11 = k.I_D11 * ones + k.I_D11_C2C2 * t.c2**2 + k.I_D11_SS23 * t.s23**2 + k.I_D11_C2S23 * t.c2 * t.s23
    d12 = k.I_D12_S2 * t.s2 + zeta2 + k.I_D12_C2 * t.c2
    d13 = zeta2 - k.I_D13_S23 * t.s23
    d22 = k.I_D22 * ones + k.I_D11_C2S23 * t.s3
    d23 = k.I_D23 * ones + k.I_D23_S3 * t.s3 - k.I_D23_C3 * t.c3
    d34, d35 = -k.I_D34_S4S5 * t.s4 * t.s5, k.I_D34_S4S5 * t.c4 * t.c5
    zero = 0.0 * d11
    d33, d44, d55, d66 = (k.I_D33 * ones, k.I_D44 * ones, k.I_D55 * ones, k.I_D66 * ones)
    rows = [
        [d11, d12, d13, zero, zero, zero],
        [d12, d22, d23, zero, zero, zero],
        [d13, d23, d33, d34, d35, zero],
        [zero, zero, d34, d44, zero, zero],
        [zero, zero, d35, zero, d55, zero],
        [zero, zero, zero, zero, zero, d66],
    ]
    if isinstance(d11, float):
        return np.array(rows)
    axis = -1 - _extra(k)
    return np.stack([np.stack(row, axis=axis) for row in rows], axis=axis - 1)


def _gravity(t: _Trig, k: _Constants) -> np.ndarray:
    """Returns g(q) = (0, G2, G3, G4, G5, 0), shape (..., 6) (or (..., 6, p))."""
    zeta1 = -k.G_zeta1_S23 * t.s23
    g2 = -k.G_G2_C2 * t.c2 + zeta1 + k.G_G2_S2 * t.s2
    g3 = zeta1 + k.G_G3_C23 * t.c23
    g4 = k.G_G4_S23S4S5 * t.s23 * t.s4 * t.s5
    g5 = -k.G_G4_S23S4S5 * (t.c23 * t.s5 + t.s23 * t.c4 * t.c5)
    return _stack([0.0 * g2, g2, g3, g4, g5, 0.0 * g2], k)


def _extra(k: _Constants) -> int:
    """Returns 1 when the constants are unit vectors over theta (so the trig terms carry a trailing axis)."""
    return 0 if np.ndim(k.I_D11) == 0 else 1


def _stack(entries: list, k: _Constants) -> np.ndarray:
    """Returns the six joint entries as one array, joints on the last axis (before theta's, if any)."""
    if isinstance(entries[0], float):
        return np.array(entries)
    return np.stack(entries, axis=-1 - _extra(k))


def _components(x: np.ndarray) -> list:
    """Returns the six components of x (..., 6): Python floats for one vector, else arrays of shape (...)."""
    return x.tolist() if x.ndim == 1 else [x[..., i] for i in range(6)]


def _velocity_products(t: _Trig, k: _Constants, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Returns B(q; x, y), the symmetric bilinear form of Table 2.2's velocity products, shape (..., 6).

    B(q; qd, qd) = c(q, qd) is the table's Coriolis/centripetal torque; B(q; qd, v) = C(q, qd) v.
    """
    xs, ys = _components(x), _components(y)
    w = lambda i, j: 0.5 * (xs[i - 1] * ys[j - 1] + xs[j - 1] * ys[i - 1])  # noqa: E731
    w23_33, w24_34, w25_35 = w(2, 3) + 0.5 * w(3, 3), w(2, 4) + w(3, 4), w(2, 5) + w(3, 5)
    s2, c2, s3, c3, s4, c4, s5, c5 = t.s2, t.c2, t.s3, t.c3, t.s4, t.c4, t.s5, t.c5
    s23, c23, ss23, sc23 = t.s23, t.c23, t.s23**2, t.s23 * t.c23
    zeta3 = -k.I_zeta3_S5 * s5
    zeta4 = (k.I_zeta4_S23 + k.I_zeta4_S4S4S23 * (1 - 2 * s4 * s4)) * s23 - k.I_zeta3_S5 * c23 * c4 * s5
    zeta5 = -(k.I_zeta3_S5 * c5 + k.I_zeta5_C23S4) * c23 * s4
    zeta6 = k.I_zeta6_SC23 * sc23 - k.I_zeta6_C2SS23 * (1 - 2 * ss23)
    zeta7 = k.I_C113_C2S23 * s3 + k.I_D11_C2S23 * c3
    c1_12 = -k.I_C112_S2C2 * s2 * c2 + k.I_D11_C2S23 * t.c223 + zeta6  # 2C1[1,2]
    c1_13 = k.I_D11_C2S23 * c2 * c23 + k.I_C113_C2S23 * c2 * s23 + zeta6  # 2C1[1,3]
    c1_14 = (-k.I_zeta3_S5 * sc23 * s4 * s5 + k.I_C114_C4S5 * c4 * s5
             - k.I_C114_C2C23S4S5 * c2 * c23 * s4 * s5)  # 2C1[1,4]  # fmt: skip
    c1_15 = (-k.I_zeta3_S5 * (ss23 * s5 - sc23 * c4 * c5) - k.I_C114_C2C23S4S5 * c2 * (s23 * s5 - c23 * c4 * c5)
             + k.I_C114_C4S5 * s4 * c5)  # 2C1[1,5]  # fmt: skip
    c1_22 = k.I_D12_S2 * c2 + k.I_D12_C23 * s23 - k.I_D12_C2 * s2  # C1[2,2]
    c1_23 = k.I_C123_S23 * s23 - k.I_C123_C23 * c23  # 2C1[2,3] (and C1[3,3]) on v2v3 + v3v3 / 2
    c2_14 = zeta4 + k.I_C114_C2C23S4S5 * s2 * c4 * s5  # 2C2[1,4]
    c2_15 = zeta5 + k.I_C114_C2C23S4S5 * s2 * s4 * c5  # 2C2[1,5]
    c2_24 = -k.I_C114_C2C23S4S5 * c3 * s4 * s5  # 2C2[2,4]
    c2_25 = zeta3 + k.I_C114_C2C23S4S5 * (c3 * c4 * c5 - s3 * s5)  # 2C2[2,5]
    c3_45 = -k.I_zeta3_S5 * s4 * c5  # 2C3[4,5]
    c3_44 = -k.I_D34_S4S5 * c4 * s5  # C3[4,4] = C3[5,5]
    c4_15 = -k.I_zeta5_C23S4 * s23 * c4  # 2C4[1,5]
    c4_25 = k.I_zeta5_C23S4 * s4  # 2C4[2,5]
    tau1 = c1_12 * w(1, 2) + c1_13 * w(1, 3) + c1_14 * w(1, 4) + c1_15 * w(1, 5) + c1_23 * w23_33 + c1_22 * w(2, 2)
    tau2 = (c2_14 * w(1, 4) + c2_15 * w(1, 5) + zeta7 * w23_33 + c2_24 * w24_34 + c2_25 * w25_35
            - 0.5 * c1_12 * w(1, 1))  # fmt: skip
    tau3 = (zeta4 * w(1, 4) + zeta5 * w(1, 5) + zeta3 * w25_35 + c3_45 * w(4, 5) - 0.5 * c1_13 * w(1, 1)
            - 0.5 * zeta7 * w(2, 2) + c3_44 * (w(4, 4) + w(5, 5)))  # fmt: skip
    tau4 = (-c2_14 * w(1, 2) - zeta4 * w(1, 3) + c4_15 * w(1, 5) + c4_25 * w25_35
            - 0.5 * (c1_14 * w(1, 1) + c2_24 * w(2, 2)))  # fmt: skip
    tau5 = (-c2_15 * w(1, 2) - zeta5 * w(1, 3) - c4_15 * w(1, 4) - zeta3 * w23_33 - c4_25 * w24_34
            - 0.5 * (c1_15 * w(1, 1) + c2_25 * w(2, 2)))  # fmt: skip
    return _stack([tau1, tau2, tau3, tau4, tau5, 0.0 * tau1], k)


class GalhanoPuma560:
    """Dynamics D(q) qdd + C(q, qd) qd + g(q) + f(qd) = tau of the PUMA 560 from Galhano (1992), Table 2.2.

    See the module docstring for what the table gives and how C, friction and the regressor are built.

    Args:
        model: the full PUMA 560 MJCF (compiled); only its joint friction (``damping``, ``frictionloss``)
            and torque limits are read, and it is kept as ``model`` (the recorder attaches it).
        joints: the six controlled joints, in DH order.
        friction_sign_width: the smoothing width w of the Coulomb sign, rad/s.
        constants: Table 2.2's constants (default: as printed), shape (34,), in ``TABLE_2_2_CONSTANTS``'s order.

    Raises:
        ValueError: if the model lacks the joints or they are not six.
    """

    #: The robot (``armbench.envs.robots``) this model describes.
    robot = "puma560"

    def __init__(
        self,
        model: mujoco.MjModel,
        joints: Sequence[str],
        friction_sign_width: float = DEFAULT_SIGN_WIDTH,
        constants: np.ndarray | None = None,
    ) -> None:
        """Reads the friction and torque limits of the joints; see the class docstring."""
        self.model = copy.deepcopy(model)
        self.joints = tuple(joints)
        if len(self.joints) != 6:
            raise ValueError(f"Table 2.2 describes the PUMA's 6 joints, got {len(self.joints)}: {self.joints}")
        ids = [mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_JOINT, name) for name in self.joints]
        missing = [name for name, joint_id in zip(self.joints, ids, strict=True) if joint_id < 0]
        if missing:
            raise ValueError(f"the model has no joint(s) {missing}")
        self.n = 6
        dofs = self.model.jnt_dofadr[ids]
        self.joint_friction_model = JointFriction(
            self.model.dof_damping[dofs], self.model.dof_frictionloss[dofs], friction_sign_width
        )
        self._torque_limit = np.full(6, np.inf)
        for actuator in range(self.model.nu):
            if self.model.actuator_trntype[actuator] == mujoco.mjtTrn.mjTRN_JOINT:
                matches = np.flatnonzero(np.array(ids) == self.model.actuator_trnid[actuator, 0])
                if matches.size and self.model.actuator_ctrllimited[actuator]:
                    self._torque_limit[matches] = np.abs(self.model.actuator_ctrlrange[actuator]).max()
        printed = np.array(list(TABLE_2_2_CONSTANTS.values()))
        self.constants = printed.copy() if constants is None else np.array(constants, dtype=float)
        if self.constants.shape != printed.shape:
            raise ValueError(f"constants must have shape {printed.shape}, got {self.constants.shape}")
        self._values = _Constants(self.constants)
        self._units = _Constants(np.eye(len(printed)))

    @property
    def torque_limit(self) -> np.ndarray:
        """Returns |tau_max| of the MJCF's actuators on the joints, shape (6,), N m (inf where none)."""
        return self._torque_limit.copy()

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """Returns D(q) of Table 2.2, shape (..., 6, 6), kg m^2.

        Args:
            q: joint positions (ours), shape (..., 6), rad.
        """
        return _mass(_Trig.at(q, False), self._values)

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """Returns g(q) = (0, G2, G3, G4, G5, 0), shape (..., 6), N m."""
        return _gravity(_Trig.at(q, False), self._values)

    def coriolis(self, q: np.ndarray, qd: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Returns C(q, qd) v, the bilinear form of the table's velocity products (module docstring), (..., 6)."""
        return _velocity_products(_Trig.at(q, False), self._values, np.asarray(qd, float), np.asarray(v, float))

    def coriolis_matrix(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """Returns C(q, qd), shape (6, 6), column j = C(q, qd) e_j."""
        return np.column_stack([self.coriolis(q, qd, unit) for unit in np.eye(6)])

    def bias(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """Returns C(q, qd) qd + g(q), shape (..., 6), N m (friction excluded)."""
        return self.coriolis(q, qd, qd) + self.gravity(q)

    def joint_friction(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Returns the full model's Coulomb levels F (N m) and viscous coefficients D (N m s/rad), each (6,)."""
        return self.joint_friction_model.coulomb.copy(), self.joint_friction_model.viscous.copy()

    def friction(self, q: np.ndarray, v: np.ndarray, sign_velocity: np.ndarray | None = None) -> np.ndarray:
        """Returns f = D v + F tanh(s / w) with the full model's D and F, shape (..., 6), N m."""
        return self.joint_friction_model.torque(v, sign_velocity)

    def inverse_dynamics(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """Returns D(q) qdd + C(q, qd) qd + g(q) + f(qd), shape (..., 6), N m."""
        trig = _Trig.at(q, False)
        inertial = np.einsum("...ij,...j->...i", _mass(trig, self._values), qdd)
        velocity = _velocity_products(trig, self._values, np.asarray(qd, float), np.asarray(qd, float))
        return inertial + velocity + _gravity(trig, self._values) + self.friction(q, qd)

    # -- linear parameterization -------------------------------------------------------------------

    def parameters(self) -> np.ndarray:
        """Returns theta: Table 2.2's 34 constants, then the viscous D and the Coulomb F of the 6 joints."""
        return np.concatenate([self.constants, self.joint_friction_model.parameters()])

    def parameter_names(self) -> list[str]:
        """Returns ``table_2_2.<constant>`` (see ``TABLE_2_2_CONSTANTS``), then ``<joint>.viscous``, ``.coulomb``."""
        return [f"table_2_2.{name}" for name in _NAMES] + [
            f"{joint}.{kind}" for kind in ("viscous", "coulomb") for joint in self.joints
        ]

    def parameter_error_bound(self, relative_error: float) -> np.ndarray:
        """Returns b = e / (1 - e) |theta|, shape (p,): the bound for constants each wrong by a factor 1 + u, |u| <= e.

        That is the rule of ``RobotModel.parameter_error_bound`` for a one-factor parameter. It bounds the
        error of the constants only: the terms the 1 % pruning dropped are not in theta and have no bound here.

        Raises:
            ValueError: if ``relative_error`` is not in [0, 1).
        """
        e = _check_relative_error(relative_error)
        return e / (1 - e) * np.abs(self.parameters())

    def regressor(self, q: np.ndarray, qd: np.ndarray, qd_r: np.ndarray, qdd_r: np.ndarray) -> np.ndarray:
        """Returns Y with Y theta = D(q) qdd_r + C(q, qd) qd_r + g(q) + f(qd_r), shape (..., 6, 46).

        The table's columns are its terms evaluated with each constant set to 1 and the others to 0 (every
        term is linear in one constant); the friction columns are ``JointFriction.regressor(qd_r)``.
        """
        trig = _Trig.at(q, True)  # each term then has a trailing theta axis: shape (..., p)
        qd, qd_r, qdd_r = (np.asarray(a, dtype=float) for a in (qd, qd_r, qdd_r))
        inertial = np.einsum("...ijp,...j->...ip", _mass(trig, self._units), qdd_r)
        lift = (lambda a: a[..., None, :]) if qd.ndim > 1 else (lambda a: a)  # noqa: E731  batches get theta's axis
        velocity = _velocity_products(trig, self._units, lift(qd), lift(qd_r))
        table = inertial + velocity + _gravity(trig, self._units)
        return np.concatenate([table, self._friction_regressor(qd_r)], axis=-1)

    def _friction_regressor(self, v: np.ndarray) -> np.ndarray:
        """Returns the friction columns at velocity v, shape (..., 6, 12)."""
        if v.ndim == 1:
            return self.joint_friction_model.regressor(v)
        eye = np.eye(6)
        sign = np.tanh(v / self.joint_friction_model.width)
        return np.concatenate([v[..., None, :] * eye, sign[..., None, :] * eye], axis=-1)


# Draws the ``fitted`` constants are identified on: q uniform over the joint ranges, qd and qdd uniform
# within these bounds (rad/s, rad/s^2), seeded so the belief is the same in every run.
FIT_SAMPLES = 2000
FIT_SPEED = 1.0
FIT_ACCELERATION = 2.0
FIT_SEED = 0


def fitted_galhano_puma560(
    model: mujoco.MjModel, joints: Sequence[str], friction_sign_width: float = DEFAULT_SIGN_WIDTH
) -> GalhanoPuma560:
    """Returns Table 2.2's pruned terms with constants fitted to ``model``'s own rigid-body dynamics.

    The pruning then is the model's only error: the 34 constants are the least-squares fit of the table's
    regressor to M(q) qdd + C(q, qd) qd + g(q) of the exact model (``RobotModel``, friction excluded: both
    models take it from the MJCF), over ``FIT_SAMPLES`` seeded draws, each joint's rows divided by that
    joint's RMS torque so the wrist counts as much as the shoulder.
    """
    exact, table = RobotModel(model, joints, friction_sign_width), GalhanoPuma560(model, joints, friction_sign_width)
    rng = np.random.default_rng(FIT_SEED)
    ids = [model.joint(name).id for name in joints]
    low, high = model.jnt_range[ids].T
    q = rng.uniform(low, high, (FIT_SAMPLES, 6))
    qd = rng.uniform(-FIT_SPEED, FIT_SPEED, (FIT_SAMPLES, 6))
    qdd = rng.uniform(-FIT_ACCELERATION, FIT_ACCELERATION, (FIT_SAMPLES, 6))
    torque = np.array([exact.inverse_dynamics(*state) - exact.friction(state[0], state[1])
                       for state in zip(q, qd, qdd, strict=True)])  # fmt: skip
    columns = table.regressor(q, qd, qd, qdd)[..., : len(TABLE_2_2_CONSTANTS)]
    weight = 1.0 / np.sqrt(np.mean(torque**2, axis=0))
    constants = np.linalg.lstsq((columns * weight[:, None]).reshape(-1, columns.shape[-1]),
                                (torque * weight).ravel(), rcond=None)[0]  # fmt: skip
    return GalhanoPuma560(model, joints, friction_sign_width, constants)
