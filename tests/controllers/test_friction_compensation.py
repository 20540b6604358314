"""Each model-based law compensates the joint friction its model has, at the velocity its docstring states.

A law given the PUMA's model and the same law given that model with the friction removed differ exactly by
the friction term D v + F tanh(s / w), written out here from the MJCF numbers at the law's velocities.
"""

import copy

import numpy as np
import pytest

from armbench.controllers import make_controller
from armbench.dynamics import RobotModel
from armbench.envs import ArmEnv

WIDTH = 0.003  # the model's sign width (armbench.dynamics.friction.DEFAULT_SIGN_WIDTH)


def friction(model, v, s):
    """Returns D v + F tanh(s / w) from the MJCF's damping and frictionloss."""
    return model.dof_damping * v + model.dof_frictionloss * np.tanh(s / WIDTH)


@pytest.fixture(scope="module")
def puma():
    """Returns the PUMA env, its model and the same model without friction."""
    env = ArmEnv("puma560")
    frictionless = copy.deepcopy(env.nominal_model)
    frictionless.dof_damping[:] = 0.0
    frictionless.dof_frictionloss[:] = 0.0
    return env, RobotModel(env.nominal_model, env.joint_names), RobotModel(frictionless, env.joint_names)


def observations(env, count=5, seed=0):
    """Returns random observations near home, velocities inside and outside the friction zone."""
    rng = np.random.default_rng(seed)
    for k in range(count):
        scale = 0.02 if k % 2 else 1.0
        yield {"q": env.home_configuration + rng.uniform(-0.2, 0.2, 6), "qd": scale * rng.normal(0, 0.5, 6),
               "q_ref": env.home_configuration + rng.uniform(-0.2, 0.2, 6), "qd_ref": scale * rng.normal(0, 0.5, 6),
               "qdd_ref": rng.normal(0, 1, 6)}  # fmt: skip


def sliding(obs, rate):
    """Returns qd_ref + rate (q_ref - q)."""
    return obs["qd_ref"] + rate * (obs["q_ref"] - obs["q"])


# law -> (viscous velocity, Coulomb sign velocity) as functions of (obs, law).
EXPECTED = {
    "feedforward": lambda o, law: (o["qd_ref"], o["qd_ref"]),
    "pd_feedforward": lambda o, law: (o["qd_ref"], o["qd_ref"]),
    "pd_plus": lambda o, law: (o["qd_ref"], o["qd_ref"]),
    "pd_compensation": lambda o, law: (sliding(o, law.kp / law.kd),) * 2,
    "computed_torque": lambda o, law: (o["qd"], sliding(o, law.kp / law.kd)),
    "computed_torque_plus": lambda o, law: (o["qd"], sliding(o, law.kp / law.kd)),
    "adaptive": lambda o, law: (sliding(o, law.sliding_rate),) * 2,
}


@pytest.mark.parametrize("law", list(EXPECTED))
def test_the_law_adds_exactly_the_friction_of_its_model(puma, law):
    """tau(model) - tau(frictionless model) = D v + F tanh(s / w) at the law's stated velocities v, s.

    The two models have the same M, so the laws design the same gains from them.
    """
    env, with_friction, without = puma
    for obs in observations(env):
        first = make_controller(law, env, model=with_friction)
        second = make_controller(law, env, model=without)
        v, s = EXPECTED[law](obs, first)
        np.testing.assert_allclose(first.act(obs) - second.act(obs), friction(env.nominal_model, v, s),
                                   atol=1e-9, err_msg=law)  # fmt: skip


def test_pd_gravity_compensates_gravity_only(puma):
    """PD+gravity (Takegaki-Arimoto) is gravity compensation by definition: the friction does not enter."""
    env, with_friction, without = puma
    for obs in observations(env):
        first = make_controller("pd_gravity", env, model=with_friction)
        second = make_controller("pd_gravity", env, model=without)
        np.testing.assert_array_equal(first.act(obs), second.act(obs))


def test_sliding_mode_model_torque_has_the_friction_and_its_gain_the_friction_bound(puma):
    """Sliding mode's model part adds f(qd_r) and its switching gain grows by 2 F / (1 - e) + |Y_f| b_f."""
    env, with_friction, without = puma
    for obs in observations(env):
        first = make_controller("sliding_mode", env, model=with_friction)
        second = make_controller("sliding_mode", env, model=without)
        first.act(obs), second.act(obs)
        qd_r = sliding(obs, first.sliding_rate)
        e = first.model_error
        coulomb, viscous = env.nominal_model.dof_frictionloss, env.nominal_model.dof_damping
        extra_gain = 2 * coulomb / (1 - e) + e / (1 - e) * (viscous * np.abs(qd_r)
                                                             + coulomb * np.abs(np.tanh(qd_r / WIDTH)))  # fmt: skip
        np.testing.assert_allclose(first.signals()["switching_gain"] - second.signals()["switching_gain"],
                                   extra_gain, rtol=1e-9, atol=1e-9)  # fmt: skip
