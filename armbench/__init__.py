"""armbench: a MuJoCo testbed for robot-arm control."""

__version__ = "0.1.0"

from armbench.controllers import make_controller  # noqa: E402
from armbench.dynamics import RobotModel  # noqa: E402
from armbench.envs import ArmEnv  # noqa: E402
from armbench.envs.registration import register_envs  # noqa: E402

register_envs()

__all__ = ["ArmEnv", "RobotModel", "make_controller", "__version__"]
