"""Weihmann (2011) ch. 4: the planar RR and the RRRR reduced to an RRR, recomputed and checked in MuJoCo."""

from pathlib import Path

import numpy as np
import pytest

from armbench.analysis.capability import CapabilityStudy, planar_direction
from armbench.analysis.capability_robots import CapabilityRobot, Redundancy
from armbench.analysis.posture_statics import TaskFrame
from armbench.analysis.verification import verify
from armbench.analysis.wrench_lp import FREE, SecondaryActions

# Planar serial arms in the x-y plane, hinges about z, unit-gear motors with the thesis's limits. The
# masses only let MuJoCo step the held arm; gravity is off in the statics and in tool_wrench.
ARM = """
<mujoco model="{name}">
  <worldbody>
    {bodies}
  </worldbody>
  <actuator>
    {motors}
  </actuator>
</mujoco>
"""
LINK = """<body name="{joint}_link" pos="{offset} 0 0">
      <joint name="{joint}_joint" axis="0 0 1"/>
      <inertial pos="{half} 0 0" mass="1" diaginertia="1e-3 1e-2 1e-2"/>"""


def arm_xml(name: str, lengths: list[float], limits: list[float]) -> str:
    """Returns the MJCF of a planar serial arm with joints a, b, c, ... and the tool site at its tip."""
    joints = "abcd"[: len(lengths)]
    bodies, offset = "", 0.0
    for joint, length in zip(joints, lengths, strict=True):
        bodies += LINK.format(joint=joint, offset=offset, half=length / 2)
        offset = length
    bodies += f'<site name="end_effector" pos="{offset} 0 0"/>' + "</body>" * len(lengths)
    motors = "".join(
        f'<motor name="{j}" joint="{j}_joint" gear="1" ctrlrange="{-limit} {limit}"/>'
        for j, limit in zip(joints, limits, strict=True)
    )
    return ARM.format(name=name, bodies=bodies, motors=motors)


def two_link_ik(base: np.ndarray, angle: float, tip: np.ndarray, l1: float, l2: float, elbow: str) -> tuple:
    """Returns (theta relative to ``angle``, elbow angle) of a 2R chain from ``base`` to ``tip``.

    Elbow-up is a negative elbow angle (Weihmann L1485: -pi < theta_C < 0).
    """
    delta = np.asarray(tip) - base
    cos_elbow = np.clip((delta @ delta - l1**2 - l2**2) / (2 * l1 * l2), -1.0, 1.0)
    elbow_angle = (-1.0 if elbow == "up" else 1.0) * np.arccos(cos_elbow)
    absolute = np.arctan2(delta[1], delta[0]) - np.arctan2(l2 * np.sin(elbow_angle), l1 + l2 * np.cos(elbow_angle))
    return absolute - angle, elbow_angle


@pytest.fixture(scope="module")
def rr(tmp_path_factory) -> CapabilityStudy:
    """The RR of L1447: a1 = a2 = sqrt(2)/2 m, tau_A <= 30, tau_B <= 10 N m, at theta_A = 0, theta_B = pi/4."""
    path = Path(tmp_path_factory.mktemp("rr")) / "rr.xml"
    path.write_text(arm_xml("rr", [np.sqrt(2) / 2] * 2, [30.0, 10.0]))
    robot = CapabilityRobot(
        name="rr",
        variant=None,
        model_path=path,
        # A point contact at the tip: two joints balance Fx and Fy (eq. 4.2).
        frame=TaskFrame("world", ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0)), ()),
        pose_coordinates=("x", "y"),
        home_pose=np.array([np.sqrt(2) / 2 + 0.5, 0.5]),
        orientation_index=None,
        modes=("fig_4_5",),
        redundancy=(),
        posture=lambda pose, mode, values: np.array([0.0, np.pi / 4]),
        mode_aliases={},
    )
    return CapabilityStudy(robot)


def rrr_robot(path: Path) -> CapabilityRobot:
    """The RRR of ch. 4.2.2 from its MJCF: tip D = (1.2, 1.2) m, redundant coordinate theta_A.

    The thesis sweeps theta_A over 0..90 degrees; the posture follows from the 2R chain B-C-D
    (0.8 m, 0.4 m) in the elbow mode.
    """

    def posture(pose: np.ndarray, mode: str, values: np.ndarray) -> np.ndarray:
        theta_a = values[0]
        base = 1.2 * np.array([np.cos(theta_a), np.sin(theta_a)])
        theta_b, theta_c = two_link_ik(base, theta_a, pose, 0.8, 0.4, mode)
        return np.array([theta_a, theta_b, theta_c])

    return CapabilityRobot(
        name="rrr",
        variant=None,
        model_path=path,
        frame=TaskFrame.planar(),
        pose_coordinates=("x", "y"),
        home_pose=np.array([1.2, 1.2]),
        orientation_index=None,
        modes=("up", "down"),
        redundancy=(Redundancy("theta_a", "a_joint", (0.0, np.pi / 2)),),
        posture=posture,
        mode_aliases={},
        # Welded at D, the three joints have no self-motion: theta_A is redundant only for the position.
        self_motion=(),
    )


@pytest.fixture(scope="module")
def rrr(tmp_path_factory) -> CapabilityStudy:
    """The RRR of Sim 01 (L1514-1537): 1.2, 0.8, 0.4 m; |tau| <= 10, 3, 1 N m."""
    path = Path(tmp_path_factory.mktemp("rrr")) / "rrr.xml"
    path.write_text(arm_xml("rrr", [1.2, 0.8, 0.4], [10.0, 3.0, 1.0]))
    return CapabilityStudy(rrr_robot(path))


def test_rr_pushes_20_n_along_y_limited_by_joint_b(rr):
    """L1447: F_y,max = 20 N with F_x = 0, joint B critical; verified in MuJoCo within 0.1 %."""
    best = rr.at(planar_direction(90.0))
    # 0.01 N: the thesis's value is exact (tau_Bmax / (a2 cos pi/4) = 10 / 0.5).
    np.testing.assert_allclose(best.force, 20.0, atol=0.01)
    assert best.saturated == ("b_joint",)
    assert verify(rr, best).relative_error < 1e-3


def test_rr_joint_a_alone_would_allow_24_8_n(rr):
    """Eq. 4.3 / L1447: joint A's limit alone (B unlimited) gives 30 / (a1 + a2 cos 45 deg) = 24.8 N."""
    only_a = CapabilityStudy(rr.robot, limits={"b": 1e9})
    best = only_a.at(planar_direction(90.0))
    # 0.05 N: printed to 0.1 N ("24,8"); exact 24.853 N.
    np.testing.assert_allclose(best.force, 24.8, atol=0.06)
    assert best.saturated == ("a_joint",)


def test_rr_with_free_fx_pushes_42_4_n_when_the_resultant_passes_through_joint_b(rr):
    """L1454 / Fig. 4.6: with F_x free and the resultant through joint B (tau_B = 0), F_y = 42.4 N.

    The thesis's "free F_x" case is this composition, tau_B pinned at 0, and the LP reproduces it
    with B's limit set to 0. It is not the optimum with F_x free (next test).
    """
    through_b = CapabilityStudy(rr.robot, limits={"b": 0.0})
    best = through_b.at(planar_direction(90.0), secondary=SecondaryActions(force=FREE))
    # 0.05 N: printed as "aproximadamente 42,4 N"; exact 30 / (a1 cos 45 deg) = 42.43 N.
    np.testing.assert_allclose(best.force, 42.4, atol=0.05)
    # F_x of the same magnitude, so that the resultant passes through B (L1449).
    np.testing.assert_allclose(best.secondary_force, [-best.force], rtol=1e-9)
    assert "a_joint" in best.saturated
    assert verify(through_b, best).relative_error < 1e-3


def test_rr_with_free_fx_and_both_joints_pushes_56_6_n(rr):
    """^F F_y with both limits: tau = J^T F gives tau_A = 0.7071 F_y + tau_B, so F_y = (30 + 10) / 0.7071.

    By hand from eq. 4.1 at theta_A = 0, theta_B = pi/4: tau_A = -0.5 F_x + 1.2071 F_y and tau_B =
    -0.5 F_x + 0.5 F_y; F_x free eliminates to tau_A - tau_B = 0.7071 F_y, largest at tau_A = 30,
    tau_B = -10 N m: 56.57 N, a third more than the thesis's 42.4 N with tau_B = 0.
    """
    best = rr.at(planar_direction(90.0), secondary=SecondaryActions(force=FREE))
    np.testing.assert_allclose(best.force, 40.0 / np.sqrt(0.5), rtol=1e-9)
    assert set(best.saturated) == {"a_joint", "b_joint"}
    assert verify(rr, best).relative_error < 1e-3


# Table 4.1 (L1550-1556), Sim 01, elbow-up, F_x only at D: theta_A (deg) and the printed joint torques
# (N m). The printed F_x is tau_A / -Y_D = -tau_A / 1.2 (J's first column is (-Y_D, X_D, 1), eq. 4.7).
TABLE_4_1 = {
    0: (-3.12, -3.00, -1.00, {"b_joint", "c_joint"}),
    10: (-3.72, -3.00, -0.76, {"b_joint"}),
    20: (-4.56, -3.00, -0.21, {"b_joint"}),
    30: (-6.12, -3.00, 0.89, {"b_joint"}),
    40: (-3.36, -1.20, 1.00, {"c_joint"}),
    50: (-3.12, -0.72, 1.00, {"c_joint"}),
    60: (-3.12, -0.41, 1.00, {"c_joint"}),
    70: (-3.24, -0.19, 1.00, {"c_joint"}),
    80: (-3.96, -0.06, 1.00, {"c_joint"}),
    90: (-10.0, -0.0, 0.0, {"a_joint"}),
}


@pytest.mark.parametrize("theta_a", sorted(TABLE_4_1))
def test_rrr_reproduces_table_4_1_row_by_row(rrr, theta_a):
    """Each theta_A of Table 4.1: F_x, the critical joints (bold in the thesis) and tau_B, tau_C.

    The thesis raised F_x in 0.1 N steps until a joint passed its limit, so each printed F_x is the
    first step past the exact optimum: it lies in (exact, exact + 0.1] N (the reference,
    002_weihmann.md §4.1; e.g. 2.50 -> 2.6, 5.00 -> 5.1). At 90 degrees the thesis prints tau_A =
    -10.0, i.e. the exact 8.33 N. tau_B, tau_C are printed to 0.01 N m at the stepped force, which
    moves an unsaturated torque by up to 4 % of its value: 0.05 N m.
    """
    tau_a, tau_b, tau_c, critical = TABLE_4_1[theta_a]
    best = rrr.at(planar_direction(0.0), mode="up", redundancy={"theta_a": np.radians(theta_a)})
    printed = -tau_a / 1.2
    if theta_a == 90:
        np.testing.assert_allclose(best.force, printed, atol=0.005)
    else:
        assert best.force < printed <= best.force + 0.1 + 1e-9, (best.force, printed)
    assert set(best.saturated) == critical
    np.testing.assert_allclose(
        [best.actuator_forces["b_joint"], best.actuator_forces["c_joint"]], [tau_b, tau_c], atol=0.05
    )
    assert verify(rrr, best).relative_error < 1e-3


def test_rrr_best_posture_over_theta_a_is_the_aligned_one_at_90_degrees(rrr):
    """L1548: the global maximum over theta_A is 8.33 N, at 90 degrees (B, C, D aligned), limited by A.

    tau_A = -Y_D F_x whatever theta_A, so A caps F_x at 10 / 1.2 N everywhere; near 90 degrees B and C
    carry little and A is the critical joint over a flat top (from ~89 degrees), where the search lands.
    """
    best = rrr.search(planar_direction(0.0), modes=["up"])
    np.testing.assert_allclose(best.force, 10.0 / 1.2, atol=1e-6)
    assert best.saturated == ("a_joint",) and best.redundancy["theta_a"] > np.radians(80.0)
    assert verify(rrr, best).relative_error < 1e-3


def test_rrr_elbow_down_second_best_is_7_n_at_40_degrees(rrr):
    """L1629-1631: elbow-down, theta_A = 40 deg gives 7.0 N, +40 % over elbow-up's local 5.0 N at 30 deg."""
    down = rrr.at(planar_direction(0.0), mode="down", redundancy={"theta_a": np.radians(40.0)})
    up = rrr.at(planar_direction(0.0), mode="up", redundancy={"theta_a": np.radians(30.0)})
    # 0.01 N: "7 N" is the exact 6.999 N; the up value is the exact optimum behind the printed 5.1.
    np.testing.assert_allclose([down.force, up.force], [7.0, 5.0], atol=0.01)


def test_rrr_with_all_limits_at_10_n_m_pushes_8_33_n_at_every_theta_a(tmp_path):
    """Sim 02 (L1569-1573): |tau| <= 10 N m everywhere; F_x = 10 / 1.2 = 8.33 N ("8,4"), joint A critical."""
    path = tmp_path / "rrr10.xml"
    path.write_text(arm_xml("rrr10", [1.2, 0.8, 0.4], [10.0, 10.0, 10.0]))
    study = CapabilityStudy(rrr_robot(path))
    for theta_a in range(0, 91, 10):
        best = study.at(planar_direction(0.0), mode="up", redundancy={"theta_a": np.radians(theta_a)})
        np.testing.assert_allclose(best.force, 10.0 / 1.2, atol=1e-6, err_msg=f"theta_A {theta_a}")
        assert "a_joint" in best.saturated
