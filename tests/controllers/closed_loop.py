"""A closed loop written out in full for the theory tests: it keeps what the controller knows each step."""

from dataclasses import dataclass

import numpy as np

from armbench.controllers import make_controller
from armbench.envs import ArmEnv


@dataclass
class Trace:
    """Per control step k: true state before the step, the reference, the torque and the law's signals."""

    env: ArmEnv
    controller: object
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    q_ref: np.ndarray
    qd_ref: np.ndarray
    qdd_ref: np.ndarray
    tau: np.ndarray
    signals: list
    final_qd: np.ndarray


def run_closed_loop(robot, controller, task, *, gains=None, model=None, steps=None, **env_kwargs):
    """Runs the law on the env and returns the trace (true states, not the noisy measurements)."""
    env = ArmEnv(robot, task=task, **env_kwargs)
    law = make_controller(controller, env, gains, model=model)
    obs, _ = env.reset(seed=0)
    rows = []
    for _ in range(steps or env.n_steps):
        q, qd = env.true_state()
        tau = law.act(obs)
        rows.append((env.data.time, q, qd, obs["q_ref"], obs["qd_ref"], obs["qdd_ref"], env.clip_action(tau),
                     {key: np.array(value, copy=True) for key, value in law.signals().items()}))  # fmt: skip
        obs, _, terminated, _, _ = env.step(tau)
        assert not terminated, "the closed loop diverged"
    columns = list(zip(*rows, strict=True))
    arrays = [np.array(column) for column in columns[:7]]
    return Trace(env, law, *arrays, list(columns[7]), env.true_state()[1].copy())
