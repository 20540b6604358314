"""The dm_env adapter: dm_env's own conformance tests on armbench robots, the specs, the seeding, episode ends."""

import unittest

import dm_env
import gymnasium
import numpy as np
import pytest
from dm_env import specs, test_utils
from gymnasium import spaces

import armbench  # noqa: F401  (registers the ids)
from armbench.envs.dm_env_adapter import DmEnvAdapter, make_dm_env, spec_from_space

# 12 control steps at 1 kHz: long enough for two episodes inside the mixin's action sequence.
SHORT = dict(duration=0.012)


class _ArmbenchConformance(test_utils.EnvironmentTestMixin):
    """dm_env's EnvironmentTestMixin on one robot, with an action sequence that ends two episodes."""

    env_id = ""

    def make_object_under_test(self):
        """Returns the adapted env of a short episode."""
        return make_dm_env(self.env_id, seed=0, initial_noise=0.01, **SHORT)

    def make_action_sequence(self):
        """Yields zero torques, enough of them to reach LAST (and the FIRST after it) twice."""
        zero = np.zeros(self.environment.action_spec().shape)
        for _ in range(30):
            yield zero


class Planar2RConformanceTest(_ArmbenchConformance, unittest.TestCase):
    """dm_env's conformance tests on the planar 2R arm."""

    env_id = "armbench/Planar2R-v0"


class Puma560ConformanceTest(_ArmbenchConformance, unittest.TestCase):
    """dm_env's conformance tests on the PUMA 560."""

    env_id = "armbench/Puma560-v0"


class Parallel3RRRConformanceTest(_ArmbenchConformance, unittest.TestCase):
    """dm_env's conformance tests on the 3-RRR closed chain."""

    env_id = "armbench/Parallel3RRR-v0"


def test_specs_carry_the_names_bounds_and_dtypes_of_the_gymnasium_spaces():
    """The action spec is the actuators' ctrlrange; each observation key is an unbounded float64 (n,) array."""
    adapter = make_dm_env("armbench/Puma560-v0", **SHORT)
    env = adapter.env.unwrapped
    action = adapter.action_spec()
    assert isinstance(action, specs.BoundedArray) and action.name == "action"
    assert action.shape == (6,) and action.dtype == np.float64
    np.testing.assert_array_equal(action.minimum, env.model.actuator_ctrlrange[:, 0])
    np.testing.assert_array_equal(action.maximum, env.model.actuator_ctrlrange[:, 1])
    observation = adapter.observation_spec()
    assert list(observation) == list(env.observation_space.spaces)  # Gymnasium's Dict order (sorted keys)
    assert sorted(observation) == sorted(["q", "qd", "q_ref", "qd_ref", "qdd_ref"])
    for key, spec in observation.items():
        assert type(spec) is specs.Array, key  # Box(-inf, inf): no bounds to state
        assert (spec.name, spec.shape, spec.dtype) == (key, (6,), np.float64)
    adapter.close()


def test_a_bounded_box_and_a_discrete_space_become_bounded_and_discrete_specs():
    """Finite Box bounds become BoundedArray bounds; Discrete(n) becomes DiscreteArray(n); others are refused."""
    box = spec_from_space(spaces.Box(low=-1.0, high=np.array([2.0, np.inf], dtype=np.float32), dtype=np.float32), "u")
    assert isinstance(box, specs.BoundedArray) and box.dtype == np.float32
    np.testing.assert_array_equal(box.maximum, [2.0, np.inf])
    assert spec_from_space(spaces.Discrete(4), "k").num_values == 4
    with pytest.raises(TypeError, match="MultiBinary"):
        spec_from_space(spaces.MultiBinary(3), "b")


def test_the_first_reset_is_gymnasium_s_seeded_reset_and_equal_seeds_give_equal_runs():
    """The adapter's seed reaches env.reset(seed=...): same start and same noisy readings as Gymnasium's."""
    kwargs = dict(scenario="sensor_noise", initial_noise=0.05, **SHORT)
    gym_env = gymnasium.make("armbench/Planar2R-v0", **kwargs)
    gym_obs, _ = gym_env.reset(seed=7)
    gym_next, *_ = gym_env.step(np.zeros(2))
    runs = []
    for _ in range(2):
        adapter = make_dm_env("armbench/Planar2R-v0", seed=7, **kwargs)
        first, second = adapter.reset(), adapter.step(np.zeros(2))
        runs.append((first.observation["q"], second.observation["q"], adapter.reset().observation["q"]))
        adapter.close()
    np.testing.assert_array_equal(runs[0][0], gym_obs["q"])
    np.testing.assert_array_equal(runs[0][1], gym_next["q"])
    for a, b in zip(runs[0], runs[1], strict=True):
        np.testing.assert_array_equal(a, b)
    assert not np.array_equal(runs[0][0], runs[0][2])  # the second episode continues the seeded stream
    other = make_dm_env("armbench/Planar2R-v0", seed=8, **kwargs)
    assert not np.array_equal(other.reset().observation["q"], runs[0][0])


def test_time_up_is_a_truncation_and_the_step_after_it_starts_a_new_episode():
    """The last control step is LAST with discount 1; the next step() is FIRST and ignores its action."""
    adapter = make_dm_env("armbench/Planar2R-v0", **SHORT)
    n_steps = adapter.env.unwrapped.n_steps
    steps = [adapter.reset()] + [adapter.step(np.zeros(2)) for _ in range(n_steps)]
    assert [s.step_type for s in steps[1:-1]] == [dm_env.StepType.MID] * (n_steps - 1)
    assert steps[-1].last() and steps[-1].discount == 1.0
    assert adapter.step(np.full(2, np.nan)).first()  # the action is ignored: a NaN would raise in env.step


class _Diverging(gymnasium.Env):
    """A one-number env that reports terminated=True on its second step (armbench's divergence)."""

    observation_space = spaces.Box(-np.inf, np.inf, shape=(1,), dtype=np.float64)
    action_space = spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float64)

    def reset(self, *, seed=None, options=None):
        """Returns the start."""
        super().reset(seed=seed)
        self.k = 0
        return np.zeros(1), {}

    def step(self, action):
        """Terminates on the second step."""
        self.k += 1
        return np.full(1, float(self.k)), -1.0, self.k == 2, False, {"diverged": self.k == 2}


def test_termination_ends_the_episode_with_discount_zero():
    """A terminated episode (a diverged plant) is dm_env's termination: LAST with discount 0, then a new episode."""
    adapter = DmEnvAdapter(_Diverging())
    adapter.reset()
    assert adapter.step(np.zeros(1)).mid()
    last = adapter.step(np.zeros(1))
    assert last.last() and last.discount == 0.0 and last.reward == -1.0 and adapter.info["diverged"]
    assert adapter.step(np.zeros(1)).first()
