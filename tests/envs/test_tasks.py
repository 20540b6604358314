"""Tasks: boundary conditions, derivatives against analytic expressions, Cartesian paths through IK."""

import numpy as np
import pytest

from armbench.envs.kinematics import planar_2r
from armbench.envs.robots import get_robot
from armbench.envs.tasks import TASKS, make_task, ramped_phase, task_is_supported

ROBOT = get_robot("planar_2r")
HOME = np.array([-np.pi / 4, np.pi / 2])


def test_quintic_is_rest_to_rest_from_home_to_goal():
    """q(0) = home, q(T) = home + offset, zero velocity and acceleration at both ends."""
    task = make_task("quintic", HOME, None, params={"offset": [0.5, -0.2], "move_time": 1.5})
    ref = task.reference(np.array([0.0, 1.5, 2.0]))
    np.testing.assert_allclose(ref.q[0], HOME, atol=1e-15)
    np.testing.assert_allclose(ref.q[1:], [HOME + [0.5, -0.2]] * 2, atol=1e-15)
    np.testing.assert_allclose(np.r_[ref.qd, ref.qdd], 0.0, atol=1e-12)


def test_quintic_peak_velocity_is_15_over_8_of_the_mean():
    """The quintic's peak rate at mid-move is 1.875 offset / move_time (a textbook property)."""
    task = make_task("quintic", HOME, None, params={"offset": 1.0, "move_time": 2.0})
    np.testing.assert_allclose(task.reference(np.array([1.0])).qd[0], 1.875 / 2.0, rtol=1e-12)


def test_ramped_phase_starts_at_rest_and_reaches_the_rate():
    """phi, its rate and acceleration start at 0; after the ramp the rate is constant."""
    t = np.array([0.0, 0.25, 0.5, 1.0])
    phi, rate, acceleration = ramped_phase(t, 2.0, 0.5)
    np.testing.assert_allclose([phi[0], rate[0], acceleration[0]], 0.0, atol=1e-15)
    np.testing.assert_allclose(rate[2:], 2.0)
    np.testing.assert_allclose(phi[3] - phi[2], 1.0)  # 0.5 s at 2 rad/s
    # Rate and acceleration are the derivatives of phi (central differences, h = 1e-6).
    h = 1e-6
    for s in (0.1, 0.3, 0.7):
        (p0, p1), (r0, r1) = ramped_phase(np.array([s - h, s + h]), 2.0, 0.5)[:2]
        assert (p1 - p0) / (2 * h) == pytest.approx(ramped_phase(np.array([s]), 2.0, 0.5)[1][0], rel=1e-8)
        assert (r1 - r0) / (2 * h) == pytest.approx(ramped_phase(np.array([s]), 2.0, 0.5)[2][0], rel=1e-6)


def test_sinusoid_derivatives_match_finite_differences():
    """qd_ref and qdd_ref of the sinusoid are the time derivatives of q_ref."""
    task = make_task("sinusoid", HOME, None, ROBOT.task_defaults["sinusoid"])
    t = np.linspace(0.1, 5.0, 40)
    h = 1e-5
    ref, ahead, behind = task.reference(t), task.reference(t + h), task.reference(t - h)
    np.testing.assert_allclose(ref.qd, (ahead.q - behind.q) / (2 * h), atol=1e-8)
    np.testing.assert_allclose(ref.qdd, (ahead.qd - behind.qd) / (2 * h), atol=1e-6)


def circle_derivatives(t, task):
    """Returns the analytic tip position, velocity and acceleration of the circle task."""
    phi, rate, acceleration = ramped_phase(t, 2 * np.pi / task.period, task.ramp_time)
    centre = planar_2r.forward_kinematics(HOME) - [task.radius, 0.0]
    r = task.radius
    p = centre + r * np.c_[np.cos(phi), np.sin(phi)]
    p_dot = r * np.c_[-np.sin(phi), np.cos(phi)] * rate[:, None]
    tangent, radial = np.c_[-np.sin(phi), np.cos(phi)], np.c_[np.cos(phi), np.sin(phi)]
    p_ddot = r * (tangent * acceleration[:, None] - radial * rate[:, None] ** 2)
    return p, p_dot, p_ddot


def test_cartesian_circle_joint_reference_follows_the_analytic_circle():
    """FK(q_ref) is the circle; qd_ref = J^-1 p_dot and qdd_ref = J^-1 (p_ddot - J_dot qd) (analytic 2R)."""
    task = make_task("circle", HOME, ROBOT.task_space, ROBOT.task_defaults["circle"])
    t = np.linspace(0.0, 4.0, 81)
    ref = task.reference(t)
    p, p_dot, p_ddot = circle_derivatives(t, task)
    np.testing.assert_allclose(planar_2r.forward_kinematics(ref.q), p, atol=1e-12)
    for k in range(len(t)):
        jacobian = planar_2r.jacobian(ref.q[k])
        qd = np.linalg.solve(jacobian, p_dot[k])
        h = 1e-6
        jacobian_dot = (planar_2r.jacobian(ref.q[k] + h * qd) - planar_2r.jacobian(ref.q[k] - h * qd)) / (2 * h)
        qdd = np.linalg.solve(jacobian, p_ddot[k] - jacobian_dot @ qd)
        # 5-point differences with h = 1 ms: truncation ~1e-12, round-off ~1e-9 on qdd.
        np.testing.assert_allclose(ref.qd[k], qd, atol=1e-8, err_msg=f"qd at t={t[k]}")
        np.testing.assert_allclose(ref.qdd[k], qdd, atol=1e-6, err_msg=f"qdd at t={t[k]}")


@pytest.mark.parametrize("name", ["circle", "line"])
def test_cartesian_paths_start_at_rest_at_home(name):
    """A path task starts at the home configuration with zero velocity and acceleration."""
    task = make_task(name, HOME, ROBOT.task_space, ROBOT.task_defaults[name])
    ref = task.reference(np.array([0.0]))
    np.testing.assert_allclose(ref.q[0], HOME, atol=1e-12)
    np.testing.assert_allclose(np.r_[ref.qd[0], ref.qdd[0]], 0.0, atol=1e-8)


def test_unknown_task_and_parameter_are_errors_listing_the_valid_ones():
    """Errors name the bad value and the valid choices."""
    with pytest.raises(ValueError, match="unknown task 'spiral'.*circle"):
        make_task("spiral", HOME, None)
    with pytest.raises(ValueError, match=r"unknown parameter\(s\) \['radiuss'\].*radius"):
        make_task("circle", HOME, ROBOT.task_space, params={"radiuss": 0.1})
    with pytest.raises(ValueError, match="needs 1 or 2 values"):
        make_task("step", HOME, None, params={"offset": [1, 2, 3]})


def test_unreachable_path_is_an_error_naming_the_point():
    """A line that leaves the workspace raises UnreachablePoseError with the target."""
    task = make_task("line", HOME, ROBOT.task_space, {"displacement": [0.3, 0.0]})
    with pytest.raises(ValueError, match="outside the 2R workspace"):
        task.reference(np.linspace(0, 4, 100))


def test_every_task_has_a_description_and_default_duration():
    """Listings and episode lengths rely on both (the 3R stands in for tasks the 2R cannot run)."""
    three_r = get_robot("planar_3r")
    for name, cls in TASKS.items():
        assert cls.description
        robot, home = (ROBOT, HOME) if task_is_supported(cls, ROBOT.task_space) else (three_r, [1.0, -0.8, -1.1])
        task = make_task(name, np.array(home), robot.task_space, robot.task_defaults.get(name))
        assert task.default_duration > 0
