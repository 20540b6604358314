"""Joint friction as a model knows it: viscous plus Coulomb, the Coulomb sign smoothed.

The plant's joints have MuJoCo's viscous ``damping`` D and dry friction ``frictionloss`` F. MuJoCo
applies F through a soft constraint: at speed it is F sign(qd) exactly, near zero velocity it acts like a
stiff damper that saturates at F. A model that a controller evaluates needs a function of a velocity,
linear in the parameters (for the regressor), so it writes

    f(v) = D v + F tanh(v / w)

with w the smoothing width, a model setting in the joint's velocity unit (rad/s, m/s). Away from zero
velocity (|v| > 3 w: tanh within 0.5 % of 1) this is the plant's friction; inside the zone, where the
plant's own friction is not a function of the velocity alone, the two differ by at most F.
"""

from __future__ import annotations

import numpy as np

# The smoothing width of the Coulomb sign, rad/s (m/s). MuJoCo's soft dry friction (default solref, 20 ms)
# reaches its level F within a zone of up to 0.08 rad/s (the PUMA's waist at rest); beyond it the plant's
# friction is F sign(v) exactly, and the model's is within 0.5 % of it beyond 3 w = 0.009 rad/s. A sign
# fed with a reference velocity crosses the zone 2 w wide in about 8 control periods at the default
# sinusoid's reversals (0.74 rad/s^2): smooth for a 1 kHz loop. Measured on the PUMA sinusoid with computed
# torque (6 s, seed 1, Coulomb sign from the reference velocity): RMS error 2.3e-4 rad at w = 0.003, 2.9e-4 at
# 0.01, 5.0e-4 at 0.03.
DEFAULT_SIGN_WIDTH = 0.003


def smooth_sign(v: np.ndarray, width: float) -> np.ndarray:
    """Returns tanh(v / width), the smooth sign of the Coulomb term, same shape as v."""
    return np.tanh(v / width)


class JointFriction:
    """Viscous and Coulomb friction of n joints, f(v) = D v + F tanh(v / w).

    Args:
        viscous: D, shape (n,), N m s/rad (N s/m for prismatic joints).
        coulomb: F, shape (n,), N m (N).
        width: w, the smoothing width of the sign, rad/s (m/s); > 0.

    Raises:
        ValueError: for a width that is not a positive finite number.
    """

    def __init__(self, viscous: np.ndarray, coulomb: np.ndarray, width: float = DEFAULT_SIGN_WIDTH) -> None:
        """Keeps the coefficients; see the class docstring."""
        if not (np.isfinite(width) and width > 0):
            raise ValueError(f"the friction sign width must be a positive number (rad/s), got {width!r}")
        self.viscous = np.array(viscous, dtype=float)
        self.coulomb = np.array(coulomb, dtype=float)
        self.width = float(width)
        n = len(self.viscous)
        self._diagonals = (np.arange(n), np.arange(n)), (np.arange(n), np.arange(n, 2 * n))

    def torque(self, v: np.ndarray, sign_velocity: np.ndarray | None = None) -> np.ndarray:
        """Returns f = D v + F tanh(s / w), shape (n,), N m (N): the torque friction opposes the motion with.

        Args:
            v: the joint velocity of the viscous term, shape (n,), rad/s (m/s).
            sign_velocity: the velocity s whose sign the Coulomb term takes (None: v itself), shape (n,).
        """
        s = v if sign_velocity is None else sign_velocity
        return self.viscous * v + self.coulomb * smooth_sign(s, self.width)

    def regressor(self, v: np.ndarray) -> np.ndarray:
        """Returns Y_f(v), shape (n, 2n), with Y_f(v) (D, F) = f(v): viscous columns first, then Coulomb."""
        out = np.zeros((len(self.viscous), 2 * len(self.viscous)))
        viscous, coulomb = self._diagonals
        out[viscous], out[coulomb] = v, smooth_sign(v, self.width)
        return out

    def parameters(self) -> np.ndarray:
        """Returns (D, F), shape (2n,)."""
        return np.concatenate([self.viscous, self.coulomb])
