"""The controller registry: names, plug-ins through the entry-point group, gains and their errors."""

from dataclasses import dataclass
from importlib import metadata
from typing import ClassVar

import numpy as np
import pytest

from armbench.benchmarks.episode import RunConfig, run_episode
from armbench.controllers import base, controller_names, get_controller_class, make_controller
from armbench.dynamics import RobotModel, perturbed_model
from armbench.envs import ROBOTS, ArmEnv


@dataclass
class ConstantTorque:
    """A third-party law for the plug-in test: a constant torque."""

    name: ClassVar[str]
    description: ClassVar[str] = "constant torque (test plug-in)"
    per_joint: ClassVar[tuple[str, ...]] = ("torque",)
    torque: object = 0.0

    def reset(self, model, period):
        """Does nothing: the law has no state."""

    def act(self, obs):
        """Returns the constant torque."""
        return np.array(self.torque, dtype=float)

    def signals(self):
        """Returns no signals."""
        return {}


def test_builtin_laws_are_registered():
    """Pd and pd_gravity are available by name."""
    assert {"pd", "pd_gravity"} <= set(controller_names())


def test_unknown_controller_lists_the_valid_ones():
    """A typo gives an error that names it and lists the controllers."""
    with pytest.raises(ValueError, match=r"unknown controller 'pd_gravty'; valid controllers: .*pd_gravity"):
        get_controller_class("pd_gravty")


def test_third_party_controller_plugs_in_through_the_entry_point_group(monkeypatch):
    """A package that declares an `armbench.controllers` entry point is found without editing armbench."""
    entry_point = metadata.EntryPoint("constant_torque", f"{__name__}:ConstantTorque", base.ENTRY_POINT_GROUP)
    real = metadata.entry_points
    monkeypatch.setattr(
        base.metadata,
        "entry_points",
        lambda group=None, **kw: [entry_point] if group == base.ENTRY_POINT_GROUP else real(group=group, **kw),
    )
    try:
        assert "constant_torque" in controller_names()
        controller = make_controller("constant_torque", ArmEnv("planar_2r"), gains={"torque": 1.5})
        np.testing.assert_array_equal(controller.act({}), [1.5, 1.5])
    finally:
        base._REGISTRY.pop("constant_torque", None)


def test_default_pd_gains_follow_the_documented_design_rule():
    """Kp = M_ii(home) w^2 and kd = 2 M_ii(home) w, with M from Galhano's eq. 4.14 at home (q2 = pi/2)."""
    env = ArmEnv("planar_2r")
    j1, j2 = 0.01755 + 2.16 * 0.15**2, 0.01324 + 1.68 * 0.15**2
    inertia = np.array([j1 + j2 + 1.68 * 0.3**2, j2])  # cos(q2) = 0 at home
    w = env.robot.bandwidth
    controller = make_controller("pd", env)
    np.testing.assert_allclose(controller.kp, inertia * w**2, rtol=1e-12)
    np.testing.assert_allclose(controller.kd, 2 * inertia * w, rtol=1e-12)


@pytest.mark.parametrize("robot", list(ROBOTS))
def test_default_gains_keep_the_default_step_within_the_torque_limits(robot):
    """PD's Kp times the default step offset plus the gravity at home stays below every robot's actuator limits.

    The designed gains are sized to the robot.
    """
    env = ArmEnv(robot, task="step")
    controller = make_controller("pd", env)
    offset = np.abs(env.robot.task_defaults["step"]["offset"])
    gravity = np.abs(env.robot_model().gravity(env.home_configuration))
    peak = controller.kp * offset + gravity
    assert np.all(peak < env.torque_limit), (peak, env.torque_limit)


def test_gain_overrides_are_broadcast_and_keep_the_other_defaults():
    """A scalar override applies to every joint; the other gains keep their defaults."""
    env = ArmEnv("planar_2r")
    default = make_controller("pd", env)
    controller = make_controller("pd", env, gains={"kp": 50.0})
    np.testing.assert_array_equal(controller.kp, [50.0, 50.0])
    np.testing.assert_array_equal(controller.kd, default.kd)


def test_unknown_or_badly_sized_gain_is_an_error_listing_the_valid_ones():
    """Errors name the bad gain and the valid names, or the expected length."""
    env = ArmEnv("planar_2r")
    with pytest.raises(ValueError, match=r"unknown gain\(s\) \['kpp'\].*\['kp', 'kd'\]"):
        make_controller("pd", env, gains={"kpp": 1.0})
    with pytest.raises(ValueError, match="needs 1 or 2 values"):
        make_controller("pd", env, gains={"kp": [1.0, 2.0, 3.0]})


def test_default_gains_are_designed_from_the_model_the_controller_is_given():
    """Under a wrong model the designed gains follow the wrong inertia (kp = m_belief w^2), not the plant's."""
    env = ArmEnv("puma560")
    belief = RobotModel(perturbed_model(env.nominal_model, 0.3, np.random.default_rng(5)), env.joint_names)
    inertia = np.diag(belief.mass_matrix(env.home_configuration))
    assert not np.allclose(inertia, np.diag(env.robot_model().mass_matrix(env.home_configuration)))
    controller = make_controller("pd", env, model=belief)
    np.testing.assert_allclose(controller.kp, inertia * env.robot.bandwidth**2, rtol=1e-12)


def test_an_episode_builds_one_dynamics_model(monkeypatch):
    """run_episode under model_error builds the perturbed belief only: one RobotModel, no nominal one besides."""
    built = []
    original = RobotModel.__init__

    def counting(self, *args, **kwargs):
        built.append(args[0])
        original(self, *args, **kwargs)

    monkeypatch.setattr(RobotModel, "__init__", counting)
    run_episode(RunConfig("puma560", "sliding_mode", "step", scenario="model_error", duration=0.01))
    assert len(built) == 1
