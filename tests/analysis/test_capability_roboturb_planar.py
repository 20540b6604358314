"""The Roboturb's planar PRRR of Weihmann (2011) sec. 7.2-7.3, recomputed by the LP and checked in MuJoCo."""

import numpy as np
import pytest

from armbench.analysis.capability import CapabilityStudy, planar_direction
from armbench.analysis.capability_robots import get_capability_robot
from armbench.analysis.trajectory import trajectory_capability
from armbench.analysis.verification import verify
from armbench.analysis.wrench_lp import FREE, HELD, SecondaryActions
from armbench.envs.kinematics import roboturb_planar as kin

X = planar_direction(0.0)
# Tables 7.15/7.16 fit only a 6 N m wrist (tau_D = M_z + 0.05 F_para = -6.00 in three rows), not the
# 4 N m of eq. 7.62 (002_weihmann.md §4.12). This is the limit the tables imply.
IMPLIED_WRIST_LIMIT = {"d": 6.0}


@pytest.fixture(scope="module")
def study() -> CapabilityStudy:
    """The PRRR with the limits of eq. 7.62."""
    return CapabilityStudy(get_capability_robot("roboturb_planar"))


@pytest.mark.parametrize(
    "mode, rail, force",
    [("down", None, 61.89), ("down", 0.3, 50.0), ("down", 0.05, 40.21), ("up", 0.3, 31.96)],
    ids=["down_free_rail", "down_rail_0.3", "down_rail_0.05", "up_rail_0.3"],
)
def test_table_7_13_by_rail_position_and_elbow(study, mode, rail, force):
    """Table 7.13 at P = (0.7, 0.1) m, theta_P = 0, along +x: the rail free or pinned, elbow up or down."""
    best = study.search(X, modes=[mode], fixed=None if rail is None else {"rail": rail})
    # 0.1 N: the acceptance (the thesis's DE optimum 61.89 N is 0.01 N under the exact 61.8998 N).
    np.testing.assert_allclose(best.force, force, atol=0.1)
    if rail is None:
        np.testing.assert_allclose(best.redundancy["rail"], 0.2231, atol=1e-3)  # Table 7.12: L_A 0.2231 m
        np.testing.assert_allclose(best.actuator_forces["rail_joint"], 53.61, atol=0.01)  # F_A, unsaturated
        assert set(best.saturated) == {"b_joint", "c_joint"}
    assert verify(study, best).relative_error < 1e-3


def test_best_over_both_elbows_and_the_rail_is_elbow_down_61_89_n(study):
    """Sec. 7.2.2: searching both modes and the rail gives 61.89 N, elbow-down; the best elbow-up is 31.96 N."""
    best = study.search(X)
    np.testing.assert_allclose(best.force, 61.89, atol=0.1)
    assert best.mode == "down"
    np.testing.assert_allclose(best.by_mode["up"], 31.96, atol=0.1)


# Tables 7.15 (theta_P = 0, along x) and 7.16 (theta_P = pi/4, along pi/4): (index, F_dir, F_para, M_z,
# F_A, saturated); N, N m.
FREE_ACTIONS = {
    "F_dir": (HELD, HELD),
    "F_F_dir": (FREE, HELD),
    "M_F_dir": (HELD, FREE),
    "FM_F_dir": (FREE, FREE),
}
TABLE_7_15 = [
    ("F_dir", 61.89, 0.0, 0.0, 53.61, {"b", "c"}),
    ("F_F_dir", 62.91, -9.33, 0.0, 49.81, {"b", "c"}),
    ("M_F_dir", 71.91, 0.0, -4.38, 62.27, {"b", "c"}),
    ("FM_F_dir", 75.98, 6.16, -6.31, 68.88, {"b", "c", "d"}),
]
TABLE_7_16 = [
    ("F_dir", 37.18, 0.0, 0.0, 35.91, {"b"}),
    ("F_F_dir", 51.68, -31.83, 0.0, 58.16, {"b", "c"}),
    ("M_F_dir", 59.48, 0.0, -6.00, 57.45, {"b", "d"}),
    ("FM_F_dir", 64.98, 23.17, -7.15, 56.77, {"b", "c", "d"}),
]


@pytest.fixture(scope="module")
def wrist_6() -> CapabilityStudy:
    """The PRRR with the 6 N m wrist that Tables 7.15/7.16 imply."""
    return CapabilityStudy(get_capability_robot("roboturb_planar"), limits=IMPLIED_WRIST_LIMIT)


@pytest.mark.parametrize(
    "angle, row",
    [(0.0, row) for row in TABLE_7_15] + [(45.0, row) for row in TABLE_7_16],
    ids=[f"7.15_{r[0]}" for r in TABLE_7_15] + [f"7.16_{r[0]}" for r in TABLE_7_16],
)
def test_tables_7_15_and_7_16_free_secondary_actions_with_the_implied_6_n_m_wrist(wrist_6, angle, row):
    """Each index of Tables 7.15/7.16 with the rail and both elbows searched and |tau_D| <= 6 N m.

    The pose is P = (0.7, 0.1) m with theta_P = the force direction (the tool points along it, 7.2.3).
    F_dir within 0.1 N (the acceptance; the thesis's DE stops up to 0.04 N short); the secondary
    actions within 0.1 N or N m, F_A within 0.1 N. Only the F_F_dir row of Table 7.15 has a flat
    optimum in F_para (several postures give 62.91 N), so its F_para and F_A are checked against the
    thesis loosely, 0.5 N.
    """
    name, force, para, moment, rail_force, saturated = row
    force_bounds, moment_bounds = FREE_ACTIONS[name]
    best = wrist_6.search(
        planar_direction(angle),
        pose=[0.7, 0.1, np.radians(angle)],
        secondary=SecondaryActions(force=force_bounds, moment=moment_bounds),
    )
    np.testing.assert_allclose(best.force, force, atol=0.1, err_msg="F_dir")
    loose = 0.5 if (angle, name) == (0.0, "F_F_dir") else 0.1
    np.testing.assert_allclose(best.secondary_force, [para], atol=loose, err_msg="F_para")
    np.testing.assert_allclose(best.secondary_moment, [moment], atol=0.1, err_msg="M_z")
    np.testing.assert_allclose(best.actuator_forces["rail_joint"], rail_force, atol=loose, err_msg="F_A")
    assert {joint.removesuffix("_joint") for joint in best.saturated} == saturated
    assert verify(wrist_6, best).relative_error < 1e-3


def test_the_4_n_m_wrist_of_eq_7_62_does_not_reproduce_the_moment_rows(study):
    """With the stated |tau_D| <= 4 N m, ^M F_dir along x is 70.9 N, 1 N under Table 7.15's 71.91 N."""
    best = study.search(X, secondary=SecondaryActions(moment=FREE))
    assert best.force < 71.91 - 0.5 and "d_joint" in best.saturated


# Sec. 7.3: X_P = 0.7 m, Y_P from 0.1 to 0.5 m in 0.005 m steps, theta_P = 0, along +x, 0.5 s a step.
PATH_Y = np.round(np.arange(0.1, 0.5 + 1e-9, 0.005), 3)
PATH = np.column_stack([np.full_like(PATH_Y, 0.7), PATH_Y, np.zeros_like(PATH_Y)])


@pytest.mark.parametrize("mode, force, bottleneck", [("up", 30.96, 0.145), ("down", 27.32, 0.365)])
def test_section_7_3_trajectory_capability_per_elbow(study, mode, force, bottleneck):
    """Sec. 7.3: F_Traj = 30.96 N, elbow-up, as the pointwise optimum along the path.

    The pointwise optimum gives 30.96 N at Y = 0.145 m (up) and 27.32 N at 0.365 m (down). A is never
    saturated (L3864).

    Those are the thesis's numbers and they need the rail to jump 0.25 m in one step (0.5 m/s), past the
    0.2 m/s of Table 7.19, which the thesis says is respected (L3853): it is not (next test).
    """
    result = trajectory_capability(study, PATH, X, mode, step_time=0.5)
    np.testing.assert_allclose(result.force, force, atol=0.01)
    assert PATH_Y[result.bottleneck] == bottleneck
    rail = study.statics.actuator_names.index("rail")
    assert all(rail not in saturated for saturated in result.saturated)
    np.testing.assert_allclose(np.nanmax(result.speeds[:, 0]), 0.5, atol=1e-3)  # the 0.3 -> 0.05 m jump
    best = study.at(
        X, pose=PATH[result.bottleneck], mode=mode, redundancy={"rail": result.redundancy[result.bottleneck, 0]}
    )
    assert verify(study, best).relative_error < 1e-3


def test_section_7_3_with_the_speed_limits_enforced_f_traj_is_lower(study):
    """Sec. 7.3 with Table 7.19's speed limits enforced: F_Traj falls below the thesis's 30.96 N.

    Each step may move the joints 0.1 m, 2, 2.5, 2.5 rad (0.5 s); no joint exceeds its speed, and the
    elbow-up F_Traj is measured at 27.66 N (the rail can no longer jump to 0.05 m at Y = 0.145).
    """
    result = trajectory_capability(study, PATH, X, "up", speed_limits=kin.JOINT_SPEED_LIMITS, step_time=0.5)
    assert np.all(result.speeds <= kin.JOINT_SPEED_LIMITS * (1 + 1e-9))
    assert 0.0 < result.force < 30.96 - 0.5
