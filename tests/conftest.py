"""Test-session settings."""

import os
import sys
from pathlib import Path

# Offscreen rendering (ArmEnv rgb_array, replay --video) without a display; set before mujoco is imported.
os.environ.setdefault("MUJOCO_GL", "egl")

# pytest puts each test file's own folder on sys.path (tests/envs, tests/envs/kinematics, ...: they have no
# __init__.py), not tests/ itself; adding it lets test files in any subfolder import `thesis_tables`.
sys.path.insert(0, str(Path(__file__).resolve().parent))
