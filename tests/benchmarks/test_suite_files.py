"""Suite and sweep-set files are checked when they are read: one ValueError naming the key and the value."""

from __future__ import annotations

import math
import os

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from armbench.benchmarks.suite import _CONTROLLER_KEYS, _SUITE_KEYS, load_suite, parse_suite
from armbench.benchmarks.sweep import _SET_KEYS, _SWEEP_KEYS, parse_sweep_set
from armbench.cli import main

BASE = {"robots": ["planar_2r"], "tasks": ["step"], "seeds": [0], "controllers": [{"name": "pd"}]}


@pytest.mark.parametrize(
    "changes, message",
    [
        ({"controllers": [{"label": "no name"}]}, "controller entry 1 has no 'name'"),  # was a KeyError
        ({"controllers": ["pd"]}, "controller entry 1 must be a table"),
        ({"controllers": [{"name": ["pd"]}]}, "controller entry 1: 'name' must be text, got ['pd']"),  # TypeError
        ({"controllers": [{"name": "pd", "label": 3}]}, "controller entry 1: 'label' must be text, got 3"),
        ({"controllers": [{"name": "pd"}, {"name": "pd"}]}, "the label(s) ['pd'] name more than one entry"),
        ({"controllers": [{"name": "pd", "gains": {"planar_2r": {"kp": math.nan}}}]},
         "controller entry 'pd', gains for planar_2r: gain 'kp' of 'pd' must be a finite number > 0"),
        ({"controllers": [{"name": "pd", "gains": {"planar_2r": 3}}]}, "gains of controller entry 'pd' for planar_2r"),
        ({"controllers": [{"name": "pd", "gains": {"planar_2r": {"kp": [1, 2, 3]}}}]}, "needs 1 or 2 values, got 3"),
        ({"seeds": ["a"]}, "suite key 'seeds': each seed must be an integer in [0, 2^63), got 'a'"),  # int("a")
        ({"seeds": [1.5]}, "each seed must be an integer in [0, 2^63), got 1.5"),  # was silently seed 1
        ({"seeds": [[1]]}, "got [1]"),  # was a TypeError
        ({"seeds": [0, 0]}, "suite key 'seeds' repeats a seed"),
        ({"seeds": 3}, "suite key 'seeds' must be a non-empty list of integers"),
        ({"scenarios": "nominal"}, "suite key 'scenarios' must be a list of names, got 'nominal'"),  # was 7 letters
        ({"scenarios": [3]}, "suite key 'scenarios' must be a list of names"),
        ({"scenarios": ["payload", "payload(scale=1)"]}, "names one condition twice"),
        ({"scenario_tasks": "x"}, "suite key 'scenario_tasks' must be a table"),  # was an AttributeError
        ({"scenario_tasks": {"nominal": ["spiral"]}}, "unknown tasks of scenario 'nominal' ['spiral']"),
        ({"scenario_tasks": {"payload": ["step"]}}, "scenario_tasks names 'payload', which is not in the suite's"),
        ({"scenario_robots": 4}, "suite key 'scenario_robots' must be a table"),  # was an AttributeError
        ({"task_params": {"spiral": {"x": 1}}}, "task_params names the unknown task 'spiral'"),
        ({"task_params": {"circle": {"period": 0}}}, "task_params.circle on planar_2r: task parameter 'period'"),
        ({"task_params": {"step": {"offset": "x"}}}, "task parameter 'offset' of 'step' must be a finite number"),
        ({"task_params": {"step": 3}}, "task_params.step must be a table"),
        ({"duration": "x"}, "suite key 'duration' must be a finite number > 0 (s), got 'x'"),
        ({"duration": math.inf}, "suite key 'duration' must be a finite number > 0 (s), got inf"),
        ({"duration": 1e9}, "over the limit max_steps"),  # every episode failed in the workers
        ({"initial_noise": [1]}, "suite key 'initial_noise' must be a finite number >= 0, got [1]"),  # TypeError
        ({"name": 5}, "suite key 'name' must be text, got 5"),
        ({"description": 5}, "suite key 'description' must be text"),
        ({"robots": ["planar_2r", "planar_2r"]}, "suite key 'robots' names ['planar_2r'] more than once"),
        ({"robots": [{"a": 1}]}, "suite key 'robots' must be a list of names"),
        ({"tasks": 5}, "suite key 'tasks' must be \"all\" or a list"),
        ({"baseline": "pid"}, "suite baseline 'pid' is not one of the suite's controllers"),
        ({"colour": "blue"}, "unknown suite key(s) ['colour']"),
    ],
)
def test_a_bad_suite_value_is_one_value_error_naming_the_key(changes, message):
    """Each kind of bad value the issue found (and its neighbours) is refused at load time, naming the key."""
    with pytest.raises(ValueError) as error:
        parse_suite({**BASE, **changes})
    assert message in str(error.value)


def test_a_suite_path_that_is_not_a_regular_file_is_refused_without_reading_it(tmp_path):
    """A folder, a FIFO (which would block) or a device is refused; so is TOML nested too deeply (RecursionError)."""
    fifo, folder = tmp_path / "pipe.toml", tmp_path / "folder.toml"
    os.mkfifo(fifo)
    folder.mkdir()
    for path in (folder, fifo, "/dev/null.toml"):
        with pytest.raises(ValueError, match="does not exist or is not a regular file"):
            load_suite(str(path))
    deep = tmp_path / "deep.toml"
    deep.write_text("x = " + "[" * 10_000 + "]" * 10_000 + "\n")
    with pytest.raises(ValueError, match="nests its arrays or tables too deeply"):
        load_suite(str(deep))


def test_a_suite_without_controller_name_ends_in_one_line_on_the_command_line(capsys, tmp_path):
    """``armbench bench`` on a suite whose controller has no name: exit 2, one line, no traceback."""
    suite = tmp_path / "bad.toml"
    suite.write_text('robots = ["planar_2r"]\n[[controllers]]\nlabel = "x"\n')
    assert main(["bench", "--suite", str(suite), "--output", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "controller entry 1 has no 'name'" in err and len(err.strip().splitlines()) == 1


SET = {"robot": "planar_2r", "task": "step", "controllers": ["pd"], "seeds": [0], "duration": 0.01,
       "sweeps": [{"vary": "delay.periods", "levels": "0:1:2"}]}  # fmt: skip


@pytest.mark.parametrize(
    "changes, message",
    [
        ({"sweeps": {"vary": "delay.periods", "levels": "0:1:2"}}, "'sweeps' must be a non-empty list of tables"),
        ({"sweeps": ["x"]}, "sweep entry 1 must be a table"),
        ({"sweeps": [{"vary": "delay.periods", "levels": ["a"]}]}, "levels must be a finite number or a list"),
        ({"sweeps": [{"vary": "delay.periods", "levels": {"a": 1}}]}, "levels must be START:STOP:COUNT or a list"),
        ({"sweeps": [{"vary": "delay.periods", "levels": "0:1:1000000000"}]}, "the count must be in [1, 1000]"),
        ({"sweeps": [{"vary": "delay.periods", "levels": "0:inf:3"}]}, "must be finite numbers"),
        ({"sweeps": [{"vary": 3, "levels": "0:1:2"}]}, "sweep vary must be text, got 3"),
        ({"sweeps": [{"vary": "delay.periods", "levels": "0:1:2", "threshold": "x"}]}, "sweep threshold must be"),
        ({"sweeps": [{"vary": "delay.periods", "levels": "0:1:2", "metric": 3}]}, "sweep metric must be text"),
        ({"robot": ["planar_2r"]}, "sweep robot must be text"),
        ({"controllers": "pd"}, "sweep set key 'controllers' must be a list of names, got 'pd'"),
        ({"seeds": "0"}, "sweep set key 'seeds' must be a non-empty list of integers"),
        ({"seeds": [-1]}, "a sweep seed must be an integer in [0, 2^63), got -1"),
        ({"duration": "x"}, "sweep duration must be a finite number > 0 (s), got 'x'"),
        ({"duration": 1e12}, "over the limit max_steps"),
        ({"scenario": 3}, "sweep base_scenario must be text, got 3"),
        ({"name": 3}, "sweep set key 'name' must be text, got 3"),
    ],
)
def test_a_bad_sweep_set_value_is_one_value_error_naming_it(changes, message):
    """parse_sweep_set refuses each malformed value in one line that names it."""
    with pytest.raises(ValueError) as error:
        parse_sweep_set({**SET, **changes})
    assert message in str(error.value)


TOML_VALUES = st.recursive(
    st.one_of(st.booleans(), st.integers(-(2**63), 2**63 - 1), st.floats(allow_nan=True, allow_infinity=True),
              st.sampled_from(["all", "pd", "planar_2r", "step", "circle", "nominal", "payload", "kp", "0:1:2",
                               "delay.periods", "model_error(size=0.2)", ""]), st.text(max_size=4)),  # fmt: skip
    lambda inner: st.one_of(st.lists(inner, max_size=3), st.dictionaries(
        st.one_of(st.sampled_from(["name", "gains", "planar_2r", "kp", "step", "vary", "levels", "nominal"]),
                  st.text(max_size=3)), inner, max_size=3)),  # fmt: skip
    max_leaves=8,
)


@settings(max_examples=300, deadline=None)
@given(st.dictionaries(st.sampled_from(sorted(_SUITE_KEYS | _CONTROLLER_KEYS) + ["x"]), TOML_VALUES, max_size=5))
def test_any_suite_table_parses_or_raises_value_error(table):
    """parse_suite on random TOML-shaped tables returns a Suite or raises ValueError, never another error."""
    try:
        parse_suite({**BASE, **table})
    except ValueError:
        pass


@settings(max_examples=300, deadline=None)
@given(st.dictionaries(st.sampled_from(sorted(_SET_KEYS | _SWEEP_KEYS) + ["x"]), TOML_VALUES, max_size=4),
       st.lists(st.dictionaries(st.sampled_from(sorted(_SWEEP_KEYS)), TOML_VALUES, max_size=4), max_size=2))
def test_any_sweep_set_table_parses_or_raises_value_error(table, entries):
    """parse_sweep_set on random TOML-shaped tables returns a SweepSet or raises ValueError."""
    try:
        parse_sweep_set({**SET, "sweeps": entries or SET["sweeps"], **table})
    except ValueError:
        pass
