"""The laws against control theory, on the plants as they are (the PUMA's joint friction included).

Every closed loop here is `armbench.benchmarks.loop.ClosedLoop`, the loop users run.
"""

import mujoco
import numpy as np
import pytest

from armbench.benchmarks.episode import RunConfig, run_episode
from armbench.benchmarks.loop import ClosedLoop
from armbench.controllers import make_controller
from armbench.dynamics import RobotModel, perturbed_model, smooth_sign
from armbench.envs import ArmEnv

# The 2R has no friction; the PUMA has the consensus viscous and Coulomb friction, which the model knows.
ROBOTS = ["planar_2r", "puma560"]
# Beyond this joint speed (rad/s) MuJoCo's soft dry friction is saturated at F on the PUMA (its zone reaches
# 0.08 rad/s at the waist) and the model's tanh(v / 0.003) equals the sign to 1e-12.
SLIDING_SPEED = 0.15


def run_law(robot, controller, task, *, model=None, gains=None, seed=0, **env_kwargs):
    """Returns (env, controller, history) of a closed-loop episode of `controller` on the plant."""
    env = ArmEnv(robot, task=task, **env_kwargs)
    law = make_controller(controller, env, gains, model=model)
    loop = ClosedLoop(env, law)
    history = loop.run(seed=seed)
    assert not loop.diverged, loop.reason
    return env, law, history


def wrong_model(robot, error=0.3, seed=0):
    """Returns the robot's model with every parameter off by up to `error` (the model_error perturbation)."""
    env = ArmEnv(robot)
    return RobotModel(perturbed_model(env.nominal_model, error, np.random.default_rng(seed)), env.joint_names)


def plant_forward(model, qpos, qvel, ctrl):
    """Returns MuJoCo's (qacc, M, qfrc_constraint) at a state under a torque: the plant's own forward dynamics."""
    data = mujoco.MjData(model)
    data.qpos[:], data.qvel[:], data.ctrl[:] = qpos, qvel, ctrl
    mujoco.mj_forward(model, data)
    mass = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, mass)
    return data.qacc.copy(), mass, data.qfrc_constraint.copy()


@pytest.mark.parametrize("robot", ROBOTS)
def test_computed_torque_cancels_the_plant_up_to_the_coulomb_sign_it_takes_from_the_error_dynamics(robot):
    """M(q) (u - qdd) = -(F tanh(qd_r / w) + the plant's dry-friction force) at every sampled state.

    Computed torque cancels M, C, g and the viscous friction at the measured state and takes the Coulomb
    sign from qd_r = qd_ref + (Kp / Kd) e, so the plant's acceleration (MuJoCo's forward dynamics at the
    logged state and torque) differs from the commanded u only by the Coulomb mismatch, whose plant side is
    MuJoCo's own friction constraint force. Where every joint slides (|qd|, |qd_r| > 0.15 rad/s, same sign)
    the mismatch is zero and the error dynamics e'' + Kd e' + Kp e = 0 hold exactly.
    """
    env, law, history = run_law(robot, "computed_torque", "sinusoid", duration=2.0, initial_noise=0.05)
    kp, kd = law.kp, law.kd
    e, de = history.q_ref - history.q, history.qd_ref - history.qd
    commanded = history.qdd_ref + kd * de + kp * e
    coulomb = env.model.dof_frictionloss
    sliding_samples = 0
    for k in range(0, len(history.t), 7):
        qacc, mass, constraint = plant_forward(env.model, history.qpos[k], history.qvel[k], history.tau[k])
        sign_velocity = history.qd_ref[k] + law.kp / law.kd * e[k]
        mismatch = coulomb * smooth_sign(sign_velocity, law.model.joint_friction_model.width) + constraint
        # Both sides are O(100) N m on the PUMA: 1e-9 N m is round-off of the two inverse dynamics.
        np.testing.assert_allclose(mass @ (commanded[k] - qacc), -mismatch, atol=1e-9, err_msg=f"k = {k}")
        speed = history.qd[k]
        sliding = np.all((np.minimum(np.abs(speed), np.abs(sign_velocity)) > SLIDING_SPEED)
                         & (speed * sign_velocity > 0) | (coulomb == 0))  # fmt: skip
        if sliding:
            sliding_samples += 1
            np.testing.assert_allclose(commanded[k] - qacc, 0.0, atol=1e-9, err_msg=f"k = {k}, sliding")
    assert sliding_samples > 10


def test_computed_torque_residual_is_first_order_in_the_control_period():
    """On the frictionless 2R the sampled error dynamics' residual halves when the control period halves.

    Over each zero-order-hold interval the command drifts from the ideal one by at most T |du/dt|.
    """
    residuals = {}
    for period in (0.001, 0.0005):
        _, law, history = run_law("planar_2r", "computed_torque", "sinusoid", duration=1.0, initial_noise=0.05,
                                  timestep=period, control_period=period)  # fmt: skip
        e, de = history.q_ref - history.q, history.qd_ref - history.qd
        qd_next = history.qd[1:]
        commanded = history.qdd_ref + law.kd * de + law.kp * e
        residual = commanded[:-1] - (qd_next - history.qd[:-1]) / period
        assert np.abs(residual).max() <= np.abs(np.diff(commanded, axis=0)).max()
        residuals[period] = np.sqrt(np.mean(residual**2))
    assert residuals[0.001] / residuals[0.0005] == pytest.approx(2.0, rel=0.1)


@pytest.mark.parametrize("robot", ROBOTS)
def test_pd_plus_lyapunov_function_decreases_but_for_the_work_of_the_plant_friction_the_model_misses(robot):
    """V = 1/2 de' M(q) de + 1/2 e' Kp e (Paden-Panja) decreases along a run from a perturbed start.

    PD+ evaluates the model's friction f at the reference velocity; with the plant's friction f_p,
    dV/dt = -de' Kd de + P, P = -de' (f(qd_ref) - f_p(qd)). P <= 0 wherever the plant's friction is the model's
    (f is monotone), so V cannot increase there. Inside MuJoCo's soft dry-friction zone f_p is not a function of
    the velocity and P can be positive: every increase of V is bounded by that work T max(P, 0), with f_p read
    from MuJoCo's own damping and friction constraint force at the logged state, plus sampling effects below
    1e-6 V(0). The 2R has no friction (P = 0).
    """
    env, law, history = run_law(robot, "pd_plus", "sinusoid", duration=3.0, initial_noise=0.1)
    plant = RobotModel(env.model, env.joint_names)
    e, de = history.q_ref - history.q, history.qd_ref - history.qd
    lyapunov = np.array([0.5 * de[k] @ plant.mass_matrix(history.q[k]) @ de[k] + 0.5 * e[k] @ (law.kp * e[k])
                         for k in range(len(e))])  # fmt: skip
    friction_work = np.zeros(len(e) - 1)
    for k in range(len(e) - 1):
        _, _, constraint = plant_forward(env.model, history.qpos[k], history.qvel[k], history.tau[k])
        plant_friction = env.model.dof_damping * history.qd[k] - constraint
        power = -de[k] @ (law.model.friction(history.q[k], history.qd_ref[k]) - plant_friction)
        friction_work[k] = env.control_period * max(power, 0.0)
    assert np.all(np.diff(lyapunov) <= friction_work + 1e-6 * lyapunov[0])
    assert lyapunov[-1] < 1e-4 * lyapunov[0]


@pytest.mark.parametrize("robot", ROBOTS)
def test_slotine_li_lyapunov_function_does_not_increase(robot):
    """V = 1/2 s' M(q) s + 1/2 theta_err' Gamma^-1 theta_err (Slotine-Li) decreases from a 30 % wrong model.

    theta includes the friction coefficients, which the law adapts; the only increases are sampling effects
    below 1e-3 V(0) per step.
    """
    env, law, history = run_law(robot, "adaptive", "sinusoid", duration=3.0, model=wrong_model(robot))
    plant = RobotModel(env.model, env.joint_names)
    theta_true = plant.parameters()
    theta_hat = np.vstack([law.theta_initial, history.signals["theta_hat"][:-1]])
    s = history.signals["s"]
    lyapunov = np.array([0.5 * s[k] @ plant.mass_matrix(history.q[k]) @ s[k]
                         + 0.5 * np.sum((theta_hat[k] - theta_true) ** 2 / law.gamma)
                         for k in range(len(s))])  # fmt: skip
    assert np.diff(lyapunov).max() <= 1e-3 * lyapunov[0]
    assert lyapunov[-1] < lyapunov[0]


def test_adaptive_law_learns_a_30_percent_wrong_puma_model_with_its_friction():
    """Under model_error (masses, inertias, friction 30 % off) the adaptive law converges on the PUMA as it is.

    On the default sinusoid (persistent excitation), 20 s, seed 1: the RMS error of the last second is below
    a tenth of the first second's, and the estimates stay within three times each parameter's size of the
    truth.
    """
    result = run_episode(RunConfig("puma560", "adaptive", "sinusoid", scenario="model_error", seed=1, duration=20.0))
    assert not result.diverged
    history = result.history
    error = history.q_ref - history.q
    first, last = np.sqrt(np.mean(error[:1000] ** 2)), np.sqrt(np.mean(error[-1000:] ** 2))
    assert last < first / 10, (first, last)
    env = ArmEnv("puma560")
    theta_true = env.robot_model().parameters()
    scale = np.maximum(np.abs(theta_true), 1e-3)
    assert np.all(np.abs(history.signals["theta_hat"] - theta_true) <= 3 * scale), "an estimate wandered off"


def test_parameter_projection_keeps_the_estimates_in_their_box():
    """With parameter_bound = 0.2 every estimate stays within 20 % of its initial value."""
    _, law, history = run_law("planar_2r", "adaptive", "sinusoid", duration=3.0, model=wrong_model("planar_2r"),
                              gains={"parameter_bound": 0.2, "adaptation_rate": 100.0})  # fmt: skip
    start = law.theta_initial
    assert np.all(np.abs(history.signals["theta_hat"] - start) <= 0.2 * np.abs(start) + 1e-15)


@pytest.mark.parametrize("robot", ROBOTS)
@pytest.mark.parametrize("task", ["step", "sinusoid"])
def test_sliding_variable_stays_in_the_boundary_layer_after_reaching_it(robot, task):
    """The sliding variable stays in the boundary layer once it has reached it, despite a 30 % wrong model.

    With the model_error perturbation (and, on the PUMA, the plant's friction), once |s_i| <= Phi_i for every
    joint it stays there: the switching gain from the stated bounds dominates the model error.
    """
    env, _, history = run_law(robot, "sliding_mode", task, model=wrong_model(robot), initial_noise=0.05)
    s = np.abs(history.signals["s"])
    inside = np.all(s <= history.signals["boundary_layer"], axis=1)
    reached = int(np.argmax(inside))
    assert inside[reached], "the layer was never reached"
    assert reached * env.control_period < 0.5
    assert inside[reached:].all(), f"left the layer at t = {history.t[reached + np.argmin(inside[reached:])]} s"


@pytest.mark.parametrize("robot", ROBOTS)
def test_on_the_model_error_scenario_adaptation_beats_a_wrong_computed_torque(robot):
    """On the model_error scenario, Slotine-Li beats computed torque that has the same wrong model.

    Computed torque with the wrong model tracks worse than with the right one, and Slotine-Li, which
    starts from the same wrong model, beats it over a long run.
    """

    def rms(controller, scenario):
        config = RunConfig(robot, controller, "sinusoid", scenario=scenario, duration=15.0)
        return run_episode(config).metrics["rms_error_rad"]

    wrong_computed_torque = rms("computed_torque", "model_error")
    assert wrong_computed_torque > rms("computed_torque", "nominal")
    assert rms("adaptive", "model_error") < wrong_computed_torque
