"""Independent-joint laws of Sasaki (1997) Table 2.1: PD, P + velocity feedback, PID, PD + gravity (at q or q_d).

Sign convention everywhere: e = q_ref - q, de = qd_ref - qd.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from armbench.checks import NON_NEGATIVE, POSITIVE
from armbench.controllers.base import Observation, register_controller
from armbench.controllers.gains import GainContext, pd_gains
from armbench.dynamics import DynamicsModel


@register_controller("pd")
@dataclass
class PD:
    """tau = Kp e + Kd de (Table 2.1 #1); no model of the robot.

    Under gravity a PD regulator settles with a steady-state error of about Kp^-1 g(q).

    Attributes:
        kp: proportional gains, shape (n,), N m/rad (N/m for prismatic joints).
        kd: derivative gains, shape (n,), N m s/rad (N s/m).
    """

    name: ClassVar[str]
    description: ClassVar[str] = "independent-joint PD, no model"
    per_joint: ClassVar[tuple[str, ...]] = ("kp", "kd")
    # kp > 0 holds a position; kd = 0 is allowed: the undamped P law is a classroom case of this family.
    gain_ranges: ClassVar[dict] = {"kp": POSITIVE, "kd": NON_NEGATIVE}
    kp: Any = 100.0
    kd: Any = 10.0

    @classmethod
    def design_gains(cls, context: GainContext) -> dict[str, Any]:
        """Returns a critically damped joint loop at the robot's bandwidth (kp = m w^2, kd = 2 m w)."""
        return pd_gains(context)

    def reset(self, model: DynamicsModel, period: float) -> None:
        """PD keeps no state."""

    def feedback(self, obs: Observation) -> np.ndarray:
        """Returns the PD term Kp e + Kd de (a new array, which a law may add its terms to in place)."""
        torque = self.kp * (obs["q_ref"] - obs["q"])
        torque += self.kd * (obs["qd_ref"] - obs["qd"])  # in place: the same sum, one temporary less
        return torque

    def act(self, obs: Observation) -> np.ndarray:
        """Returns Kp e + Kd de."""
        return self.feedback(obs)

    def signals(self) -> dict[str, Any]:
        """PD has no internal signals beyond the logged state and reference."""
        return {}


@register_controller("p_velocity")
@dataclass
class PVelocityFeedback(PD):
    """tau = Kp e - Kd qd (Table 2.1 #2): the damping acts on the velocity, not on the velocity error."""

    description: ClassVar[str] = "P with velocity feedback, no model"

    def act(self, obs: Observation) -> np.ndarray:
        """Returns Kp e - Kd qd."""
        return self.kp * (obs["q_ref"] - obs["q"]) - self.kd * obs["qd"]


@register_controller("pid")
@dataclass
class PID(PD):
    """tau = Kp e + Kd de + Ki integral(e) (Table 2.1 #3), with conditional-integration anti-windup.

    The integrator holds while the last command exceeded a torque limit and e would push it further, so a
    saturated joint does not wind up. The integral is the Euler sum of e over the control periods.

    Attributes:
        ki: integral gains, shape (n,), N m/(rad s) (N/(m s)).
    """

    description: ClassVar[str] = "PID with anti-windup (conditional integration), no model"
    per_joint: ClassVar[tuple[str, ...]] = ("kp", "kd", "ki")
    gain_ranges: ClassVar[dict] = {"ki": NON_NEGATIVE}
    ki: Any = 0.0

    @classmethod
    def design_gains(cls, context: GainContext) -> dict[str, Any]:
        """Returns the closed-loop poles at -w (double) and -w/5: kd = 2.2 m w, kp = 1.4 m w^2, ki = 0.2 m w^3."""
        m, w = context.inertia, context.bandwidth
        return {"kp": 1.4 * m * w**2, "kd": 2.2 * m * w, "ki": 0.2 * m * w**3}

    def reset(self, model: DynamicsModel, period: float) -> None:
        """Clears the integral; keeps the period and the torque limits."""
        self.period = period
        self.torque_limit = model.torque_limit
        self.integral = np.zeros(model.n)
        self._frozen = np.zeros(model.n, dtype=bool)
        self._last = np.zeros(model.n)

    def act(self, obs: Observation) -> np.ndarray:
        """Returns Kp e + Kd de + Ki integral(e), integrating unless that would deepen saturation."""
        e = obs["q_ref"] - obs["q"]
        self._frozen = (np.abs(self._last) >= self.torque_limit) & (np.sign(e) == np.sign(self._last))
        self.integral = self.integral + np.where(self._frozen, 0.0, e * self.period)
        self._last = self.feedback(obs) + self.ki * self.integral
        return self._last

    def signals(self) -> dict[str, Any]:
        """Returns the integral of e (rad s) and which joints held their integrator (1) this step."""
        return {"integral": self.integral, "integrator_held": self._frozen.astype(float)}


@register_controller("pd_gravity")
@dataclass
class PDGravity(PD):
    """tau = Kp e + Kd de + g(q) (Table 2.1 #5), g from the controller's model.

    With an exact g and a constant reference, the set point is globally asymptotically stable
    (Takegaki & Arimoto 1981); a wrong g leaves a steady-state error of Kp^-1 (g - g_hat).
    """

    description: ClassVar[str] = "PD plus gravity compensation g(q) from the model"

    def reset(self, model: DynamicsModel, period: float) -> None:
        """Keeps the model that supplies g."""
        self.model = model
        self._gravity = np.zeros(model.n)

    def gravity_configuration(self, obs: Observation) -> np.ndarray:
        """Returns where gravity is evaluated: the measured q."""
        return obs["q"]

    def act(self, obs: Observation) -> np.ndarray:
        """Returns Kp e + Kd de + g."""
        self._gravity = self.model.gravity(self.gravity_configuration(obs))
        torque = self.feedback(obs)
        torque += self._gravity
        return torque

    def signals(self) -> dict[str, Any]:
        """Returns the gravity compensation torque, N m."""
        return {"gravity": self._gravity}


@register_controller("pd_precomputed_gravity")
@dataclass
class PDPrecomputedGravity(PDGravity):
    """tau = Kp e + Kd de + g(q_ref) (Table 2.1 #6): gravity along the desired path.

    The gravity term can thus be tabulated before the run, and the law equals PD+gravity at a reached set
    point.
    """

    description: ClassVar[str] = "PD plus gravity g(q_ref) along the reference (precomputable)"

    def gravity_configuration(self, obs: Observation) -> np.ndarray:
        """Returns where gravity is evaluated: the reference q_ref."""
        return obs["q_ref"]
