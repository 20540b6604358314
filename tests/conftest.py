"""Test-session settings."""

import os

# Offscreen rendering (ArmEnv rgb_array, replay --video) without a display; set before mujoco is imported.
os.environ.setdefault("MUJOCO_GL", "egl")
