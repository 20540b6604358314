"""Independent-joint PD and PD plus gravity compensation (Sasaki 1997, Table 2.1; Takegaki & Arimoto 1981)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from armbench.controllers.base import Observation, register_controller
from armbench.controllers.robot_model import RobotModel


@register_controller("pd")
@dataclass
class PD:
    """tau = Kp e + Kd de, with e = q_ref - q and de = qd_ref - qd; no model of the robot.

    Under gravity a PD regulator settles with a steady-state error of about Kp^-1 g(q).

    Attributes:
        kp: proportional gains, shape (n,), N m/rad (N/m for prismatic joints).
        kd: derivative gains, shape (n,), N m s/rad (N s/m).
    """

    name: ClassVar[str]
    description: ClassVar[str] = "independent-joint PD, no model"
    per_joint: ClassVar[tuple[str, ...]] = ("kp", "kd")
    kp: Any = 100.0
    kd: Any = 10.0

    def reset(self, model: RobotModel, period: float) -> None:
        """PD keeps no state."""

    def act(self, obs: Observation) -> np.ndarray:
        """Returns Kp e + Kd de."""
        return self.kp * (obs["q_ref"] - obs["q"]) + self.kd * (obs["qd_ref"] - obs["qd"])

    def signals(self) -> dict[str, Any]:
        """PD has no internal signals beyond the logged state and reference."""
        return {}


@register_controller("pd_gravity")
@dataclass
class PDGravity(PD):
    """tau = Kp e + Kd de + g(q), with g from the controller's model.

    With an exact g and a constant reference, the set point is globally asymptotically stable
    (Takegaki & Arimoto 1981); a wrong g leaves a steady-state error of Kp^-1 (g - g_hat).
    """

    description: ClassVar[str] = "PD plus gravity compensation g(q) from the model"

    def reset(self, model: RobotModel, period: float) -> None:
        """Keeps the model that supplies g(q)."""
        self.model = model
        self._gravity = np.zeros(model.n)

    def act(self, obs: Observation) -> np.ndarray:
        """Returns Kp e + Kd de + g(q)."""
        self._gravity = self.model.gravity(obs["q"])
        return super().act(obs) + self._gravity

    def signals(self) -> dict[str, Any]:
        """Returns the gravity compensation torque g(q), N m."""
        return {"gravity": self._gravity}
