"""ArmEnv: the Gymnasium contract, the spaces, timing, clipping, refusal of bad input, divergence."""

import inspect
import re
import warnings

import gymnasium as gym
import mujoco
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import armbench  # noqa: F401  (registers the ids)
from armbench.envs import ROBOTS, ArmEnv
from armbench.envs.arm_env import frame_skip_for
from armbench.envs.scenarios import Scenario

ENV_IDS = [spec.env_id for spec in ROBOTS.values()]

# Deliberate departures from Gymnasium's recommendations, not defects: actions are physical torques with the
# actuators' real limits (not [-1, 1]), and joint states have no a-priori bound.
_EXPECTED_RECOMMENDATIONS = (
    "symmetric and normalized space",
    "minimum value is -infinity",
    "maximum value is infinity",
)


@pytest.mark.parametrize("env_id", ENV_IDS)
@pytest.mark.parametrize("task", ["step", "circle"])
def test_check_env_passes_without_unexpected_warnings(env_id, task):
    """Gymnasium's env checker passes; the only warnings are the deliberate design choices above."""
    env = gym.make(env_id, task=task, duration=0.05).unwrapped
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env, skip_render_check=True)
    unexpected = [str(w.message) for w in caught if not any(s in str(w.message) for s in _EXPECTED_RECOMMENDATIONS)]
    assert not unexpected, unexpected
    env.close()


def test_script_without_import_reaches_the_env_through_the_module_prefix():
    """gym.make("armbench:armbench/Planar2R-v0") works (it imports armbench first)."""
    env = gym.make("armbench:armbench/Planar2R-v0")
    assert isinstance(env.unwrapped, ArmEnv)
    env.close()


@pytest.mark.parametrize("control_period", [0.001, 0.002, 0.022])
def test_dt_equals_control_period_and_frame_skip_follows(control_period):
    """env.dt is the control period, an integer number of physics steps."""
    env = ArmEnv("planar_2r", control_period=control_period, duration=0.1)
    assert env.dt == pytest.approx(control_period, rel=1e-12)
    assert env.frame_skip == round(control_period / env.model.opt.timestep)
    obs, _ = env.reset(seed=0)
    env.step(np.zeros(2))
    assert env.data.time == pytest.approx(control_period, rel=1e-9)
    assert env.metadata["render_fps"] == round(1 / control_period)


def test_control_period_that_is_not_a_multiple_of_the_timestep_is_refused():
    """A control period of 1.5 timesteps raises ValueError quoting both numbers."""
    with pytest.raises(ValueError, match=r"0\.0015 s.*0\.001 s"):
        frame_skip_for(0.0015, 0.001)
    with pytest.raises(ValueError, match="multiple"):
        ArmEnv("planar_2r", control_period=0.0005)


def test_non_finite_action_is_refused_with_a_clear_error():
    """NaN or inf actions raise ValueError naming the value."""
    env = ArmEnv("planar_2r")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="finite.*nan"):
        env.step(np.array([np.nan, 0.0]))
    with pytest.raises(ValueError, match=r"shape \(2,\)"):
        env.step(np.zeros(3))


def test_out_of_range_actions_are_clipped_and_counted():
    """A torque above the limit is applied at the limit and counted in info."""
    env = ArmEnv("planar_2r")
    env.reset(seed=0)
    limit = env.model.actuator_ctrlrange[:, 1]
    _, _, _, _, info = env.step(np.array([10 * limit[0], 0.5 * limit[1]]))
    np.testing.assert_array_equal(env.data.ctrl, [limit[0], 0.5 * limit[1]])
    assert info["clipped"] == 1
    _, _, _, _, info = env.step(-10 * limit)
    assert info["clipped"] == 2 and info["clipped_total"] == 3


def test_observation_holds_measured_state_and_reference_without_sharing_memory():
    """Obs has q, qd, q_ref, qd_ref, qdd_ref of shape (n,), fresh arrays at every step."""
    env = ArmEnv("planar_2r", task="sinusoid")
    obs, _ = env.reset(seed=0)
    assert set(obs) == {"q", "qd", "q_ref", "qd_ref", "qdd_ref"}
    assert all(value.shape == (2,) and value.dtype == np.float64 for value in obs.values())
    next_obs, *_ = env.step(np.zeros(2))
    for key in obs:
        assert not np.shares_memory(obs[key], next_obs[key]), key
    assert not np.shares_memory(next_obs["q"], env.data.qpos)


def test_reset_with_equal_seeds_gives_equal_trajectories_under_noise():
    """Sensor noise and the start perturbation come from the seeded generator only."""
    noisy = Scenario("noisy", "", position_noise=1e-2, velocity_noise=1e-1)

    def rollout(seed):
        env = ArmEnv("planar_2r", scenario=noisy, initial_noise=0.05)
        obs, _ = env.reset(seed=seed)
        observations = [obs["q"]]
        for _ in range(20):
            obs, *_ = env.step(np.ones(2))
            observations.append(obs["q"])
        return np.array(observations)

    np.testing.assert_array_equal(rollout(3), rollout(3))
    assert not np.array_equal(rollout(3), rollout(4))


def test_episode_truncates_after_the_duration():
    """An episode of 0.05 s at 1 ms lasts 50 steps and ends with truncated=True."""
    env = ArmEnv("planar_2r", duration=0.05)
    env.reset(seed=0)
    flags = [env.step(np.zeros(2))[3] for _ in range(50)]
    assert flags == [False] * 49 + [True]


def test_divergence_ends_the_episode_with_diverged_in_info():
    """A plant that blows up terminates the episode; info["diverged"] is True."""
    env = ArmEnv("planar_2r")
    env.reset(seed=0)
    env.data.qvel[:] = 1e200  # far past anything the integrator can handle
    _, _, terminated, _, info = env.step(np.zeros(2))
    assert terminated and info["diverged"]


def test_reward_is_minus_weighted_tracking_error_and_effort():
    """Reward = -(w_tracking |e|^2 + w_effort |tau/tau_max|^2), both terms in info."""
    env = ArmEnv("planar_2r", task="step", reward_tracking_weight=2.0, reward_effort_weight=0.5)
    env.reset(seed=0)
    tau = np.array([3.0, -1.0])
    _, reward, _, _, info = env.step(tau)
    error = env.reference.q[1] - env.data.qpos
    expected_tracking = -2.0 * error @ error
    expected_effort = -0.5 * np.sum((tau / np.array([30.0, 10.0])) ** 2)
    assert info["reward_tracking"] == pytest.approx(expected_tracking)
    assert info["reward_effort"] == pytest.approx(expected_effort)
    assert reward == pytest.approx(expected_tracking + expected_effort)


def test_rgb_array_rendering_returns_an_image():
    """render_mode="rgb_array" gives an (H, W, 3) uint8 frame that is not blank."""
    env = ArmEnv("planar_2r", render_mode="rgb_array", width=160, height=120)
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (120, 160, 3) and frame.dtype == np.uint8
    assert frame.std() > 5
    env.close()


def test_docstring_argument_table_matches_the_signature():
    """The manual's Arguments table lists exactly the constructor's parameters, with their defaults."""
    signature = inspect.signature(ArmEnv.__init__)
    documented = {}
    for line in ArmEnv.__doc__.splitlines():
        cells = [cell.strip() for cell in line.strip().split("|")[1:-1]]
        if len(cells) == 4 and cells[0].startswith("`"):
            names = re.findall(r"`(\w+)`", cells[0])
            defaults = re.findall(r"`([^`]*)`", cells[2]) or [""] * len(names)
            documented.update(zip(names, defaults, strict=True))
    assert set(documented) == set(signature.parameters) - {"self"}
    for name, default in documented.items():
        actual = signature.parameters[name].default
        expected = "" if actual is inspect.Parameter.empty else repr(actual)
        assert default.replace('"', "'") == expected, f"{name}: documented {default!r}, signature {expected!r}"


def test_payload_scenario_changes_the_plant_but_not_the_nominal_model():
    """The payload body is in the plant; the nominal model the controller gets has none."""
    env = ArmEnv("planar_2r", scenario="payload")
    assert mujoco.mj_name2id(env.model, mujoco.mjtObj.mjOBJ_BODY, "payload_link") >= 0
    assert mujoco.mj_name2id(env.nominal_model, mujoco.mjtObj.mjOBJ_BODY, "payload_link") < 0
    assert env.model.body("payload_link").mass[0] == pytest.approx(env.robot.payload.mass)


def test_info_end_effector_position_belongs_to_the_returned_state():
    """info["end_effector_position"] is the tip at the observed q (not one physics step stale)."""
    from armbench.envs.kinematics import planar_2r

    env = ArmEnv("planar_2r")
    env.reset(seed=0)
    for _ in range(5):
        obs, _, _, _, info = env.step(np.array([20.0, 5.0]))
    shoulder = env.data.body("upper_arm_link").xpos
    np.testing.assert_allclose((info["end_effector_position"] - shoulder)[[0, 2]],
                               planar_2r.forward_kinematics(obs["q"]), atol=1e-12)  # fmt: skip


@pytest.mark.parametrize("robot", list(ROBOTS))
def test_returned_arrays_are_the_callers_kept_unchanged_and_shared_with_nothing(robot):
    """Every obs and info array is new: kept ones keep their values, and writing into them changes nothing.

    (dm_control's "consecutive observations don't share memory", extended to the env's own buffers: the
    reference table and MjData, which the env reuses at every step.)
    """

    def arrays(obs, info):
        return [value for value in [*obs.values(), *info.values()] if isinstance(value, np.ndarray)]

    def rollout(scribble):
        env = ArmEnv(robot, task="sinusoid", scenario="sensor_noise", duration=0.5)
        kept = [env.reset(seed=0)]
        for _ in range(4):
            obs, _, _, _, info = env.step(0.01 * env.torque_limit)
            kept.append((obs, info))
        snapshot = [[value.copy() for value in arrays(*step)] for step in kept]
        buffers = [env.reference.q, env.reference.qd, env.reference.qdd, env.data.qpos, env.data.qvel,
                   env.data.ctrl, env.data.site_xpos, env.data.xpos]  # fmt: skip
        for k, step in enumerate(kept):
            for a, value in enumerate(arrays(*step)):
                assert not any(np.shares_memory(value, buffer) for buffer in buffers)
                others = [other for j, later in enumerate(kept[k:]) for b, other in enumerate(arrays(*later))
                          if (j, b) != (0, a)]  # fmt: skip
                assert not any(np.shares_memory(value, other) for other in others)
        for kept_step, values in zip(kept, snapshot, strict=True):
            for value, copy in zip(arrays(*kept_step), values, strict=True):
                np.testing.assert_array_equal(value, copy)
                if scribble:
                    value[...] = 1e3  # the caller's to modify
        second = [env.reset(seed=0)[0]]  # the next episode: the env's tables and buffers must be as they were
        second += [env.step(0.01 * env.torque_limit)[0] for _ in range(5)]
        return second

    for untouched, scribbled in zip(rollout(False), rollout(True), strict=True):
        for key in untouched:
            np.testing.assert_array_equal(untouched[key], scribbled[key])


def test_the_divergence_check_reads_exactly_mujocos_bad_state_warnings():
    """The env reads a slice of data.warning: it holds the bad qpos, qvel and qacc codes and nothing else."""
    from armbench.envs.arm_env import _DIVERGENCE_WARNINGS

    bad = {mujoco.mjtWarning.mjWARN_BADQPOS, mujoco.mjtWarning.mjWARN_BADQVEL, mujoco.mjtWarning.mjWARN_BADQACC}
    assert set(range(len(mujoco.MjData(ArmEnv("planar_2r").model).warning))[_DIVERGENCE_WARNINGS]) == set(map(int, bad))
