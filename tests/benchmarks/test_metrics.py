"""The metrics against closed forms and independent computations; one metric set for run and replay."""

import numpy as np
import pytest

from armbench.benchmarks.episode import RunConfig, run_episode
from armbench.benchmarks.metrics import (
    METRICS,
    l2_norm,
    mechanical_energy,
    rotation_angles,
    step_response,
    total_variation_rate,
)
from armbench.benchmarks.replay import log_metrics
from armbench.record import read_log


def second_order_response(t, zeta, omega):
    """Returns the unit-step response of w^2 / (s^2 + 2 zeta w s + w^2), underdamped (closed form)."""
    damped = omega * np.sqrt(1 - zeta**2)
    phase = np.arccos(zeta)
    return 1 - np.exp(-zeta * omega * t) * np.sin(damped * t + phase) / np.sqrt(1 - zeta**2)


def test_step_response_figures_of_a_second_order_system_match_their_closed_forms():
    """Overshoot exp(-pi zeta / sqrt(1 - zeta^2)); rise 10-90 % and 2 % settling by bisection on the closed form.

    Sampled at 0.1 ms, the interpolated crossings are within 1e-6 s of the exact ones; the settling time (the
    last exit from the band, at a sample) within one sample.
    """
    zeta, omega = 0.4, 12.0
    t = np.arange(0, 3.0, 1e-4)
    y = second_order_response(t, zeta, omega)
    response = step_response(t, 0.2 + 0.5 * y[:, None], np.array([0.2]), np.array([0.7]))

    def first_time(level, lo=0.0, hi=0.5):  # bisection on the rising first half-period
        for _ in range(80):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if second_order_response(mid, zeta, omega) < level else (lo, mid)
        return hi

    assert response.overshoot[0] == pytest.approx(100 * np.exp(-np.pi * zeta / np.sqrt(1 - zeta**2)), rel=1e-6)
    assert response.rise_time[0] == pytest.approx(first_time(0.9) - first_time(0.1), abs=1e-6)
    # The envelope exp(-zeta w t)/sqrt(1 - zeta^2) bounds |y - 1|; the true last exit is found on a fine grid.
    fine = np.arange(0, 3.0, 1e-7)
    last_exit = fine[np.flatnonzero(np.abs(second_order_response(fine, zeta, omega) - 1) > 0.02)[-1]]
    assert response.settling_time[0] == pytest.approx(last_exit, abs=2e-4)
    assert response.steady_state_error[0] < 1e-6


def test_a_response_that_never_settles_or_rises_has_no_such_figures():
    """A response stuck at 50 % never rises to 90 % and never settles: NaN, not a number made up."""
    t = np.linspace(0, 1, 101)
    response = step_response(t, np.full((101, 1), 0.5), np.array([0.0]), np.array([1.0]))
    assert np.isnan(response.rise_time[0]) and np.isnan(response.settling_time[0])
    assert response.overshoot[0] == 0.0 and response.steady_state_error[0] == pytest.approx(0.5)


def test_whitcomb_l2_norm_of_a_sinusoid_is_its_amplitude_over_root_two():
    """L2[e] = sqrt(1/T int |e|^2) = A / sqrt(2) per component for whole periods; two components add squares."""
    t = np.arange(0, 2.0, 1e-3)
    e = np.column_stack([0.3 * np.sin(2 * np.pi * t), 0.4 * np.cos(2 * np.pi * 3 * t)])
    assert l2_norm(t, e[:, :1]) == pytest.approx(0.3 / np.sqrt(2), rel=1e-9)
    assert l2_norm(t, e) == pytest.approx(np.sqrt(0.3**2 + 0.4**2) / np.sqrt(2), rel=1e-9)


def test_total_variation_rate_of_a_square_wave_is_twice_its_amplitude_per_half_period():
    """A +-1 square wave at 5 Hz jumps 2 units ten times a second: 20 per second (and 0 for a constant)."""
    t = np.arange(0, 1.0, 1e-3)
    square = np.where(np.sin(2 * np.pi * 5 * t + 1e-9) >= 0, 1.0, -1.0)
    rates = total_variation_rate(t, np.column_stack([square, np.ones_like(t)]))
    assert rates[0] == pytest.approx(2.0 * 9, abs=1e-12)  # 9 jumps inside [0, 1) s
    assert rates[1] == 0.0


def test_rotation_angle_is_the_angle_of_the_relative_rotation():
    """R = Rz(a) Rx(b) against R_ref = Rz(a): the error is |b|."""
    a, b = 0.7, np.array([0.0, 0.01, -0.3, 2.0])
    rz = np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])
    rx = np.array([[[1, 0, 0], [0, np.cos(x), -np.sin(x)], [0, np.sin(x), np.cos(x)]] for x in b])
    np.testing.assert_allclose(rotation_angles(rz @ rx, np.broadcast_to(rz, rx.shape)), np.abs(b), atol=1e-7)


def test_mechanical_energy_of_a_constant_power_is_power_times_time():
    """|tau qd| = 6 W for 2 s (zero-order hold): 12 J."""
    t = np.arange(0, 2.0, 0.01)
    assert mechanical_energy(t, np.full((200, 1), 3.0), np.full((200, 1), -2.0)) == pytest.approx(12.0)


def test_every_metric_states_a_unit_and_a_description():
    """The registry documents itself: a unit and a line for each metric."""
    for entry in METRICS.values():
        assert entry.unit and entry.description, entry.name


def test_errors_are_never_averaged_across_units_on_a_robot_with_a_rail():
    """The Roboturb PRRR reports rail (m) and revolute (rad) errors apart, and their per-joint values agree."""
    result = run_episode(RunConfig("roboturb_planar", "pd", "sinusoid", duration=0.5))
    metrics, units = result.metrics, result.joint_units
    per_joint = np.array(metrics["rms_error_per_joint"])
    rail = np.array([unit == "m" for unit in units])
    assert metrics["rms_error_m"] == pytest.approx(np.sqrt(np.mean(per_joint[rail] ** 2)))
    assert metrics["rms_error_rad"] == pytest.approx(np.sqrt(np.mean(per_joint[~rail] ** 2)))
    assert "rms_force_N" in metrics and "rms_torque_Nm" in metrics


def test_tool_error_of_a_cartesian_task_is_the_distance_to_the_reference_tool_point():
    """On the 2R circle the tool error in mm is |FK(q) - FK(q_ref)| with the arm's own closed-form kinematics."""
    from armbench.envs.kinematics import planar_2r

    result = run_episode(RunConfig("planar_2r", "pd_gravity", "circle", duration=1.0))
    history = result.history
    distance = [np.linalg.norm(planar_2r.forward_kinematics(q) - planar_2r.forward_kinematics(r))
                for q, r in zip(history.q, history.q_ref, strict=True)]  # fmt: skip
    assert result.metrics["tool_rms_error_mm"] == pytest.approx(1e3 * np.sqrt(np.mean(np.square(distance))), rel=1e-9)
    assert "tool_orientation_rms_error_rad" not in result.metrics  # the 2R's circle prescribes no orientation


def test_set_point_metrics_exist_for_steps_only():
    """Overshoot, settling and steady-state error are reported for the step, not for a path."""
    step = run_episode(RunConfig("planar_2r", "pd_gravity", "step", duration=2.0)).metrics
    path = run_episode(RunConfig("planar_2r", "pd_gravity", "circle", duration=0.5)).metrics
    assert {"overshoot", "rise_time", "settling_time", "steady_state_error_rad"} <= set(step)
    assert not {"overshoot", "settling_time"} & set(path)


def test_adaptive_parameter_error_falls_from_the_wrong_model_it_starts_with():
    """Under model_error the adaptive law starts with its belief's error and reports it at the start and end."""
    metrics = run_episode(RunConfig("planar_2r", "adaptive", "sinusoid", scenario="model_error", duration=2.0)).metrics
    assert 0.05 < metrics["parameter_error_initial"] < 0.5
    assert "parameter_error_final" in metrics
    assert "parameter_error_initial" not in run_episode(RunConfig("planar_2r", "pd", "step", duration=0.1)).metrics


@pytest.mark.parametrize("robot, task", [("roboturb_planar", "circle"), ("parallel_3rrr", "pose_step")])
def test_replay_computes_the_same_metrics_as_the_run(tmp_path, robot, task):
    """Replay's metrics of a log equal the run's, speed limits and the closed chain's tool included."""
    path = tmp_path / "run.mcap"
    result = run_episode(RunConfig(robot, "pd_plus", task, duration=0.3), log_path=path)
    replayed = log_metrics(read_log(path))
    assert replayed.keys() == result.metrics.keys()
    for key, value in result.metrics.items():
        np.testing.assert_allclose(replayed[key], value, rtol=1e-9, atol=1e-12, err_msg=key)
