"""Wrenches on a holder, measured in MuJoCo: Weihmann's tables, closed-form statics, a 3R arm."""

from pathlib import Path

import mujoco
import numpy as np
import pytest
from thesis_tables import TABLE_7_3, TABLE_7_5, TABLE_7_6

from armbench.envs.kinematics import parallel_3rrr as kin
from armbench.envs.statics import ToolWrench, tool_wrench

FOLDER = Path(__file__).resolve().parents[2] / "armbench" / "assets" / "parallel_3rrr"
# The 3-RPRR's prismatic joints: held at the tabulated extensions, as in the thesis.
SLIDERS = ("d1_joint", "d2_joint", "d3_joint")

# A planar 3R arm (the thesis's RRR of §4.2.2 in miniature): 0.3 m, 0.2 m, then the tool 0.1 m on.
THREE_LINK_ARM = """
<mujoco model="three_link_arm">
  <option timestep="0.001"/>
  <worldbody>
    <body name="upper_link">
      <joint name="shoulder_joint" axis="0 0 1"/>
      <inertial pos="0.15 0 0" mass="1" diaginertia="1e-3 1e-2 1e-2"/>
      <body name="fore_link" pos="0.3 0 0">
        <joint name="elbow_joint" axis="0 0 1"/>
        <inertial pos="0.1 0 0" mass="0.5" diaginertia="1e-3 5e-3 5e-3"/>
        <body name="hand_link" pos="0.2 0 0">
          <joint name="wrist_joint" axis="0 0 1"/>
          <inertial pos="0.05 0 0" mass="0.2" diaginertia="1e-4 5e-4 5e-4"/>
          <site name="end_effector" pos="0.1 0 0"/>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="shoulder" joint="shoulder_joint" gear="1" ctrlrange="-10 10"/>
    <motor name="elbow" joint="elbow_joint" gear="1" ctrlrange="-10 10"/>
    <motor name="wrist" joint="wrist_joint" gear="1" ctrlrange="-10 10"/>
  </actuator>
</mujoco>
"""


def qpos_3rrr(table: dict) -> np.ndarray:
    """Returns the 3-RRR tree qpos of a table's posture (theta_c1 from phi = 0)."""
    a, b = table["theta_a"], table["theta_b"]
    return np.array([a[0], b[0], -a[0] - b[0], a[1], b[1], a[2], b[2]])


def planar(held: ToolWrench) -> np.ndarray:
    """Returns the in-plane wrench (Fx, Fy, Mz) on the holder, shape (3,), N and N m."""
    return np.r_[held.force[:2], held.moment[2]]


def test_table_7_3_torques_push_the_held_platform_with_46_46_n_along_x():
    """Weihmann §7.1.2: F = (46.46, 0) N and Mz = 0, from tau_A alone, on the held platform.

    The best fitness 2.152336 = 100 / F fixes F = 46.46114 N to +-1e-5 N; the weld lets the
    platform yield 3e-10 m, which changes F by < 1e-6 N, so 2e-4 N is ample. Fy, Mz: the posture
    closes to 3e-9 m, worth ~1e-6 N.
    """
    held = tool_wrench(FOLDER / "parallel_3rrr.xml", qpos_3rrr(TABLE_7_3), ctrl=TABLE_7_3["tau_a"])
    fx, fy, mz = planar(held)
    np.testing.assert_allclose(fx, 100 / 2.152336, atol=2e-4, err_msg="Fx")
    np.testing.assert_allclose([fy, mz], 0.0, atol=1e-5, err_msg="Fy, Mz")
    np.testing.assert_allclose(
        [held.force[2], *held.moment[:2]], 0.0, atol=1e-12, err_msg="no out-of-plane wrench"
    )
    assert held.max_speed < 1e-9 and held.site_offset < 1e-8, held


def test_table_7_5_torques_with_b_actuators_give_90_86_n_along_minus_0_2996_rad():
    """Weihmann §7.1.4: F_app = 90.86 N along theta_F = -0.2996 rad, F_para = 0, Mz = 0.

    F_app is printed to 0.01 N. The printed theta_F and the direction of the force of the printed
    torques differ by 1.2e-4 rad (the optimiser's tolerance), i.e. F_para = -0.011 N: 0.02 N.
    """
    ctrl = np.r_[TABLE_7_5["tau_a"], TABLE_7_5["tau_b"]]
    held = tool_wrench(FOLDER / "parallel_3rrr_b_actuated.xml", qpos_3rrr(TABLE_7_5), ctrl=ctrl)
    fx, fy, mz = planar(held)
    theta_f = TABLE_7_5["theta_f"]
    np.testing.assert_allclose(
        fx * np.cos(theta_f) + fy * np.sin(theta_f), 90.86, atol=5e-3, err_msg="F_app"
    )
    np.testing.assert_allclose(
        -fx * np.sin(theta_f) + fy * np.cos(theta_f), 0.0, atol=2e-2, err_msg="F_para"
    )
    np.testing.assert_allclose(mz, 0.0, atol=1e-4, err_msg="Mz")
    assert held.max_speed < 1e-9, held


def test_table_7_6_3rprr_pushes_with_56_15_n_and_its_held_sliders_carry_the_required_forces():
    """Weihmann §7.1.5: tau_A of Table 7.6 give Fx = 56.15 N; D1 must carry -18.04 N.

    The sliders are held at the tabulated extensions and MuJoCo reports the force each hold
    carries. Fx, Fy, F_D1: printed to 0.01 N, and the posture closes only to 2e-6 m (Fy = 3 mN).
    Against the closed-form slider forces at the same, unclosed posture: MuJoCo pulls the loops
    shut, which moves the forces by 7e-5 N, so 2e-4 N.
    """
    extension = TABLE_7_6["extension"]
    a, b = TABLE_7_6["theta_a"], TABLE_7_6["theta_b"]
    qpos = np.array(
        [a[0], extension[0], b[0], -a[0] - b[0], a[1], extension[1], b[1], a[2], extension[2], b[2]]
    )
    ctrl = np.r_[TABLE_7_6["tau_a"], np.zeros(3)]
    held = tool_wrench(FOLDER / "parallel_3rprr.xml", qpos, ctrl=ctrl, held_joints=SLIDERS)
    np.testing.assert_allclose(held.force[0], 56.15, atol=1e-2, err_msg="Fx")
    np.testing.assert_allclose(planar(held)[1:], 0.0, atol=5e-3, err_msg="Fy, Mz")
    slider_forces = [held.held_forces[joint] for joint in SLIDERS]
    np.testing.assert_allclose(slider_forces[0], -18.04, atol=5e-3, err_msg="F_D1")
    required = kin.statics(
        kin.HOME_POSE, TABLE_7_6["theta_a"], TABLE_7_6["tau_a"], extension=extension
    )
    np.testing.assert_allclose(
        slider_forces, required.prismatic_forces, atol=2e-4, err_msg="closed-form F_D"
    )
    assert held.max_speed < 1e-9, held


@pytest.mark.parametrize(
    "name, b_actuated, rprr",
    [
        ("parallel_3rrr.xml", False, False),
        ("parallel_3rrr_b_actuated.xml", True, False),
        ("parallel_3rprr.xml", False, True),
        ("parallel_3rprr_b_actuated.xml", True, True),
    ],
)
def test_held_wrench_matches_the_closed_form_leg_statics(name, b_actuated, rprr):
    """At random postures, modes and torques, MuJoCo's weld force equals the closed-form statics.

    The two are independent (MuJoCo's constraint solver versus each leg's 2x2 moment balance);
    the weld yields ~1e-10 m under these loads, so they agree to 1e-5 N on forces of ~10-100 N,
    and so do the 3-RPRR's slider holds.
    """
    rng = np.random.default_rng(8)
    for mode in ["mmm", "mpp", "pmm"]:
        pose = kin.HOME_POSE + rng.uniform([-0.03, -0.03, -0.3], [0.03, 0.03, 0.3])
        extension = rng.uniform(-0.04, 0.04, 3) if rprr else None
        legs = kin.inverse_kinematics(pose, mode, extension)
        tau_a = rng.uniform(-4.2, 4.2, 3)
        tau_b = rng.uniform(-4.2, 4.2, 3) if b_actuated else None
        expected = kin.statics(pose, legs.theta_a, tau_a, tau_b, extension)
        message = f"{name}, mode {mode}, pose {pose}"
        if rprr:
            qpos = kin.qpos_from_pose_3rprr(pose, mode, extension)
            ctrl = np.r_[tau_a, np.zeros(3)] if tau_b is None else np.r_[tau_a, np.zeros(3), tau_b]
            held = tool_wrench(FOLDER / name, qpos, ctrl=ctrl, held_joints=SLIDERS)
            np.testing.assert_allclose(
                [held.held_forces[joint] for joint in SLIDERS],
                expected.prismatic_forces,
                atol=1e-5,
                err_msg=message,
            )
        else:
            qpos = kin.qpos_from_pose(pose, mode)
            ctrl = tau_a if tau_b is None else np.r_[tau_a, tau_b]
            held = tool_wrench(FOLDER / name, qpos, ctrl=ctrl)
        np.testing.assert_allclose(planar(held), expected.wrench, atol=1e-5, err_msg=message)


def test_held_wrench_of_a_serial_arm_solves_weihmanns_rrr_statics():
    """The same measurement on a 3R arm's tool: tau = J^T (Fx, Fy, Mz), Weihmann eqs. B.6 and D.40.

    J = [[-Y_P, Y_B - Y_P, Y_C - Y_P], [X_P, X_P - X_B, X_P - X_C], [1, 1, 1]] with the joints A, B,
    C and the tool point P in the base frame. Exact statics: only the weld's ~1e-10 m yield differs.
    The torques go in once as actuator controls and once as joint forces (gear 1: the same).
    """
    spec = mujoco.MjSpec.from_string(THREE_LINK_ARM)
    q, tau = np.array([0.4, 1.1, -0.7]), np.array([2.0, -1.5, 0.5])
    angles = np.cumsum(q)
    steps = [
        [length * np.cos(a), length * np.sin(a)]
        for length, a in zip([0.3, 0.2, 0.1], angles, strict=True)
    ]
    points = np.vstack([[0.0, 0.0], np.cumsum(steps, axis=0)])
    joints, tool = points[:3], points[3]
    jacobian = np.vstack([-(tool[1] - joints[:, 1]), tool[0] - joints[:, 0], np.ones(3)])
    for held in [tool_wrench(spec, q, ctrl=tau), tool_wrench(spec, q, joint_forces=tau)]:
        np.testing.assert_allclose(planar(held), np.linalg.solve(jacobian.T, tau), atol=1e-6)
        np.testing.assert_allclose([held.force[2], *held.moment[:2]], 0.0, atol=1e-9)


def test_tool_wrench_refuses_wrong_sizes_and_unknown_names():
    """Errors name the expected sizes and list the model's sites, joints and bodies."""
    spec = mujoco.MjSpec.from_string(THREE_LINK_ARM)
    with pytest.raises(ValueError, match=r"qpos must have shape \(3,\)"):
        tool_wrench(spec, np.zeros(2), ctrl=np.zeros(3))
    with pytest.raises(ValueError, match=r"ctrl must have shape \(3,\)"):
        tool_wrench(spec, np.zeros(3), ctrl=np.zeros(2))
    with pytest.raises(ValueError, match=r"joint_forces must have shape \(3,\)"):
        tool_wrench(spec, np.zeros(3), joint_forces=np.zeros(4))
    with pytest.raises(ValueError, match=r"site \['tool'\] not in the model, which has \['end_effector'\]"):
        tool_wrench(spec, np.zeros(3), site="tool")
    with pytest.raises(ValueError, match=r"joint \['hip_joint'\] not in the model, which has .*'wrist_joint'"):
        tool_wrench(spec, np.zeros(3), held_joints=["hip_joint"])
    with pytest.raises(ValueError, match=r"body \['base_link'\] not in the model, which has .*'hand_link'"):
        tool_wrench(spec, np.zeros(3), frame="base_link")
