"""Default gains: each law designs its gains from the robot's inertia and a closed-loop bandwidth.

A robot spec gives one number, its joint-loop bandwidth w (rad/s), chosen so the default references stay
inside the torque limits; every law turns it into its own gains with the rule in its ``design_gains``
classmethod (e.g. a PD gets kp = m w^2, kd = 2 m w per joint, m the joint's inertia at home, so all laws
have comparable stiffness). Entries in ``RobotSpec.default_gains`` override the designed values, and the
user's overrides come last. ``armbench gains ROBOT`` prints the result.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class GainContext:
    """What a law may use to design its default gains.

    Attributes:
        inertia: diagonal of the joint-space inertia matrix at home (armature included), shape (n,),
            kg m^2 (kg for prismatic joints).
        bandwidth: the robot's joint-loop natural frequency, rad/s.
        control_period: s.
        torque_limit: |tau_max| per joint, shape (n,), N m (N).
    """

    inertia: np.ndarray
    bandwidth: float
    control_period: float
    torque_limit: np.ndarray


def pd_gains(context: GainContext, damping_ratio: float = 1.0) -> dict[str, np.ndarray]:
    """Returns kp = m w^2 and kd = 2 zeta m w per joint: a critically damped joint loop at the bandwidth."""
    m, w = context.inertia, context.bandwidth
    return {"kp": m * w**2, "kd": 2 * damping_ratio * m * w}


def acceleration_gains(context: GainContext) -> dict[str, np.ndarray]:
    """Returns kp = w^2 (1/s^2) and kd = 2 w (1/s): the same loop for laws that act through M(q)."""
    n, w = len(context.inertia), context.bandwidth
    return {"kp": np.full(n, w**2), "kd": np.full(n, 2 * w)}
