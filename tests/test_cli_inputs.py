"""Every input of the command line is checked where it enters: one line on stderr, exit status 2, no traceback.

The first tests replay the defects issue 11 listed (each failed before: a traceback, a silent wrong answer, or
gigabytes allocated); the property tests feed random argument lists to ``armbench.cli.main`` and accept only
exit status 0 or 2.
"""

from __future__ import annotations

import json
import tracemalloc

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from armbench.benchmarks.episode import RunConfig, run_episode
from armbench.benchmarks.replay import verify
from armbench.cli import main
from armbench.controllers import controller_names, gain_names, get_controller_class
from armbench.envs.robots import ROBOTS
from armbench.envs.tasks import TASKS, task_parameters
from armbench.record import Limits, read_log

FUZZ = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])


def run_cli(capsys, *args):
    """Runs the command line in-process; returns (exit code, stdout, stderr)."""
    code = main([str(arg) for arg in args])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def assert_one_line_error(code, err, message):
    """Exit status 2, and stderr is one line holding message, with no traceback."""
    assert code == 2, err
    assert message in err, err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1, err


@pytest.fixture(scope="module")
def log(tmp_path_factory):
    """A 0.05 s planar_2r run log."""
    path = tmp_path_factory.mktemp("inputs") / "run.mcap"
    run_episode(RunConfig("planar_2r", "pd", duration=0.05), log_path=path)
    return path


RUN = ["run", "planar_2r", "-c", "pd", "--duration", "0.01"]


@pytest.mark.parametrize(
    "args, message",
    [
        # Infinite or NaN durations and periods ended in OverflowError / "cannot convert float NaN to integer".
        (["run", "planar_2r", "-c", "pd", "--duration", "inf"], "argument --duration: must be a finite number > 0"),
        (["run", "planar_2r", "-c", "pd", "--duration", "nan"], "argument --duration: must be a finite number > 0"),
        (["run", "planar_2r", "-c", "pd", "--duration", "-1"], "argument --duration: must be a finite number > 0"),
        ([*RUN, "--control-period", "inf"], "argument --control-period: must be a finite number > 0"),
        ([*RUN, "--control-period", "0"], "argument --control-period: must be a finite number > 0"),
        ([*RUN, "--timestep", "inf"], "argument --timestep: must be a finite number > 0"),
        ([*RUN, "--timestep", "1e-12"], "more than 100,000; use a longer timestep"),
        # NaN or negative initial noise: OverflowError / numpy's "high - low < 0".
        ([*RUN, "--initial-noise", "nan"], "argument --initial-noise: must be a finite number >= 0"),
        ([*RUN, "--initial-noise", "-1"], "argument --initial-noise: must be a finite number >= 0"),
        # Seed -1: gymnasium's error; a seed beyond 2^63 ran, and wrote a log that --verify refuses.
        ([*RUN, "--seed", "-1"], "argument --seed: must be an integer in [0, 2^63), got -1"),
        ([*RUN, "--seed", str(2**63)], "argument --seed: must be an integer in [0, 2^63)"),
        # The circle's period=0 (ZeroDivisionError), a bad plane (IndexError, int() message), negative radius.
        ([*RUN, "-t", "circle", "--task-param", "period=0"], "task parameter 'period' of 'circle' must be a finite "
                                                              "number > 0 (s), got 0.0"),
        ([*RUN, "-t", "circle", "--task-param", "plane=x"], "task parameter 'plane' of 'circle' must be 2 integers"),
        ([*RUN, "-t", "circle", "--task-param", "plane=0,5"], "two distinct task coordinate indices in [0, 1]"),
        ([*RUN, "-t", "circle", "--task-param", "plane=1,1"], "two distinct task coordinate indices"),
        ([*RUN, "-t", "circle", "--task-param", "radius=-1"], "task parameter 'radius' of 'circle' must be a finite "
                                                              "number > 0"),
        ([*RUN, "-t", "sinusoid", "--task-param", "ramp_time=-1"], "'ramp_time' of 'sinusoid' must be a finite "
                                                                    "number >= 0"),
        ([*RUN, "-t", "line", "--task-param", "period=0"], "task parameter 'period' of 'line'"),
        ([*RUN, "--task-param", "offset=1,2,3"], "task parameter 'offset' of 'step' needs 1 or 2 values, got 3"),
        ([*RUN, "--task-param", "offset=nan"], "task parameter 'offset' of 'step' must be a finite number"),
        ([*RUN, "--task-param", "start_configuration=x"], "'start_configuration' of 'step' must be a finite number"),
        ([*RUN, "-t", "quintic", "--task-param", "move_time=x"], "'move_time' of 'quintic' must be a finite number"),
        ([*RUN, "-t", "sinusoid", "--task-param", "frequency=inf"], "'frequency' of 'sinusoid' must be a finite"),
        ([*RUN, "-t", "line", "--task-param", "displacement=1,2,3"], "'displacement' of 'line' needs 1 or 2 values"),
        # NaN or infinite gains ran and "succeeded" with 0 steps; zeros a law divides by ran with warnings.
        ([*RUN, "--gain", "kp=nan"], "gain 'kp' of 'pd' must be a finite number > 0"),
        ([*RUN, "--gain", "kd=inf"], "gain 'kd' of 'pd' must be a finite number >= 0"),
        ([*RUN, "--gain", "kp=x"], "gain 'kp' of 'pd' must be a finite number > 0"),
        ([*RUN, "--gain", "kp=-5"], "gain 'kp' of 'pd' must be a finite number > 0"),
        (["run", "planar_2r", "-c", "sliding_mode", "--gain", "layer_gain=0"], "gain 'layer_gain' of 'sliding_mode'"),
        (["run", "planar_2r", "-c", "sliding_mode", "--gain", "model_error=1"], "must be a finite number in [0, 1)"),
        (["run", "planar_2r", "-c", "computed_torque", "--gain", "kd=0"], "gain 'kd' of 'computed_torque'"),
        (["run", "planar_2r", "-c", "computed_torque_plus", "--gain", "filter_rate=0"], "gain 'filter_rate'"),
        (["run", "planar_2r", "-c", "adaptive", "--gain", "adaptation_rate=1,2"], "'adaptation_rate' of 'adaptive' "
                                                                                   "must be a finite number >= 0, got"),
        (["run", "planar_2r", "-c", "adaptive", "--gain", "sliding_rate=0,1"], "gain 'sliding_rate' of 'adaptive'"),
        # --duration 1e5 preallocated gigabytes before the first step.
        (["run", "planar_2r", "-c", "pd", "--duration", "1e5"], "100,000,000 control steps, over the limit max_steps "
                                                                "= 1,000,000"),
        (["bench", "--jobs", "0"], "argument --jobs/-j: must be an integer in [1, "),
        (["bench", "--jobs", "100000"], "argument --jobs/-j: must be an integer in [1, "),  # 100,000 processes
        (["sweep", "planar_2r", "-c", "pd", "-t", "step", "--vary", "delay.periods", "--levels", "0:1:2", "--jobs",
          "-1"], "argument --jobs/-j: must be an integer in [1, "),
        (["sweep", "planar_2r", "-c", "pd", "-t", "step", "--vary", "delay.periods", "--levels", "0:1:1000000000"],
         "the count must be in [1, 1000]"),
        (["sweep", "--seeds", "0"], "argument --seeds: must be an integer in [1, 1000]"),
        (["sweep", "--threshold", "nan"], "argument --threshold: must be a finite number, got nan"),
        (["statistics", "planar_2r", "--samples", "10", "--seed", "-1"], "argument --seed: must be an integer"),
        (["statistics", "planar_2r", "--samples", str(10**12)], "argument --samples: must be an integer in "
                                                                "[1, 2000000]"),
        (["overhead", "nope", "--steps", "10"], "unknown robot 'nope'; valid robots:"),  # was a KeyError
        (["overhead", "--steps", "0"], "argument --steps: must be an integer >= 1"),
        (["capability", "planar_2r", "--direction", "inf"], "argument --direction: must be a finite number"),
        (["capability", "planar_2r", "--free", "position", "--box", "0:1,0:nan"], "--box '0:1,0:nan' must look like"),
        (["capability", "planar_2r", "--pose", "nan,0"], "--pose 'nan,0' must be finite numbers"),
        (["run", "planar_2r", "-c", "pd", "--seed", "x"], "argument --seed: must be an integer in [0, 2^63), got 'x'"),
        (["run", "planar_2r"], "the following arguments are required: -c/--controller"),
        (["nope"], "invalid choice: 'nope'"),
    ],
)
def test_a_bad_option_is_one_clear_line_and_exit_status_2(capsys, tmp_path, monkeypatch, args, message):
    """Each input the issue listed (and its neighbours) is refused in one line that names it."""
    monkeypatch.chdir(tmp_path)
    code, _, err = run_cli(capsys, *args)
    assert_one_line_error(code, err, message)


def test_a_long_episode_is_refused_before_its_memory_is_allocated(capsys):
    """--duration 1e5 would need 5.6 GB for the reference alone; the refusal allocates next to nothing."""
    tracemalloc.start()
    code, _, err = run_cli(capsys, "run", "planar_2r", "-c", "pd", "-t", "sinusoid", "--duration", "1e5")
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert_one_line_error(code, err, "ARMBENCH_LIMIT_MAX_STEPS")
    assert peak < 100 * 2**20  # a 100,000,000-step reference: 5.6 GB


def test_verify_re_simulates_under_the_same_step_limit_as_the_run(capsys, monkeypatch, log):
    """Replay --verify and the run share ARMBENCH_LIMIT_MAX_STEPS; a Limits(max_steps=...) argument reaches the env."""
    monkeypatch.setenv("ARMBENCH_LIMIT_MAX_STEPS", "20")
    code, _, err = run_cli(capsys, "replay", log, "--verify")
    assert_one_line_error(code, err, "over the limit max_steps = 20")
    assert verify(read_log(log), Limits(max_steps=50)).identical  # 50 steps: the env is allowed them too


def test_the_step_limit_is_raised_by_its_environment_variable(capsys, monkeypatch):
    """ARMBENCH_LIMIT_MAX_STEPS lowers or raises the limit for every run of the process."""
    monkeypatch.setenv("ARMBENCH_LIMIT_MAX_STEPS", "20")
    code, _, err = run_cli(capsys, *RUN[:-1], "0.05")
    assert_one_line_error(code, err, "50 control steps, over the limit max_steps = 20")
    assert run_cli(capsys, *RUN[:-1], "0.02")[0] == 0
    monkeypatch.setenv("ARMBENCH_LIMIT_MAX_STEPS", "many")
    code, _, err = run_cli(capsys, *RUN)
    assert_one_line_error(code, err, "ARMBENCH_LIMIT_MAX_STEPS must be a positive integer, got 'many'")


@pytest.mark.parametrize("fps", ["0", "-5"])
def test_a_video_frame_rate_below_1_is_refused_and_no_video_is_claimed(capsys, tmp_path, log, fps):
    """``--fps -5`` reported a video it did not write; now it is refused before anything is rendered."""
    video = tmp_path / "run.gif"
    code, out, err = run_cli(capsys, "replay", log, "--video", video, "--fps", fps)
    assert_one_line_error(code, err, "argument --fps: must be an integer in [1, 1000]")
    assert "video written" not in out and not video.exists()


def test_plot_writes_exactly_the_path_given(capsys, tmp_path, log):
    """The plot is the file named (any case of a known suffix), and the message names that file."""
    for name in ("run.svg", "RUN.PNG"):
        code, out, _ = run_cli(capsys, "replay", log, "--plot", tmp_path / name)
        assert code == 0 and f"plot written to {tmp_path / name}" in out
        assert (tmp_path / name).stat().st_size > 1000
    assert sorted(path.name for path in tmp_path.iterdir()) == ["RUN.PNG", "run.svg"]


@pytest.mark.parametrize(
    "target, message",
    [
        ("folder", "is a folder; give a file name"),  # wrote folder.png and reported 'folder'
        ("missing/run.png", "the folder"),
        ("run", "must end in one of .png, .pdf, .svg"),  # wrote run.png and reported 'run'
    ],
)
def test_plot_refuses_a_folder_a_missing_folder_or_no_suffix(capsys, tmp_path, log, target, message):
    """``--plot DIR`` wrote DIR.png and reported DIR; now it, a missing parent and a bare name are refused."""
    (tmp_path / "folder").mkdir()
    code, out, err = run_cli(capsys, "replay", log, "--plot", tmp_path / target)
    assert_one_line_error(code, err, message)
    assert out == "" and sorted(path.name for path in tmp_path.iterdir()) == ["folder"]


@pytest.mark.parametrize("flag", ["--plot", "--video"])
def test_every_written_file_is_checked_before_the_work(capsys, tmp_path, log, flag):
    """--video and the statistics and capability --plot take the same checks as replay --plot."""
    commands = {
        "--plot": [["statistics", "planar_2r", "--samples", "100"], ["capability", "planar_2r"], ["replay", log]],
        "--video": [["replay", log]],
    }[flag]
    for command in commands:
        code, _, err = run_cli(capsys, *command, flag, tmp_path)
        assert_one_line_error(code, err, "is a folder")


def test_run_output_must_be_a_file_in_an_existing_folder(capsys, tmp_path):
    """-o FOLDER and -o missing/run.mcap are refused before the episode runs."""
    code, _, err = run_cli(capsys, *RUN, "-o", tmp_path)
    assert_one_line_error(code, err, "is a folder")
    code, _, err = run_cli(capsys, *RUN, "-o", tmp_path / "missing" / "run.mcap")
    assert_one_line_error(code, err, "does not exist")


def test_every_json_output_is_strict_json(capsys):
    """run, statistics and capability --json parse with a parser that refuses NaN and Infinity."""

    def refuse(constant):
        raise AssertionError(f"{constant} is not JSON")

    for args in (["run", "planar_2r", "-c", "feedforward", "-t", "step", "--duration", "0.01", "--json"],
                 ["statistics", "planar_2r", "--samples", "200", "--json"],
                 ["capability", "planar_2r", "--json"]):  # fmt: skip
        code, out, _ = run_cli(capsys, *args)
        assert code == 0
        json.loads(out, parse_constant=refuse)


def test_help_exits_with_status_0(capsys):
    """--help is not an error: main returns 0 (a usage error returns 2)."""
    assert main(["run", "--help"]) == 0
    assert "--duration" in capsys.readouterr().out


# -- property tests: random argument lists -------------------------------------------------------------

SPECIAL_TEXTS = st.sampled_from(["0", "-0", "-1", "nan", "-nan", "inf", "-inf", "1e308", "1e-308", "1e400", "x", "",
                                  str(2**63), "-1e-3"])  # fmt: skip
NUMBER_TEXTS = st.one_of(
    SPECIAL_TEXTS,
    st.sampled_from(["1", "1,2", "0x10", " 3", "1_0", "True", "None", "[1]", str(2**64)]),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(min_value=-(2**70), max_value=2**70).map(str),
)


def _junk_below(limit: float) -> st.SearchStrategy[str]:
    """Returns junk number texts, without the valid values above limit that would only cost time.

    (2,000,000 statistics draws on the 3-RRR take minutes; so do a million overhead steps.)
    """

    def cheap(text: str) -> bool:
        try:
            return not limit < float(text) < 1e9
        except ValueError:
            return True

    return NUMBER_TEXTS.filter(cheap)


# Short valid episodes, and anything that is not a valid long one (those would only cost time).
SHORT_DURATIONS = st.one_of(st.sampled_from(["0.01", "0.005", "0.002"]), _junk_below(0.05))
WORDS = st.one_of(st.sampled_from(["", "x", "all", "nominal", "../x", "a=b", "-", "--"]), st.text(max_size=8))


def _pairs(names: list[str]) -> st.SearchStrategy[str]:
    """Returns key=value texts: keys from names or junk, values numbers, number lists or junk."""
    keys = st.one_of(st.sampled_from(names or ["x"]), WORDS)
    values = st.one_of(NUMBER_TEXTS, st.lists(NUMBER_TEXTS, min_size=1, max_size=8).map(",".join), WORDS)
    return st.one_of(st.tuples(keys, values).map("=".join), WORDS)


PLAIN_NUMBERS = st.one_of(st.floats(min_value=-3.0, max_value=3.0), st.floats(min_value=0.01, max_value=500.0)).map(
    lambda x: f"{x:.6g}"
)


@st.composite
def run_arguments(draw):
    """Returns an ``armbench run`` argument list: mostly plausible values, some fields replaced by junk."""
    robot = draw(st.sampled_from(list(ROBOTS)))
    controller = draw(st.sampled_from(controller_names()))
    task = draw(st.sampled_from(list(TASKS)))
    n = len(ROBOTS[robot].joints)
    values = st.one_of(PLAIN_NUMBERS, st.lists(PLAIN_NUMBERS, min_size=n, max_size=n).map(",".join))
    gains, params = gain_names(get_controller_class(controller)), task_parameters(TASKS[task])
    fields = {
        "robot": robot,
        "controller": controller,
        "task": task,
        "duration": draw(st.sampled_from(["0.01", "0.005", "0.002"])),
        "--seed": draw(st.integers(0, 2**63 - 1).map(str)),
        "--timestep": draw(st.sampled_from(["0.001", "0.0005", "0.00025"])),
        "--control-period": draw(st.sampled_from(["0.001", "0.002", "0.0015"])),
        "--initial-noise": draw(st.sampled_from(["0", "0.01", "0.3"])),
        "-s": draw(st.sampled_from(["nominal", "payload", "delay(periods=2)", "sensor_noise", "torque_noise",
                                    "disturbance(start=0)", "actuator_lag", "quantization", "friction_off"])),
        "--gain": f"{draw(st.sampled_from(gains or ['kp']))}={draw(values)}",
        "--task-param": f"{draw(st.sampled_from(params))}={draw(values)}",
    }
    junk = {
        "robot": WORDS, "controller": WORDS, "task": WORDS, "duration": st.one_of(SPECIAL_TEXTS, SHORT_DURATIONS),
        "--seed": NUMBER_TEXTS, "--timestep": st.one_of(SPECIAL_TEXTS, NUMBER_TEXTS),
        "--control-period": st.one_of(SPECIAL_TEXTS, NUMBER_TEXTS), "--initial-noise": NUMBER_TEXTS, "-s": st.one_of(
            WORDS, st.sampled_from(["model_error(size=nan)", "sampling(period=0)", "torque_noise(std=-1)",
                                    "delay(periods=1e9)", "payload+payload", "disturbance(start=inf)"])),
        "--gain": _pairs(gains), "--task-param": _pairs(params),
    }  # fmt: skip
    broken = draw(st.lists(st.sampled_from(sorted(junk)), max_size=2, unique=True))
    for field in broken:
        fields[field] = draw(junk[field])
    args = ["run", fields["robot"], "-c", fields["controller"], "-t", fields["task"], "--duration", fields["duration"]]
    flags = [key for key in fields if key.startswith("-")]
    for flag in [*[key for key in broken if key.startswith("-")], *draw(st.lists(st.sampled_from(flags), max_size=3))]:
        args += [flag, fields[flag]]  # a broken option is always given
    return args


@FUZZ
@given(args=run_arguments())
def test_random_run_arguments_end_in_status_0_or_2(capsys, args):
    """``armbench run`` with random robots, laws, tasks, options, gains and task parameters: 0 or 2, no traceback."""
    code = main(args)
    err = capsys.readouterr().err
    assert code in (0, 2), (args, err)
    assert "Traceback" not in err
    if code == 2:
        assert len(err.strip().splitlines()) == 1, (args, err)


@st.composite
def other_arguments(draw, log_path, folder):
    """Returns an argument list for replay, statistics, gains, overhead, sweep or list: plausible, some junk."""
    command = draw(st.sampled_from(["replay", "statistics", "gains", "overhead", "sweep", "list"]))
    robot = draw(st.sampled_from(list(ROBOTS)))
    paths = st.sampled_from([str(folder), str(folder / "none" / "a.png"), str(folder / "a"), str(folder / "a.avi"),
                             str(folder / "a.mp4"), ""])  # fmt: skip
    plot, video = str(folder / "a.png"), str(folder / "a.gif")
    if command == "replay":
        fields = {"log": str(log_path), "--plot": plot, "--video": video, "--fps": draw(st.sampled_from(["5", "30"]))}
        junk = {"log": st.sampled_from([str(folder), "/dev/null", str(folder / "no.mcap")]), "--plot": paths,
                "--video": paths, "--fps": NUMBER_TEXTS}  # fmt: skip
    elif command == "statistics":
        fields = {"robot": robot, "--samples": draw(st.sampled_from(["50", "200"])), "--seed": "3", "--speed": "1.5",
                  "--acceleration": "2,3", "--space": draw(st.sampled_from(["joint", "task"])), "--plot": plot,
                  "--distribution": draw(st.sampled_from(["uniform", "normal"])), "--model": "exact"}  # fmt: skip
        junk = {"robot": WORDS, "--samples": _junk_below(200), "--seed": NUMBER_TEXTS, "--speed": NUMBER_TEXTS,
                "--acceleration": NUMBER_TEXTS, "--space": WORDS, "--plot": paths, "--distribution": WORDS,
                "--model": WORDS}  # fmt: skip
    elif command == "gains":
        fields = {"robot": robot, "controller": draw(st.sampled_from(controller_names()))}
        junk = {"robot": WORDS, "controller": WORDS}
    elif command == "overhead":
        fields = {"robot": robot, "--steps": draw(st.sampled_from(["5", "20"]))}
        junk = {"robot": WORDS, "--steps": _junk_below(50)}
    elif command == "sweep":
        fields = {"robot": "planar_2r", "-c": "pd", "-t": "step", "--duration": "0.01", "--seeds": "1",
                  "--vary": draw(st.sampled_from(["delay.periods", "payload.scale", "model_error.size"])),
                  "--levels": draw(st.sampled_from(["0:1:2", "0:0:1"])), "--threshold": "0.5", "--scenario": "nominal",
                  "--metric": "rms_error_rad"}  # fmt: skip
        junk = {key: WORDS for key in fields}
        junk.update({"--duration": _junk_below(0.05), "--seeds": _junk_below(3), "--threshold": NUMBER_TEXTS})
        junk["--levels"] = st.one_of(WORDS, st.tuples(NUMBER_TEXTS, NUMBER_TEXTS, _junk_below(3)).map(":".join))
    else:
        fields, junk = {}, {}
    for field in draw(st.lists(st.sampled_from(sorted(junk)), max_size=2, unique=True)) if junk else []:
        fields[field] = draw(junk[field])
    args = [command] + [value for key, value in fields.items() if not key.startswith("-")]
    required = {"--samples", "--steps"}  # their defaults (100,000 draws, 5000 steps) would only cost time
    for flag in [key for key in fields if key.startswith("-")]:
        if command == "sweep" or flag in required or draw(st.booleans()):
            args += [flag, fields[flag]]
    if command == "sweep":
        args += ["--no-progress", "-j", "1", "--output", str(folder)]
    return args


@settings(FUZZ, max_examples=15)  # about 1 s each (plots, videos, statistics): 300 examples ran clean once
@given(data=st.data())
def test_random_arguments_of_the_other_commands_end_in_status_0_or_2(capsys, tmp_path, log, data):
    """replay, statistics, gains, overhead, sweep and list with random options and paths: 0 or 2, no traceback."""
    args = data.draw(other_arguments(log, tmp_path))
    code = main(args)
    err = capsys.readouterr().err
    assert code in (0, 2), (args, err)
    assert "Traceback" not in err
