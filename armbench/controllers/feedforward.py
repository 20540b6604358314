"""Model-based laws of Sasaki (1997) Table 2.1 that add the reference's dynamics to a PD.

Sign convention: e = q_ref - q, de = qd_ref - qd. The model terms come from the controller's dynamics model
(exact or perturbed); C is the Christoffel form, f the joint friction (viscous plus smooth Coulomb).

Each law evaluates the friction at the velocity its model terms are built on, never at the measured one: the
measured velocity crosses zero noisily at every reversal, where f's Coulomb step would turn sensor noise into
torque chatter. The reference velocities are smooth, and for PD+ and PD with compensation the choice keeps
the Lyapunov argument: with a monotone f, (qd_r - qd)' (f(qd_r) - f(qd)) >= 0 adds to the dissipation.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from armbench.checks import POSITIVE
from armbench.controllers.base import Observation, register_controller
from armbench.controllers.pd import PD
from armbench.controllers.sliding_surface import sliding_reference
from armbench.dynamics import DynamicsModel


@dataclass
class _ModelBasedPD(PD):
    """A PD that keeps the controller's model and logs the model torque it adds."""

    def reset(self, model: DynamicsModel, period: float) -> None:
        """Keeps the model."""
        self.model = model
        self._model_torque = np.zeros(model.n)

    def model_torque(self, obs: Observation) -> np.ndarray:
        """Returns the model-based term of the law."""
        raise NotImplementedError

    def act(self, obs: Observation) -> np.ndarray:
        """Returns the PD term plus the model term."""
        self._model_torque = self.model_torque(obs)
        torque = self.feedback(obs)
        torque += self._model_torque
        return torque

    def signals(self) -> dict[str, Any]:
        """Returns the model-based torque term, N m."""
        return {"model_torque": self._model_torque}


@register_controller("feedforward")
@dataclass
class PrecomputedFeedforward:
    """tau = M(q_ref) qdd_ref + C(q_ref, qd_ref) qd_ref + g(q_ref) + f(qd_ref) (Table 2.1 #4): open loop.

    The torque depends on the reference only, so it can be computed before the run; any model error,
    disturbance or initial error goes uncorrected. It has no gains.
    """

    name: ClassVar[str]
    description: ClassVar[str] = "open-loop inverse dynamics along the reference (precomputable)"

    def reset(self, model: DynamicsModel, period: float) -> None:
        """Keeps the model."""
        self.model = model
        self._model_torque = np.zeros(model.n)

    def act(self, obs: Observation) -> np.ndarray:
        """Returns the reference's inverse dynamics, whatever the measured state."""
        self._model_torque = self.model.inverse_dynamics(obs["q_ref"], obs["qd_ref"], obs["qdd_ref"])
        return self._model_torque

    def signals(self) -> dict[str, Any]:
        """Returns the model-based torque, N m."""
        return {"model_torque": self._model_torque}


@register_controller("pd_feedforward")
@dataclass
class PDPrecomputedFeedforward(_ModelBasedPD):
    """tau = Kp e + Kd de + M(q_ref) qdd_ref + C(q_ref, qd_ref) qd_ref + g(q_ref) + f(qd_ref) (Table 2.1 #7)."""

    description: ClassVar[str] = "PD plus inverse dynamics along the reference (precomputable)"

    def model_torque(self, obs: Observation) -> np.ndarray:
        """Returns the inverse dynamics of the reference."""
        return self.model.inverse_dynamics(obs["q_ref"], obs["qd_ref"], obs["qdd_ref"])


@register_controller("pd_plus")
@dataclass
class PDPlus(_ModelBasedPD):
    """tau = M(q) qdd_ref + C(q, qd) qd_ref + g(q) + f(qd_ref) + Kp e + Kd de (Paden & Panja 1988; #8).

    With the exact model, V = 1/2 de' M(q) de + 1/2 e' Kp e has dV/dt = -de' Kd de - de' (f(qd_ref) - f(qd))
    <= -de' Kd de (skew-symmetry of dM/dt - 2C, f monotone), so tracking is globally asymptotically stable.
    """

    description: ClassVar[str] = "PD+ (Paden-Panja): PD plus M qdd_ref + C(q, qd) qd_ref + g at the measured state"

    def model_torque(self, obs: Observation) -> np.ndarray:
        """Returns M(q) qdd_ref + C(q, qd) qd_ref + g(q) + f(qd_ref)."""
        q, qd = obs["q"], obs["qd"]
        return (
            self.model.mass_matrix(q) @ obs["qdd_ref"]
            + self.model.coriolis(q, qd, obs["qd_ref"])
            + self.model.gravity(q)
            + self.model.friction(q, obs["qd_ref"])
        )


@register_controller("pd_compensation")
@dataclass
class PDCompensation(_ModelBasedPD):
    """tau = Kp e + Kd de + M(q) qdd_r + C(q, qd) qd_r + g(q) + f(qd_r), qd_r = qd_ref + L e, L = Kd^-1 Kp (#9).

    The model terms act on the reference velocity qd_r of a sliding surface (qdd_r = qdd_ref + L de), the
    non-adaptive core of the Slotine-Li law.
    """

    description: ClassVar[str] = "PD with compensation: model terms on the sliding reference qd_ref + Kd^-1 Kp e"
    gain_ranges: ClassVar[dict] = {"kd": POSITIVE}  # L = Kd^-1 Kp

    def model_torque(self, obs: Observation) -> np.ndarray:
        """Returns M(q) qdd_r + C(q, qd) qd_r + g(q) + f(qd_r)."""
        q, qd = obs["q"], obs["qd"]
        qd_r, qdd_r, _ = sliding_reference(obs, self.kp / self.kd)
        model = self.model
        return model.mass_matrix(q) @ qdd_r + model.coriolis(q, qd, qd_r) + model.gravity(q) + model.friction(q, qd_r)
