"""Forward and inverse kinematics of each robot, as pure numpy functions."""


class UnreachablePoseError(ValueError):
    """Raised when an inverse-kinematics target cannot be reached by the robot."""
