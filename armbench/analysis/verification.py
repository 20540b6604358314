"""Checks a capability in simulation: hold the tool, apply the computed forces, measure the wrench.

``armbench.envs.statics.tool_wrench`` welds the tool site to the world at the posture, applies the
actuator forces as generalized forces (so a limit other than the MJCF's ctrlrange, such as the
6 N m wrist of Weihmann's Tables 7.15/7.16, is not clipped), holds the joints of the self-motion
(the rail, the prismatic legs) and lets MuJoCo's constraint solver find the rest. The weld's force
is the wrench on the environment. It is independent of the LP's statics: MuJoCo's equality and
weld constraints instead of the Jacobian-transpose map and its null-space projection.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from armbench.analysis.capability import Capability, CapabilityStudy
from armbench.envs.statics import tool_wrench


@dataclass(frozen=True)
class Verification:
    """The simulated wrench of a capability.

    Attributes:
        force: the measured force along the capability's direction, N (``verified_force``).
        relative_error: |force - capability force| / capability force.
        wrench: the measured wrench in task coordinates, shape (k,), N and N m.
        held_forces: force each held joint's hold carries on top of the applied actuator force,
            N or N m (0 when the computed actuator force is exactly what equilibrium needs).
    """

    force: float
    relative_error: float
    wrench: np.ndarray
    held_forces: dict[str, float]


def verify(study: CapabilityStudy, capability: Capability) -> Verification:
    """Returns the wrench that MuJoCo measures for a capability's posture and actuator forces.

    Raises:
        ValueError: if the capability is infinite (a singular posture has no finite forces to apply),
            or the held model does not come to rest (``tool_wrench``).
    """
    if not np.isfinite(capability.force):
        raise ValueError(f"cannot verify an unbounded capability ({capability.force} N) in simulation")
    statics = study.statics
    forces = np.array([capability.actuator_forces[joint] for joint in statics.actuator_joints])
    held = tool_wrench(
        study.spec,
        capability.qpos,
        joint_forces=statics.generalized_forces(capability.qpos, forces),
        held_joints=study.robot.held_joints,
        frame=study.robot.frame.body,
        # A task frame without moments is a point contact (a 2R tip): MuJoCo holds it by a connect.
        point_contact=not study.robot.frame.moment_axes,
    )
    frame = study.robot.frame
    axes = np.array(frame.force_axes + frame.moment_axes, dtype=float).reshape(-1, 3)
    wrench = np.r_[axes[: frame.n_forces] @ held.force, axes[frame.n_forces :] @ held.moment]
    measured = float(capability.direction @ wrench[: frame.n_forces])
    error = abs(measured - capability.force) / abs(capability.force) if capability.force else abs(measured)
    return Verification(force=measured, relative_error=error, wrench=wrench, held_forces=held.held_forces)
