"""Scenarios: what differs from the nominal plant in an episode (payload, friction, sensor noise, ...).

A scenario changes the plant (the MJCF the env simulates, and what its sensors report) and, for the model
mismatch studies, the controller's belief about the robot; it never changes the task.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# Converts the angular noise levels to prismatic joints, m/rad: an angle error of 1e-3 rad at a 0.1 m lever
# arm moves a point by 1e-4 m, the resolution a linear encoder of the same class would have.
PRISMATIC_NOISE_RATIO = 0.1


@dataclass(frozen=True)
class Scenario:
    """A plant condition.

    Attributes:
        name: registry key.
        description: one line for listings and reports.
        payload_scale: multiple of the robot's rated payload (``RobotSpec.payload``) rigidly attached at
            the end effector of the plant; the controller's model does not know about it.
        friction_scale: factor on the plant's joint damping and dry friction (0 removes them).
        position_noise: standard deviation of the Gaussian noise on the measured q of a revolute joint,
            rad; a prismatic joint gets ``PRISMATIC_NOISE_RATIO`` m per rad of it.
        velocity_noise: the same for the measured qd, rad/s.
        model_error: relative error bound of the controller's model: each body's mass, inertia and
            centre-of-mass offset and each joint's armature are scaled by 1 + U(-e, e) (seeded).
        control_period: the sampling period this condition imposes, s (None: the env's own).
    """

    name: str
    description: str
    payload_scale: float = 0.0
    friction_scale: float = 1.0
    position_noise: float = 0.0
    velocity_noise: float = 0.0
    model_error: float = 0.0
    control_period: float | None = None

    @property
    def changes_plant(self) -> bool:
        """Returns True when the scenario edits the plant's MJCF (payload, friction)."""
        return self.payload_scale != 0.0 or self.friction_scale != 1.0

    def measure(
        self, q: np.ndarray, qd: np.ndarray, rng: np.random.Generator, unit_scale: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Returns the sensor readings of (q, qd), adding this scenario's noise in place.

        Args:
            q: true joint positions, shape (n,), modified in place.
            qd: true joint velocities, shape (n,), modified in place.
            rng: the env's seeded generator.
            unit_scale: per-joint factor on the noise (1 for revolute joints), shape (n,).
        """
        if self.position_noise:
            q += self.position_noise * unit_scale * rng.standard_normal(q.shape)
        if self.velocity_noise:
            qd += self.velocity_noise * unit_scale * rng.standard_normal(qd.shape)
        return q, qd


SCENARIOS: dict[str, Scenario] = {
    scenario.name: scenario
    for scenario in (
        Scenario("nominal", "the plant as modelled"),
        Scenario("payload", "rated payload at the end effector, unknown to the controller", payload_scale=1.0),
        Scenario(
            "sensor_noise",
            "Gaussian noise on the measured q (1e-3 rad) and qd (1e-2 rad/s)",
            position_noise=1e-3,
            velocity_noise=1e-2,
        ),
        Scenario("friction_off", "joint damping and dry friction removed from the plant", friction_scale=0.0),
        Scenario(
            "model_error",
            "controller's model wrong by up to 30 % (masses, inertias, centres of mass, armature); plant exact",
            model_error=0.3,
        ),
        Scenario(
            "sampling_22ms",
            "control sampled every 22 ms, the period of Sasaki's (1997) DSP controller",
            control_period=0.022,
        ),
        Scenario(
            "sampling_1ms",
            "control sampled every 1 ms (Duarte's step; Sasaki's arm, whose own period is 22 ms, 22 times faster)",
            control_period=0.001,
        ),
    )
}


def combine(first: Scenario, second: Scenario) -> Scenario:
    """Returns the scenario that applies both.

    Payloads add, friction factors multiply, noises and model errors take the larger.
    """
    return Scenario(
        name=f"{first.name}+{second.name}",
        description=f"{first.description}; {second.description}",
        payload_scale=first.payload_scale + second.payload_scale,
        friction_scale=first.friction_scale * second.friction_scale,
        position_noise=max(first.position_noise, second.position_noise),
        velocity_noise=max(first.velocity_noise, second.velocity_noise),
        model_error=max(first.model_error, second.model_error),
        control_period=second.control_period if second.control_period is not None else first.control_period,
    )


def get_scenario(name: str) -> Scenario:
    """Returns the registered scenario ``name``, or the combination ``a+b`` of registered ones.

    Raises:
        ValueError: for an unknown name; the message lists the valid ones.
    """
    parts = name.split("+")
    unknown = [part for part in parts if part not in SCENARIOS]
    if unknown:
        raise ValueError(
            f"unknown scenario {unknown[0]!r}; valid scenarios: {', '.join(SCENARIOS)} (combine them with '+')"
        )
    scenario = SCENARIOS[parts[0]]
    for part in parts[1:]:
        scenario = combine(scenario, SCENARIOS[part])
    return scenario
