"""Sliding-mode control with a boundary layer (Slotine 1984; Slotine & Li 1991 ch. 7 and 9)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from armbench.controllers.base import Observation, register_controller
from armbench.controllers.gains import GainContext
from armbench.controllers.robot_model import RobotModel
from armbench.controllers.sliding_surface import sliding_reference


def parameter_error_bound(model_error: float) -> float:
    """Returns the relative bound on each regressor parameter implied by armbench's model_error scenario.

    The scenario scales masses, centre-of-mass offsets and inertias by independent factors in
    [1 - e, 1 + e]; a first moment m c is off by a product of two factors, so the worst relative error
    of an estimate is 1 / (1 - e)^2 - 1 (1.04 for e = 0.3).
    """
    return 1.0 / (1.0 - model_error) ** 2 - 1.0


@register_controller("sliding_mode")
@dataclass
class SlidingMode:
    """tau = M_hat qdd_r + C_hat qd_r + g_hat - K sat(s / Phi).

    With e = q_ref - q: qd_r = qd_ref + L e, qdd_r = qdd_ref + L de, s = qd - qd_r. The switching gain
    comes from a stated bound on the model error: if every true parameter lies within
    ``parameter_error`` |theta_hat_j| of the model's, and the joint friction (not part of M, C, g) within
    the same relative error of the model's dry level F_i and viscous coefficient B_i, the torque error is at
    most K_i = sum_j |Y_ij| parameter_error |theta_hat_j| + (1 + parameter_error)(F_i + B_i |qd_i|) + eta_i,
    which makes |s_i| shrink outside the layer (d/dt 1/2 s' M s <= -eta' |s|). The layer width is
    Phi_i = K_i / layer_gain_i, so inside it the law is a linear damping -layer_gain s that the sampled loop
    tolerates; s then stays within |s_i| <= Phi_i.

    Attributes:
        sliding_rate: L, shape (n,), 1/s.
        layer_gain: K_i / Phi_i, shape (n,), N m s/rad.
        reaching_margin: eta, shape (n,), N m.
        parameter_error: the stated relative bound on the model's parameters (1.04 covers the 30 %
            model_error scenario, see ``parameter_error_bound``).
    """

    name: ClassVar[str]
    description: ClassVar[str] = "sliding mode with boundary layer, switching gain from model-error bounds"
    per_joint: ClassVar[tuple[str, ...]] = ("sliding_rate", "layer_gain", "reaching_margin")
    sliding_rate: Any = 5.0
    layer_gain: Any = 10.0
    reaching_margin: Any = 0.1
    parameter_error: float = parameter_error_bound(0.3)

    @classmethod
    def design_gains(cls, context: GainContext) -> dict[str, Any]:
        """Returns L = w/2, layer_gain = m / (4 T) and eta = 1 % of the torque limit.

        The layer is as thin as the sampled loop allows: inside it m ds/dt = -layer_gain s, whose discrete
        pole with a control period T is 1 - layer_gain T / m = 0.75, a margin of 8 on the stability limit.
        """
        m, w = context.inertia, context.bandwidth
        return {
            "sliding_rate": np.full(len(m), w / 2),
            "layer_gain": m / (4 * context.control_period),
            "reaching_margin": 0.01 * context.torque_limit,
        }

    def reset(self, model: RobotModel, period: float) -> None:
        """Keeps the model and its parameters (the centre of the stated uncertainty)."""
        self.model = model
        self.theta_hat = model.parameters()
        dry, viscous = model.joint_friction()
        self._friction_bound = (1 + self.parameter_error) * dry, (1 + self.parameter_error) * viscous
        self._s = np.zeros(model.n)
        self._gain = np.zeros(model.n)
        self._layer = np.zeros(model.n)

    def act(self, obs: Observation) -> np.ndarray:
        """Returns the model torque along the sliding reference minus K sat(s / Phi)."""
        qd = obs["qd"]
        qd_r, qdd_r, self._s = sliding_reference(obs, self.sliding_rate)
        regressor = self.model.regressor(obs["q"], qd, qd_r, qdd_r)
        dry, viscous = self._friction_bound
        self._gain = (
            np.abs(regressor) @ (self.parameter_error * np.abs(self.theta_hat))
            + dry
            + viscous * np.abs(qd)
            + self.reaching_margin
        )
        self._layer = self._gain / self.layer_gain
        return regressor @ self.theta_hat - self._gain * np.clip(self._s / self._layer, -1.0, 1.0)

    def signals(self) -> dict[str, Any]:
        """Returns s (rad/s), the switching gain K (N m) and the boundary-layer width Phi (rad/s)."""
        return {"s": self._s, "switching_gain": self._gain, "boundary_layer": self._layer}
