"""The 3-RRR family of Weihmann (2011) sec. 7.1, recomputed by the LP and checked in MuJoCo."""

import numpy as np
import pytest

from armbench.analysis.capability import CapabilityStudy, planar_direction
from armbench.analysis.capability_robots import THESIS_MODE_LETTERS, get_capability_robot
from armbench.analysis.polygon import capability_polygon, plot_polygon
from armbench.analysis.verification import verify
from armbench.analysis.wrench_lp import FREE, SecondaryActions
from armbench.envs.kinematics import parallel_3rrr as kin

X = planar_direction(0.0)
# Table 7.4 (L2595-2601): F_x by working mode at the home pose, N.
TABLE_7_4 = {"a": 46.46, "b": 46.46, "c": 33.57, "f": 33.57, "d": 44.77, "e": 44.77, "g": 26.28, "h": 26.28}


@pytest.fixture(scope="module")
def study() -> CapabilityStudy:
    """The 3-RRR, A actuated."""
    return CapabilityStudy(get_capability_robot("parallel_3rrr"))


def test_search_over_the_modes_finds_46_46_n_in_mode_a_with_a3_saturated(study):
    """Sec. 7.1.2: the best over all modes is 46.46 N (fitness 2.152336 = 100 / 46.4611), only A3 saturated."""
    best = study.search(X)
    # 1e-4 N: the best fitness of Table 7.23, 2.152336, fixes the thesis's optimum to 46.4611 +- 1e-5 N.
    np.testing.assert_allclose(best.force, 100 / 2.152336, atol=1e-4)
    assert best.mode in ("a", "b") and best.saturated == ("a3_joint",)
    for mode, force in best.by_mode.items():
        # 0.1 N: the acceptance; the thesis prints 0.01 N and Table 7.4's rows are its DE's optima.
        np.testing.assert_allclose(force, TABLE_7_4[mode], atol=0.1, err_msg=f"mode {mode}")
    verified = verify(study, best)
    assert verified.relative_error < 1e-3, verified


@pytest.mark.parametrize("mode", sorted(TABLE_7_4))
def test_table_7_4_force_of_each_working_mode(study, mode):
    """Table 7.4 per mode, within 0.1 N (in fact within 0.006 N), each verified in MuJoCo within 0.1 %."""
    best = study.at(X, mode=mode)
    np.testing.assert_allclose(best.force, TABLE_7_4[mode], atol=0.01)
    assert kin.mode_of(best.qpos[[1, 4, 6]]) == THESIS_MODE_LETTERS[mode]
    assert verify(study, best).relative_error < 1e-3


def test_table_7_3_posture_is_the_mode_a_optimum(study):
    """Table 7.3's joint angles are those of mode (a), and its torques those of the LP's optimum there."""
    best = study.at(X, mode="a")
    np.testing.assert_allclose(best.qpos[[0, 1, 3, 4, 5, 6]], [
        1.646562703315009, -2.245927855454739, 1.495029948068421, 2.245927862776900, -2.693760265245804,
        2.245927868024713], atol=1e-7)  # fmt: skip
    # 1e-6 N m: the printed torques carry the DE's residue (F = 46.46114 N from fitness 2.152336).
    np.testing.assert_allclose(
        [best.actuator_forces[f"a{i}_joint"] for i in (1, 2, 3)],
        [-0.488057119670404, -3.711942994239819, 4.2],
        atol=1e-5,
    )


def test_free_orientation_gives_46_35_n_at_minus_0_1097_rad(study):
    """Sec. 7.1.7, Table 7.8: mode (d), theta_p free in (-pi/2, pi/2): 46.35 N at theta_p = -0.1097 rad."""
    best = study.search(X, modes=["d"], free=["orientation"])
    np.testing.assert_allclose(best.force, 46.35, atol=0.01)
    np.testing.assert_allclose(best.pose[2], -0.1097, atol=1e-3)
    assert set(best.saturated) == {"a1_joint", "a3_joint"}
    assert verify(study, best).relative_error < 1e-3


def test_free_position_gives_56_87_n_on_the_box_edge(study):
    """Sec. 7.1.8, Table 7.9: mode (d), P in [0.2, 0.3] x [0.094, 0.194] m: 56.87 N at (0.200, 0.1706) m."""
    best = study.search(X, modes=["d"], free=["position"], box=((0.2, 0.3), (0.094, 0.194)))
    np.testing.assert_allclose(best.force, 56.87, atol=0.02)
    np.testing.assert_allclose(best.pose[:2], [0.2, 0.1706], atol=5e-4)
    assert verify(study, best).relative_error < 1e-3


def test_b_actuated_pushes_86_81_n_along_x_and_90_86_n_along_minus_0_2996_rad():
    """Table 7.10 (86.81 N pure x) and sec. 7.1.4 (F_app = 90.86 N at theta_F = -0.2996 rad, F_para -> 0)."""
    study = CapabilityStudy(get_capability_robot("parallel_3rrr", "b_actuated"))
    along_x = study.search(X, modes=["d"])
    np.testing.assert_allclose(along_x.force, 86.81, atol=0.01)
    theta_f = -0.299561902387001  # Table 7.5
    applied = study.search(planar_direction(np.degrees(theta_f)), modes=["d"], secondary=SecondaryActions(force=FREE))
    np.testing.assert_allclose(applied.force, 90.86, atol=0.01)
    # F_para is free yet comes out ~0 at the optimum direction (L2752); 0.05 N at the printed theta_F.
    np.testing.assert_allclose(applied.secondary_force, [0.0], atol=0.05)
    for best in (along_x, applied):
        assert verify(study, best).relative_error < 1e-3


def test_3rprr_at_table_7_7_extensions_with_b_drives_gives_106_1_n_with_the_torque_signs_flipped():
    """Sec. 7.1.6: 3-RPRR with B actuators, 106.1 N; Table 7.7's torque signs are inverted.

    At Table 7.7's extensions the LP gives 106.10 N with every torque of the opposite sign to the
    table's (the table's torques push -106.10 N: its signs are inverted, 002_weihmann.md §4.6), and D3
    the most loaded slider at 16.38 N (printed 16.05 N).
    """
    study = CapabilityStudy(get_capability_robot("parallel_3rrr", "3rprr_b_actuated"))
    extensions = {"d1": -0.049971552151669, "d2": -0.049999987214071, "d3": 0.016731282670597}
    best = study.at(X, mode="d", redundancy=extensions)
    np.testing.assert_allclose(best.force, 106.1, atol=0.01)
    table_7_7 = {"a1_joint": 4.199928786350950, "a3_joint": -4.199999114778899,
                 "b1_joint": -4.199997240080897, "b2_joint": 4.199575789830336}  # fmt: skip
    for joint, printed in table_7_7.items():
        np.testing.assert_allclose(best.actuator_forces[joint], -printed, atol=1e-3, err_msg=joint)
    sliders = [abs(best.actuator_forces[f"d{i}_joint"]) for i in (1, 2, 3)]
    assert np.argmax(sliders) == 2 and max(sliders) < 20.0
    assert verify(study, best).relative_error < 1e-3


def test_3rprr_legs_raise_mode_d_to_56_15_n_with_d1_at_its_stroke_end():
    """Sec. 7.1.5, Table 7.6: mode (d), L_D in [-0.05, 0.05] m: 56.15 N, A1 and A3 saturated, F_D1 = -18.04 N.

    Leg 2 carries no load at the optimum (tau_A2 = 0, L2925), so its slider is pinned at 0 and the scan
    covers d1 and d3 (a 2-D scan instead of the 3-D differential evolution, which finds the same).
    """
    study = CapabilityStudy(get_capability_robot("parallel_3rrr", "3rprr"))
    best = study.search(X, modes=["d"], fixed={"d2": 0.0})
    np.testing.assert_allclose(best.force, 56.15, atol=0.01)
    np.testing.assert_allclose(best.redundancy["d1"], -0.05, atol=1e-4)
    np.testing.assert_allclose(best.actuator_forces["d1_joint"], -18.04, atol=0.01)
    assert {"a1_joint", "a3_joint"} <= set(best.saturated)
    verified = verify(study, best)
    assert verified.relative_error < 1e-3
    # The held sliders carry nothing on top of the computed slider forces: those are the equilibrium's.
    np.testing.assert_allclose(list(verified.held_forces.values()), 0.0, atol=1e-5)


def test_capability_polygon_in_mode_d_has_the_60_degree_symmetry_of_the_robot():
    """Fig. 7.5: mode (d), every 2 degrees; the polygon repeats every 60 degrees.

    The base and the platform are equilateral and the limits symmetric, so turning the robot by 120
    degrees and reversing the torques (F -> -F) map it onto itself: F_dir(theta) = F_dir(theta + 60 deg).
    F_dir(0) = 44.77 N (Table 7.4, mode d).
    """
    polygon = capability_polygon(CapabilityStudy(get_capability_robot("parallel_3rrr")), modes=["d"])
    np.testing.assert_allclose(polygon.forces[0], 44.77, atol=0.01)
    np.testing.assert_allclose(polygon.forces, np.roll(polygon.forces, 30), rtol=1e-9)
    assert 40.0 < polygon.forces.min() < polygon.forces.max() < polygon.forces[0] * 1.05


def test_polygon_plot_is_written(tmp_path):
    """A coarse polygon is drawn to a PNG without a display (Agg)."""
    polygon = capability_polygon(CapabilityStudy(get_capability_robot("parallel_3rrr")), step=30.0, modes=["d"])
    path = plot_polygon(polygon, tmp_path / "polygon.png")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and path.stat().st_size > 10_000
