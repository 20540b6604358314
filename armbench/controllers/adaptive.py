"""The Slotine-Li adaptive law (Slotine & Li 1987; Sasaki 1997 Table 2.2, first row)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from armbench.checks import NON_NEGATIVE, POSITIVE
from armbench.controllers.base import Observation, register_controller
from armbench.controllers.gains import GainContext
from armbench.controllers.sliding_surface import sliding_reference
from armbench.dynamics import DynamicsModel, parameter_scale


@register_controller("adaptive")
@dataclass
class SlotineLi:
    """tau = Y(q, qd, qd_r, qdd_r) theta_hat - K_D s,  d(theta_hat)/dt = -Gamma Y' s.

    With e = q_ref - q: qd_r = qd_ref + L e, qdd_r = qdd_ref + L de, s = qd - qd_r. Y is the regressor of
    the controller's dynamics model (its kinematics are exact; its inertial and friction parameters are only
    the initial estimate theta_hat(0)), friction columns included, evaluated at qd_r: the law adapts the
    viscous and Coulomb coefficients too. V = 1/2 s' M s + 1/2 theta_err' Gamma^-1 theta_err has
    dV/dt = -s' (K_D + D) s - s' F (sgn(qd) - sgn(qd_r)) <= -s' K_D s (the sign is monotone), so s -> 0 and
    e -> 0; the estimates converge only under persistent excitation.

    Gamma = adaptation_rate * diag(scale^2), scale the natural size of each parameter (its initial value,
    with a floor per kind), so every parameter adapts at a comparable relative rate. The update is an Euler
    step per control period. With ``parameter_bound`` > 0 the estimates are projected (clipped) onto
    theta_hat(0) +- parameter_bound |theta_hat(0)|, which keeps masses positive when the bound is < 1.

    Attributes:
        kd: K_D, shape (n,), N m s/rad.
        sliding_rate: L, shape (n,), 1/s.
        adaptation_rate: gamma, 1/(N m rad s^-1 s) on the scaled parameters.
        parameter_bound: relative half-width of the projection box (0: no projection).
    """

    name: ClassVar[str]
    description: ClassVar[str] = "Slotine-Li adaptive control (regressor, gradient update, optional projection)"
    per_joint: ClassVar[tuple[str, ...]] = ("kd", "sliding_rate")
    # K_D > 0 makes dV/dt negative; L > 0 makes e decay on s = 0; gamma = 0 freezes the estimates.
    gain_ranges: ClassVar[dict] = {"kd": POSITIVE, "sliding_rate": POSITIVE, "adaptation_rate": NON_NEGATIVE,
                                   "parameter_bound": NON_NEGATIVE}  # fmt: skip
    kd: Any = 10.0
    sliding_rate: Any = 5.0
    adaptation_rate: float = 3.0
    parameter_bound: float = 0.0

    @classmethod
    def design_gains(cls, context: GainContext) -> dict[str, Any]:
        """Returns K_D = 2 m w and L = w/2 (so K_D L = m w^2, the PD stiffness)."""
        m, w = context.inertia, context.bandwidth
        return {"kd": 2 * m * w, "sliding_rate": np.full(len(m), w / 2)}

    def reset(self, model: DynamicsModel, period: float) -> None:
        """Starts from the model's parameters as the estimate."""
        self.model = model
        self.period = period
        self.theta_initial = model.parameters()
        self.theta_hat = self.theta_initial.copy()
        scale = parameter_scale(model.parameter_names(), self.theta_initial)
        self.gamma = self.adaptation_rate * scale**2
        if self.parameter_bound > 0:
            half_width = self.parameter_bound * np.abs(self.theta_initial)
            self._lower, self._upper = self.theta_initial - half_width, self.theta_initial + half_width
        self._s = np.zeros(model.n)

    def act(self, obs: Observation) -> np.ndarray:
        """Returns Y theta_hat - K_D s, then steps theta_hat along -Gamma Y' s."""
        qd_r, qdd_r, self._s = sliding_reference(obs, self.sliding_rate)
        regressor = self.model.regressor(obs["q"], obs["qd"], qd_r, qdd_r)
        tau = regressor @ self.theta_hat - self.kd * self._s
        self.theta_hat = self.theta_hat - self.period * self.gamma * (regressor.T @ self._s)
        if self.parameter_bound > 0:
            self.theta_hat = np.clip(self.theta_hat, self._lower, self._upper)
        return tau

    def signals(self) -> dict[str, Any]:
        """Returns the sliding variable s (rad/s) and the parameter estimates theta_hat."""
        return {"s": self._s, "theta_hat": self.theta_hat}
