"""Scenario texts (parsing, canonical names, levels) and each plant condition against a direct computation."""

import copy
import dataclasses
import math

import mujoco
import numpy as np
import pytest

from armbench.benchmarks.episode import RunConfig, run_episode
from armbench.benchmarks.loop import ClosedLoop
from armbench.envs import ROBOTS
from armbench.envs.arm_env import ArmEnv
from armbench.envs.plant import add_actuator_lag, robot_spec_from_assets
from armbench.envs.robots import get_robot
from armbench.envs.scenarios import (
    KINDS,
    SCENARIOS,
    STANDARD_GRAVITY,
    Scenario,
    get_scenario,
    scenario_parameters,
    with_level,
)

CONDITION_FIELDS = [f.name for f in dataclasses.fields(Scenario) if f.name not in ("name", "description")]


def condition(scenario):
    """Returns the plant condition of a scenario: every field but its name and description."""
    return {name: getattr(scenario, name) for name in CONDITION_FIELDS}


# -- names ------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", list(SCENARIOS))
def test_the_preset_names_keep_their_name_and_their_condition(name):
    """Each preset (nominal, payload, ..., sampling_22ms) parses to itself, under its own name."""
    scenario = get_scenario(name)
    assert scenario.name == name
    assert condition(scenario) == condition(SCENARIOS[name])


@pytest.mark.parametrize(
    "text, canonical",
    [
        ("nominal", "nominal"),
        ("sensor_noise+model_error", "model_error+sensor_noise"),  # kinds in registry order
        ("friction(scale=0)", "friction_off"),  # a kind at a preset's level is the preset
        ("friction", "friction_off"),
        ("sampling(period=0.022)", "sampling_22ms"),
        ("model_error(size=0.3)", "model_error"),  # a default is omitted
        ("delay(periods=0)", "nominal"),  # a neutral level changes nothing
        ("disturbance(force=0, start=3)", "nominal"),
        ("nominal+payload", "payload"),
        ("  delay ( periods = 2.0 ) + model_error(size=5e-1)", "model_error(size=0.5)+delay(periods=2)"),
        ("disturbance(start=1e+1)", "disturbance(start=10.0)"),  # a '+' inside a number is not a join
        ("sensor_noise(velocity=0.02, position=0.001)", "sensor_noise(velocity=0.02)"),
        ("disturbance(duration=0.5, force=2)", "disturbance(force=2.0, duration=0.5)"),
    ],
)
def test_equal_conditions_have_one_canonical_name(text, canonical):
    """The canonical name orders kinds, drops defaults and neutral kinds, and prefers preset names."""
    assert get_scenario(text).name == canonical


@pytest.mark.parametrize(
    "text",
    ["payload(scale=0.25)+friction(scale=2)+model_error(size=0.1)+sensor_noise(position=0.002)",
     "quantization(counts=1000)+torque_noise(std=0.05)+delay(periods=3)+actuator_lag(time_constant=0.002)",
     "disturbance(force=3, start=0.2, duration=0.05)+sampling(period=0.005)", "sensor_noise+sampling_22ms"],
)  # fmt: skip
def test_a_canonical_name_parses_back_to_the_same_scenario(text):
    """get_scenario(s.name) == s: the name carries the whole condition."""
    scenario = get_scenario(text)
    assert get_scenario(scenario.name) == scenario


def test_with_level_sets_one_parameter_and_adds_the_kind_at_its_defaults():
    """with_level returns the canonical text of the condition with the level set."""
    assert with_level("nominal", "delay.periods", 3) == "delay(periods=3)"
    assert with_level("nominal", "model_error.size", 0.0) == "nominal"
    assert with_level("model_error", "model_error.size", 0.5) == "model_error(size=0.5)"
    assert with_level("sampling_22ms", "sampling.period", 0.002) == "sampling(period=0.002)"
    assert with_level("sampling_22ms", "sampling.period", 0.001) == "sampling_1ms"  # a preset's level
    assert with_level("friction(scale=0.5)", "friction.scale", 0) == "friction_off"
    assert with_level("payload", "sensor_noise.velocity", 0.05) == "payload+sensor_noise(velocity=0.05)"
    assert with_level("delay(periods=2)", "disturbance.force", 2.0) == "delay(periods=2)+disturbance(force=2.0)"
    # The same condition spelt two ways gives the same result.
    assert with_level("sensor_noise(position=0, velocity=0)", "sensor_noise.velocity", 0.05) == with_level(
        "nominal", "sensor_noise.velocity", 0.05
    )


def test_levels_computed_by_a_sweep_get_the_name_of_the_typed_number():
    """Levels from a linspace (0.15000000000000002, ...) are rounded to 12 digits: names a user can type."""
    for level in np.linspace(0.0, 0.5, 11):
        name = with_level("nominal", "model_error.size", level)
        assert get_scenario(name).model_error == round(level, 12)
        assert "0000000" not in name and "9999999" not in name, name
    assert with_level("nominal", "delay.periods", np.float64(4.0)) == "delay(periods=4)"
    assert with_level("nominal", "quantization.counts", np.int64(1024)) == "quantization(counts=1024)"


@pytest.mark.parametrize(
    "text, attribute, expected",
    [
        ("payload+payload(scale=0.5)", "payload_scale", 1.5),  # payloads add
        ("friction(scale=0.5)+friction(scale=3)", "friction_scale", 1.5),  # factors multiply
        ("sensor_noise(position=0.004)+sensor_noise", "position_noise", 0.004),  # noises take the larger
        ("sensor_noise(position=0.004)+sensor_noise", "velocity_noise", 0.01),
        ("model_error(size=0.1)+model_error", "model_error", 0.3),
        ("torque_noise(std=0.2)+torque_noise", "torque_noise", 0.2),
        ("delay(periods=2)+delay", "delay_periods", 3),  # delays in series add
        ("quantization(counts=1000)+quantization", "quantization_counts", 1000),  # the coarser encoder
        ("actuator_lag(time_constant=0.05)+actuator_lag", "actuator_lag", 0.05),  # the slower drive
        ("disturbance+disturbance(force=2)", "disturbance_force", 3.0),  # forces add, same timing
        ("sampling_22ms+sampling(period=0.022)", "control_period", 0.022),
    ],
)
def test_a_kind_given_twice_combines_by_its_rule(text, attribute, expected):
    """Each parameter combines by its documented rule."""
    assert getattr(get_scenario(text), attribute) == expected


@pytest.mark.parametrize(
    "text, message",
    [
        ("icy", "unknown scenario 'icy'; valid scenarios: nominal, payload"),
        ("delay(period=2)", "bad parameter 'period=2' of scenario 'delay'; delay takes delay(periods (control"),
        ("delay(periods=1.5)", "delay.periods = '1.5' is not an integer"),
        ("model_error(size=1)", "model_error.size = '1' is outside [0, 1)"),
        ("payload(scale=-1)", "payload.scale = '-1' is outside [0, 100]"),
        ("payload(scale=inf)", "payload.scale = 'inf' is not finite"),
        ("torque_noise(std=nan)", "torque_noise.std = 'nan' is not finite"),
        ("sampling(period=0)", "sampling.period = '0' is outside (0, 10]"),
        ("actuator_lag(time_constant=fast)", "actuator_lag.time_constant = 'fast' is not a number"),
        ("delay(periods=1, periods=2)", "delay.periods given twice"),
        ("friction_off(scale=0.5)", "'friction_off' is a preset and takes no parameters"),
        ("sampling_22ms+sampling(period=0.001)", "sampling.period = 0.022 and 0.001; its period must agree"),
        ("disturbance+disturbance(start=2)", "disturbance.start = 1.0 and 2.0"),
        ("payload(scale=60)+payload(scale=60)", "payload.scale = 120.0 is outside [0, 100]"),
        ("delay(periods=2", "malformed scenario 'delay(periods=2'"),
        ("payload+", "malformed scenario ''"),
        ("", "scenario must be a non-empty text"),
    ],
)
def test_a_bad_scenario_text_names_the_bad_value_and_the_valid_choices(text, message):
    """Every error names what is wrong; unknown names list the valid ones with units and ranges."""
    with pytest.raises(ValueError) as error:
        get_scenario(text)
    assert message in str(error.value)
    if message.startswith("unknown"):
        assert "delay(periods (control periods, integer in [0, 10000], default 1))" in str(error.value)


def test_with_level_refuses_unknown_parameters_and_non_numbers():
    """with_level lists the valid kind.parameter names; a bool is not a level."""
    message = r"unknown scenario parameter 'delay.period'; valid parameters: .*delay.periods"
    with pytest.raises(ValueError, match=message):
        with_level("nominal", "delay.period", 2)
    with pytest.raises(ValueError, match="has type bool, not a number"):
        with_level("nominal", "delay.periods", True)


def test_every_scenario_field_is_one_parameter_of_one_kind():
    """A new field must be registered as a kind's parameter, or names and sweeps would not see it.

    Each field's default is its parameter's neutral level (the value that changes nothing), except a
    qualifier's (a disturbance's timing), whose default is the kind's default.
    """
    owners = [(kind, name, info) for kind, table in scenario_parameters().items() for name, info in table.items()]
    assert sorted(info.field for _, _, info in owners) == sorted(CONDITION_FIELDS)
    defaults = {f.name: f.default for f in dataclasses.fields(Scenario)}
    for kind, name, info in owners:
        assert info.unit and info.description and info.low <= info.default <= info.high, f"{kind}.{name}"
        if info.qualifier:
            assert defaults[info.field] == info.default, f"{kind}.{name}"
        assert not KINDS[kind].is_present({n: defaults[i.field] for n, i in KINDS[kind].parameters.items()})


def test_is_random_marks_the_conditions_that_draw_random_numbers():
    """Noises, model error and the disturbance's direction are random; the rest is deterministic."""
    random = ["sensor_noise", "model_error", "torque_noise", "disturbance", "payload+torque_noise(std=0.001)"]
    deterministic = ["nominal", "payload", "friction_off", "sampling_22ms", "delay", "quantization", "actuator_lag",
                     "sensor_noise(position=0, velocity=0)", "model_error(size=0)+delay(periods=3)"]  # fmt: skip
    assert all(get_scenario(text).is_random for text in random)
    assert not any(get_scenario(text).is_random for text in deterministic)


# -- the conditions on the plant ---------------------------------------------------------------------------


class Replay:
    """A controller that returns a fixed torque sequence, one row per step."""

    def __init__(self, torques):
        """Keeps the sequence, shape (N, n)."""
        self.torques, self.k = torques, 0

    def act(self, obs):
        """Returns the next row."""
        self.k += 1
        return self.torques[self.k - 1]

    def signals(self):
        """Returns no signals."""
        return {}


def test_delay_applies_at_step_k_the_command_of_step_k_minus_d():
    """The loop's tau (data.ctrl) at step k is the command of step k - d; the first d steps get the first one."""
    delay, steps = 3, 40
    env = ArmEnv("planar_2r", scenario=f"delay(periods={delay})", duration=steps * 0.001)
    commands = np.random.default_rng(0).uniform(-5.0, 5.0, size=(steps, 2))  # inside the limits: no clipping
    loop = ClosedLoop(env, Replay(commands))
    history = loop.run(seed=0)
    expected = commands[np.maximum(np.arange(steps) - delay, 0)]
    np.testing.assert_array_equal(history.tau, expected)
    assert not loop.diverged


def test_torque_noise_has_the_standard_deviation_of_its_level():
    """Applied minus commanded torque: zero-mean Gaussian, std = level x each joint's limit, white.

    N = 1500 draws per joint: a sample std's relative standard error is 1/sqrt(2N) = 1.8 %, a mean's and a
    lag-1 correlation's standard error 1/sqrt(N) = 2.6 % (of the std); each is checked at 5 standard errors.
    """
    level, steps = 0.02, 1500
    env = ArmEnv("puma560", scenario=f"torque_noise(std={level})", duration=steps * 0.001)
    env.reset(seed=0)
    command = 0.1 * env.torque_limit  # 0.1 + 5 sigma of noise stays inside the limits: nothing clipped
    noise = np.zeros((steps, env.n_joints))
    for k in range(steps):
        _, _, _, _, info = env.step(command)
        noise[k] = (env.data.ctrl - command) / (level * env.torque_limit)
        assert info["clipped"] == 0
    assert np.all(np.abs(noise.std(axis=0) - 1.0) < 5 / math.sqrt(2 * steps))
    assert np.all(np.abs(noise.mean(axis=0)) < 5 / math.sqrt(steps))
    lag1 = (noise[1:] * noise[:-1]).mean(axis=0)
    assert np.all(np.abs(lag1) < 5 / math.sqrt(steps))


def test_actuator_lag_force_step_response_is_one_minus_exp_of_minus_t_over_tau():
    """After a step of the command at t1, the actuator force is u (1 - exp(-(t - t1)/tau)) at every physics step.

    The lag is MuJoCo's filter integrated by RK4 with h / tau = 0.1: RK4's local error on a linear ODE is
    (h/tau)^5 / 5! = 8.3e-8 per step, so at most 4.2e-6 after 50 steps; tolerance 5e-6 of the step.
    """
    tau, h = 0.01, 0.001
    env = ArmEnv("planar_2r", scenario=f"actuator_lag(time_constant={tau})", control_period=h, duration=1.0)
    env.reset(seed=0)
    assert env.model.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4 and env.model.opt.timestep == h
    first = np.array([2.0, -1.0])
    _, _, _, _, info = env.step(first)
    np.testing.assert_allclose(info["actuator_force"], first, atol=1e-15)  # the first command sets the filter
    step = np.array([12.0, -4.0])
    forces, times = [], []
    for _ in range(50):
        _, _, _, _, info = env.step(step)
        forces.append(info["actuator_force"])
        times.append(info["time"] - h)  # the step began at t1 = h
        np.testing.assert_array_equal(env.data.ctrl, step)  # the loop's tau stays the command
    response = first + (step - first) * (1 - np.exp(-np.array(times) / tau))[:, None]
    np.testing.assert_allclose(forces, response, rtol=0, atol=5e-6 * np.abs(step - first).max())


def test_actuator_lag_is_exact_under_the_euler_integrator():
    """Under Euler the lag uses MuJoCo's filterexact: act = 1 - exp(-t/tau) to round-off at every step."""
    spec = robot_spec_from_assets(get_robot("planar_2r"))
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_EULER
    spec.option.gravity = [0.0, 0.0, 0.0]
    add_actuator_lag(spec, 0.004)
    model = spec.compile()
    data = mujoco.MjData(model)
    data.ctrl[:] = [1.0, -2.0]
    for i in range(1, 30):
        mujoco.mj_step(model, data)
        np.testing.assert_allclose(data.act, data.ctrl * (1 - math.exp(-i * model.opt.timestep / 0.004)), atol=1e-14)


def test_quantised_q_is_a_whole_count_within_half_a_count_of_the_truth():
    """Measured q = a multiple of 2 pi / N (0.1 m per rad on the rail), at most half a count from the true q."""
    counts = 1000
    env = ArmEnv("roboturb_planar", scenario=f"quantization(counts={counts})", duration=1.0)
    assert env.joint_units[0] == "m"
    count = 2 * math.pi / counts * np.where(np.array(env.joint_units) == "m", 0.1, 1.0)
    obs, _ = env.reset(seed=0)
    rng = np.random.default_rng(1)
    for _ in range(60):
        q, qd = (value.copy() for value in env.true_state())
        ratio = obs["q"] / count
        np.testing.assert_allclose(ratio, np.round(ratio), rtol=0, atol=1e-9)
        assert np.all(np.abs(obs["q"] - q) <= 0.5 * count * (1 + 1e-12))
        np.testing.assert_array_equal(obs["qd"], qd)  # the velocity reading is not quantised
        obs, *_ = env.step(rng.uniform(-0.5, 0.5) * env.torque_limit)


@pytest.mark.parametrize("robot", ["planar_2r", "puma560", "parallel_3rrr", "roboturb"])
def test_the_disturbance_acts_on_the_joints_as_the_jacobian_transpose_of_the_force(robot):
    """The wrench the env applies gives the joints the accelerations of qfrc = J_site^T F (MuJoCo's mapping).

    F has the documented magnitude (force x payload mass x g) and lies in the span of the tool's motion.
    The env's wrench (force at the tool body's centre of mass plus the moment of the site's offset), set
    for the one physics step of the control period, is compared at the pose it was computed at with the
    site Jacobian's J^T F, both through MuJoCo's forward dynamics; they agree to round-off.
    """
    spec = get_robot(robot)
    timestep = robot_spec_from_assets(spec).option.timestep
    env = ArmEnv(robot, scenario="disturbance(force=3, start=0, duration=1)", control_period=timestep)
    env.reset(seed=2)
    force = env.disturbance_force
    np.testing.assert_allclose(np.linalg.norm(force), 3 * spec.payload.mass * STANDARD_GRAVITY, rtol=1e-12)
    model = env.model
    start = mujoco.MjData(model)
    start.qpos[:], start.qvel[:] = env.data.qpos, env.data.qvel
    env.step(np.zeros(env.n_joints))
    body = model.site_bodyid[env._site_id]
    wrench = env.data.xfrc_applied[body].copy()

    def accelerations(xfrc=None, qfrc=None):
        data = copy.copy(start)
        if xfrc is not None:
            data.xfrc_applied[body] = xfrc
        if qfrc is not None:
            data.qfrc_applied[:] = qfrc
        mujoco.mj_forward(model, data)
        return data.qacc.copy()

    mujoco.mj_forward(model, start)
    jacobian = np.zeros((3, model.nv))
    mujoco.mj_jacSite(model, start, jacobian, None, env._site_id)
    np.testing.assert_allclose(jacobian @ np.linalg.pinv(jacobian) @ force, force, atol=1e-9 * np.linalg.norm(force))
    free, pushed, expected = accelerations(), accelerations(xfrc=wrench), accelerations(qfrc=jacobian.T @ force)
    scale = np.abs(expected - free).max()
    assert scale > 1e-3  # the force changes the accelerations: the comparison is not between equal states
    np.testing.assert_allclose(pushed, expected, rtol=0, atol=1e-9 * scale)


@pytest.mark.parametrize("robot", ["planar_2r", "roboturb"])
def test_holding_a_pose_under_the_disturbance_needs_gravity_minus_j_transpose_f_in_its_window(robot):
    """Rest needs tau = g(q) - J^T F while the force is on (steps in [start, start + duration)), else g(q).

    Both robots have no joint friction, so a wrong force, moment arm or window would move them; without
    the J^T F term the same law does move the robot (the check can fail).
    """
    h, start, duration, steps = 0.001, 0.05, 0.1, 200

    def final_motion(compensate):
        env = ArmEnv(robot, scenario=f"disturbance(force=1, start={start}, duration={duration})", duration=steps * h)
        env.reset(seed=5)
        home, scratch = env.data.qpos.copy(), mujoco.MjData(env.model)
        jacobian = np.zeros((3, env.model.nv))
        for k in range(steps):
            scratch.qpos[:], scratch.qvel[:] = env.data.qpos, env.data.qvel
            mujoco.mj_forward(env.model, scratch)
            tau = scratch.qfrc_bias[env.dof_index].copy()  # gravity at rest
            if compensate and start <= k * h < start + duration - 1e-12:
                mujoco.mj_jacSite(env.model, scratch, jacobian, None, env._site_id)
                tau -= (jacobian.T @ env.disturbance_force)[env.dof_index]
            env.step(tau)
        return np.abs(env.data.qpos - home).max()

    assert final_motion(compensate=True) < 1e-9
    assert final_motion(compensate=False) > 1e-3


NEW_KINDS = ["delay(periods=2)", "torque_noise(std=0.02)", "quantization(counts=2048)",
             "actuator_lag(time_constant=0.005)", "disturbance(force=2, start=0.05, duration=0.05)"]  # fmt: skip


@pytest.mark.parametrize("robot", list(ROBOTS))
@pytest.mark.parametrize("scenario", NEW_KINDS)
def test_every_new_kind_runs_an_episode_on_every_robot(robot, scenario):
    """PD+gravity holds a short step episode under each new condition without diverging."""
    result = run_episode(RunConfig(robot, "pd_gravity", "step", scenario=scenario, duration=0.15))
    assert not result.diverged, result.reason
    assert result.steps == result.history.t.shape[0] > 0
    assert np.isfinite(result.history.qpos).all()


@pytest.mark.parametrize("robot", list(ROBOTS))
def test_all_conditions_together_are_reproducible_from_the_seed(robot):
    """Every kind at once: equal seeds give identical episodes, another seed a different one."""
    scenario = "+".join([*NEW_KINDS, "sensor_noise", "payload", "model_error"])

    def run(seed):
        return run_episode(RunConfig(robot, "pd_gravity", "step", scenario=scenario, seed=seed, duration=0.1))

    first, second, other = run(3), run(3), run(4)
    assert not first.diverged, first.reason
    np.testing.assert_array_equal(first.history.qpos, second.history.qpos)
    np.testing.assert_array_equal(first.history.tau, second.history.tau)
    assert not np.array_equal(first.history.qpos, other.history.qpos)
