"""Controllers: the protocol, the registry, the laws, and RobotModel."""

from armbench.controllers import pd  # noqa: F401  (registers the laws)
from armbench.controllers.base import (
    Controller,
    controller_names,
    gain_names,
    get_controller_class,
    make_controller,
    register_controller,
)
from armbench.controllers.robot_model import RobotModel

__all__ = [
    "Controller",
    "RobotModel",
    "controller_names",
    "gain_names",
    "get_controller_class",
    "make_controller",
    "register_controller",
]
