"""Quasi-static tool wrench: hold the tool still, apply joint forces, measure what the tool pushes.

This is how Weihmann (2011) states force capability (the thesis's statics, tau = J^T F, gravity
off): the tool site is welded to the world at its pose for the given posture, chosen joints are
held, the given joint forces and actuator controls are applied, and the model is stepped until it
is at rest. The weld's constraint force is then the wrench the robot applies to the environment.
It works for any robot whose tool is a site, a serial arm's flange as well as a parallel platform
(closed loops are the model's own equality constraints). The robot's MJCF is not changed: the weld,
the holds and the settings live in a copy of its spec.
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from dataclasses import dataclass

import mujoco
import numpy as np

_TIMESTEP = 1e-4
# A near-rigid weld and holds: impedance 0.9999 (MuJoCo's maximum) and a time constant of two
# timesteps (the stiffest MuJoCo allows), so the tool yields ~3e-10 m under tens of newtons.
_SOLIMP = [0.9999, 0.9999, 0.001, 0.5, 2.0]
_SOLREF = [2 * _TIMESTEP, 1.0]
# Rest criteria after settling: max |qvel| in rad/s or m/s, and the unbalanced generalized force
# relative to the largest one applied (N or N m).
_REST_SPEED = 1e-8
_REST_FORCE = 1e-6


@dataclass(frozen=True)
class ToolWrench:
    """The wrench the robot applies to the environment at the held site, and how good the rest is.

    Attributes:
        force: force on the environment, shape (3,), N, in the ``frame`` of the call. Components
            the robot cannot transmit (out of the plane of a planar robot) are 0.
        moment: moment on the environment about the site point, shape (3,), N m, same frame.
        held_forces: per held joint, the generalized force (N or N m) its actuator must supply for
            the same equilibrium, with the joint's sign convention.
        residual: max |M qacc| at rest, the unbalanced generalized force, N or N m (0 for an exact
            equilibrium).
        max_speed: max |qvel| at rest, rad/s or m/s.
        drift: max |qpos - requested qpos| at rest, rad or m (the constraints' softness, plus the
            closure error of a requested posture that does not quite close the loops).
        site_offset: distance the site moved from where it is welded, m (the weld's yield).
    """

    force: np.ndarray
    moment: np.ndarray
    held_forces: dict[str, float]
    residual: float
    max_speed: float
    drift: float
    site_offset: float


def tool_wrench(
    spec: mujoco.MjSpec | str | os.PathLike,
    qpos: np.ndarray,
    *,
    joint_forces: np.ndarray | None = None,
    ctrl: np.ndarray | None = None,
    site: str = "end_effector",
    held_joints: Iterable[str] = (),
    frame: str = "world",
    settle_time: float = 0.1,
    point_contact: bool = False,
) -> ToolWrench:
    """Returns the wrench at ``site`` when the site is held still and the given forces are applied.

    Forces go in as generalized forces per dof (``joint_forces``), as actuator controls (``ctrl``),
    or both (they add). Gravity, joint limits and contacts are off in the measurement: the thesis's
    statics ignore them, and a posture may sit exactly on a stop, such as Table 7.14's L_A = 0.3 m.

    The wrench is unique when the held robot is statically determinate: its mobility equals the
    number of wrench components it can transmit (3 for a planar 3-dof robot, 6 for a 6-axis arm).
    Hold the joints of a redundant robot's self-motion, which would otherwise not come to rest.

    Args:
        spec: the robot's MJCF, as an ``MjSpec`` (not modified) or a file path.
        qpos: the posture, shape (nq,), m and rad. For closed chains it should close the loops
            (e.g. from the robot's inverse kinematics); MuJoCo pulls a small gap shut.
        joint_forces: generalized forces applied at the dofs, shape (nv,), N and N m (for one-dof
            joints the dof order is the joint order); None for zeros.
        ctrl: actuator controls, shape (nu,), in actuator units (N or N m for armbench's gear-1
            motors; MuJoCo clamps them to a limited actuator's ctrlrange); None for zeros.
        site: the tool site that is welded to the world.
        held_joints: hinge or slide joints held at their ``qpos`` value; their required actuator
            forces are returned in ``held_forces``.
        frame: name of the body whose frame expresses ``force`` and ``moment`` ("world" for the
            world frame).
        settle_time: simulated time allowed to come to rest, s.
        point_contact: hold only the site's position (a ``connect``: a point contact that takes
            no moment, e.g. the tip of a 2R arm, whose two joints cannot balance three wrench
            components) instead of welding it; the returned moment is then 0.

    Returns:
        ``ToolWrench`` with the wrench on the environment, the held joints' forces and the rest
        diagnostics.

    Raises:
        ValueError: for wrong shapes or unknown site, joint or body names (the message quotes the
            expected ones), or when the model does not come to rest (a self-motion left free: hold
            more joints).
    """
    if not isinstance(spec, mujoco.MjSpec):
        spec = mujoco.MjSpec.from_file(os.fspath(spec))
    qpos, held_joints = np.asarray(qpos, dtype=float), tuple(held_joints)
    model = _held_model(spec.copy(), qpos, site, held_joints, frame, point_contact)
    data = mujoco.MjData(model)
    data.qpos[:] = qpos
    data.qfrc_applied[:] = _vector("joint_forces", joint_forces, model.nv)
    data.ctrl[:] = _vector("ctrl", ctrl, model.nu)
    residual, max_speed = _settle(model, data, settle_time)
    # The wrench (force; moment about the site) on the robot whose generalized force equals the
    # weld's. Least squares: what no joint can feel (out of plane, for a planar arm) comes out 0.
    site_jacobian = np.zeros((6, model.nv))
    mujoco.mj_jacSite(model, data, site_jacobian[:3], site_jacobian[3:], model.site(site).id)
    weld_force = _constraint_force(model, data, "statics_weld")
    rows = 3 if point_contact else 6
    on_robot = np.r_[np.linalg.lstsq(site_jacobian[:rows].T, weld_force, rcond=None)[0], np.zeros(6 - rows)]
    rotation = data.body(frame).xmat.reshape(3, 3)
    held_forces = {}
    for joint in held_joints:
        hold_force = _constraint_force(model, data, f"statics_hold_{joint}")
        held_forces[joint] = float(hold_force[model.joint(joint).dofadr[0]])
    # Drift as a velocity-space difference, so that it also means something for ball/free joints.
    drift = np.zeros(model.nv)
    mujoco.mj_differentiatePos(model, drift, 1.0, qpos, data.qpos)
    return ToolWrench(
        force=-rotation.T @ on_robot[:3],
        moment=-rotation.T @ on_robot[3:],
        held_forces=held_forces,
        residual=residual,
        max_speed=max_speed,
        drift=float(np.max(np.abs(drift), initial=0.0)),
        site_offset=float(np.linalg.norm(data.site(site).xpos - data.site("statics_anchor").xpos)),
    )


def _settle(model: mujoco.MjModel, data: mujoco.MjData, settle_time: float) -> tuple[float, float]:
    """Steps until ``settle_time``; returns (residual, max speed) at rest, or raises ValueError."""
    for _ in range(int(round(settle_time / _TIMESTEP))):
        mujoco.mj_step(model, data)
    mujoco.mj_forward(model, data)
    # M qacc = qfrc_smooth + qfrc_constraint: what is left unbalanced by the applied forces
    # (joint forces and actuators), the springs and the constraints.
    residual = float(np.max(np.abs(data.qfrc_smooth + data.qfrc_constraint), initial=0.0))
    speed = float(np.max(np.abs(data.qvel), initial=0.0))
    scale = max(1.0, float(np.max(np.abs(data.qfrc_applied + data.qfrc_actuator), initial=0.0)))
    if speed > _REST_SPEED or residual > _REST_FORCE * scale:
        raise ValueError(
            f"the model did not come to rest within {settle_time} s (max |qvel| {speed:.3g}, force "
            f"residual {residual:.3g}); hold the joints of its self-motion with held_joints"
        )
    return residual, speed


def _held_model(
    spec: mujoco.MjSpec, qpos: np.ndarray, site: str, held_joints: tuple[str, ...], frame: str, point_contact: bool
) -> mujoco.MjModel:
    """Returns the measurement model: ``spec`` (modified) with the site welded, the joints held."""
    reference = spec.compile()
    if qpos.shape != (reference.nq,):
        raise ValueError(f"qpos must have shape ({reference.nq},), got {qpos.shape}")
    _check_names("site", [site], [reference.site(i).name for i in range(reference.nsite)])
    _check_names("joint", held_joints, [reference.joint(i).name for i in range(reference.njnt)])
    _check_names("body", [frame], [reference.body(i).name for i in range(reference.nbody)])
    data = mujoco.MjData(reference)
    data.qpos[:] = qpos
    mujoco.mj_kinematics(reference, data)
    anchor_quat = np.zeros(4)
    mujoco.mju_mat2Quat(anchor_quat, data.site(site).xmat)
    spec.worldbody.add_site(name="statics_anchor", pos=data.site(site).xpos, quat=anchor_quat)
    spec.add_equality(
        name="statics_weld",
        type=mujoco.mjtEq.mjEQ_CONNECT if point_contact else mujoco.mjtEq.mjEQ_WELD,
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
    spec.option.jacobian = mujoco.mjtJacobian.mjJAC_DENSE  # efc_J as an (nefc, nv) array
    disabled = mujoco.mjtDisableBit
    spec.option.disableflags |= disabled.mjDSBL_LIMIT | disabled.mjDSBL_CONTACT
    return spec.compile()


def _vector(name: str, values: np.ndarray | None, size: int) -> np.ndarray:
    """Returns ``values`` as a float array of shape (size,), zeros for None, or raises ValueError."""
    vector = np.zeros(size) if values is None else np.asarray(values, dtype=float)
    if vector.shape != (size,):
        raise ValueError(f"{name} must have shape ({size},), got {vector.shape}")
    return vector


def _check_names(kind: str, wanted: Iterable[str], known: list[str]) -> None:
    """Raises ValueError naming the ``wanted`` names that are not in ``known``, and listing those."""
    missing = [name for name in wanted if name not in known]
    if missing:
        raise ValueError(f"{kind} {missing} not in the model, which has {known}")


def _constraint_force(model: mujoco.MjModel, data: mujoco.MjData, equality: str) -> np.ndarray:
    """Returns the generalized force of one equality constraint, shape (nv,), N or N m."""
    is_equality = data.efc_type == mujoco.mjtConstraint.mjCNSTR_EQUALITY
    rows = is_equality & (data.efc_id == model.equality(equality).id)
    return data.efc_J.reshape(data.nefc, model.nv)[rows].T @ data.efc_force[rows]
