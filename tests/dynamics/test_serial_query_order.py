"""RobotModel's cached stages: any order of queries gives MuJoCo's own answer at that state.

RobotModel keeps MuJoCo's position stage per q and skips the velocity stage for gravity while it is known
to be at rest; a query that forgot to invalidate either would answer with another state's numbers. The
reference here is MuJoCo itself on a fresh MjData (mj_rne with zero velocity, mj_fullM).
"""

import mujoco
import numpy as np
import pytest

from armbench.dynamics import RobotModel
from armbench.envs import ArmEnv


def reference_gravity_and_mass(model: mujoco.MjModel, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Returns g(q) and M(q) computed by MuJoCo on a fresh MjData (the robots' joints are in model order)."""
    data = mujoco.MjData(model)
    data.qpos[:] = q
    mujoco.mj_forward(model, data)
    data.qvel[:] = 0.0
    mujoco.mj_forward(model, data)
    gravity = np.zeros(model.nv)
    mujoco.mj_rne(model, data, 0, gravity)
    mass = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, mass)
    return gravity, mass


@pytest.mark.parametrize("robot", ["puma560", "planar_2r", "roboturb"])
def test_gravity_and_mass_are_right_after_any_sequence_of_queries(robot):
    """Random q, qd and random query orders: every gravity and M equals a fresh MuJoCo computation."""
    env = ArmEnv(robot)
    model = RobotModel(env.nominal_model, env.joint_names)
    rng = np.random.default_rng(11)
    low, high = env.nominal_model.jnt_range[:, 0], env.nominal_model.jnt_range[:, 1]
    states = [(rng.uniform(low, high), rng.uniform(-2, 2, len(low))) for _ in range(6)]
    queries = ["gravity", "mass", "bias", "inverse_dynamics", "regressor", "coriolis"]
    checked = 0
    for _ in range(60):
        q, qd = states[rng.integers(len(states))]
        query = queries[rng.integers(len(queries))]
        if query == "gravity":
            expected, _ = reference_gravity_and_mass(env.nominal_model, q)
            np.testing.assert_allclose(model.gravity(q), expected, rtol=1e-12, atol=1e-12)
            checked += 1
        elif query == "mass":
            _, expected = reference_gravity_and_mass(env.nominal_model, q)
            np.testing.assert_allclose(model.mass_matrix(q), expected, rtol=1e-12, atol=1e-12)
            checked += 1
        elif query == "bias":
            model.bias(q, qd)
        elif query == "inverse_dynamics":
            model.inverse_dynamics(q, qd, rng.uniform(-1, 1, len(q)))
        elif query == "regressor":
            model.regressor(q, qd, qd, rng.uniform(-1, 1, len(q)))
        else:
            model.coriolis(q, qd, qd)
    assert checked >= 10
