"""Computed torque and computed torque+ (Sasaki 1997, Table 2.1 #10 and #11).

Sign convention: e = q_ref - q, de = qd_ref - qd. Gains act on accelerations: kp in 1/s^2, kd in 1/s.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from armbench.checks import POSITIVE
from armbench.controllers.base import Observation, register_controller
from armbench.controllers.gains import GainContext, acceleration_gains
from armbench.dynamics import DynamicsModel


@register_controller("computed_torque")
@dataclass
class ComputedTorque:
    """tau = M(q) u + C(q, qd) qd + g(q) + D qd + F tanh(qd_r / w), u = qdd_ref + Kd de + Kp e.

    Everything that is a smooth function of the measured state is cancelled at that state (M, C, g and the
    viscous friction D qd); the Coulomb friction F takes its sign from qd_r = qd_ref + (Kp / Kd) e, the
    velocity the error dynamics ask for. The measured velocity crosses zero at every reversal, where the
    plant's dry friction sticks and the measured sign turns each small oscillation into a torque step of 2F
    (on the PUMA sinusoid, 6 s, seed 1: 1.5e-3 rad RMS against 2.3e-4); the reference velocity alone is zero
    at a set point, so nothing would break the dry friction there (the PUMA's step stops 0.038 rad short;
    with qd_r, 2.6e-9 rad). With the exact model the error then obeys
    e'' + Kd e' + Kp e = M(q)^-1 F (s_plant - tanh(qd_r / w)), s_plant the plant's normalised dry friction,
    which is zero wherever the joint slides in qd_r's direction (|qd|, |qd_r| outside both friction zones):
    there the linear error dynamics hold exactly.

    Attributes:
        kp: 1/s^2, shape (n,).
        kd: 1/s, shape (n,).
    """

    name: ClassVar[str]
    description: ClassVar[str] = "computed torque (inverse dynamics with PD on the acceleration)"
    per_joint: ClassVar[tuple[str, ...]] = ("kp", "kd")
    # e'' + Kd e' + Kp e = 0 is stable for Kp, Kd > 0, and qd_r divides by Kd.
    gain_ranges: ClassVar[dict] = {"kp": POSITIVE, "kd": POSITIVE}
    kp: Any = 100.0
    kd: Any = 20.0

    @classmethod
    def design_gains(cls, context: GainContext) -> dict[str, Any]:
        """Returns the error dynamics (s + w)^2: kp = w^2, kd = 2 w."""
        return acceleration_gains(context)

    def reset(self, model: DynamicsModel, period: float) -> None:
        """Keeps the model."""
        self.model = model
        self._acceleration = np.zeros(model.n)

    def commanded_acceleration(self, obs: Observation) -> np.ndarray:
        """Returns qdd_ref + Kd de + Kp e."""
        return obs["qdd_ref"] + self.kd * (obs["qd_ref"] - obs["qd"]) + self.kp * (obs["q_ref"] - obs["q"])

    def act(self, obs: Observation) -> np.ndarray:
        """Returns M(q) u + C(q, qd) qd + g(q) + D qd + F tanh(qd_r / w) for the commanded acceleration u."""
        q, qd, model = obs["q"], obs["qd"], self.model
        self._acceleration = self.commanded_acceleration(obs)
        friction = model.friction(q, qd, sign_velocity=self.friction_sign_velocity(obs))
        return model.mass_matrix(q) @ self._acceleration + model.bias(q, qd) + friction

    def friction_sign_velocity(self, obs: Observation) -> np.ndarray:
        """Returns qd_r = qd_ref + (Kp / Kd) e, whose sign the Coulomb compensation takes."""
        return obs["qd_ref"] + (self.kp / self.kd) * (obs["q_ref"] - obs["q"])

    def signals(self) -> dict[str, Any]:
        """Returns the commanded acceleration u, rad/s^2."""
        return {"commanded_acceleration": self._acceleration}


@register_controller("computed_torque_plus")
@dataclass
class ComputedTorquePlus(ComputedTorque):
    """Computed torque minus C(q, qd) v, with v a first-order filter of the errors (Table 2.1 #11).

    v = -p/(p + lam) de - 1/(p + lam) (Kp e + Kd de), p = d/dt. With x1 = de/(p + lam) and
    x2 = (Kp e + Kd de)/(p + lam) this is v = -(de - lam x1) - x2; both filters are discretised exactly for
    an input held over the control period.

    Attributes:
        filter_rate: lam, 1/s.
    """

    description: ClassVar[str] = "computed torque+ (computed torque minus C v, v a filtered error)"
    gain_ranges: ClassVar[dict] = {"filter_rate": POSITIVE}  # the exact discretisation divides by lam
    filter_rate: float = 20.0

    @classmethod
    def design_gains(cls, context: GainContext) -> dict[str, Any]:
        """Returns the computed-torque gains and a filter as fast as the loop (lam = w)."""
        return {**acceleration_gains(context), "filter_rate": context.bandwidth}

    def reset(self, model: DynamicsModel, period: float) -> None:
        """Clears the filter states."""
        super().reset(model, period)
        self._decay = np.exp(-self.filter_rate * period)
        self._input_weight = (1 - self._decay) / self.filter_rate
        self._x1 = np.zeros(model.n)
        self._x2 = np.zeros(model.n)
        self._v = np.zeros(model.n)

    def act(self, obs: Observation) -> np.ndarray:
        """Returns the computed-torque command minus C(q, qd) v."""
        e, de = obs["q_ref"] - obs["q"], obs["qd_ref"] - obs["qd"]
        self._v = -(de - self.filter_rate * self._x1) - self._x2
        tau = super().act(obs) - self.model.coriolis(obs["q"], obs["qd"], self._v)
        self._x1 = self._decay * self._x1 + self._input_weight * de
        self._x2 = self._decay * self._x2 + self._input_weight * (self.kp * e + self.kd * de)
        return tau

    def signals(self) -> dict[str, Any]:
        """Returns the commanded acceleration and the filtered error v."""
        return {**super().signals(), "v": self._v}
