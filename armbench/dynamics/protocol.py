"""DynamicsModel: what every model of a robot answers, serial or closed chain; controllers are typed against it."""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np


@runtime_checkable
class DynamicsModel(Protocol):
    """The dynamics M(q) qdd + C(q, qd) qd + g(q) + f(qd) = tau in the controlled joints' coordinates.

    Vectors have shape (n,), in the controlled joints' order and units (rad, m; N m, N). C is the
    Christoffel form, so dM/dt - 2C is skew-symmetric; f is the joint friction, viscous plus Coulomb with a
    smooth sign (``armbench.dynamics.friction``). The regressor is linear in ``parameters()``:
    Y(q, qd, qd_r, qdd_r) theta = M(q) qdd_r + C(q, qd) qd_r + g(q) + f(qd_r).

    Attributes:
        joints: the controlled joints, in order.
        n: their number.
    """

    joints: tuple[str, ...]
    n: int

    @property
    def torque_limit(self) -> np.ndarray:
        """Returns |tau_max| per controlled joint, shape (n,), inf where there is none."""

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """Returns M(q), shape (n, n)."""

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """Returns g(q), the torque that holds the robot still at q, shape (n,)."""

    def bias(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """Returns C(q, qd) qd + g(q), shape (n,) (friction excluded)."""

    def coriolis(self, q: np.ndarray, qd: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Returns C(q, qd) v, shape (n,)."""

    def friction(self, q: np.ndarray, v: np.ndarray, sign_velocity: np.ndarray | None = None) -> np.ndarray:
        """Returns the joint friction f = D v + F tanh(s / w) at q, s = sign_velocity (default v), shape (n,)."""

    def joint_friction(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Returns the Coulomb levels (N m) and viscous coefficients (N m s/rad) seen at the joints at q, each (n,)."""

    def inverse_dynamics(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """Returns M(q) qdd + C(q, qd) qd + g(q) + f(qd), shape (n,)."""

    def parameters(self) -> np.ndarray:
        """Returns the parameter vector theta, shape (p,)."""

    def parameter_names(self) -> list[str]:
        """Returns one name per entry of theta."""

    def parameter_error_bound(self, relative_error: float) -> np.ndarray:
        """Returns b, shape (p,), with |theta_true - theta| <= b under the ``model_error`` scenario of that size."""

    def regressor(self, q: np.ndarray, qd: np.ndarray, qd_r: np.ndarray, qdd_r: np.ndarray) -> np.ndarray:
        """Returns Y(q, qd, qd_r, qdd_r), shape (n, p)."""
