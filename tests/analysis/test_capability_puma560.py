"""The PUMA 560's capability (a spatial arm) against the Jacobian-transpose closed form and MuJoCo.

With the moment and the perpendicular force held at zero, a serial arm's joint torques are
tau = J^T(q) [F d; 0] = F J_v(q)^T d, so the largest F within symmetric limits is the ratio test
F = min_i tau_max_i / |(J_v^T d)_i|. The reference below computes it from MuJoCo's mj_jacSite and
the MJCF's ctrlrange on a model of its own, without the LP, the statics projection or the IK.
"""

import json

import mujoco
import numpy as np
import pytest

from armbench.analysis.capability import CapabilityStudy
from armbench.analysis.capability_robots import PUMA_MODES, get_capability_robot
from armbench.analysis.verification import verify
from armbench.analysis.wrench_lp import FREE, SecondaryActions
from armbench.cli import main
from armbench.envs.kinematics import puma560

ROBOT = get_capability_robot("puma560")
MODEL = mujoco.MjModel.from_xml_path(str(ROBOT.model_path))
# Postures off the home key too: every joint turned, the wrist away from its singularity.
POSTURES = {
    "home": MODEL.key("home").qpos.copy(),
    "turned": np.array([0.4, 0.3, -2.2, 0.5, 0.9, -0.7]),
    "left": np.array([2.6, 2.1, 0.3, -0.8, -1.1, 1.2]),
}
DIRECTIONS = [(1.0, 0.0, 0.0), (0.0, 0.0, -1.0), (0.3, -0.8, 0.5)]


@pytest.fixture(scope="module")
def study() -> CapabilityStudy:
    """The PUMA 560's study, shared (loading the model is the slow part)."""
    return CapabilityStudy(ROBOT)


def site_pose(q: np.ndarray) -> np.ndarray:
    """Returns the tool site's pose in the study's coordinates (x, y, z, rotation row by row) from MuJoCo."""
    data = mujoco.MjData(MODEL)
    data.qpos[:] = q
    mujoco.mj_kinematics(MODEL, data)
    return np.r_[data.site("end_effector").xpos, data.site("end_effector").xmat]


def closed_form(q: np.ndarray, direction: np.ndarray) -> float:
    """Returns min_i tau_max_i / |(J_v^T d)_i| at q, from mj_jacSite and the ctrlrange (module docstring)."""
    data = mujoco.MjData(MODEL)
    data.qpos[:] = q
    mujoco.mj_kinematics(MODEL, data)
    mujoco.mj_comPos(MODEL, data)
    jacp, jacr = np.zeros((3, MODEL.nv)), np.zeros((3, MODEL.nv))
    mujoco.mj_jacSite(MODEL, data, jacp, jacr, MODEL.site("end_effector").id)
    unit = np.asarray(direction) / np.linalg.norm(direction)
    torques = np.vstack([jacp, jacr]).T @ np.r_[unit, 0.0, 0.0, 0.0]
    limits = MODEL.actuator_ctrlrange[:, 1]  # symmetric, actuator i drives joint i with gear 1
    assert np.allclose(MODEL.actuator_ctrlrange[:, 0], -limits) and np.all(MODEL.actuator_gear[:, 0] == 1.0)
    moving = np.abs(torques) > 1e-12
    return float(np.min(limits[moving] / np.abs(torques[moving])))


@pytest.mark.parametrize("posture", POSTURES)
@pytest.mark.parametrize("direction", DIRECTIONS)
def test_lp_equals_the_jacobian_transpose_closed_form_and_mujoco(study, posture, direction):
    """The LP at a posture (its own branch) gives the closed-form force; MuJoCo's held tool agrees within 0.1 %."""
    q = POSTURES[posture]
    mode = "-".join(puma560.branch_of(q))
    capability = study.at(np.array(direction), pose=site_pose(q), mode=mode)
    reference = closed_form(q, np.array(direction))
    assert capability.force == pytest.approx(reference, rel=1e-9)
    assert capability.secondary_moment == pytest.approx(np.zeros(3), abs=1e-9 * reference)
    check = verify(study, capability)
    assert check.relative_error < 1e-3
    assert check.force == pytest.approx(reference, rel=1e-3)
    assert check.wrench[3:] == pytest.approx(np.zeros(3), abs=1e-3 * reference)


def within_joint_ranges(q: np.ndarray) -> bool:
    """Returns True when every angle of q, give or take whole turns, lies in its MJCF joint range."""
    low, high = MODEL.jnt_range[:, 0], MODEL.jnt_range[:, 1]
    return all(any(lo <= angle + 2 * np.pi * k <= hi for k in range(-2, 3))
               for angle, lo, hi in zip(q, low, high, strict=True))  # fmt: skip


def test_home_pose_is_the_tool_pose_at_the_home_key_and_the_search_takes_the_best_reachable_branch(study):
    """Home = the site's pose at the home key; the answer is the best branch within the joints' ranges.

    At home the best branch overall needs the shoulder beyond its range: it is not the answer.
    """
    assert ROBOT.home_pose == pytest.approx(site_pose(POSTURES["home"]), abs=1e-12)
    direction = np.array([1.0, 0.0, 0.0])
    best = study.search(direction)
    branches = puma560.inverse_kinematics_all(ROBOT.home_pose[:3], ROBOT.home_pose[3:].reshape(3, 3))
    references = {"-".join(branch): closed_form(q, direction) for branch, q in branches.items()}
    reachable = {mode: force for mode, force in references.items()
                 if within_joint_ranges(branches[tuple(mode.split("-"))])}  # fmt: skip
    assert set(best.by_mode) == set(PUMA_MODES) == set(references)
    assert 0 < len(reachable) < len(references)  # some branches of home are beyond the joint limits
    assert max(references.values()) > max(reachable.values())  # and one of them would be the best
    assert best.force == pytest.approx(max(reachable.values()), rel=1e-9)
    assert references[best.mode] == pytest.approx(best.force, rel=1e-9)
    assert all(best.by_mode[mode] == -np.inf for mode in set(references) - set(reachable))


def test_a_free_moment_uses_the_wrist_and_is_verified(study):
    """Releasing the moment can only raise the force; MuJoCo measures the LP's wrench within 0.1 %."""
    direction = np.array([0.0, 0.0, -1.0])
    held = study.at(direction, mode="right-up-flip")
    free = study.at(direction, mode="right-up-flip", secondary=SecondaryActions(moment=FREE))
    assert free.force > held.force
    check = verify(study, free)
    assert check.relative_error < 1e-3
    assert check.wrench[3:] == pytest.approx(free.secondary_moment, abs=1e-3 * free.force)


def test_cli_takes_a_vector_direction_and_reports_the_unit_vector(capsys):
    """--direction x,y,z is normalised; the JSON's direction is the unit vector, the force verified."""
    assert main(["capability", "puma560", "--direction", "0,0,-2", "--mode", "right-up-flip", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["direction"] == [0.0, 0.0, -1.0]
    assert result["force"] == pytest.approx(closed_form(POSTURES["home"], np.array([0.0, 0.0, -1.0])), rel=1e-9)
    assert result["verification_error"] < 1e-3


@pytest.mark.parametrize(
    "direction, message",
    [
        ("0,0,0", "--direction on puma560 must be a non-zero finite vector x,y,z (e.g. 0,0,-1), got 0,0,0"),
        ("30", "--direction on puma560 must be a non-zero finite vector x,y,z"),
        ("1,0", "--direction on puma560 must be a non-zero finite vector x,y,z (e.g. 0,0,-1), got 1,0"),
        ("1,inf,0", "argument --direction: must be degrees or a vector x,y,z of finite numbers, got '1,inf,0'"),
    ],
)
def test_a_bad_direction_vector_is_a_one_line_error(capsys, direction, message):
    """Exit status 2 and one line that names the bad direction."""
    assert main(["capability", "puma560", "--direction", direction]) == 2
    error = capsys.readouterr().err
    assert message in error and error.count("\n") == 1, error


def test_a_planar_robot_refuses_a_vector_direction(capsys):
    """A planar robot's direction stays an angle in degrees."""
    assert main(["capability", "planar_2r", "--direction", "1,0,0"]) == 2
    assert "--direction on planar_2r is a finite angle in degrees, got 1,0,0" in capsys.readouterr().err
