"""Models of the robots (not control laws): rigid-body dynamics, friction, closed chains, regressor, wrong models.

This layer imports no other armbench package: the plant (``armbench.envs``) and the laws
(``armbench.controllers``) both build on it.
"""

from __future__ import annotations

from collections.abc import Sequence

import mujoco
import numpy as np

from armbench.dynamics.closed_chain import ClosedChainRobotModel
from armbench.dynamics.closure import LoopClosureError, close_loops
from armbench.dynamics.friction import DEFAULT_SIGN_WIDTH, JointFriction, smooth_sign
from armbench.dynamics.galhano_puma import GalhanoPuma560, fitted_galhano_puma560
from armbench.dynamics.loop_closures import LoopClosures
from armbench.dynamics.perturbation import parameter_error_bound, perturbed_model
from armbench.dynamics.protocol import DynamicsModel
from armbench.dynamics.regressor import parameter_scale
from armbench.dynamics.serial import RobotModel


def robot_model_for(model: mujoco.MjModel, joints: Sequence[str]) -> RobotModel | ClosedChainRobotModel:
    """Returns the exact model of a compiled robot: a RobotModel without equalities, else a ClosedChainRobotModel."""
    return ClosedChainRobotModel(model, joints) if model.neq > 0 else RobotModel(model, joints)


# Simplified models a scenario can give the controller instead of the exact one (``Scenario.simplified_model``):
# name -> (the robot it describes, a factory (compiled MJCF, joints) -> model).
SIMPLIFIED_MODELS = {
    "galhano_table_2_2": ("puma560", GalhanoPuma560),
    "galhano_table_2_2_fitted": ("puma560", fitted_galhano_puma560),
}


def simplified_model_for(name: str, robot: str, model: mujoco.MjModel, joints: Sequence[str]) -> DynamicsModel:
    """Returns the simplified model ``name`` of ``robot``, built on its compiled MJCF (friction, torque limits).

    Raises:
        ValueError: for an unknown name, or a model that describes another robot; the message lists the choices.
    """
    if name not in SIMPLIFIED_MODELS:
        raise ValueError(f"unknown simplified model {name!r}; valid: {', '.join(SIMPLIFIED_MODELS)}")
    described, factory = SIMPLIFIED_MODELS[name]
    if described != robot:
        raise ValueError(f"the simplified model {name!r} describes {described}, not {robot}")
    return factory(model, joints)


def perturbed_robot_model_for(
    model: mujoco.MjModel, joints: Sequence[str], relative_error: float, rng: np.random.Generator
) -> RobotModel | ClosedChainRobotModel:
    """Returns ``robot_model_for`` of ``perturbed_model(model, relative_error, rng)`` (the kinematics are exact)."""
    return robot_model_for(perturbed_model(model, relative_error, rng), joints)


__all__ = [
    "DEFAULT_SIGN_WIDTH",
    "ClosedChainRobotModel",
    "DynamicsModel",
    "GalhanoPuma560",
    "JointFriction",
    "LoopClosureError",
    "LoopClosures",
    "RobotModel",
    "SIMPLIFIED_MODELS",
    "close_loops",
    "fitted_galhano_puma560",
    "parameter_error_bound",
    "perturbed_model",
    "parameter_scale",
    "perturbed_robot_model_for",
    "robot_model_for",
    "simplified_model_for",
    "smooth_sign",
]
