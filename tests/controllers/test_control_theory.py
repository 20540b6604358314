"""The laws against control theory: error dynamics, Lyapunov functions, adaptation, sliding, mismatch."""

import mujoco
import numpy as np
import pytest
from closed_loop import run_closed_loop

from armbench.benchmarks.episode import RunConfig, run_episode
from armbench.dynamics import RobotModel
from armbench.envs import ArmEnv

# Plants whose dynamics the controller's model describes exactly: the 2R has no friction; the PUMA's
# friction is not part of M, C, g, so it is removed.
EXACT_PLANTS = [("planar_2r", "nominal"), ("puma560", "friction_off")]


def wrong_model(robot, error=0.3, seed=0):
    """Returns the robot's model with every inertial parameter off by up to `error`."""
    env = ArmEnv(robot)
    return RobotModel.perturbed(env.nominal_model, env.joint_names, error, np.random.default_rng(seed))


@pytest.mark.parametrize("robot, scenario", EXACT_PLANTS)
def test_computed_torque_with_the_exact_model_gives_linear_error_dynamics(robot, scenario):
    """E'' + Kd e' + Kp e = 0 holds exactly at each sampling instant (plant forward dynamics).

    Over each zero-order-hold interval the residual is first order in the period: it halves when T halves.
    """
    residuals = {}
    for period in (0.001, 0.0005):
        trace = run_closed_loop(robot, "computed_torque", "sinusoid", scenario=scenario, duration=1.0,
                                initial_noise=0.05, timestep=period, control_period=period)  # fmt: skip
        kp, kd = trace.controller.kp, trace.controller.kd
        e, de = trace.q_ref - trace.q, trace.qd_ref - trace.qd
        qd_next = np.vstack([trace.qd[1:], trace.final_qd])
        residual = trace.qdd_ref - (qd_next - trace.qd) / period + kd * de + kp * e
        commanded = trace.qdd_ref + kd * de + kp * e
        # A held command drifts from the ideal one by at most T |du/dt| = |u_(k+1) - u_k| over an interval.
        assert np.abs(residual).max() <= np.abs(np.diff(commanded, axis=0)).max()
        residuals[period] = np.sqrt(np.mean(residual**2))
        if period == 0.001:
            model, data = trace.env.model, mujoco.MjData(trace.env.model)
            for k in range(0, len(trace.t), 97):
                data.qpos[:], data.qvel[:], data.ctrl[:] = trace.q[k], trace.qd[k], trace.tau[k]
                mujoco.mj_forward(model, data)
                instantaneous = trace.qdd_ref[k] - data.qacc + kd * de[k] + kp * e[k]
                np.testing.assert_allclose(instantaneous, 0.0, atol=1e-9, err_msg=f"t = {trace.t[k]}")
    assert residuals[0.001] / residuals[0.0005] == pytest.approx(2.0, rel=0.1)


@pytest.mark.parametrize("robot, scenario", EXACT_PLANTS)
def test_pd_plus_lyapunov_function_does_not_increase(robot, scenario):
    """V = 1/2 de' M(q) de + 1/2 e' Kp e (Paden-Panja) decreases along a run from a perturbed start.

    The only increases are sampling effects below 1e-6 V(0).
    """
    trace = run_closed_loop(robot, "pd_plus", "sinusoid", scenario=scenario, duration=3.0, initial_noise=0.1)
    plant = RobotModel(trace.env.model, trace.env.joint_names)
    e, de = trace.q_ref - trace.q, trace.qd_ref - trace.qd
    kp = trace.controller.kp
    lyapunov = np.array([0.5 * de[k] @ plant.mass_matrix(trace.q[k]) @ de[k] + 0.5 * e[k] @ (kp * e[k])
                         for k in range(len(e))])  # fmt: skip
    assert np.diff(lyapunov).max() <= 1e-6 * lyapunov[0]
    assert lyapunov[-1] < 1e-4 * lyapunov[0]


@pytest.mark.parametrize("robot, scenario", EXACT_PLANTS)
def test_slotine_li_lyapunov_function_does_not_increase(robot, scenario):
    """V = 1/2 s' M(q) s + 1/2 theta_err' Gamma^-1 theta_err (Slotine-Li) decreases from a 30 % wrong model.

    V decreases along a run that starts from a 30 % wrong model; the only increases are sampling effects
    below 1e-3 V(0) per step.
    """
    trace = run_closed_loop(robot, "adaptive", "sinusoid", scenario=scenario, duration=3.0, model=wrong_model(robot))
    plant = RobotModel(trace.env.model, trace.env.joint_names)
    law = trace.controller
    theta_true = plant.parameters()
    theta_hat = np.vstack([law.theta_initial] + [signals["theta_hat"] for signals in trace.signals[:-1]])
    s = np.array([signals["s"] for signals in trace.signals])
    lyapunov = np.array([0.5 * s[k] @ plant.mass_matrix(trace.q[k]) @ s[k]
                         + 0.5 * np.sum((theta_hat[k] - theta_true) ** 2 / law.gamma)
                         for k in range(len(s))])  # fmt: skip
    assert np.diff(lyapunov).max() <= 1e-3 * lyapunov[0]
    assert lyapunov[-1] < lyapunov[0]


def test_adaptive_law_learns_a_30_percent_wrong_puma_model_under_persistent_excitation():
    """The adaptive law learns a 30 % wrong model of the frictionless PUMA under persistent excitation.

    With six incommensurate sinusoids (0.37-0.92 Hz) as the excitation, the RMS error of the last second is
    below a tenth of the first second's, and the estimates stay bounded.
    """
    frequencies = (1.5 * np.array([0.25, 0.31, 0.37, 0.43, 0.53, 0.61])).tolist()
    trace = run_closed_loop("puma560", "adaptive", "sinusoid", scenario="model_error+friction_off", duration=30.0,
                            model=wrong_model("puma560"), task_params={"frequency": frequencies})  # fmt: skip
    error = trace.q_ref - trace.q
    first, last = np.sqrt(np.mean(error[:1000] ** 2)), np.sqrt(np.mean(error[-1000:] ** 2))
    assert last < first / 10, (first, last)
    theta_hat = np.array([signals["theta_hat"] for signals in trace.signals])
    theta_true = RobotModel(trace.env.model, trace.env.joint_names).parameters()
    scale = np.maximum(np.abs(theta_true), 1e-3)
    assert np.all(np.abs(theta_hat - theta_true) <= 3 * scale), "an estimate wandered off"


def test_parameter_projection_keeps_the_estimates_in_their_box():
    """With parameter_bound = 0.2 every estimate stays within 20 % of its initial value."""
    trace = run_closed_loop("planar_2r", "adaptive", "sinusoid", duration=3.0, model=wrong_model("planar_2r"),
                            gains={"parameter_bound": 0.2, "adaptation_rate": 100.0})  # fmt: skip
    start = trace.controller.theta_initial
    for signals in trace.signals:
        assert np.all(np.abs(signals["theta_hat"] - start) <= 0.2 * np.abs(start) + 1e-15)


@pytest.mark.parametrize("robot", ["planar_2r", "puma560"])
@pytest.mark.parametrize("task", ["step", "sinusoid"])
def test_sliding_variable_stays_in_the_boundary_layer_after_reaching_it(robot, task):
    """The sliding variable stays in the boundary layer once it has reached it, despite a 30 % wrong model.

    With a 30 % wrong model (and, on the PUMA, the plant's friction), once |s_i| <= Phi_i for every joint
    it stays there: the switching gain from the stated bounds dominates the model error.
    """
    trace = run_closed_loop(robot, "sliding_mode", task, model=wrong_model(robot), initial_noise=0.05)
    s = np.abs(np.array([signals["s"] for signals in trace.signals]))
    layer = np.array([signals["boundary_layer"] for signals in trace.signals])
    inside = np.all(s <= layer, axis=1)
    reached = int(np.argmax(inside))
    assert inside[reached], "the layer was never reached"
    assert reached * trace.env.control_period < 0.5
    assert inside[reached:].all(), f"left the layer at t = {trace.t[reached + np.argmin(inside[reached:])]} s"


@pytest.mark.parametrize("robot", ["planar_2r", "puma560"])
def test_on_the_model_error_scenario_adaptation_beats_a_wrong_computed_torque(robot):
    """On the model_error scenario, Slotine-Li beats computed torque that has the same wrong model.

    Computed torque with the wrong model tracks worse than with the right one, and Slotine-Li, which
    starts from the same wrong model, beats it over a long run.
    """

    def rms(controller, scenario):
        config = RunConfig(robot, controller, "sinusoid", scenario=scenario, duration=15.0)
        return run_episode(config).metrics["rms_error"]

    wrong_computed_torque = rms("computed_torque", "model_error")
    assert wrong_computed_torque > rms("computed_torque", "nominal")
    assert rms("adaptive", "model_error") < wrong_computed_torque
