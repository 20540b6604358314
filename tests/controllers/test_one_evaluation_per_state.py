"""A law's act at a state evaluates the robot model there once: one set of kinematics, one closure solve.

Every law asks its model several questions at one state (M, C v, g, friction, the regressor); the model answers
them from one position stage. On the 3-RRR the closure solve's own kinematics serve every question.
"""

from collections import Counter

import mujoco
import pytest

from armbench.controllers import controller_names, make_controller
from armbench.dynamics.closure import ClosureSolver
from armbench.envs import ArmEnv


@pytest.fixture
def counts(monkeypatch):
    """Counts MuJoCo's kinematics and composite-inertia calls, inside and outside closure solves, and the solves."""
    counter = Counter()
    inside = []
    for name in ("mj_kinematics", "mj_crb"):
        original = getattr(mujoco, name)

        def counted(*args, _original=original, _name=name):
            counter[_name + (" in solve" if inside else "")] += 1
            return _original(*args)

        monkeypatch.setattr(mujoco, name, counted)
    solve = ClosureSolver.solve

    def counted_solve(self, q):
        counter["solve"] += 1
        inside.append(True)
        try:
            return solve(self, q)
        finally:
            inside.pop()

    monkeypatch.setattr(ClosureSolver, "solve", counted_solve)
    return counter


@pytest.mark.parametrize("robot", ["puma560", "parallel_3rrr"])
@pytest.mark.parametrize("law", controller_names())
def test_an_act_at_a_new_state_runs_the_kinematics_once_and_a_second_act_there_not_at_all(robot, law, counts):
    """Serial: one mj_kinematics per act at a new state; closed chain: one solve and no kinematics of its own."""
    env = ArmEnv(robot, task="sinusoid", duration=0.05)
    controller = make_controller(law, env)
    obs, _ = env.reset(seed=0)
    for _ in range(3):  # leave the start: the next act is at a state the model has not seen
        obs, *_ = env.step(controller.act(obs))
    uses_model = hasattr(controller, "model")
    counts.clear()
    controller.act(obs)
    if robot == "parallel_3rrr":
        assert counts["solve"] == uses_model
        assert counts["mj_kinematics"] == 0  # the solve's last Newton iteration left them at the solution
    else:
        assert counts["solve"] == 0 and counts["mj_kinematics"] == uses_model
    if law in ("pd_gravity", "pd_precomputed_gravity"):
        assert counts["mj_crb"] == 0  # g alone never builds M
    counts.clear()
    controller.act(obs)
    assert counts["solve"] == counts["mj_kinematics"] == counts["mj_crb"] == 0
