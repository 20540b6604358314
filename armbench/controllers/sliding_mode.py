"""Sliding-mode control with a boundary layer (Slotine 1984; Slotine & Li 1991 ch. 7 and 9)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from armbench.checks import NON_NEGATIVE, POSITIVE, Range
from armbench.controllers.base import Observation, register_controller
from armbench.controllers.gains import GainContext
from armbench.controllers.sliding_surface import sliding_reference
from armbench.dynamics import DynamicsModel


@register_controller("sliding_mode")
@dataclass
class SlidingMode:
    """tau = Y(q, qd, qd_r, qdd_r) theta_hat - K sat(s / Phi): the model along the sliding reference, then a switch.

    With e = q_ref - q: qd_r = qd_ref + L e, qdd_r = qdd_ref + L de, s = qd - qd_r; Y theta_hat is the model's
    M qdd_r + C(q, qd) qd_r + g + f(qd_r), friction included. The switching gain comes from a stated bound:
    the model is the ``model_error`` scenario's belief of size e = ``model_error``, so every parameter's error
    is within the model's ``parameter_error_bound(e)`` b (masses one factor, first moments two, inertias
    about the body origin three, absolute for products of inertia). With the true parameters theta,

        M ds/dt + C s = Y (theta_hat - theta) - D s - F (s_plant(qd) - tanh(qd_r / w)) - K sat(s / Phi),

    s_plant the plant's normalised dry friction (MuJoCo's, |s_plant| <= 1, not a function of qd alone inside
    its zone). The part F (tanh(qd) - tanh(qd_r)) has the sign of s and dissipates; what is left is at most
    2 F_true <= 2 F / (1 - e) per joint (F the model's Coulomb level seen at the joint). So

        K_i = sum_j |Y_ij| b_j + 2 F_i / (1 - e) + eta_i

    makes |s_i| shrink outside the layer (d/dt 1/2 s' M s <= -eta' |s|). The layer width is
    Phi_i = K_i / layer_gain_i, so inside it the law is a linear damping -layer_gain s that the sampled loop
    tolerates, whatever K is; s then stays within |s_i| <= Phi_i. A payload (unknown to the model) is not
    covered by the bound.

    Attributes:
        sliding_rate: L, shape (n,), 1/s.
        layer_gain: K_i / Phi_i, shape (n,), N m s/rad.
        reaching_margin: eta, shape (n,), N m.
        model_error: the stated size e of the model error the bounds cover (0.3: the ``model_error``
            scenario), in [0, 1).
    """

    name: ClassVar[str]
    description: ClassVar[str] = "sliding mode with boundary layer, switching gain from model-error bounds"
    per_joint: ClassVar[tuple[str, ...]] = ("sliding_rate", "layer_gain", "reaching_margin")
    # Phi = K / layer_gain, and the friction bound divides by 1 - e.
    gain_ranges: ClassVar[dict] = {"sliding_rate": POSITIVE, "layer_gain": POSITIVE, "reaching_margin": NON_NEGATIVE,
                                   "model_error": Range(0.0, 1.0, high_open=True)}  # fmt: skip
    sliding_rate: Any = 5.0
    layer_gain: Any = 10.0
    reaching_margin: Any = 0.1
    model_error: float = 0.3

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

    def reset(self, model: DynamicsModel, period: float) -> None:
        """Keeps the model, its parameters (the centre of the stated uncertainty) and their error bounds."""
        self.model = model
        self.theta_hat = model.parameters()
        self.parameter_bound = model.parameter_error_bound(self.model_error)
        self._s = np.zeros(model.n)
        self._gain = np.zeros(model.n)
        self._layer = np.zeros(model.n)

    def act(self, obs: Observation) -> np.ndarray:
        """Returns the model torque along the sliding reference minus K sat(s / Phi)."""
        q, qd = obs["q"], obs["qd"]
        qd_r, qdd_r, self._s = sliding_reference(obs, self.sliding_rate)
        regressor = self.model.regressor(q, qd, qd_r, qdd_r)
        coulomb, _ = self.model.joint_friction(q)
        friction_shape = 2 * coulomb / (1 - self.model_error)
        self._gain = np.abs(regressor) @ self.parameter_bound + friction_shape + self.reaching_margin
        self._layer = self._gain / self.layer_gain
        return regressor @ self.theta_hat - self._gain * np.clip(self._s / self._layer, -1.0, 1.0)

    def signals(self) -> dict[str, Any]:
        """Returns s (rad/s), the switching gain K (N m) and the boundary-layer width Phi (rad/s)."""
        return {"s": self._s, "switching_gain": self._gain, "boundary_layer": self._layer}
