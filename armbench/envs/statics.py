"""Quasi-static wrench a robot exerts on a holder, measured in MuJoCo.

The robot's tool site is welded to a fixed site placed at the site's pose for the given `qpos`,
the given actuator controls are applied, the simulation runs until it is at rest, and the weld's
constraint force is read back. This is how Weihmann (2011) defines a force capability (a wrench
applied to the environment by a robot at rest, without gravity), and it works for any robot whose
tool is a site: a serial arm's end effector as well as a parallel platform.
"""

from __future__ import annotations

import os
from typing import NamedTuple

import mujoco
import numpy as np

_HOLDER_SITE = "armbench_holder_site"
_HOLD_SOLIMP = (0.9999, 0.9999, 0.001, 0.5, 2.0)


class HeldWrench(NamedTuple):
    """What a held robot does to its holder.

    Attributes:
        wrench: (Fx, Fy, Fz, Mx, My, Mz) the robot exerts on the holder, in the world frame, with
            the moment about the held site, shape (6,), N and N m. Components the robot cannot
            transmit (e.g. out of the plane of a planar robot) are 0.
        site_offset: distance the held site moved from its commanded pose while settling, m (the
            compliance of the soft weld; about 1e-9 m for tens of newtons).
        max_speed: largest |qvel| at the end of the settling time, rad/s or m/s (close to 0 when
            the robot is in equilibrium).
    """

    wrench: np.ndarray
    site_offset: float
    max_speed: float


def holding_wrench(
    spec: mujoco.MjSpec | str | os.PathLike,
    qpos: np.ndarray,
    ctrl: np.ndarray,
    site: str = "end_effector",
    *,
    settle_time: float = 0.05,
    gravity: bool = False,
) -> HeldWrench:
    """Returns the wrench a robot at `qpos` exerts on a holder that keeps `site` fixed.

    The model is copied; the copy gets a world site at the pose of `site` for `qpos` and a stiff
    weld between the two (solref = 2 timesteps, solimp d = 0.9999). Starting at rest at `qpos`, the
    copy is stepped for `settle_time` with `ctrl` held, then the weld's generalized force
    J_weld^T f_weld is mapped to a wrench at `site` by least squares on the site Jacobian.

    The wrench is unique when the held robot is statically determinate: its mobility equals the
    number of wrench components it can transmit (3 for a planar robot with 3 degrees of freedom such
    as the 3-RRR, 6 for a spatial 6-axis arm). A planar 2R arm held by a weld, for instance, is
    statically indeterminate and the split between force and moment is MuJoCo's regularised one.

    Args:
        spec: the robot model, as an `MjSpec` (left unchanged) or the path of its MJCF file.
        qpos: joint positions at which the robot is held, shape (nq,). For closed chains they must
            close the loops (e.g. from the robot's inverse kinematics).
        ctrl: actuator controls held during the measurement, shape (nu,), in actuator units.
        site: name of the held site.
        settle_time: simulated time allowed to reach rest, s.
        gravity: keep the model's gravity; False (the default) sets it to zero, as in the
            quasi-static force-capability analysis.

    Returns:
        `HeldWrench` with the wrench on the holder and two rest diagnostics.

    Raises:
        ValueError: if `qpos` or `ctrl` has the wrong size, or `site` is not in the model.
    """
    if not isinstance(spec, mujoco.MjSpec):
        spec = mujoco.MjSpec.from_file(os.fspath(spec))
    model = spec.copy().compile()
    qpos = np.asarray(qpos, dtype=float)
    ctrl = np.asarray(ctrl, dtype=float)
    if qpos.shape != (model.nq,) or ctrl.shape != (model.nu,):
        raise ValueError(
            f"Expected qpos of shape ({model.nq},) and ctrl of shape ({model.nu},), "
            f"got {qpos.shape} and {ctrl.shape}"
        )
    site_names = [model.site(i).name for i in range(model.nsite)]
    if site not in site_names:
        raise ValueError(f"Site {site!r} is not in the model; its sites are {site_names}")

    held_pos, held_quat = _site_pose(model, qpos, site)
    held = spec.copy()
    held.worldbody.add_site(name=_HOLDER_SITE, pos=held_pos, quat=held_quat)
    weld = held.add_equality(
        type=mujoco.mjtEq.mjEQ_WELD,
        objtype=mujoco.mjtObj.mjOBJ_SITE,
        name1=site,
        name2=_HOLDER_SITE,
    )
    weld.solref = [2 * held.option.timestep, 1.0]
    weld.solimp = list(_HOLD_SOLIMP)
    held.option.jacobian = mujoco.mjtJacobian.mjJAC_DENSE  # efc_J as an (nefc, nv) array
    if not gravity:
        held.option.gravity = [0.0, 0.0, 0.0]
    model = held.compile()
    data = mujoco.MjData(model)
    data.qpos[:] = qpos
    data.ctrl[:] = ctrl
    for _ in range(int(round(settle_time / model.opt.timestep))):
        mujoco.mj_step(model, data)
    mujoco.mj_forward(model, data)

    weld_id = model.neq - 1
    rows = np.flatnonzero(
        (data.efc_type == mujoco.mjtConstraint.mjCNSTR_EQUALITY) & (data.efc_id == weld_id)
    )
    efc_jac = data.efc_J[: data.nefc * model.nv].reshape(data.nefc, model.nv)
    qfrc_weld = efc_jac[rows].T @ data.efc_force[rows]
    site_id = model.site(site).id
    jacp, jacr = np.zeros((3, model.nv)), np.zeros((3, model.nv))
    mujoco.mj_jacSite(model, data, jacp, jacr, site_id)
    wrench_on_robot = np.linalg.lstsq(np.vstack([jacp, jacr]).T, qfrc_weld, rcond=None)[0]
    offset = float(np.linalg.norm(data.site_xpos[site_id] - held_pos))
    return HeldWrench(-wrench_on_robot, offset, float(np.max(np.abs(data.qvel), initial=0.0)))


def _site_pose(model: mujoco.MjModel, qpos: np.ndarray, site: str) -> tuple[np.ndarray, np.ndarray]:
    """Returns the world position (3,) and quaternion (4,) of `site` at `qpos`."""
    data = mujoco.MjData(model)
    data.qpos[:] = qpos
    mujoco.mj_kinematics(model, data)
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, data.site(site).xmat)
    return data.site(site).xpos.copy(), quat
