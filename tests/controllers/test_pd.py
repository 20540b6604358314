"""PD and PD plus gravity on the planar 2R, checked against regulation theory."""

import numpy as np
import pytest

from armbench.benchmarks.episode import RunConfig, run_episode
from armbench.controllers import make_controller
from armbench.envs import ArmEnv

L1, M1, M2, R1, R2, G = 0.3, 2.16, 1.68, 0.15, 0.15, 9.81


def galhano_gravity(q):
    """Returns G(q) of Galhano's eq. 4.16 (no payload)."""
    c1, c12 = np.cos(q[0]), np.cos(q[0] + q[1])
    return G * np.array([(M1 * R1 + M2 * L1) * c1 + M2 * R2 * c12, M2 * R2 * c12])


def test_pd_gravity_brings_a_step_to_within_a_milliradian():
    """With exact gravity compensation the set point is reached: |e| < 1e-3 rad at the end of the step."""
    result = run_episode(RunConfig("planar_2r", "pd_gravity", "step"))
    assert not result.diverged
    assert result.metrics["final_error_rad"] < 1e-3


def test_pd_settles_where_the_spring_balances_gravity():
    """Plain PD settles at q* with Kp (q_ref - q*) = g(q*) (Galhano's closed-form G), not at the goal."""
    result = run_episode(RunConfig("planar_2r", "pd", "step", duration=6.0))
    q_final, q_goal = result.history.q[-1], result.history.q_ref[-1]
    kp = make_controller("pd", ArmEnv("planar_2r")).kp
    # The residual is the decay left after 6 s of a ~15 rad/s critically damped loop: far below 1e-6.
    np.testing.assert_allclose(kp * (q_goal - q_final), galhano_gravity(q_final), atol=1e-6)
    assert np.abs(q_goal - q_final).max() > 0.05  # the offset PD+gravity removes is real


@pytest.mark.parametrize("task", ["quintic", "sinusoid", "circle", "line"])
def test_gravity_compensation_reduces_the_tracking_error(task):
    """On every path task PD+gravity tracks at least 5x better than PD with the same gains."""
    pd = run_episode(RunConfig("planar_2r", "pd", task)).metrics["rms_error_rad"]
    pd_gravity = run_episode(RunConfig("planar_2r", "pd_gravity", task)).metrics["rms_error_rad"]
    assert pd_gravity < pd / 5
