"""`armbench perf`: runs quickly with a few steps and reports every figure (timings are never asserted)."""

import json

import pytest

from armbench.benchmarks.perf import SUITE_JOBS
from armbench.cli import build_parser, main
from armbench.controllers import controller_names


def test_perf_json_has_every_figure_for_the_robot_the_references_and_the_suite(capsys):
    """Per robot: bare loop, rollout, env.step, env.step + every law, loop, episode, episode + log; Reacher; suite."""
    assert main(["perf", "planar_2r", "--steps", "5", "--repeats", "1", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    expected = {"mj_step", "rollout", "env.step", "loop", "episode", "episode+log"}
    expected |= {f"env.step+{name}" for name in controller_names()}
    figures = report["robots"]["planar_2r"]["figures"]
    assert set(figures) == expected
    assert set(report["reacher"]["figures"]) == {"mj_step", "env.step"}
    for figure in [*figures.values(), *report["reacher"]["figures"].values()]:
        assert figure["us"] > 0 and figure["ratio"] > 0
    assert figures["mj_step"]["ratio"] == 1.0
    logging = report["robots"]["planar_2r"]["logging"]  # what the MCAP log adds to the episode
    assert logging["ratio"] == pytest.approx(figures["episode+log"]["us"] / figures["episode"]["us"], rel=1e-12)
    assert logging["us"] == pytest.approx(figures["episode+log"]["us"] - figures["episode"]["us"], rel=1e-9)
    rates = report["suite"]["episodes_per_second"]
    assert set(rates) == {str(jobs) for jobs in SUITE_JOBS} and all(rate > 0 for rate in rates.values())
    assert report["steps"] == 5 and report["machine"]["cpus"] >= 1


def test_overhead_is_an_alias_of_perf():
    """The command's former name parses to the same handler."""
    parser = build_parser()
    assert parser.parse_args(["overhead"]).handler is parser.parse_args(["perf"]).handler


def test_perf_refuses_an_unknown_robot_in_one_line(capsys):
    """An unknown robot is a user error (exit 2) naming the valid robots."""
    assert main(["perf", "no_such_robot", "--steps", "5"]) == 2
    assert "valid robots" in capsys.readouterr().err
