"""Quasi-static tool force of the Roboturb models against Weihmann (2011) Tables 7.12-7.18."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest

import armbench
from armbench.envs.kinematics import roboturb as spatial
from armbench.envs.kinematics import roboturb_planar as planar
from armbench.envs.statics import tool_wrench

ASSETS = Path(armbench.__file__).resolve().parent / "assets"
PLANAR = ASSETS / "roboturb_planar" / "roboturb_planar.xml"
SPATIAL = ASSETS / "roboturb" / "roboturb.xml"

# Table 7.12 (sec. 7.2.2, x direction): posture (L_A, theta_B, theta_C, theta_D) and torques (tau_B,
# C, D).
TABLE_7_12 = (
    [0.223102947199773, -1.819189850276430, 2.264573132674993, -0.445383492704798],
    [9.999992890772317, -7.999992254492535, 0.000000638683132],
)
# Table 7.14 (sec. 7.2.3, direction pi/4); L_A is printed in "rad", a typo for m.
TABLE_7_14 = (
    [0.3, 0.073413260526988, -2.183905671638252, 2.895890574515390],
    [10.0, 2.712961441500319, -0.000000000016168],
)
# Table 7.18 (sec. 7.2.7, spatial): the printed L_A = -0.255841436766456 m is the carriage's y;
# along the model's rail axis (-y) it is +0.2558 m, inside the stroke (model README, step 3).
TABLE_7_18 = (
    [
        0.255841436766456,
        -0.000000372977172,
        1.049372617186499,
        0.352063488418462,
        3.141591606953095,
        1.401436800409113,
        3.141592477154664,
    ],
    [
        1.601023409288864,
        -9.998638541296238,
        -5.319283571354330,
        -0.000060273911129,
        0.000002343711516,
        0.000011544989554,
    ],
)


def _planar_wrench(table):
    posture, torques = table
    return tool_wrench(
        PLANAR, posture, joint_forces=[0.0, *torques], held_joints=("rail_joint",), frame="base_link"
    )


def test_table_7_12_torques_push_61_89_newtons_along_x_with_53_61_newtons_on_the_rail():
    """Asserts sec. 7.2.2: F = (61.89, 0) N, M_z = 0 at P = (0.7, 0.1), F_A = 53.61 N."""
    wrench = _planar_wrench(TABLE_7_12)
    # 0.015 N: the thesis prints 61.89 N while its best fitness 1.6155e-5 = 0.001 / 61.90 N; the
    # torques carry the DE's residue (7e-6 N m). The measurement itself is exact to ~1e-7 N (test
    # below).
    np.testing.assert_allclose(wrench.force[0], 61.89, rtol=0, atol=0.015, err_msg="F_x")
    np.testing.assert_allclose(wrench.force[1], 0.0, atol=1e-3, err_msg="F_y must vanish (7.63)")
    np.testing.assert_allclose(wrench.moment[2], 0.0, atol=1e-3, err_msg="M_z must vanish (7.63)")
    # 0.005 N: F_A is printed to 0.01 N.
    np.testing.assert_allclose(
        wrench.held_forces["rail_joint"], 53.61, rtol=0, atol=0.005, err_msg="F_A"
    )
    assert abs(wrench.held_forces["rail_joint"]) < planar.JOINT_FORCE_LIMITS[0], (
        "F_A is not saturated in the thesis"
    )


def test_table_7_14_torques_push_37_18_newtons_along_pi_over_4_with_35_91_newtons_on_the_rail():
    """Asserts sec. 7.2.3: F_dir = 37.18 N along pi/4, F_para = M_z = 0, F_A = 35.91 N."""
    wrench = _planar_wrench(TABLE_7_14)
    direction = np.array([np.cos(np.pi / 4), np.sin(np.pi / 4)])
    normal = np.array([-np.sin(np.pi / 4), np.cos(np.pi / 4)])
    # 0.005 N: both are printed to 0.01 N (eqs. 7.72/7.73).
    np.testing.assert_allclose(
        wrench.force[:2] @ direction, 37.18, rtol=0, atol=0.005, err_msg="F_dir"
    )
    np.testing.assert_allclose(wrench.force[:2] @ normal, 0.0, atol=1e-3, err_msg="F_para")
    np.testing.assert_allclose(wrench.moment[2], 0.0, atol=1e-3, err_msg="M_z")
    np.testing.assert_allclose(
        wrench.held_forces["rail_joint"], 35.91, rtol=0, atol=0.005, err_msg="F_A"
    )


@pytest.mark.parametrize("table", [TABLE_7_12, TABLE_7_14], ids=["table_7_12", "table_7_14"])
def test_measured_wrench_equals_the_transposed_jacobian_statics(table):
    """Asserts the MuJoCo measurement equals tau = J^T F solved with the numpy Jacobian."""
    posture, torques = table
    jacobian = planar.jacobian(np.array(posture))
    wrench = np.linalg.solve(jacobian[:, 1:].T, torques)  # (F_x, F_y, M_z) from tau_B, tau_C, tau_D
    measured = _planar_wrench(table)
    # 1e-7: the near-rigid weld lets the posture drift by ~1e-9, which moves the lever arms by as
    # much (2e-8 N on these ~60 N).
    np.testing.assert_allclose([*measured.force[:2], measured.moment[2]], wrench, rtol=0, atol=1e-7)
    np.testing.assert_allclose(
        measured.held_forces["rail_joint"], jacobian[:, 0] @ wrench, rtol=0, atol=1e-7
    )
    assert measured.residual < 1e-8 and measured.drift < 1e-8


def test_reconstructed_spatial_robot_reproduces_table_7_18():
    """Asserts sec. 7.2.7 on the reconstruction: flange at P_des, F = (17.98, 0, 0) N.

    Not independent of the geometry: the shoulder offsets (0.15 m, 0.089 m) were read from this
    table (model README, step 4). The link lengths, the rail sign and the axes were not, and they
    carry tau_C, tau_D, the zero F_y, F_z, moments and rail force, and the tool position's y.
    """
    posture, torques = TABLE_7_18
    position, rotation = spatial.forward_kinematics(np.array(posture))
    # 1e-6 m: with these offsets the printed angles put the flange 4e-7 m from the thesis point.
    np.testing.assert_allclose(
        position, [0.4, 0.3, -0.089], rtol=0, atol=1e-6, err_msg="flange point P_des"
    )
    np.testing.assert_allclose(
        rotation[:, 0], [1, 0, 0], atol=1e-6, err_msg="the flange must point along the force"
    )
    wrench = tool_wrench(
        SPATIAL, posture, joint_forces=[0.0, *torques], held_joints=("rail_joint",), frame="base_link"
    )
    # 0.01 N: the printed 17.98 N; the best fitness 5.5602e-6 = 0.0001 / 17.985 N.
    np.testing.assert_allclose(wrench.force[0], 17.98, rtol=0, atol=0.01, err_msg="F_x")
    np.testing.assert_allclose(
        wrench.force[1:], 0.0, atol=1e-3, err_msg="F_y, F_z must vanish (7.99)"
    )
    # 1e-3 N m: the wrist torques are printed as ~1e-5 N m residues.
    np.testing.assert_allclose(
        wrench.moment, 0.0, atol=1e-3, err_msg="M_x, M_y, M_z must vanish (7.99)"
    )
    np.testing.assert_allclose(
        wrench.held_forces["rail_joint"],
        0.0,
        atol=1e-3,
        err_msg="F_A = 0 (force normal to the rail)",
    )


SLIDER_XML = """
<mujoco model="slider">
  <worldbody>
    <body name="slider_link">
      <joint name="slider_joint" type="slide" axis="1 0 0"/>
      <inertial pos="0 0 0" mass="1" diaginertia="0.01 0.01 0.01"/>
      <site name="tip" pos="0.1 0 0"/>
    </body>
  </worldbody>
</mujoco>
"""


def test_tool_wrench_is_the_force_on_the_environment():
    """Asserts the sign convention: a slider driven with +1 N pushes with +1 N."""
    wrench = tool_wrench(mujoco.MjSpec.from_string(SLIDER_XML), [0.0], joint_forces=[1.0], site="tip")
    np.testing.assert_allclose(
        wrench.force, [1.0, 0.0, 0.0], atol=1e-9, err_msg="force on the environment"
    )
    np.testing.assert_allclose(wrench.moment, 0.0, atol=1e-9)


def test_tool_wrench_refuses_a_free_self_motion_and_leaves_the_spec_alone():
    """Asserts ValueError when the redundant rail is free; the caller's spec is untouched."""
    spec = mujoco.MjSpec.from_file(str(PLANAR))
    with pytest.raises(ValueError, match="held_joints"):
        tool_wrench(spec, TABLE_7_12[0], joint_forces=[0.0, *TABLE_7_12[1]])
    assert len(spec.equalities) == 0 and len(spec.sites) == 1
