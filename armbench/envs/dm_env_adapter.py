"""Any armbench env (any Gymnasium env with Box, Dict or Discrete spaces) as a ``dm_env.Environment``.

DeepMind's agents and tools speak ``dm_env``: ``reset() -> TimeStep``, ``step(action) -> TimeStep`` and
specs instead of spaces. The adapter maps one onto the other without changing the env:

======================================  ==========================================================
Gymnasium                               dm_env
======================================  ==========================================================
``Box(low, high, shape, dtype)``        ``BoundedArray`` with the same bounds and dtype (``Array``
                                        when every bound is infinite), named after its Dict key,
                                        or ``"action"`` / ``"observation"``
``Dict``                                a dict of specs, in the Dict's key order
``Discrete(n)``                         ``DiscreteArray(n)``
``reset(seed=s)``                       the first ``reset()`` (the adapter's ``seed``); later
                                        resets continue the seeded stream, as Gymnasium's do
``terminated`` (armbench: diverged)     ``LAST`` with discount 0
``truncated`` (armbench: time is up)    ``LAST`` with discount 1
======================================  ==========================================================

``step()`` on a fresh env or after a ``LAST`` step starts a new episode and ignores its action, as the
``dm_env`` contract asks. Rewards are float64 scalars; the last ``info`` dict is kept in ``info``.

``make_dm_env("armbench/Puma560-v0", seed=0, task="circle")`` builds the Gymnasium env and adapts it.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import dm_env
import gymnasium
import numpy as np
from dm_env import specs
from gymnasium import spaces


def spec_from_space(space: spaces.Space, name: str) -> Any:
    """Returns the dm_env spec of a Gymnasium space (see the module docstring).

    Raises:
        TypeError: for a space type other than Box, Dict and Discrete (the message names it).
    """
    if isinstance(space, spaces.Dict):
        return {key: spec_from_space(sub, key) for key, sub in space.spaces.items()}
    if isinstance(space, spaces.Box):
        low, high = np.asarray(space.low), np.asarray(space.high)
        if np.isinf(low).all() and np.isinf(high).all():
            return specs.Array(space.shape, space.dtype, name=name)
        return specs.BoundedArray(space.shape, space.dtype, minimum=low, maximum=high, name=name)
    if isinstance(space, spaces.Discrete) and space.start == 0:
        return specs.DiscreteArray(int(space.n), dtype=space.dtype, name=name)
    raise TypeError(f"cannot express a {type(space).__name__} space as a dm_env spec; supported: Box, Dict, "
                    "Discrete (starting at 0)")  # fmt: skip


class DmEnvAdapter(dm_env.Environment):
    """Presents a Gymnasium env as a ``dm_env.Environment``.

    Args:
        env: the Gymnasium env (``gymnasium.make("armbench/Planar2R-v0")`` or an ``ArmEnv``); the adapter
            owns it from now on and closes it in ``close()``.
        seed: the seed of the first reset (None: unseeded), which seeds the initial perturbation and the
            sensor noise exactly as ``env.reset(seed=seed)`` does.
    """

    def __init__(self, env: gymnasium.Env, seed: int | None = None) -> None:
        """Builds the specs from the env's spaces; the first ``reset`` or ``step`` starts an episode."""
        self.env = env
        self._seed = seed
        self._observation_spec = spec_from_space(env.observation_space, "observation")
        self._action_spec = spec_from_space(env.action_space, "action")
        self._reward_spec = specs.Array((), np.float64, name="reward")
        self._discount_spec = specs.BoundedArray((), np.float64, minimum=0.0, maximum=1.0, name="discount")
        self._needs_reset = True
        self.info: dict[str, Any] = {}

    def reset(self) -> dm_env.TimeStep:
        """Starts an episode and returns its FIRST time step (the seeded one the first time)."""
        observation, self.info = self.env.reset(seed=self._seed)
        self._seed = None  # later episodes continue the seeded stream, like Gymnasium's reset()
        self._needs_reset = False
        return dm_env.restart(self._observation(observation))

    def step(self, action: Any) -> dm_env.TimeStep:
        """Applies the action for one control period; starts a new episode instead after a LAST step."""
        if self._needs_reset:
            return self.reset()
        observation, reward, terminated, truncated, self.info = self.env.step(action)
        observation, reward = self._observation(observation), np.float64(reward)
        if terminated:
            self._needs_reset = True
            return dm_env.termination(reward, observation)
        if truncated:
            self._needs_reset = True
            return dm_env.truncation(reward, observation, discount=np.float64(1.0))
        return dm_env.transition(reward, observation, discount=np.float64(1.0))

    def _observation(self, observation: Any) -> Any:
        """Returns the observation with arrays in the spec's dtypes (a dict stays a dict in spec order)."""
        spec = self._observation_spec
        if isinstance(spec, Mapping):
            return {key: np.asarray(observation[key], dtype=sub.dtype) for key, sub in spec.items()}
        return np.asarray(observation, dtype=spec.dtype)

    def observation_spec(self) -> Any:
        """Returns the observation's spec (a dict of Array specs for armbench's Dict observation)."""
        return self._observation_spec

    def action_spec(self) -> Any:
        """Returns the action's spec: the joint torques within the actuators' limits, N m (N)."""
        return self._action_spec

    def reward_spec(self) -> specs.Array:
        """Returns the reward's spec: a float64 scalar."""
        return self._reward_spec

    def discount_spec(self) -> specs.BoundedArray:
        """Returns the discount's spec: a float64 scalar in [0, 1]."""
        return self._discount_spec

    def close(self) -> None:
        """Closes the Gymnasium env."""
        self.env.close()


def make_dm_env(env_id: str, seed: int | None = None, **kwargs: Any) -> DmEnvAdapter:
    """Returns ``gymnasium.make(env_id, **kwargs)`` as a dm_env.Environment whose first reset uses ``seed``."""
    return DmEnvAdapter(gymnasium.make(env_id, **kwargs), seed=seed)
