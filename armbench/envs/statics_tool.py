"""Quasi-static tool wrench: hold the tool still, apply joint forces, measure what the tool pushes.

This is how Weihmann (2011) states force capability (the thesis's statics, tau = J^T F, gravity
off): the tool point is welded to the world at its current pose, chosen joints are held, the given
generalized forces are applied, and the model is stepped until it is at rest. The weld's constraint
force is then the force the robot applies to the environment. The robot's own MJCF is not changed:
the weld, the holds and the settings live in a copy of its spec.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import mujoco
import numpy as np

# A near-rigid constraint: impedance 0.9999 (MuJoCo's maximum) and a 2 ms time constant (twice the
# measurement timestep below), so the tool drifts by about 1e-7 m under tens of newtons.
_SOLIMP = [0.9999, 0.9999, 0.001, 0.5, 2.0]
_SOLREF = [0.002, 1.0]
_TIMESTEP = 1e-4
# Rest criteria after settling, in rad/s or m/s and N or N m.
_REST_SPEED = 1e-8
_REST_FORCE = 1e-6


@dataclass(frozen=True)
class ToolWrench:
    """The wrench the robot applies to the environment at the held site, and how good the rest is.

    Attributes:
        force: force on the environment, shape (3,), N, in the ``frame`` of the call.
        moment: moment on the environment about the site point, shape (3,), N m, same frame.
        held_forces: per held joint, the generalized force (N or N m) its actuator must supply for
            the same equilibrium, with the joint's sign convention.
        residual: max |qfrc_applied + qfrc_constraint| at rest, N or N m (0 for an exact
            equilibrium).
        drift: max |qpos - requested qpos| at rest, m or rad (the constraints' softness).
    """

    force: np.ndarray
    moment: np.ndarray
    held_forces: dict[str, float]
    residual: float
    drift: float


def tool_wrench(
    spec: mujoco.MjSpec | str | os.PathLike,
    qpos: np.ndarray,
    joint_forces: np.ndarray,
    site: str = "end_effector",
    held_joints: tuple[str, ...] = (),
    frame: str = "world",
    settle_time: float = 0.1,
) -> ToolWrench:
    """Returns the wrench at ``site`` when the site is held still and ``joint_forces`` are applied.

    Gravity, joint limits and contacts are off in the measurement (the thesis's statics ignore them;
    a posture may sit exactly on a stop, such as Table 7.14's L_A = 0.3 m).

    Args:
        spec: the robot's MJCF, as an ``MjSpec`` (not modified) or a file path.
        qpos: the posture, shape (nq,), m and rad.
        joint_forces: generalized forces applied at the dofs, shape (nv,), N and N m (for one-dof
            joints the dof order is the joint order).
        site: the tool site that is welded to the world.
        held_joints: joints held at their ``qpos`` value by a joint equality, for a redundant robot
            whose self-motion would otherwise not come to rest; their required actuator forces are
            returned.
        frame: name of the body whose frame expresses ``force`` and ``moment``, or "world".
        settle_time: simulated time allowed to come to rest, s.

    Raises:
        ValueError: when the model does not come to rest (a self-motion left free: hold more
            joints), or for wrong shapes (the message quotes them).
        KeyError: for an unknown site, joint or body name.
    """
    if not isinstance(spec, mujoco.MjSpec):
        spec = mujoco.MjSpec.from_file(os.fspath(spec))
    model = _held_model(spec.copy(), np.asarray(qpos, dtype=float), site, held_joints)
    joint_forces = np.asarray(joint_forces, dtype=float)
    if joint_forces.shape != (model.nv,):
        raise ValueError(f"joint_forces must have shape ({model.nv},), got {joint_forces.shape}")
    data = mujoco.MjData(model)
    data.qpos[:] = qpos
    data.qfrc_applied[:] = joint_forces
    residual = _settle(model, data, settle_time)
    # The wrench (force; moment about the site) on the robot whose generalized force equals the
    # weld's. Least squares: what no joint can feel (out of plane, for a planar arm) comes out 0.
    site_jacobian = np.zeros((6, model.nv))
    mujoco.mj_jacSite(model, data, site_jacobian[:3], site_jacobian[3:], model.site(site).id)
    weld_force = _constraint_force(model, data, "statics_weld")
    on_robot = np.linalg.lstsq(site_jacobian.T, weld_force, rcond=None)[0]
    rotation = np.eye(3) if frame == "world" else data.body(frame).xmat.reshape(3, 3)
    held_forces = {}
    for joint in held_joints:
        hold_force = _constraint_force(model, data, f"statics_hold_{joint}")
        held_forces[joint] = float(hold_force[model.joint(joint).dofadr[0]])
    return ToolWrench(
        force=-rotation.T @ on_robot[:3],
        moment=-rotation.T @ on_robot[3:],
        held_forces=held_forces,
        residual=residual,
        drift=float(np.max(np.abs(data.qpos - qpos))),
    )


def _settle(model: mujoco.MjModel, data: mujoco.MjData, settle_time: float) -> float:
    """Steps until ``settle_time``; returns the force residual at rest, or raises ValueError."""
    for _ in range(int(round(settle_time / _TIMESTEP))):
        mujoco.mj_step(model, data)
    mujoco.mj_forward(model, data)
    residual = float(np.max(np.abs(data.qfrc_applied + data.qfrc_constraint)))
    speed = float(np.max(np.abs(data.qvel)))
    scale = max(1.0, float(np.max(np.abs(data.qfrc_applied))))
    if speed > _REST_SPEED or residual > _REST_FORCE * scale:
        raise ValueError(
            f"the model did not come to rest within {settle_time} s (max |qvel| {speed:.3g}, force "
            f"residual {residual:.3g}); hold the joints of its self-motion with held_joints"
        )
    return residual


def _held_model(
    spec: mujoco.MjSpec, qpos: np.ndarray, site: str, held_joints: tuple[str, ...]
) -> mujoco.MjModel:
    """Returns the measurement model: ``spec`` (modified) with the site welded, the joints held."""
    reference = spec.compile()
    if qpos.shape != (reference.nq,):
        raise ValueError(f"qpos must have shape ({reference.nq},), got {qpos.shape}")
    data = mujoco.MjData(reference)
    data.qpos[:] = qpos
    mujoco.mj_kinematics(reference, data)
    anchor_quat = np.zeros(4)
    mujoco.mju_mat2Quat(anchor_quat, data.site(site).xmat)
    spec.worldbody.add_site(name="statics_anchor", pos=data.site(site).xpos, quat=anchor_quat)
    spec.add_equality(
        name="statics_weld",
        type=mujoco.mjtEq.mjEQ_WELD,
        objtype=mujoco.mjtObj.mjOBJ_SITE,
        name1=site,
        name2="statics_anchor",
        solimp=_SOLIMP,
        solref=_SOLREF,
    )
    for joint in held_joints:
        hold = spec.add_equality(
            name=f"statics_hold_{joint}",
            type=mujoco.mjtEq.mjEQ_JOINT,
            name1=joint,
            solimp=_SOLIMP,
            solref=_SOLREF,
        )
        # polycoef: q = data[0] + data[1] q2 + ...; with no second joint q2, a constant.
        hold.data[:5] = [qpos[reference.joint(joint).qposadr[0]], 0.0, 0.0, 0.0, 0.0]
    spec.option.gravity = [0.0, 0.0, 0.0]
    spec.option.timestep = _TIMESTEP
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    disabled = mujoco.mjtDisableBit
    spec.option.disableflags |= disabled.mjDSBL_LIMIT | disabled.mjDSBL_CONTACT
    return spec.compile()


def _constraint_force(model: mujoco.MjModel, data: mujoco.MjData, equality: str) -> np.ndarray:
    """Returns the generalized force of one equality constraint, shape (nv,), N or N m."""
    is_equality = data.efc_type == mujoco.mjtConstraint.mjCNSTR_EQUALITY
    rows = is_equality & (data.efc_id == model.equality(equality).id)
    return data.efc_J.reshape(data.nefc, model.nv)[rows].T @ data.efc_force[rows]
