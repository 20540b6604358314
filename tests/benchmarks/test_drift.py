"""Drift metrics: the functions against analytic signals, then Duarte's result (CLP drifts, OLM repeats)."""

import json

import mujoco
import numpy as np
import pytest

from armbench.benchmarks.drift import (
    cycle_instants,
    dc_component,
    drift_metrics,
    drift_per_cycle,
    hermite_interpolate,
    plot_phase_portraits,
)
from armbench.benchmarks.episode import RunConfig, run_episode
from armbench.cli import main
from armbench.envs.robot_spec import ASSETS_DIR
from armbench.envs.robots import get_robot
from armbench.envs.tasks import make_task

PERIOD = 2 * np.pi / 3  # Duarte's omega0 = 3 rad/s
T = 1e-3  # his step


def drifting_signal(t, rate):
    """Returns q = (sin 3t, cos 3t + rate t) and its exact derivative: a cycle plus a steady drift."""
    q = np.c_[np.sin(3 * t), np.cos(3 * t) + rate * t]
    qd = np.c_[3 * np.cos(3 * t), -3 * np.sin(3 * t) + rate]
    return q, qd


def test_hermite_interpolation_is_exact_for_cubics():
    """A cubic polynomial and its derivative are reproduced between samples to round-off."""
    t = np.linspace(0.0, 1.0, 11)
    q = np.c_[t**3 - 2 * t, 4 * t**2]
    qd = np.c_[3 * t**2 - 2, 8 * t]
    query = np.array([0.03, 0.55, 0.999, 1.0])
    np.testing.assert_allclose(hermite_interpolate(t, q, qd, query), np.c_[query**3 - 2 * query, 4 * query**2],
                               atol=1e-15)  # fmt: skip


def test_drift_per_cycle_is_zero_for_a_periodic_motion_and_the_shift_for_a_drifting_one():
    """Sampled at 1 ms (the period is not a multiple of it), a periodic q reads < 1e-12 rad of drift per cycle."""
    t = T * np.arange(int(round((0.5 + 10 * PERIOD + 0.01) / T)))
    for rate in (0.0, 0.05):
        q, qd = drifting_signal(t, rate)
        drift = drift_per_cycle(t, q, qd, PERIOD, 0.5)
        assert len(drift) == 10
        np.testing.assert_allclose(drift, rate * PERIOD, atol=1e-12)
        np.testing.assert_allclose(dc_component(t, q, qd, PERIOD, 0.5), [0.0, rate], atol=1e-12)


def test_dc_component_is_the_zero_frequency_bin_of_the_rate_spectrum():
    """Over whole cycles, the DC term equals the FFT's bin 0 of densely and evenly sampled qd (divided by N)."""
    rate = 0.02
    samples_per_cycle = 4096
    dense = 0.5 + PERIOD * np.arange(7 * samples_per_cycle) / samples_per_cycle  # 7 cycles, endpoint excluded
    _, qd_dense = drifting_signal(dense, rate)
    fft_dc = np.fft.rfft(qd_dense, axis=0)[0].real / len(dense)
    t = T * np.arange(int(round((0.5 + 7 * PERIOD + 0.01) / T)))
    q, qd = drifting_signal(t, rate)
    np.testing.assert_allclose(dc_component(t, q, qd, PERIOD, 0.5), fft_dc, atol=1e-12)


def test_metrics_are_absent_without_two_cycle_instants():
    """An episode shorter than one whole cycle has no drift metrics (and the instants list is empty or one)."""
    t = T * np.arange(500)
    q, qd = drifting_signal(t, 0.1)
    assert len(cycle_instants(t, PERIOD, 0.2)) == 1
    assert drift_metrics(t, q, qd, q, qd, PERIOD, 0.2, lambda q: np.ones(len(q))) == {}


def reference_over_cycles(robot, name, cycles=20):
    """Returns (t, reference, task) of a redundancy task with the robot's defaults, sampled at 1 ms."""
    spec = get_robot(robot)
    home = mujoco.MjModel.from_xml_path(str(ASSETS_DIR / robot / f"{robot}.xml")).key("home").qpos.copy()
    task = make_task(name, home, spec.task_space, spec.task_defaults.get(name), {"cycles": cycles})
    t = T * np.arange(int(round(task.default_duration / T)))
    return t, task.reference(t), task


@pytest.mark.parametrize("robot", ["planar_3r", "planar_4r", "planar_5r", "roboturb_planar", "roboturb"])
def test_over_20_cycles_clp_drifts_and_olm_repeats(robot):
    """Duarte's result on every redundant robot: CLP's joints drift every cycle, OLM's come back.

    The default circle is Duarte's drifting case (r = 1 m, rho = 0.5 m, omega0 = 3 rad/s on the 3 m arms; the
    same proportions on the Roboturbs' 0.65 m chain). CLP drifts by 0.2-0.7 rad per cycle on the nR arms and
    ~0.02 rad on the Roboturbs (whose 0.05 m tool link leaves little redundancy); OLM repeats to round-off.
    """
    t, clp, task = reference_over_cycles(robot, "clp_circle")
    _, olm, _ = reference_over_cycles(robot, "olm_circle")
    clp_drift = drift_per_cycle(t, clp.q, clp.qd, task.cycle_period, task.cycle_start)
    olm_drift = drift_per_cycle(t, olm.q, olm.qd, task.cycle_period, task.cycle_start)
    assert len(clp_drift) == len(olm_drift) == 20
    assert clp_drift.mean() > 1e-2 and clp_drift.min() > 1e-4
    assert olm_drift.max() < 1e-9


def test_the_non_redundant_2r_does_not_drift_under_clp():
    """With n = m there is no null space: CLP's integration comes back to the same joints every cycle.

    What it reads, ~1e-7 rad, is the Euler samples' own ripple (their steps are qd T, not the path's chord),
    which the 1 ms grid samples at a different phase each cycle; it does not accumulate (DC < 1e-8 rad/s),
    while the 3R's drift is 0.3 rad per cycle.
    """
    t, clp, task = reference_over_cycles("planar_2r_duarte", "clp_circle")
    assert drift_per_cycle(t, clp.q, clp.qd, task.cycle_period, task.cycle_start).max() < 1e-6
    assert np.abs(dc_component(t, clp.q, clp.qd, task.cycle_period, task.cycle_start)).max() < 1e-8


def test_episode_metrics_and_run_json_report_the_drift(capsys):
    """A tracked episode reports drift, tracked_drift, qd_dc and mean_manipulability; `run --json` prints them."""
    olm = run_episode(RunConfig("planar_3r", "computed_torque", "olm_circle", task_params={"cycles": 2}))
    clp = run_episode(RunConfig("planar_3r", "computed_torque", "clp_circle", task_params={"cycles": 2}))
    assert olm.metrics["drift"] < 1e-9 and clp.metrics["drift"] > 1e-2
    assert olm.metrics["mean_manipulability"] > clp.metrics["mean_manipulability"]  # Duarte: OLM has higher mu
    assert clp.metrics["qd_dc"] > 1e-2 > 1e-9 > olm.metrics["qd_dc"]
    assert olm.metrics["tracked_drift"] < 1e-3  # the plant repeats to the tracking error's cycle-to-cycle change
    code = main(["run", "planar_3r", "-c", "pd_gravity", "-t", "clp_circle", "--task-param", "cycles=2", "--json"])
    metrics = json.loads(capsys.readouterr().out)["metrics"]
    assert code == 0 and metrics["drift"] > 1e-2


def test_phase_portraits_are_written(tmp_path):
    """The plot function writes one image with a panel per joint."""
    t = T * np.arange(3000)
    q, qd = drifting_signal(t, 0.05)
    path = plot_phase_portraits(t, q, qd, tmp_path / "phase.png", start=0.5, title="test")
    assert path.stat().st_size > 5_000
