"""Galhano's (1992) statistical experiments on the planar 2R arm, re-run (its plots were lost in the OCR).

The setups are the thesis's (``shared/reference/000_galhano.md`` §3); the conclusions it states in words are
checked in ``tests/analysis/test_galhano_experiments.py``. Every draw goes through the MuJoCo model of the arm
(``armbench.dynamics.RobotModel``, via ``armbench.analysis.statistics.torque_parts``).

- ``link_ratio_kinematics`` / ``link_ratio_torques`` (E1, Ch. 2 §2.4.2.1): total length l1 + l2 = 0.6 m,
  mu = l1 / l2 from 0.4 to 1.6; tip positions uniform on the workspace annulus, either elbow branch with
  probability 1/2, tip velocity and acceleration isotropic zero-mean Gaussians (sigma per Table 2.4's
  categories). Links of other lengths keep Table 3.1's arm as uniform rods do (assumption, the thesis gives
  no scaling): each link keeps its mass per length (m_i = m_i(3.1) l_i / 0.3 m), its centroidal inertia
  scales with m l^2 (I_i = I_i(3.1) (l_i / 0.3 m)^3) and its centre of mass stays at mid-link.
- ``manipulability`` (E2): |det J| = l1 l2 |S2|, the Jacobian factor of the statistical kinematics.
- ``joint_space_categories`` (E6, §3.3): q uniform on [-pi, pi]^2, qd and qdd zero-mean Gaussians with the
  sigmas of Table 3.2's 16 categories (0.1 or 10 s^-1, s^-2); the Table 3.1 arm.
- ``speed_versus_acceleration`` (E7, §3.4): the task-space draws above on the Table 3.1 arm (mu = 1) with
  Table 3.3's 9 categories of (sigma_pd, sigma_pdd).

All use common random numbers: one set of standard variates per call, mapped for each arm or category, so
differences between rows are not sampling noise. The 2R MJCF has no friction (nor has the thesis's model), so
the friction part is zero.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import mujoco
import numpy as np

from armbench.analysis.statistics import PARTS, percentiles, torque_parts
from armbench.dynamics import RobotModel
from armbench.envs.kinematics import planar_2r as kinematics
from armbench.envs.plant import build_plant_spec
from armbench.envs.robots import get_robot
from armbench.envs.scenarios import get_scenario

TOTAL_LENGTH = 0.6  # m, l1 + l2 of the sweep (§2.4.2.1)
LINK_RATIOS = (0.4, 0.6, 0.8, 1.0, 1.2, 1.4, 1.6)
# Table 3.1 (link 1, link 2): length m, mass kg, centroidal inertia kg m^2.
TABLE_3_1 = {"length": (0.3, 0.3), "mass": (2.16, 1.68), "inertia": (0.01755, 0.01324)}
# Table 2.4 = Table 3.3 = Table 4.4: (sigma of the tip speed m/s, sigma of the tip acceleration m/s^2).
TABLE_3_3 = tuple((speed, acceleration) for speed in (0.1, 1.0, 10.0) for acceleration in (0.1, 1.0, 10.0))
# Table 3.2: (sigma qd1, sigma qd2 in s^-1, sigma qdd1, sigma qdd2 in s^-2), categories 1 to 16.
TABLE_3_2 = tuple(
    (a, b, c, d) for a in (0.1, 10.0) for b in (0.1, 10.0) for c in (0.1, 10.0) for d in (0.1, 10.0)
)
JOINTS = ("shoulder_joint", "elbow_joint")


@dataclass(frozen=True)
class ExperimentRow:
    """One arm or category of an experiment: its settings and the IP95 of each quantity, per joint.

    Attributes:
        settings: what distinguishes the row (link ratio, sigmas), by name.
        qd, qdd: IP95 of the joint velocities (rad/s) and accelerations (rad/s^2), shape (2,).
        torque: IP95 of each torque part of ``PARTS`` and of their sum "total", N m, each shape (2,).
    """

    settings: dict[str, float]
    qd: np.ndarray
    qdd: np.ndarray
    torque: dict[str, np.ndarray]


def table_3_1_arm() -> mujoco.MjModel:
    """Returns the compiled planar 2R MJCF (Table 3.1, centres of mass at mid-link)."""
    return build_plant_spec(get_robot("planar_2r"), get_scenario("nominal")).compile()


def link_lengths(ratio: float, total_length: float = TOTAL_LENGTH) -> tuple[float, float]:
    """Returns (l1, l2) with l1 / l2 = ratio and l1 + l2 = total_length, m."""
    if not ratio > 0:
        raise ValueError(f"the link ratio must be > 0, got {ratio!r}")
    return total_length * ratio / (1 + ratio), total_length / (1 + ratio)


def link_ratio_arm(ratio: float, total_length: float = TOTAL_LENGTH) -> mujoco.MjModel:
    """Returns the 2R MJCF with links (l1, l2) = ``link_lengths(ratio)``, scaled as uniform rods (module doc).

    The compiled model is edited in place of the MJCF: body and site positions, masses, inertias (the
    dynamics read only these), so the visual geoms keep Table 3.1's lengths.
    """
    model = copy.deepcopy(table_3_1_arm())
    lengths = link_lengths(ratio, total_length)
    for body, length, nominal in zip(("upper_arm_link", "forearm_link"), lengths, TABLE_3_1["length"], strict=True):
        scale = length / nominal
        index = model.body(body).id
        model.body_mass[index] *= scale
        model.body_inertia[index] *= scale**3
        model.body_ipos[index] = (length / 2, 0.0, 0.0)
    model.body_pos[model.body("forearm_link").id] = (lengths[0], 0.0, 0.0)
    model.site_pos[model.site("end_effector").id] = (lengths[1], 0.0, 0.0)
    mujoco.mj_setConst(model, mujoco.MjData(model))  # the derived constants (subtree masses, ...) follow
    return model


def standard_task_variates(count: int, seed: int) -> dict[str, np.ndarray]:
    """Returns the standard variates of ``count`` task-space draws: two uniforms, a branch sign, two normals."""
    rng = np.random.default_rng(seed)
    return {"area": rng.uniform(size=count), "angle": rng.uniform(-np.pi, np.pi, count),
            "elbow_down": rng.uniform(size=count) < 0.5, "speed": rng.standard_normal((count, 2)),
            "acceleration": rng.standard_normal((count, 2))}  # fmt: skip


def task_space_states(
    lengths: tuple[float, float], speed_sigma: float, acceleration_sigma: float, variates: dict[str, np.ndarray]
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Returns (q, qd, qdd), each (N, 2), of tip draws: p uniform on the annulus, either branch, Gaussian rates.

    p is uniform in area on (l1 - l2)^2 <= |p|^2 <= (l1 + l2)^2 (eq. 2.1); pd, pdd are isotropic Gaussians
    with the given sigmas (eqs. 2.2-2.3); q by eq. 4.11a on the drawn branch, qd, qdd by eqs. 4.11b-c.
    """
    l1, l2 = lengths
    inner, outer = (l1 - l2) ** 2, (l1 + l2) ** 2
    radius = np.sqrt(inner + variates["area"] * (outer - inner))
    p = np.column_stack([radius * np.cos(variates["angle"]), radius * np.sin(variates["angle"])])
    down = variates["elbow_down"][:, None]
    down_branch, up_branch = (kinematics.inverse_kinematics(p, elbow, lengths) for elbow in ("down", "up"))
    q = np.where(down, down_branch, up_branch)
    pd, pdd = speed_sigma * variates["speed"], acceleration_sigma * variates["acceleration"]
    qd, qdd = kinematics.inverse_rates(q, pd, pdd, lengths)
    return q, qd, qdd


def _row(settings: dict[str, float], model: RobotModel | None, q, qd, qdd) -> ExperimentRow:
    """Returns the row of one set of states (torques only if a model is given)."""
    torque: dict[str, np.ndarray] = {}
    if model is not None:
        parts, _ = torque_parts(model, q, qd, qdd)
        parts["total"] = sum(parts[p] for p in PARTS)
        torque = {part: percentiles(values)["ip95"] for part, values in parts.items()}
    return ExperimentRow(settings, percentiles(qd)["ip95"], percentiles(qdd)["ip95"], torque)


def link_ratio_kinematics(
    ratios: tuple[float, ...] = LINK_RATIOS, samples: int = 400_000, speed_sigma: float = 0.1,
    acceleration_sigma: float = 0.1, seed: int = 0,
) -> list[ExperimentRow]:
    """Returns, per link ratio, the IP95 of qd and qdd for task-space draws (E1; Table 2.4 category 1 default)."""
    variates = standard_task_variates(samples, seed)
    rows = []
    for ratio in ratios:
        q, qd, qdd = task_space_states(link_lengths(ratio), speed_sigma, acceleration_sigma, variates)
        rows.append(_row({"ratio": ratio}, None, q, qd, qdd))
    return rows


def link_ratio_torques(
    ratios: tuple[float, ...] = LINK_RATIOS, samples: int = 20_000, speed_sigma: float = 1.0,
    acceleration_sigma: float = 1.0, seed: int = 0,
) -> list[ExperimentRow]:
    """Returns, per link ratio, the IP95 of qd, qdd and of each torque part for task-space draws (Fig. 3.9's sigmas)."""
    variates = standard_task_variates(samples, seed)
    rows = []
    for ratio in ratios:
        q, qd, qdd = task_space_states(link_lengths(ratio), speed_sigma, acceleration_sigma, variates)
        rows.append(_row({"ratio": ratio}, RobotModel(link_ratio_arm(ratio), JOINTS), q, qd, qdd))
    return rows


def speed_versus_acceleration(
    categories: tuple[tuple[float, float], ...] = TABLE_3_3, samples: int = 20_000, seed: int = 0
) -> list[ExperimentRow]:
    """Returns, per (sigma_pd, sigma_pdd) category, the IP95 of qd, qdd and each torque part (E7, mu = 1)."""
    variates = standard_task_variates(samples, seed)
    model = RobotModel(table_3_1_arm(), JOINTS)
    rows = []
    for speed, acceleration in categories:
        q, qd, qdd = task_space_states(TABLE_3_1["length"], speed, acceleration, variates)
        rows.append(_row({"speed_sigma": speed, "acceleration_sigma": acceleration}, model, q, qd, qdd))
    return rows


def joint_space_categories(
    categories: tuple[tuple[float, float, float, float], ...] = TABLE_3_2, samples: int = 20_000, seed: int = 0
) -> list[ExperimentRow]:
    """Returns, per Table 3.2 category, the IP95 of each torque part for joint-space draws (E6)."""
    rng = np.random.default_rng(seed)
    q = rng.uniform(-np.pi, np.pi, (samples, 2))
    unit_speed, unit_acceleration = rng.standard_normal((samples, 2)), rng.standard_normal((samples, 2))
    model = RobotModel(table_3_1_arm(), JOINTS)
    rows = []
    for qd1, qd2, qdd1, qdd2 in categories:
        qd, qdd = unit_speed * (qd1, qd2), unit_acceleration * (qdd1, qdd2)
        settings = {"qd1_sigma": qd1, "qd2_sigma": qd2, "qdd1_sigma": qdd1, "qdd2_sigma": qdd2}
        rows.append(_row(settings, model, q, qd, qdd))
    return rows


def manipulability(ratios: tuple[float, ...], q2: np.ndarray, q1: float = 0.0) -> np.ndarray:
    """Returns |det J| of the tip Jacobian in the plane of motion, from MuJoCo, shape (len(ratios), len(q2)), m^2.

    J is ``mj_jacSite`` of the end-effector site restricted to the plane's x and z rows (Galhano's p1, p2).
    """
    result = np.zeros((len(ratios), len(q2)))
    jac_p = np.zeros((3, 2))
    for row, ratio in enumerate(ratios):
        model = link_ratio_arm(ratio)
        data = mujoco.MjData(model)
        site = model.site("end_effector").id
        for column, angle in enumerate(q2):
            data.qpos[:] = (q1, angle)
            mujoco.mj_kinematics(model, data)
            mujoco.mj_comPos(model, data)  # the Jacobian reads the dof motion axes (cdof)
            mujoco.mj_jacSite(model, data, jac_p, None, site)
            result[row, column] = abs(np.linalg.det(jac_p[[0, 2]]))
    return result
