"""The ray executor: the same rows as the process executor, resumable, failures reported per episode.

The runs happen in a child Python: a process that has hosted Ray keeps native threads, and a later fork of it
(a process pool, an async vector env in the same pytest worker) could deadlock.
"""

import json
import subprocess
import sys

import pytest

pytest.importorskip("ray", reason='the ray executor needs Ray (pip install "armbench[ray]")')

SCRIPT = """
import json, sys
from pathlib import Path

import ray

from armbench.benchmarks.episode import RunConfig
from armbench.benchmarks.runner import run_episodes
from armbench.benchmarks.suite import Episode

folder = Path(sys.argv[1])
episodes = [
    Episode(RunConfig(robot=robot, controller=law, task="step", duration=0.05, initial_noise=0.01, seed=seed), law)
    for robot, law, seed in [("planar_2r", "pd", 0), ("planar_2r", "computed_torque", 1), ("puma560", "adaptive", 2)]
] + [Episode(RunConfig(robot="planar_2r", controller="pd", task="step", duration=0.05, gains={"no_such_gain": 1.0}),
             "broken")]
local = run_episodes(episodes, folder / "process.csv", jobs=2, progress=False)
on_ray = run_episodes(episodes, folder / "ray.csv", jobs=2, progress=False, executor="ray")
shut_down = not ray.is_initialized()
again = run_episodes(episodes[:3], folder / "ray.csv", jobs=2, progress=False, executor="ray")
json.dump({"local": local, "ray": on_ray, "again": again, "shut_down": shut_down}, open(folder / "rows.json", "w"))
"""


def _comparable(row):
    """Returns a row without what depends on wall time (the act_time columns)."""
    return {key: value for key, value in row.items() if not key.startswith("act_time")}


def test_ray_rows_equal_the_process_rows_and_a_rerun_resumes(tmp_path):
    """A local Ray instance gives the process pool's rows; a re-run of finished episodes runs nothing."""
    with open(tmp_path / "output.txt", "w") as output:  # a file, not a pipe: no wait on Ray's children
        child = subprocess.run([sys.executable, "-c", SCRIPT, str(tmp_path)], stdout=output,
                               stderr=subprocess.STDOUT, timeout=300)  # fmt: skip
    assert child.returncode == 0, (tmp_path / "output.txt").read_text()[-4000:]
    rows = json.loads((tmp_path / "rows.json").read_text())
    assert [_comparable(row) for row in rows["ray"]] == [_comparable(row) for row in rows["local"]]
    assert [bool(row["error"]) for row in rows["ray"]] == [False, False, False, True]
    assert "no_such_gain" in rows["ray"][-1]["error"]
    assert rows["shut_down"]  # the local instance the run started is shut down
    assert rows["again"] == rows["ray"][:3]  # every episode was done: nothing ran (act times would differ)
