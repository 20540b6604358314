"""Builds the MuJoCo models of an episode: the plant (with the scenario applied) and the nominal robot."""

from __future__ import annotations

import mujoco
import numpy as np

from armbench.envs.robot_spec import Payload, RobotSpec
from armbench.envs.scenarios import Scenario


def robot_spec_from_assets(robot: RobotSpec, timestep: float | None = None) -> mujoco.MjSpec:
    """Returns the robot's scene as an editable MjSpec, with the physics timestep overridden if given.

    Automatic reset on bad accelerations is disabled, so a diverging simulation shows up as non-finite
    state that the env reports, instead of a silent jump back to qpos0.
    """
    spec = mujoco.MjSpec.from_file(str(robot.scene_path))
    if timestep is not None:
        if not timestep > 0:
            raise ValueError(f"timestep must be > 0 s, got {timestep}")
        spec.option.timestep = timestep
    spec.option.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_AUTORESET)
    return spec


def attach_payload(spec: mujoco.MjSpec, site_name: str, payload: Payload, scale: float) -> None:
    """Adds ``scale`` times ``payload`` as a rigid body at the site (mass and inertia scale together)."""
    site = spec.site(site_name)
    if site is None:
        raise ValueError(f"the model has no site {site_name!r} to attach a payload to")
    offset = np.asarray(payload.offset, dtype=float)
    body = site.parent.add_body(name="payload_link", pos=site.pos, quat=site.quat)
    body.explicitinertial = True
    body.mass = scale * payload.mass
    body.ipos = offset
    body.inertia = scale * np.asarray(payload.inertia, dtype=float)


def scale_joint_friction(spec: mujoco.MjSpec, factor: float) -> None:
    """Multiplies every joint's viscous damping and dry friction (frictionloss) by ``factor``."""
    for joint in spec.joints:
        joint.damping = factor * np.asarray(joint.damping)
        joint.frictionloss = factor * joint.frictionloss


def add_actuator_lag(spec: mujoco.MjSpec, time_constant: float) -> None:
    """Gives every actuator a first-order torque response: force = act, d act / dt = (ctrl - act) / time_constant.

    The filter is MuJoCo's own actuator dynamics, so the lag is integrated inside the physics steps, by the
    plant's integrator: ``filter`` under RK4, which integrates it like the rest of the state, and
    ``filterexact`` (the closed-form update) under the Euler and implicit integrators. Measured with MuJoCo
    4.1, ``filterexact`` under RK4 is only first-order accurate (0.019 error on a unit step at h / tau = 0.1,
    where ``filter`` under RK4 has 3e-7).

    Raises:
        ValueError: for an actuator that is not a plain motor (fixed gain, no bias, no dynamics yet).
    """
    rk4 = spec.option.integrator == mujoco.mjtIntegrator.mjINT_RK4
    dyntype = mujoco.mjtDyn.mjDYN_FILTER if rk4 else mujoco.mjtDyn.mjDYN_FILTEREXACT
    for actuator in spec.actuators:
        plain = (actuator.dyntype == mujoco.mjtDyn.mjDYN_NONE and actuator.gaintype == mujoco.mjtGain.mjGAIN_FIXED
                 and actuator.biastype == mujoco.mjtBias.mjBIAS_NONE)  # fmt: skip
        if not plain:
            raise ValueError(f"actuator {actuator.name!r} is not a plain motor: cannot add a torque lag to it")
        actuator.dyntype = dyntype
        actuator.dynprm = np.r_[time_constant, np.zeros(len(actuator.dynprm) - 1)]


def build_plant_spec(robot: RobotSpec, scenario: Scenario, timestep: float | None = None) -> mujoco.MjSpec:
    """Returns the spec of the plant an episode simulates: the robot's scene with the scenario applied."""
    spec = robot_spec_from_assets(robot, timestep)
    if scenario.payload_scale:
        attach_payload(spec, robot.end_effector_site, robot.payload, scenario.payload_scale)
    if scenario.friction_scale != 1.0:
        scale_joint_friction(spec, scenario.friction_scale)
    if scenario.actuator_lag:
        add_actuator_lag(spec, scenario.actuator_lag)
    return spec


def model_to_bytes(model: mujoco.MjModel) -> bytes:
    """Returns the exact binary (MJB) image of a compiled model."""
    buffer = np.zeros(mujoco.mj_sizeModel(model), dtype=np.uint8)
    mujoco.mj_saveModel(model, None, buffer)
    return buffer.tobytes()


def model_from_bytes(blob: bytes) -> mujoco.MjModel:
    """Returns the model stored by ``model_to_bytes`` (same MuJoCo version required)."""
    import tempfile

    with tempfile.NamedTemporaryFile(suffix=".mjb") as handle:
        handle.write(blob)
        handle.flush()
        return mujoco.MjModel.from_binary_path(handle.name)
