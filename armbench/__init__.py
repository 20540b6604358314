"""armbench: a MuJoCo testbed for robot-arm control."""

__version__ = "0.1.0"
