"""Vector envs: gymnasium.make_vec of an armbench id, sync and async, with Gymnasium's autoreset and seeding."""

import gymnasium
import numpy as np
import pytest

import armbench  # noqa: F401  (registers the ids)
from armbench.envs import ArmEnv

NUM_ENVS, SEED, STEPS = 3, 7, 14
# Noise on the start and on every reading: each env's trajectory depends on its own seeded generator.
KWARGS = {"task": "sinusoid", "duration": 0.006, "scenario": "sensor_noise", "initial_noise": 0.02}


def vector_rollout(mode):
    """Returns (observations (STEPS + 1, N, n) of q, truncations (STEPS, N)) of a seeded vector rollout."""
    env = gymnasium.make_vec("armbench/Puma560-v0", num_envs=NUM_ENVS, vectorization_mode=mode, **KWARGS)
    obs, _ = env.reset(seed=SEED)
    observations, truncations = [obs["q"]], []
    action = np.tile(np.linspace(-20.0, 20.0, 6), (NUM_ENVS, 1))
    for _ in range(STEPS):
        obs, _, terminated, truncated, _ = env.step(action)
        observations.append(obs["q"])
        truncations.append(truncated)
        assert not terminated.any()
    env.close()
    return np.array(observations), np.array(truncations)


def single_rollout(seed):
    """Returns the observations of one ArmEnv seeded `seed`, reset by hand as Gymnasium's next-step autoreset does."""
    env = ArmEnv("puma560", **KWARGS)
    obs, _ = env.reset(seed=seed)
    observations, truncated = [obs["q"]], False
    for _ in range(STEPS):
        if truncated:  # autoreset: the step after the last one resets (unseeded: the env's stream goes on)
            obs, _ = env.reset()
            truncated = False
        else:
            obs, _, _, truncated, _ = env.step(np.linspace(-20.0, 20.0, 6))
        observations.append(obs["q"])
    return np.array(observations)


@pytest.fixture(scope="module")
def rollouts():
    """Returns the sync and async rollouts (one async start-up for the module)."""
    return {mode: vector_rollout(mode) for mode in ("sync", "async")}


def test_sync_and_async_give_identical_trajectories_for_the_same_seed(rollouts):
    """Same seed, same trajectories, bit for bit, whether the envs step in this process or in workers."""
    np.testing.assert_array_equal(rollouts["sync"][0], rollouts["async"][0])
    np.testing.assert_array_equal(rollouts["sync"][1], rollouts["async"][1])


def test_env_i_is_seeded_seed_plus_i_and_autoresets_after_its_episode(rollouts):
    """reset(seed=s) gives env i the seed s + i (Gymnasium's rule); after truncation the next step resets it."""
    observations, truncations = rollouts["sync"]
    episode = round(KWARGS["duration"] / 0.001)  # steps; then one step that resets
    expected = [k >= episode - 1 and (k - (episode - 1)) % (episode + 1) == 0 for k in range(STEPS)]
    assert expected.count(True) == 2
    assert truncations.tolist() == [[value] * NUM_ENVS for value in expected]
    for i in range(NUM_ENVS):
        np.testing.assert_array_equal(observations[:, i], single_rollout(SEED + i))


def test_the_envs_of_one_vector_differ(rollouts):
    """Each env draws its own start and noise: no two envs share a trajectory."""
    observations = rollouts["async"][0]
    for i in range(NUM_ENVS):
        for j in range(i + 1, NUM_ENVS):
            assert not np.allclose(observations[:, i], observations[:, j])
