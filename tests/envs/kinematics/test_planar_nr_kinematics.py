"""Planar-chain kinematics (Duarte's nR arms, the Roboturbs' chains) against MuJoCo and Duarte's closed forms."""

import mujoco
import numpy as np
import pytest

from armbench.envs.kinematics import UnreachablePoseError
from armbench.envs.kinematics.planar_nr import PlanarChain, elbow_sign, proximal_inverse_kinematics
from armbench.envs.robot_spec import ASSETS_DIR
from armbench.envs.robots import get_robot

# Every robot with a planar chain: name -> its chain's joints (the others are held).
CHAIN_ROBOTS = ["planar_2r_duarte", "planar_3r", "planar_4r", "planar_5r", "roboturb_planar", "roboturb"]


def chain_and_plane(robot: str, data: mujoco.MjData):
    """Returns the robot's PlanarSubchain and the plane's origin, x and y axes in the world (shape (3,) each).

    The plane is that of ``base_link`` (its x-y plane for the Roboturbs, the world x-z plane for the nR arms,
    whose base_link is not rotated).
    """
    subchain = get_robot(robot).task_space.planar_subchain
    base = data.body("base_link")
    rotation = base.xmat.reshape(3, 3)
    if robot.startswith("planar"):
        return subchain, base.xpos, rotation[:, 0], rotation[:, 2]
    return subchain, base.xpos, rotation[:, 0], rotation[:, 1]


@pytest.mark.parametrize("robot", CHAIN_ROBOTS)
def test_chain_position_jacobian_and_manipulability_match_mujoco(robot):
    """FK, the 2 x n Jacobian (Duarte eq. 3.12) and mu = sqrt(det(J J^T)) equal MuJoCo's to 1e-12.

    The reference is the end_effector site's position and mj_jacSite, projected on the plane, at random
    configurations (the robot's other joints at home); mu is then computed from MuJoCo's Jacobian.
    """
    model = mujoco.MjModel.from_xml_path(str(ASSETS_DIR / robot / f"{robot}.xml"))
    data = mujoco.MjData(model)
    rng = np.random.default_rng(11)
    home = model.key("home").qpos.copy()
    for _ in range(30):
        data.qpos[:] = home
        subchain = get_robot(robot).task_space.planar_subchain
        q_chain = rng.uniform(-np.pi, np.pi, subchain.chain.n)
        data.qpos[list(subchain.joints)] = q_chain
        mujoco.mj_forward(model, data)
        subchain, origin, x_axis, y_axis = chain_and_plane(robot, data)
        plane = np.array([x_axis, y_axis])
        site = data.site("end_effector")
        jacobian = np.zeros((3, model.nv))
        mujoco.mj_jacSite(model, data, jacobian, None, site.id)
        expected_jacobian = (plane @ jacobian)[:, list(subchain.joints)]
        chain = subchain.chain
        np.testing.assert_allclose(chain.forward_kinematics(q_chain), plane @ (site.xpos - origin), atol=1e-12)
        np.testing.assert_allclose(chain.jacobian(q_chain), expected_jacobian, atol=1e-12)
        expected_mu = np.sqrt(np.linalg.det(expected_jacobian @ expected_jacobian.T))
        assert chain.manipulability(q_chain) == pytest.approx(expected_mu, rel=1e-12, abs=1e-12)
        # Out of the plane the tool point does not move.
        normal = np.cross(x_axis, y_axis)
        np.testing.assert_allclose((normal @ jacobian)[list(subchain.joints)], 0.0, atol=1e-12)


def duarte_3r_manipulability(l1, l2, l3, q2, q3):
    """Returns Duarte's eq. 3.30."""
    return 0.5 * np.sqrt(
        4 * l1**2 * l2 * l3 * np.cos(q3) - 4 * l1**2 * l2 * l3 * np.cos(2 * q2 + q3)
        + 4 * l1 * l2 * l3**2 * (np.cos(q2) - np.cos(q2 + 2 * q3)) + 4 * l3**2 * (l1**2 + l2**2)
        - 4 * l2**2 * l3**2 * np.cos(2 * q3) + 2 * l1**2 * l2**2 - 4 * l1**2 * l3**2 * np.cos(2 * (q2 + q3))
        - 2 * l1**2 * l2**2 * np.cos(2 * q2)
    )  # fmt: skip


def test_manipulability_matches_duartes_2r_and_3r_closed_forms():
    """Manipulability is |l1 l2 S2| for a 2R (eq. 3.29) and eq. 3.30 for a 3R, unequal links too; q1 is irrelevant."""
    rng = np.random.default_rng(5)
    for _ in range(50):
        lengths = rng.uniform(0.2, 1.5, 3)
        q = rng.uniform(-np.pi, np.pi, 3)
        two = PlanarChain(tuple(lengths[:2]))
        three = PlanarChain(tuple(lengths))
        assert two.manipulability(q[:2]) == pytest.approx(abs(lengths[0] * lengths[1] * np.sin(q[1])), rel=1e-12)
        assert three.manipulability(q) == pytest.approx(duarte_3r_manipulability(*lengths, q[1], q[2]), rel=1e-10)
        assert three.manipulability(q + [1.0, 0, 0]) == pytest.approx(three.manipulability(q), rel=1e-12)


@pytest.mark.parametrize(
    ("n", "configuration", "radius"),
    [
        (2, (0.0, 0.0), 3.0), (2, (0.0, np.pi), 0.0),
        (3, (0.0, 0.0, np.pi), 1.0), (3, (0.0, 0.0, 0.0), 3.0),
        (4, (0.0, -np.pi, -np.pi, -np.pi), 0.0), (4, (0.0, 0.0, -np.pi, 0.0), 0.0),
        (4, (0.0, 0.0, -np.pi, -np.pi), 1.5), (4, (0.0, -np.pi, -np.pi, 0.0), 1.5), (4, (0.0, 0.0, 0.0, 0.0), 3.0),
        (5, (0.0, 0.0, np.pi, 0.0, np.pi), 0.6), (5, (0.0, 0.0, 0.0, 0.0, -np.pi), 1.8),
        (5, (0.0, 0.0, 0.0, 0.0, 0.0), 3.0),
    ],
)  # fmt: skip
def test_duartes_singular_configurations_have_zero_manipulability(n, configuration, radius):
    """The singular configurations of Duarte sec. 3.4 (equal links, 3 m) lie at the stated radii with mu = 0."""
    chain = PlanarChain((3.0 / n,) * n)
    assert np.linalg.norm(chain.forward_kinematics(configuration)) == pytest.approx(radius, abs=1e-12)
    assert chain.manipulability(np.array(configuration)) == pytest.approx(0.0, abs=1e-7)


@pytest.mark.parametrize(("robot", "mu_max"), [("planar_2r_duarte", 2.25), ("planar_3r", 2.6346),
                                               ("planar_4r", 3.1567), ("planar_5r", 3.6867)])  # fmt: skip
def test_home_is_the_arms_largest_manipulability(robot, mu_max):
    """The home keyframe has the global maximum mu (`003_duarte.md` §8: 2.25, 2.6346, 3.1567, 3.6867 m^2).

    The keyframe's angles are rounded to 1e-6 rad, which lowers mu by far less than the 4 digits quoted.
    """
    model = mujoco.MjModel.from_xml_path(str(ASSETS_DIR / robot / f"{robot}.xml"))
    chain = get_robot(robot).task_space.planar_subchain.chain
    assert chain.manipulability(model.key("home").qpos) == pytest.approx(mu_max, abs=5e-5)


def test_proximal_inverse_kinematics_reaches_the_point_with_the_distal_joints_given():
    """FK of the returned q is the target; the distal joints and the elbow branch are the ones asked for."""
    chain = PlanarChain((1.0, 1.0, 1.0), base=(0.2, -0.1), angle_offset=0.3)
    rng = np.random.default_rng(2)
    for _ in range(40):
        q = rng.uniform(-np.pi, np.pi, 3)
        elbow = elbow_sign(chain, q)
        solution = proximal_inverse_kinematics(chain, chain.forward_kinematics(q), q[2:], elbow)
        np.testing.assert_allclose(chain.forward_kinematics(solution), chain.forward_kinematics(q), atol=1e-12)
        np.testing.assert_allclose(np.mod(solution - q + np.pi, 2 * np.pi) - np.pi, 0.0, atol=1e-9)


def test_unreachable_point_is_an_error_naming_it():
    """A point beyond the reach of links 1-2 with the distal joints given raises UnreachablePoseError."""
    chain = PlanarChain((1.0, 1.0, 1.0))
    with pytest.raises(UnreachablePoseError, match=r"\[3\.5, 0\.0\]"):
        proximal_inverse_kinematics(chain, np.array([3.5, 0.0]), np.array([0.0]), 1.0)


def test_velocity_product_is_the_tool_acceleration_at_zero_joint_acceleration():
    """J_dot qd equals the second time derivative of FK along q(t) = q0 + qd t (central differences)."""
    chain = PlanarChain((0.6, 0.6, 0.6, 0.6, 0.6))
    rng = np.random.default_rng(8)
    q, qd = rng.uniform(-np.pi, np.pi, 5), rng.uniform(-2, 2, 5)
    h = 1e-4
    second = (chain.forward_kinematics(q + h * qd) - 2 * chain.forward_kinematics(q)
              + chain.forward_kinematics(q - h * qd)) / h**2  # fmt: skip
    np.testing.assert_allclose(chain.velocity_product(q, qd), second, atol=1e-5)  # h^2 truncation, eps/h^2
