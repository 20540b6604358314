"""The ray executor: the same rows as the process executor, resumable, failures reported per episode."""

import pytest

from armbench.benchmarks.episode import RunConfig
from armbench.benchmarks.runner import run_episodes
from armbench.benchmarks.suite import Episode

ray = pytest.importorskip("ray", reason='the ray executor needs Ray (pip install "armbench[ray]")')

EPISODES = [
    Episode(RunConfig(robot=robot, controller=law, task="step", duration=0.05, initial_noise=0.01, seed=seed), law)
    for robot, law, seed in [("planar_2r", "pd", 0), ("planar_2r", "computed_torque", 1), ("puma560", "adaptive", 2)]
] + [Episode(RunConfig(robot="planar_2r", controller="pd", task="step", duration=0.05, gains={"no_such_gain": 1.0}),
             "broken")]  # fmt: skip


def _comparable(row):
    """Returns a row without what depends on wall time (the act_time columns)."""
    return {key: value for key, value in row.items() if not key.startswith("act_time")}


def test_ray_rows_equal_the_process_rows_and_a_rerun_resumes(tmp_path):
    """A local Ray instance gives the process pool's rows; a re-run only retries the failed episode."""
    local = run_episodes(EPISODES, tmp_path / "process.csv", jobs=2, progress=False)
    on_ray = run_episodes(EPISODES, tmp_path / "ray.csv", jobs=2, progress=False, executor="ray")
    assert [_comparable(row) for row in on_ray] == [_comparable(row) for row in local]
    assert [bool(row["error"]) for row in on_ray] == [False, False, False, True]
    assert "no_such_gain" in on_ray[-1]["error"]
    assert not ray.is_initialized()  # the local instance the run started is shut down
    again = run_episodes(EPISODES[:3], tmp_path / "ray.csv", jobs=2, progress=False, executor="ray")
    assert again == on_ray[:3]  # every episode was done: nothing ran, the file's rows came back
