"""The model_error perturbation and the parameter bounds a robust law may rely on, over many draws."""

import numpy as np
import pytest

from armbench.dynamics import perturbed_model, robot_model_for
from armbench.envs import ROBOTS, ArmEnv

ERROR = 0.3  # the model_error scenario's size
SEEDS = range(200)


def parameters(model, joints):
    """Returns theta of the robot built from `model` (a plain call: the thing the bound is about)."""
    return robot_model_for(model, joints).parameters()


@pytest.fixture(scope="module", params=list(ROBOTS))
def draws(request):
    """Returns (robot, theta_true, [(theta_belief, bound)] over 200 seeds) for one robot."""
    env = ArmEnv(request.param)
    true_model, joints = env.nominal_model, env.joint_names
    theta_true = parameters(true_model, joints)
    beliefs = []
    for seed in SEEDS:
        belief = robot_model_for(perturbed_model(true_model, ERROR, np.random.default_rng(seed)), joints)
        beliefs.append((belief.parameters(), belief.parameter_error_bound(ERROR)))
    return request.param, theta_true, beliefs


def test_every_parameter_error_is_within_its_bound_over_200_draws(draws):
    """|theta - theta_hat| <= bound(theta_hat) entry by entry for 200 seeded draws of the 30 % perturbation."""
    robot, theta_true, beliefs = draws
    for seed, (theta_hat, bound) in zip(SEEDS, beliefs, strict=True):
        error = np.abs(theta_true - theta_hat)
        # 1e-12 relative: the bound and the parameters are separate float computations.
        excess = error - bound - 1e-12 * np.maximum(np.abs(theta_true), 1.0)
        assert np.all(excess <= 0), f"{robot}, seed {seed}: entries {np.flatnonzero(excess > 0).tolist()}"


def test_the_bounds_are_reached_not_vacuous(draws):
    """Over the draws some error comes within 60 % of its bound for each parameter kind that varies.

    A bound a few times too large would make the sliding-mode layer needlessly wide. The worst case of a kind
    is a corner of its factors (a first moment: mass and offset both at -30 %), which 200 uniform draws
    approach the more loosely the more factors the kind has.
    """
    robot, theta_true, beliefs = draws
    names = robot_model_for(ArmEnv(robot).nominal_model, ArmEnv(robot).joint_names).parameter_names()
    ratio = np.zeros(len(theta_true))
    for theta_hat, bound in beliefs:
        ratio = np.maximum(ratio, np.divide(np.abs(theta_true - theta_hat), bound, out=np.zeros_like(bound),
                                            where=bound > 0))  # fmt: skip
    for kind in ("m", "mcx", "Ixx", "armature"):
        selected = [i for i, name in enumerate(names) if name.rsplit(".", 1)[1] == kind and ratio[i] > 0]
        if selected:
            assert ratio[selected].max() > 0.6, f"{robot}: {kind} reaches {ratio[selected].max():.2f} of its bound"


def test_a_relative_bound_on_the_inertia_about_the_origin_fails():
    """The old relative bound 1/(1-e)^2 - 1 = 1.04 |theta_hat| is exceeded by some inertia about the body origin.

    I_O = I_com + m S(c) carries three factors (mass, offset twice): its error can reach 1/(1-e)^3 - 1 = 1.92
    of the belief, and a product of inertia whose two terms nearly cancel has an error far beyond any multiple
    of its belief.
    """
    env = ArmEnv("puma560")
    theta_true = parameters(env.nominal_model, env.joint_names)
    names = robot_model_for(env.nominal_model, env.joint_names).parameter_names()
    inertia = np.array([name.rsplit(".", 1)[1].startswith("I") for name in names])
    worst = 0.0
    for seed in SEEDS:
        theta_hat = parameters(perturbed_model(env.nominal_model, ERROR, np.random.default_rng(seed)),
                               env.joint_names)  # fmt: skip
        relative = np.abs(theta_true - theta_hat)[inertia] / np.maximum(np.abs(theta_hat[inertia]), 1e-300)
        worst = max(worst, relative.max())
    assert worst > 1 / (1 - ERROR) ** 2 - 1


def test_perturbation_scales_friction_and_armature_within_the_stated_range():
    """Damping, frictionloss and armature are each scaled by a factor in [1 - e, 1 + e]; the kinematics stay."""
    env = ArmEnv("puma560")
    true_model = env.nominal_model
    for seed in range(20):
        wrong = perturbed_model(true_model, ERROR, np.random.default_rng(seed))
        for field in ("dof_damping", "dof_frictionloss", "dof_armature"):
            factor = getattr(wrong, field) / getattr(true_model, field)
            assert np.all((factor >= 1 - ERROR) & (factor <= 1 + ERROR)), (field, factor)
            assert not np.allclose(factor, 1.0), field
        np.testing.assert_array_equal(wrong.body_pos, true_model.body_pos)
        np.testing.assert_array_equal(wrong.jnt_axis, true_model.jnt_axis)


@pytest.mark.parametrize("error", [-0.1, 1.0, float("nan")])
def test_a_relative_error_outside_zero_one_is_refused(error):
    """Perturbing by a size outside [0, 1) raises ValueError naming it."""
    env = ArmEnv("planar_2r")
    with pytest.raises(ValueError, match="relative_error must be in"):
        perturbed_model(env.nominal_model, error, np.random.default_rng(0))
