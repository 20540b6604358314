"""Controllers: the protocol, the registry and the laws; they see the robot through ``armbench.dynamics``."""

# Importing the law modules registers them; this order (Sasaki's Table 2.1, then adaptive and sliding mode)
# is the order of `armbench list` and of the reports.
from armbench.controllers import pd  # noqa: F401, I001
from armbench.controllers import feedforward  # noqa: F401
from armbench.controllers import computed_torque  # noqa: F401
from armbench.controllers import adaptive  # noqa: F401
from armbench.controllers import sliding_mode  # noqa: F401
from armbench.controllers.base import (
    Controller,
    controller_names,
    designed_gains,
    gain_names,
    get_controller_class,
    make_controller,
    register_controller,
)

__all__ = [
    "Controller",
    "controller_names",
    "designed_gains",
    "gain_names",
    "get_controller_class",
    "make_controller",
    "register_controller",
]
