"""Executor choices of the runner and the command line (no Ray needed: see test_ray_executor for runs on Ray)."""

import sys

import pytest

from armbench.benchmarks.episode import RunConfig
from armbench.benchmarks.runner import EXECUTORS, ExecutorError, run_episodes
from armbench.benchmarks.suite import Episode
from armbench.cli import build_parser

EPISODE = Episode(RunConfig(robot="planar_2r", controller="pd", task="step", duration=0.01), "pd")


def test_an_address_without_the_ray_executor_and_an_unknown_executor_are_refused(tmp_path):
    """--address belongs to the ray executor; an unknown executor lists the valid ones."""
    with pytest.raises(ValueError, match="ray executor"):
        run_episodes([EPISODE], tmp_path / "results.csv", address="auto")
    with pytest.raises(ValueError, match="valid executors: process, ray"):
        run_episodes([EPISODE], tmp_path / "results.csv", executor="dask")


def test_the_ray_executor_without_ray_says_how_to_install_it(tmp_path, monkeypatch):
    """Without Ray the run stops with the install command, before any episode runs."""
    monkeypatch.setitem(sys.modules, "ray", None)  # `import ray` raises ImportError
    with pytest.raises(ExecutorError, match=r'pip install "armbench\[ray\]"'):
        run_episodes([EPISODE], tmp_path / "results.csv", executor="ray", progress=False)


def test_bench_and_sweep_take_the_executor_and_the_address():
    """Both commands that run episode lists choose the executor; the default runs processes here."""
    parser = build_parser()
    assert set(EXECUTORS) == {"process", "ray"}
    args = parser.parse_args(["bench", "--executor", "ray", "--address", "ray://head:10001"])
    assert (args.executor, args.address) == ("ray", "ray://head:10001")
    assert parser.parse_args(["bench"]).executor == "process"
    assert parser.parse_args(["sweep", "--set", "robustness", "--executor", "ray"]).executor == "ray"
