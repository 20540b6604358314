"""Planar 2R kinematics against MuJoCo's site positions and Jacobian, and IK round trips."""

import mujoco
import numpy as np
import pytest

from armbench.envs.kinematics import UnreachablePoseError, planar_2r
from armbench.envs.robots import get_robot


@pytest.fixture(scope="module")
def model():
    """Returns the compiled planar 2R scene."""
    return mujoco.MjModel.from_xml_path(str(get_robot("planar_2r").scene_path))


def test_forward_kinematics_and_jacobian_match_mujoco(model):
    """Galhano's FK (x = p1, z = p2 relative to the shoulder) and J equal the MJCF site's pose and jacobian."""
    data = mujoco.MjData(model)
    site = model.site("end_effector").id
    shoulder = model.body("upper_arm_link").id
    jacobian = np.zeros((3, 2))
    for q in np.random.default_rng(0).uniform(-np.pi, np.pi, (50, 2)):
        data.qpos[:] = q
        mujoco.mj_forward(model, data)
        tip = data.site_xpos[site] - data.xpos[shoulder]
        np.testing.assert_allclose(planar_2r.forward_kinematics(q), tip[[0, 2]], atol=1e-12)
        mujoco.mj_jacSite(model, data, jacobian, None, site)
        np.testing.assert_allclose(planar_2r.jacobian(q), jacobian[[0, 2]], atol=1e-12)


@pytest.mark.parametrize("elbow", ["up", "down"])
def test_inverse_kinematics_round_trips_on_both_branches(elbow):
    """IK(FK(q)) lands on the tip for random reachable targets, on the requested branch."""
    rng = np.random.default_rng(1)
    q = np.c_[rng.uniform(-np.pi, np.pi, 200), rng.uniform(0.05, np.pi - 0.05, 200) * (-1 if elbow == "up" else 1)]
    targets = planar_2r.forward_kinematics(q)
    solution = planar_2r.inverse_kinematics(targets, elbow=elbow)
    np.testing.assert_allclose(planar_2r.forward_kinematics(solution), targets, atol=1e-12)
    np.testing.assert_allclose(solution, q, atol=1e-9)


def test_unreachable_target_raises_with_the_target_in_the_message():
    """A target beyond l1 + l2 raises UnreachablePoseError naming it."""
    with pytest.raises(UnreachablePoseError, match=r"\[0.7, 0.0\]"):
        planar_2r.inverse_kinematics(np.array([0.7, 0.0]))
