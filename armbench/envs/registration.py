"""Registers one Gymnasium id per robot when armbench is imported.

Gymnasium >= 1.0 reads no plugin entry point, so a script that does not import armbench writes
``gymnasium.make("armbench:armbench/Planar2R-v0")``, which imports armbench first.
"""

from __future__ import annotations

import gymnasium

from armbench.envs.robots import ROBOTS


def register_envs() -> None:
    """Registers ``armbench/<Name>-v0`` for every robot spec (idempotent)."""
    for spec in ROBOTS.values():
        if spec.env_id not in gymnasium.registry:
            gymnasium.register(
                id=spec.env_id,
                entry_point="armbench.envs.arm_env:ArmEnv",
                kwargs={"robot": spec.name},
                # Episodes end by truncation after the task's duration; ArmEnv counts the steps itself
                # because the number depends on the control period.
                max_episode_steps=None,
            )
