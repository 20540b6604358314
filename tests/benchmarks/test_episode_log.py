"""Episodes logged to MCAP: round trip, interruption, re-simulation."""

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
import pytest

from armbench.benchmarks.episode import RunConfig, run_episode
from armbench.benchmarks.replay import verify
from armbench.controllers import base
from armbench.record import read_log


def test_logged_arrays_equal_the_episode_history(tmp_path):
    """Every sampled array of the episode reads back from the log bit for bit."""
    path = tmp_path / "run.mcap"
    result = run_episode(RunConfig("planar_2r", "pd_gravity", "circle", duration=0.5), log_path=path)
    log = read_log(path)
    state, reference = log.topics["/armbench/state"], log.topics["/armbench/reference"]
    history = result.history
    for key in ("t", "q", "qd", "tau", "qpos", "qvel"):
        np.testing.assert_array_equal(state[key], getattr(history, key), err_msg=key)
    for key in ("q_ref", "qd_ref", "qdd_ref"):
        np.testing.assert_array_equal(reference[key], getattr(history, key), err_msg=key)
    np.testing.assert_array_equal(log.topics["/armbench/controller"]["act_time"], history.act_time)
    assert log.outcome["status"] == "completed" and log.outcome["summary"]["steps"] == 500
    assert log.config == RunConfig("planar_2r", "pd_gravity", "circle", duration=0.5).to_dict()
    assert {"model.xml", "config.json", "model.mjb", "controller_model.mjb"} <= set(log.attachments)


def test_fresh_run_re_simulates_with_zero_difference(tmp_path):
    """Replay --verify of a fresh run reproduces every logged state and torque exactly."""
    path = tmp_path / "run.mcap"
    run_episode(RunConfig("planar_2r", "pd_gravity", "sinusoid", scenario="sensor_noise", seed=4,
                          duration=0.5), log_path=path)  # fmt: skip
    log = read_log(path)
    plant, state = log.topics["/armbench/plant"], log.topics["/armbench/state"]
    noise = plant["q_measured"] - state["q"]  # what the controller saw, next to the truth
    assert 0.5e-3 < noise.std() < 2e-3  # the scenario's 1e-3 rad
    result = verify(log)
    assert result.steps_logged == result.steps_simulated == 500
    assert result.max_abs_difference == {"t": 0.0, "qpos": 0.0, "qvel": 0.0, "tau": 0.0}
    assert result.identical


@dataclass
class RaisesAtStep100:
    """A law that fails mid-episode (test helper, registered only inside the test)."""

    name: ClassVar[str] = "raises_at_step_100"
    description: ClassVar[str] = "raises an exception at its 100th call"

    def reset(self, model, period):
        """Zeroes the call counter."""
        self.calls = 0

    def act(self, obs):
        """Returns zero torque, and raises at the 100th call."""
        self.calls += 1
        if self.calls == 100:
            raise RuntimeError("controller blew up")
        return np.zeros(2)

    def signals(self):
        """Returns the number of calls so far."""
        return {"calls": float(self.calls)}


def test_run_interrupted_by_an_exception_leaves_a_readable_log(tmp_path, monkeypatch):
    """The exception propagates; the log holds the 99 steps before it and says interrupted."""
    monkeypatch.setitem(base._REGISTRY, RaisesAtStep100.name, RaisesAtStep100)
    path = tmp_path / "run.mcap"
    with pytest.raises(RuntimeError, match="blew up"):
        run_episode(RunConfig("planar_2r", "raises_at_step_100", "step"), log_path=path)
    log = read_log(path)
    assert not log.truncated
    assert log.outcome["status"] == "interrupted" and "controller blew up" in log.outcome["error"]
    assert len(log.topics["/armbench/state"]["t"]) == 99
    np.testing.assert_array_equal(log.topics["/armbench/controller"]["calls"], np.arange(1, 100))


def test_diverging_controller_ends_the_episode_without_raising(monkeypatch):
    """A law returning NaN ends the episode as diverged with the reason; nothing raises."""

    @dataclass
    class ReturnsNaN:
        name: ClassVar[str] = "returns_nan"
        description: ClassVar[str] = "returns NaN"

        def reset(self, model, period):
            pass

        def act(self, obs):
            return np.full(2, np.nan)

        def signals(self):
            return {}

    monkeypatch.setitem(base._REGISTRY, "returns_nan", ReturnsNaN)
    result = run_episode(RunConfig("planar_2r", "returns_nan", "step", duration=0.1))
    assert result.diverged and "controller returned" in result.reason and result.steps == 0


@pytest.mark.parametrize("robot", ["planar_2r", "puma560", "parallel_3rrr", "roboturb_planar", "roboturb"])
def test_every_robot_logs_and_re_simulates_exactly(robot, tmp_path):
    """A short logged run of each robot reads back and re-simulates with zero difference."""
    path = tmp_path / "run.mcap"
    run_episode(RunConfig(robot, "pd_plus", "sinusoid", duration=0.1), log_path=path)
    log = read_log(path)
    assert log.outcome["status"] == "completed"
    assert verify(log).identical
