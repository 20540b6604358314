"""Duarte's CLP and OLM joint references: optimality of the fit, consistency of q, qd, qdd, errors."""

import numpy as np
import pytest

from armbench.envs.kinematics.planar_nr import PlanarChain, proximal_inverse_kinematics
from armbench.envs.redundancy import clp_reference, fit_distal_joints, olm_reference, optimal_distal_joints
from armbench.envs.robots import get_robot
from armbench.envs.tasks import make_task

THREE_R = PlanarChain((1.0, 1.0, 1.0))
# Duarte's 3R max-mu configuration (sec. 3.2), on the branch the OLM keeps (q3 < 0).
THREE_R_START = np.array([np.pi / 3, -0.796, -1.134])


def task(robot, name, **params):
    """Returns the task for the robot with its defaults, updated by params."""
    spec = get_robot(robot)
    home = np.array(spec_home(robot))
    return make_task(name, home, spec.task_space, spec.task_defaults.get(name), params)


def spec_home(robot):
    """Returns the robot's home keyframe (its controlled joints are all its joints)."""
    import mujoco

    from armbench.envs.robot_spec import ASSETS_DIR

    model = mujoco.MjModel.from_xml_path(str(ASSETS_DIR / robot / f"{robot}.xml"))
    return model.key("home").qpos.copy()


def test_3r_maximum_manipulability_distal_joint_matches_duartes_fit():
    """The optimum q3(r) is the independent optimum of `003_duarte.md` §8.5 and within 0.04 rad of eq. 4.23.

    Eq. 4.23, q3 = -2.078 + 0.957 r - 0.586 r^2 + 0.159 r^3, is Duarte's least-squares cubic of the same
    optimum: its own fitting error is about 0.03 rad.
    """
    fit = fit_distal_joints(THREE_R, 0.5, 2.5, THREE_R_START)
    radii = np.array([0.5, 1.0, 1.5, 2.0, 2.5])
    optimum = fit.optimal[np.searchsorted(fit.radii, radii - 1e-9), 0]
    np.testing.assert_allclose(optimum, [-1.738, -1.571, -1.402, -1.205, -0.892], atol=1e-3)
    duarte = -2.078 + 0.957 * radii - 0.586 * radii**2 + 0.159 * radii**3
    np.testing.assert_allclose(fit.distal(radii)[:, 0], duarte, atol=0.04)


def test_optimum_beats_a_brute_force_search_over_the_distal_joint():
    """At r = 1 m, no q3 on a 0.0005 rad grid (either elbow) gives a larger mu than the Newton optimum."""
    point = np.array([1.0, 0.0])
    optimum = optimal_distal_joints(THREE_R, 1.0, np.array([-1.0]), -1.0)
    best = THREE_R.manipulability(proximal_inverse_kinematics(THREE_R, point, optimum, -1.0))
    grid = np.arange(-np.pi, np.pi, 5e-4)[:, None]
    for elbow in (1.0, -1.0):
        reachable = grid[np.abs(np.cos(grid[:, 0])) <= 1]  # with l = 1 m every q3 reaches r = 1 m
        values = THREE_R.manipulability(proximal_inverse_kinematics(THREE_R, point, reachable, elbow))
        assert values.max() <= best + 1e-12
    assert optimum[0] == pytest.approx(-np.pi / 2, abs=1e-9)  # §8.5: -1.571 at r = 1 m
    assert best == pytest.approx(np.sqrt(3.0), rel=1e-9)  # eq. 3.30 there: mu^2 = 3 m^4


@pytest.mark.parametrize("robot", ["planar_3r", "planar_4r", "planar_5r", "roboturb_planar"])
def test_fitted_distal_joints_keep_mu_within_a_tenth_of_a_percent_of_the_optimum(robot):
    """The cubic fit over the circle's radial span loses less than 0.1 % of mu (Duarte: 'sufficient precision')."""
    olm = task(robot, "olm_circle")
    fit = olm._fit
    chain = get_robot(robot).task_space.planar_subchain.chain
    point = lambda r: np.asarray(chain.base) + np.c_[r, np.zeros_like(r)]  # noqa: E731
    optimal = chain.manipulability(proximal_inverse_kinematics(chain, point(fit.radii), fit.optimal, fit.elbow))
    fitted = chain.manipulability(proximal_inverse_kinematics(chain, point(fit.radii), fit.distal(fit.radii),
                                                              fit.elbow))  # fmt: skip
    assert np.all(fitted >= 0.999 * optimal) and np.all(fitted <= optimal * (1 + 1e-9))


def plain_clp(chain, q_start, p, p_dot, period, feedback_gain):
    """Returns the CLP configurations the obvious way: numpy's pseudoinverse of the chain's Jacobian."""
    q = [np.array(q_start, dtype=float)]
    for k in range(len(p)):
        error = p[k] - chain.forward_kinematics(q[-1])
        q.append(q[-1] + period * np.linalg.pinv(chain.jacobian(q[-1])) @ (p_dot[k] + feedback_gain / period * error))
    return np.array(q[:-1])


def test_clp_fast_loop_matches_the_plain_pseudoinverse_integration():
    """The scalar Euler loop gives the same path as numpy's pinv (500 steps of a 5R on a circle)."""
    chain = PlanarChain((0.6,) * 5, base=(0.1, 0.2), angle_offset=0.2)
    t = 1e-3 * np.arange(500)
    p = np.c_[1.5 + 0.3 * np.cos(3 * t), 0.3 * np.sin(3 * t)]
    p_dot = np.c_[-0.9 * np.sin(3 * t), 0.9 * np.cos(3 * t)]
    start = proximal_inverse_kinematics(chain, p[0], np.array([-0.5, -0.5, -0.5]), -1.0)
    q, qd, _ = clp_reference(chain, start, p, p_dot, 1e-3, 0.7)
    np.testing.assert_allclose(q, plain_clp(chain, start, p, p_dot, 1e-3, 0.7), atol=1e-12)
    np.testing.assert_allclose(q[1:], q[:-1] + 1e-3 * qd[:-1], atol=1e-14)  # q_ref and qd_ref are consistent


def test_clp_reference_follows_the_circle():
    """FK of the CLP joints stays on Duarte's 3R circle to 0.1 mm (feedback removes the Euler chord error)."""
    clp = task("planar_3r", "clp_circle", cycles=2)
    t = 1e-3 * np.arange(int(clp.default_duration / 1e-3))
    reference = clp.reference(t)
    p, _, _ = clp.path(t)
    assert np.abs(THREE_R.forward_kinematics(reference.q) - p).max() < 1e-4


@pytest.mark.parametrize("robot", ["planar_4r", "roboturb"])
def test_olm_reference_is_on_the_path_with_exact_derivatives(robot):
    """FK(q_ref) is the path; qd_ref and qdd_ref are the time derivatives of q_ref and qd_ref."""
    olm = task(robot, "olm_circle")
    subchain = get_robot(robot).task_space.planar_subchain
    t = np.linspace(0.0, 3.0, 61)
    h = 1e-6
    reference, ahead, behind = olm.reference(t), olm.reference(t + h), olm.reference(t - h)
    p, _, _ = olm.path(t)
    np.testing.assert_allclose(subchain.chain.forward_kinematics(subchain.chain_angles(reference.q)), p, atol=1e-12)
    # Central differences: truncation ~h^2 q''' ~ 1e-10, round-off ~eps / h ~ 1e-10 (qd), ~1e-9 (qdd).
    np.testing.assert_allclose(reference.qd, (ahead.q - behind.q) / (2 * h), atol=1e-7)
    np.testing.assert_allclose(reference.qdd, (ahead.qd - behind.qd) / (2 * h), atol=1e-6)
    held = [i for i in range(len(olm.home)) if i not in subchain.joints]
    np.testing.assert_array_equal(reference.q[:, held], np.broadcast_to(olm.home[held], (len(t), len(held))))


def test_both_schemes_start_at_rest_on_the_same_configuration():
    """CLP and OLM start where the fitted max-mu configuration puts the tool on the circle's first point."""
    clp, olm = task("planar_5r", "clp_circle"), task("planar_5r", "olm_circle")
    np.testing.assert_array_equal(clp.start, olm.start)
    t = 1e-3 * np.arange(3)
    for reference in (clp.reference(t), olm.reference(t)):
        np.testing.assert_allclose(reference.q[0], olm.start, atol=1e-12)
        np.testing.assert_allclose(reference.qd[0], 0.0, atol=1e-12)


def test_redundancy_tasks_are_refused_where_they_cannot_run():
    """A robot without a planar chain, a circle round the base or beyond reach, and an unstable gain are errors."""
    puma = get_robot("puma560")
    with pytest.raises(ValueError, match="planar revolute chain"):
        make_task("clp_circle", np.zeros(6), puma.task_space)
    with pytest.raises(ValueError, match="'radius'.*below 'centre_distance'"):
        task("planar_3r", "olm_circle", centre_distance=0.5, radius=0.6)
    with pytest.raises(ValueError, match="beyond the chain's reach of 3 m"):
        task("planar_3r", "olm_circle", centre_distance=2.6, radius=0.5)
    with pytest.raises(ValueError, match=r"feedback_gain.*\(0, 2\)"):
        task("planar_3r", "clp_circle", feedback_gain=2.5, cycles=1).reference(1e-3 * np.arange(10))
    with pytest.raises(ValueError, match="evenly spaced"):
        task("planar_3r", "clp_circle").reference(np.array([0.0, 0.1, 0.3]))


def test_olm_needs_only_the_path_point():
    """OLM's q is a function of the tool point: the same point at two times gives the same joints."""
    chain = PlanarChain((1.0, 1.0, 1.0))
    fit = fit_distal_joints(chain, 0.5, 1.5, THREE_R_START)
    p = np.array([[1.2, 0.3], [1.2, 0.3]])
    velocity = np.array([[0.0, 1.0], [1.0, 0.0]])
    q, _, _ = olm_reference(chain, fit, 1.0, p, velocity, np.zeros_like(p))
    np.testing.assert_array_equal(q[0], q[1])
