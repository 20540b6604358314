"""The fixed-posture LP: its statics against the kinematics modules, its closed form against HiGHS."""

import ast
from pathlib import Path

import mujoco
import numpy as np
import pytest

from armbench.analysis.capability_robots import get_capability_robot
from armbench.analysis.posture_statics import StaticsModel, TaskFrame
from armbench.analysis.wrench_lp import FREE, SecondaryActions, direction_basis, max_force
from armbench.envs.kinematics import parallel_3rrr, roboturb_planar

ANALYSIS = Path(__file__).resolve().parents[2] / "armbench" / "analysis"


def statics_model(name: str, variant: str | None = None) -> StaticsModel:
    """Returns the statics of a capability robot's MJCF in its task frame."""
    robot = get_capability_robot(name, variant)
    return StaticsModel(mujoco.MjModel.from_xml_path(str(robot.model_path)), robot.frame)


@pytest.mark.parametrize("variant", [None, "b_actuated"])
def test_lp_forces_reproduce_their_wrench_through_the_closed_form_leg_statics(variant):
    """The LP's actuator forces, put into the closed-form leg statics, give the LP's wrench.

    parallel_3rrr.statics solves each leg's 2x2 moment balance, no MuJoCo: the null-space statics of the
    MuJoCo tree is the closed chain's.
    """
    model = statics_model("parallel_3rrr", variant)
    rng = np.random.default_rng(3)
    for mode in parallel_3rrr.MODES:
        pose = parallel_3rrr.HOME_POSE + rng.uniform([-0.03, -0.03, -0.3], [0.03, 0.03, 0.3])
        legs = parallel_3rrr.inverse_kinematics(pose, mode)
        direction = rng.normal(size=2)
        optimum = max_force(model.at(parallel_3rrr.qpos_from_pose(pose, mode)), model.limits, direction,
                            SecondaryActions(force=(-5.0, 5.0), moment=(-0.2, 0.2)))  # fmt: skip
        u = optimum.actuator_forces
        expected = parallel_3rrr.statics(pose, legs.theta_a, u[:3], None if variant is None else u[3:])
        # 1e-8 N: both are exact statics; HiGHS meets the equalities to ~1e-9 of ~50 N.
        np.testing.assert_allclose(optimum.wrench, expected.wrench, atol=1e-7, err_msg=f"mode {mode}")
        assert np.all(np.abs(optimum.secondary_force) <= 5.0 + 1e-9) and abs(optimum.secondary_moment[0]) <= 0.2 + 1e-9


def test_prrr_lp_forces_are_the_transposed_jacobian_of_the_numpy_kinematics():
    """Tau = J^T w with roboturb_planar.jacobian (App. B.4 columns), at random reachable postures."""
    model = statics_model("roboturb_planar")
    rng = np.random.default_rng(4)
    for _ in range(20):
        q = np.r_[rng.uniform(0.05, 0.3), rng.uniform(-np.pi, np.pi, 3)]
        optimum = max_force(model.at(q), model.limits, rng.normal(size=2), SecondaryActions(moment=FREE))
        np.testing.assert_allclose(optimum.actuator_forces, roboturb_planar.jacobian(q).T @ optimum.wrench, atol=1e-7)


@pytest.mark.parametrize(
    "name, variant",
    [("parallel_3rrr", None), ("parallel_3rrr", "3rprr"), ("roboturb_planar", None), ("planar_2r", None)],
)
def test_closed_form_ratio_test_equals_the_lp(name, variant):
    """Where the secondary actions are held, the ratio test's force and forces are HiGHS's, posture by posture."""
    robot = get_capability_robot(name, variant)
    model = StaticsModel(mujoco.MjModel.from_xml_path(str(robot.model_path)), robot.frame)
    rng = np.random.default_rng(5)
    checked = 0
    while checked < 15:
        pose = robot.home_pose + rng.uniform(-0.03, 0.03, robot.home_pose.shape)
        values = np.array([rng.uniform(*coordinate.bounds) for coordinate in robot.redundancy])
        mode = robot.modes[rng.integers(len(robot.modes))]
        try:
            qpos = robot.posture(pose, mode, values)
        except ValueError:
            continue
        statics, direction = model.at(qpos), rng.normal(size=2)
        lp = max_force(statics, model.limits, direction, exact_lp=True)
        closed = max_force(statics, model.limits, direction, exact_lp=False)
        np.testing.assert_allclose(closed.force, lp.force, rtol=1e-9, err_msg=f"{name} {mode} {pose}")
        np.testing.assert_allclose(closed.actuator_forces, lp.actuator_forces, atol=1e-7 * max(1.0, lp.force))
        assert closed.saturated == lp.saturated
        checked += 1


def test_direction_basis_is_orthonormal_and_starts_with_the_direction():
    """[d, e_1, ...] is orthonormal; in the plane e_1 is d turned +90 degrees (F_para, eq. 7.20)."""
    for direction in ([3.0, 4.0], [1.0, -2.0, 0.5]):
        basis = direction_basis(np.array(direction))
        np.testing.assert_allclose(basis.T @ basis, np.eye(len(direction)), atol=1e-12)
        np.testing.assert_allclose(basis[:, 0], np.array(direction) / np.linalg.norm(direction))
    np.testing.assert_allclose(direction_basis(np.array([1.0, 0.0]))[:, 1], [0.0, 1.0])
    with pytest.raises(ValueError, match="non-zero finite"):
        direction_basis(np.zeros(2))


def test_a_stretched_arm_pushing_along_itself_is_unbounded():
    """At a singular posture the structure carries the load: the LP reports an infinite force."""
    robot = get_capability_robot("planar_2r")
    model = StaticsModel(mujoco.MjModel.from_xml_path(str(robot.model_path)), robot.frame)
    assert max_force(model.at(np.zeros(2)), model.limits, np.array([1.0, 0.0])).force == np.inf


def test_spatial_frame_gives_six_components():
    """A spatial task frame: the statics has six task columns, and a force along x can be maximised."""
    path = Path(__file__).resolve().parents[2] / "armbench" / "assets" / "puma560" / "puma560.xml"
    model = StaticsModel(mujoco.MjModel.from_xml_path(str(path)), TaskFrame.spatial())
    statics = model.at(np.array([0.0, 0.3, -0.5, 0.1, 0.6, 0.2]))
    assert statics.task.shape == (6, 6)
    optimum = max_force(statics, model.limits, np.array([1.0, 0.0, 0.0]))
    np.testing.assert_allclose(statics.actuation @ optimum.actuator_forces, statics.task @ optimum.wrench, atol=1e-7)
    assert 0 < optimum.force < np.inf and optimum.saturated


def test_analysis_imports_only_the_layers_below_it():
    """armbench.analysis may import dynamics, envs and controllers (DESIGN.md), never cli, benchmarks, record."""
    forbidden = ("armbench.cli", "armbench.benchmarks", "armbench.record")
    for path in ANALYSIS.glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else []
            if isinstance(node, ast.ImportFrom) and node.module:
                names = [node.module]
            bad = [name for name in names if name.startswith(forbidden)]
            assert not bad, f"{path.name} imports {bad}"
