"""The ``armbench`` command.

Subcommands: list, gains, run, view, bench, sweep, replay, perf (alias overhead), capability, statistics.

Every input is checked where it enters: the options by their argparse types here, the names, gains, task
parameters and files by the library, so a bad input ends in one line on stderr and exit status 2, never
a traceback; ``--json`` prints strict JSON (``strict_json``).
"""

from __future__ import annotations

import os

# Offscreen rendering (replay --video) needs a GL backend before mujoco is imported; without a display
# EGL is the one that works on servers and CI. A user's own MUJOCO_GL choice wins.
if not os.environ.get("DISPLAY"):
    os.environ.setdefault("MUJOCO_GL", "egl")

import argparse  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import signal  # noqa: E402
import sys  # noqa: E402
from collections.abc import Callable  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import TYPE_CHECKING, Any, NoReturn  # noqa: E402

from armbench import checks  # noqa: E402

if TYPE_CHECKING:  # the commands import the library lazily, so `armbench --help` starts fast
    from armbench.benchmarks.episode import RunConfig

# File types matplotlib writes (``--plot``): the suffix picks the format, so the file is the path given.
PLOT_SUFFIXES = (".png", ".pdf", ".svg", ".jpg", ".jpeg", ".eps", ".ps", ".tif", ".tiff", ".webp")
VIDEO_SUFFIXES = (".mp4", ".gif")
# The most seeds per sweep level and law, and the largest video frame rate: far beyond use, small enough
# that a typo does not build millions of episodes or frames.
MAX_SEEDS = 1000
MAX_FPS = 1000


class _Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line (what ``main`` promises), with exit status 2."""

    def error(self, message: str) -> NoReturn:
        """Prints ``armbench run: error: <message> (see 'armbench run --help')`` and exits with status 2."""
        self.exit(2, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


def _number_type(valid: checks.Range = checks.FINITE, unit: str = "", integer: bool = False) -> Callable[[str], Any]:
    """Returns an argparse type: text -> a finite number (or an integer) in ``valid``, else a clear error."""

    def parse(text: str) -> float | int:
        try:
            value: Any = int(text) if integer else float(text)
        except ValueError:
            value = text
        check = checks.integer if integer else checks.number
        try:
            return check(value, "value", valid, unit)
        except ValueError as error:
            raise argparse.ArgumentTypeError(str(error).removeprefix("value ")) from None

    return parse


def _direction_type(text: str) -> float | tuple[float, ...]:
    """Returns a capability direction: degrees (one number) or a vector (comma-separated finite numbers)."""
    if "," not in text:
        return _number_type(unit="deg")(text)
    try:
        vector = tuple(checks.number(float(part), "value") for part in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be degrees or a vector x,y,z of finite numbers, got {text!r}") from None
    return vector


def _seed_type(text: str) -> int:
    """Returns a seed (an integer in [0, 2^63)) from the command line."""
    return _number_type(checks.Range(0, checks.SEED_LIMIT, high_open=True), integer=True)(text)


_POSITIVE_TIME = _number_type(checks.POSITIVE, "s")
_POSITIVE_COUNT = _number_type(checks.Range(1), integer=True)
# Episodes are CPU-bound: workers beyond the cores only cost memory (~100 MB each), so a typo is refused.
MAX_JOBS = 4 * (os.cpu_count() or 1)
_JOBS = _number_type(checks.Range(1, MAX_JOBS), integer=True)


def _output_file(flag: str, path: str | None, suffixes: tuple[str, ...] | None = None) -> None:
    """Checks a file the command will write: not a folder, in a folder that exists, with a known suffix.

    Raises:
        ValueError: naming the flag and what is wrong, before anything is computed.
    """
    if path is None:
        return
    target = Path(path)
    if target.is_dir():
        example = target / ("out" + (suffixes or ("",))[0])
        raise ValueError(f"{flag} {path!r} is a folder; give a file name, e.g. {str(example)!r}")
    if not target.parent.is_dir():
        raise ValueError(f"{flag} {path!r}: the folder {str(target.parent)!r} does not exist")
    if suffixes is not None and target.suffix.lower() not in suffixes:
        raise ValueError(f"{flag} {path!r} must end in one of {', '.join(suffixes)}")


def _output_folder(flag: str, path: str | None) -> None:
    """Checks a folder the command will write into (created if missing): it is not a file.

    Raises:
        ValueError: naming the flag, when the path exists and is not a folder.
    """
    if path is not None and Path(path).exists() and not Path(path).is_dir():
        raise ValueError(f"{flag} {path!r} is not a folder")


def _key_values(pairs: list[str], what: str) -> dict[str, Any]:
    """Parses ``key=value`` options; a value is a number, a comma-separated list of numbers, or text."""
    result: dict[str, Any] = {}
    for pair in pairs:
        key, sep, text = pair.partition("=")
        if not sep or not key:
            raise ValueError(f"{what} {pair!r} must look like key=value (e.g. kp=100 or kp=100,20)")
        result[key] = _parse_value(text)
    return result


def _parse_value(text: str) -> Any:
    """Returns a float, a list of floats, or the text itself."""
    parts = text.split(",")
    try:
        numbers = [float(part) for part in parts]
    except ValueError:
        return text
    return numbers[0] if len(numbers) == 1 else numbers


def strict_json(value: Any) -> str:
    """Returns value as strict JSON: NaN and infinities (a metric that does not exist) become null."""

    def clean(item: Any) -> Any:
        if hasattr(item, "tolist") and not isinstance(item, (str, bytes)):  # numpy arrays and scalars
            item = item.tolist()
        if isinstance(item, float) and not math.isfinite(item):
            return None
        if isinstance(item, dict):
            return {key: clean(entry) for key, entry in item.items()}
        if isinstance(item, (list, tuple)):
            return [clean(entry) for entry in item]
        return item

    return json.dumps(clean(value), allow_nan=False)


def _command_list(args: argparse.Namespace) -> int:
    """Prints the robots, controllers, tasks, scenarios and suites."""
    from armbench.benchmarks.metrics import METRICS
    from armbench.benchmarks.suite import suite_names, supported_tasks
    from armbench.controllers import controller_names, gain_names, get_controller_class
    from armbench.envs.robots import ROBOTS
    from armbench.envs.scenarios import KINDS, SCENARIOS
    from armbench.envs.tasks import TASKS, task_parameters

    print("robots:")
    for spec in ROBOTS.values():
        print(f"  {spec.name:<16} {spec.env_id:<28} {spec.description}")
        print(f"  {'':<16} joints: {', '.join(spec.joints)}; tasks: {', '.join(supported_tasks(spec.name))}")
    print("controllers:")
    width = max(map(len, controller_names()))
    for name in controller_names():
        cls = get_controller_class(name)
        print(f"  {name:<{width}} {cls.description} (gains: {', '.join(gain_names(cls)) or 'none'})")
    print("tasks:")
    for name, cls in TASKS.items():
        print(f"  {name:<16} {cls.description} (parameters: {', '.join(task_parameters(cls))})")
    print("scenarios (combine with '+'; a kind takes parameters, e.g. model_error(size=0.5)+delay(periods=2)):")
    for scenario in SCENARIOS.values():
        print(f"  {scenario.name:<16} {scenario.description}")
    for kind in KINDS.values():
        print(f"  {kind.name}({', '.join(kind.parameters)}){' (random)' if kind.random else ''}")
        for name, info in kind.parameters.items():
            default = f"default {info.default!r}"
            print(f"      {name:<14} {info.unit:<24} {info.range_text:<12} {default:<15} {info.description}")
    print("metrics (a metric that does not apply to an episode is absent):")
    for entry in METRICS.values():
        print(f"  {entry.name:<32} {entry.unit:<9} {entry.description}")
    print("suites:")
    for name in suite_names():
        print(f"  {name}")
    return 0


def _command_gains(args: argparse.Namespace) -> int:
    """Prints the default gains of every controller (or one) on a robot, as designed for its bandwidth."""
    import numpy as np

    from armbench.controllers import controller_names, make_controller
    from armbench.controllers.base import gain_names
    from armbench.envs import ArmEnv

    env = ArmEnv(args.robot)
    print(f"{env.robot.name}: bandwidth {env.robot.bandwidth} rad/s, control period {env.control_period} s, "
          f"joints {', '.join(env.joint_names)}")  # fmt: skip
    for name in [args.controller] if args.controller else controller_names():
        controller = make_controller(name, env)
        values = []
        for gain in gain_names(type(controller)):
            value = np.round(np.asarray(getattr(controller, gain), dtype=float), 4)
            values.append(f"{gain}={value.tolist()}")
        print(f"  {name:<24} {' '.join(values) or '(no gains)'}")
    return 0


def _episode_config(args: argparse.Namespace, **settings: Any) -> RunConfig:
    """Returns the RunConfig of the episode options ``_add_episode_arguments`` adds, with further settings."""
    from armbench.benchmarks.episode import RunConfig

    return RunConfig(robot=args.robot, controller=args.controller, task=args.task, scenario=args.scenario,
                     seed=args.seed, gains=_key_values(args.gain, "--gain"),
                     task_params=_key_values(args.task_param, "--task-param"), duration=args.duration,
                     **settings)  # fmt: skip


def _command_run(args: argparse.Namespace) -> int:
    """Runs one episode, optionally logging it, and prints its metrics."""
    from armbench.benchmarks.episode import run_episode
    from armbench.benchmarks.metrics import format_metrics

    _output_file("--output", args.output)
    config = _episode_config(args, timestep=args.timestep, control_period=args.control_period,
                             initial_noise=args.initial_noise)  # fmt: skip
    sinks = [_live_stream(args.port, args.realtime)] if args.live else []
    result = run_episode(config, log_path=args.output, sinks=sinks)
    if args.json:
        print(strict_json({"config": config.to_dict(), "metrics": result.metrics, "diverged": result.diverged,
                           "reason": result.reason, "steps": result.steps, "log": args.output}))  # fmt: skip
        return 0
    print(f"{config.robot} / {config.controller} / {config.task} / {config.scenario} / seed {config.seed}: "
          f"{result.steps} steps" + (f", DIVERGED: {result.reason}" if result.diverged else ""))  # fmt: skip
    print("\n".join(format_metrics(result.metrics)))
    if args.output:
        print(f"log written to {args.output}")
    return 0


def _live_stream(port: int, realtime: bool):
    """Returns the factory of the run's live Foxglove stream; it says where to connect (on stderr)."""

    def open_stream(env):
        from armbench.record.live import LiveStream

        stream = LiveStream(env.model, port=port, realtime=realtime)
        print(f"armbench: streaming on {stream.url}; in Foxglove: Open connection > Foxglove WebSocket > "
              f"{stream.url} (the run starts when a client connects)", file=sys.stderr, flush=True)  # fmt: skip
        return stream

    return open_stream


def _command_view(args: argparse.Namespace) -> int:
    """Opens MuJoCo's viewer with the controller driving the robot and the reference drawn as a ghost."""
    from armbench.benchmarks.viewer import view

    view(_episode_config(args), report=lambda line: print(line, flush=True))
    return 0


def _command_bench(args: argparse.Namespace) -> int:
    """Runs a suite, then writes its markdown and HTML reports and plots."""
    from armbench.benchmarks.html_report import write_html
    from armbench.benchmarks.report import write_markdown, write_plots
    from armbench.benchmarks.runner import results_path, run_episodes
    from armbench.benchmarks.suite import load_suite

    _output_folder("--output", args.output)
    _output_folder("--logs", args.logs)
    suite = load_suite(args.suite)
    output = Path(args.output)
    csv_path = results_path(output, suite.name)
    log_dir = Path(args.logs) if args.logs else None
    rows = run_episodes(suite.episodes(), csv_path, jobs=args.jobs, log_dir=log_dir, progress=not args.no_progress,
                        description=f"suite {suite.name}", executor=args.executor, address=args.address)  # fmt: skip
    report = write_markdown(rows, suite, output / f"{suite.name}.md")
    plots = write_plots(rows, suite, output)
    page = write_html(rows, suite, output / f"{suite.name}.html", plots, log_dir)
    failed = [row for row in rows if row.get("error")]
    diverged = [row for row in rows if row.get("diverged") == "True"]
    print(f"{len(rows)} episodes ({len(diverged)} diverged, {len(failed)} failed): {csv_path}, {report}, {page}")
    for path in plots.values():
        print(f"plot: {path}")
    for row in failed:
        print(f"FAILED {row['robot']} {row['controller']} {row['task']} {row['scenario']} seed {row['seed']}: "
              f"{row['error']}", file=sys.stderr)  # fmt: skip
    return 1 if failed else 0


def _command_sweep(args: argparse.Namespace) -> int:
    """Runs a graded sweep (or a sweep set), writes its CSV, plot and page, and prints the success fractions."""
    from armbench.benchmarks.html_report import write_sweep_html, write_sweep_set_html
    from armbench.benchmarks.runner import results_path, run_episodes
    from armbench.benchmarks.sweep import (
        Sweep,
        SweepSet,
        format_summary,
        load_sweep_set,
        parse_levels,
        plot_summary,
        robustness_scores,
        summarize,
    )

    _output_folder("--output", args.output)
    if args.set:
        sweep_set = load_sweep_set(args.set)
    else:
        missing = [flag for flag, value in (("ROBOT", args.robot), ("-c", args.controller), ("-t", args.task),
                                            ("--vary", args.vary), ("--levels", args.levels)) if not value]  # fmt: skip
        if missing:
            raise ValueError(f"sweep needs {', '.join(missing)} (or --set NAME for a sweep set)")
        sweep = Sweep(args.robot, args.task, tuple(args.controller), args.vary, parse_levels(args.levels),
                      tuple(range(args.seeds)), args.scenario, args.metric, args.threshold, args.duration)  # fmt: skip
        sweep_set = SweepSet(sweep.name, (sweep,))
    output = Path(args.output)
    summaries, plots = [], []
    for sweep in sweep_set.sweeps:
        rows = run_episodes(sweep.episodes(), results_path(output, sweep.name), jobs=args.jobs,
                            progress=not args.no_progress, description=sweep.name, executor=args.executor,
                            address=args.address)  # fmt: skip
        summary = summarize(sweep, rows)
        summaries.append(summary)
        print(format_summary(summary))
        plots.append(plot_summary(summary, output / f"{sweep.name}.png"))
        page = write_sweep_html(summary, plots[-1], output / f"{sweep.name}.html")
        print(f"results: {results_path(output, sweep.name)}, plot: {plots[-1]}, page: {page}")
    if len(summaries) > 1:
        print(f"robustness scores ({sweep_set.name}: mean success over {len(summaries)} sweeps):")
        for law, score in sorted(robustness_scores(summaries).items(), key=lambda item: -item[1]):
            print(f"  {law:<22} {score:.2f}")
        print(f"page: {write_sweep_set_html(sweep_set.name, summaries, plots, output / f'{sweep_set.name}.html')}")
    return 0


def _command_replay(args: argparse.Namespace) -> int:
    """Prints a log's summary; optionally plots, renders or re-simulates it."""
    from armbench.benchmarks import replay
    from armbench.record import read_log

    _output_file("--plot", args.plot, PLOT_SUFFIXES)
    _output_file("--video", args.video, VIDEO_SUFFIXES)
    log = read_log(args.log)
    print(replay.summary(log))
    if args.plot:
        print(f"plot written to {replay.plot(log, args.plot)}")
    if args.video:
        print(f"video written to {replay.video(log, args.video, fps=args.fps)}")
    if args.verify:
        result = replay.verify(log)
        print(f"verify: re-simulated {result.steps_simulated} steps against {result.steps_logged} logged")
        if not result.complete:
            print(f"verify: the log is incomplete (cut short); only its {result.steps_logged} logged steps are "
                  "compared with the re-simulation's first ones")
        for key, value in result.max_abs_difference.items():
            print(f"  max |logged - simulated| {key:<5} {value:.3g}")
        prefix = "" if result.complete else " (the logged prefix)"
        print(f"verify: identical{prefix}" if result.identical else f"verify: DIFFERENT{prefix}")
        return 0 if result.identical else 1
    return 0


def _command_perf(args: argparse.Namespace) -> int:
    """Measures the cost of a control step against a bare mj_step loop on the same model, and suite throughput."""
    from armbench.benchmarks.perf import as_report, format_report, measure
    from armbench.envs.robots import get_robot

    for robot in args.robots:
        get_robot(robot)  # an unknown name lists the valid ones
    results = measure(args.robots or None, steps=args.steps, repeats=args.repeats)
    print(strict_json(as_report(results)) if args.json else format_report(results))
    return 0


def _command_capability(args: argparse.Namespace) -> int:
    """Prints the largest force the robot can apply along a direction, checked in MuJoCo."""
    from armbench.analysis.capability_report import answer

    _output_file("--plot", args.plot, PLOT_SUFFIXES)
    fixed = {}
    for pair in args.fix:
        name, sep, text = pair.partition("=")
        try:
            fixed[name] = checks.number(float(text), "value")
        except ValueError:
            raise ValueError(f"--fix {pair!r} must look like NAME=VALUE, a finite number (e.g. rail=0.3)") from None
        if not sep or not name:
            raise ValueError(f"--fix {pair!r} must look like NAME=VALUE (e.g. rail=0.3)")
    pose = None
    if args.pose is not None:
        try:
            pose = [checks.number(float(part), "value") for part in args.pose.split(",")]
        except ValueError:
            raise ValueError(f"--pose {args.pose!r} must be finite numbers, e.g. 0.25,0.14,0") from None
    result = answer(args.robot, args.variant, args.direction, args.mode, args.free, args.box, pose, fixed, args.plot)
    if args.json:
        print(strict_json(result))
        return 0
    label = args.robot + (f"/{args.variant}" if args.variant else "")
    force = "unbounded" if result["force"] is None else f"{result['force']:.4f} N"
    direction = result["direction"]
    if isinstance(direction, float):
        along = f"{direction:g} deg"
    else:
        along = "(" + ", ".join(f"{v:.4g}" for v in direction) + ")"
    print(f"{label}: {force} along {along}, mode {result['mode']}, "
          f"pose {result['pose']}, {result['seconds'] * 1e3:.1f} ms ({result['evaluations']} postures)")  # fmt: skip
    print("  torques: " + ", ".join(f"{k} {_format(v, '.4f')}" for k, v in result["joint_torques"].items()))
    print(f"  saturated: {', '.join(result['saturated']) or 'none'}")
    if result["redundancy"]:
        print("  redundancy: " + ", ".join(f"{k} {_format(v, '.6g')}" for k, v in result["redundancy"].items()))
    if result["verified_force"] is not None:
        print(f"  MuJoCo (held tool): {result['verified_force']:.4f} N, relative error "
              f"{result['verification_error']:.1e}")  # fmt: skip
    if "plot" in result:
        print(f"polygon written to {result['plot']}")
    return 0


def _format(value: float | None, spec: str) -> str:
    """Returns a number formatted by spec, or "n/a" for None (a value without a finite optimum: unbounded)."""
    return "n/a" if value is None else format(value, spec)


def _command_statistics(args: argparse.Namespace) -> int:
    """Prints a robot's torque statistics (P2.5, P97.5, IP95 per joint and part); optionally plots them."""
    import time

    from armbench.analysis.statistics import format_statistics, torque_statistics

    _output_file("--plot", args.plot, PLOT_SUFFIXES)
    start = time.perf_counter()
    speed = _parse_value(args.speed) if args.speed is not None else None
    acceleration = _parse_value(args.acceleration) if args.acceleration is not None else None
    for name, value in (("--speed", speed), ("--acceleration", acceleration)):
        if isinstance(value, str):
            raise ValueError(f"{name} must be a number or a comma-separated list of numbers, got {value!r}")
    stats = torque_statistics(args.robot, samples=args.samples, space=args.space, distribution=args.distribution,
                              seed=args.seed, speed=speed, acceleration=acceleration, model=args.model)  # fmt: skip
    elapsed = time.perf_counter() - start
    plot = None
    if args.plot:
        from armbench.analysis.statistics_plot import plot_torque_statistics

        plot = str(plot_torque_statistics(stats, args.plot))
    if args.json:
        print(strict_json({**stats.to_dict(), "plot": plot}))
        return 0
    print(format_statistics(stats))
    print(f"{stats.samples} samples in {elapsed:.2f} s")
    if plot:
        print(f"plot written to {plot}")
    return 0


def _add_episode_arguments(parser: argparse.ArgumentParser) -> None:
    """Adds the options that name one episode (run and view): robot, law, task, scenario, overrides, seed."""
    parser.add_argument("robot", help="robot name (armbench list)")
    parser.add_argument("-c", "--controller", required=True, help="controller name")
    parser.add_argument("-t", "--task", default="step", help="task name (default: step)")
    parser.add_argument("-s", "--scenario", default="nominal", help="plant scenario (default: nominal)")
    parser.add_argument("--gain", action="append", default=[], metavar="NAME=VALUE",
                        help="override a gain; a comma list gives one value per joint (repeatable)")  # fmt: skip
    parser.add_argument("--task-param", action="append", default=[], metavar="NAME=VALUE",
                        help="override a task parameter (repeatable)")  # fmt: skip
    parser.add_argument("--duration", type=_POSITIVE_TIME, help="episode length, s (default: the task's)")
    parser.add_argument("--seed", type=_seed_type, default=0, help="an integer in [0, 2^63) (default: 0)")


def _add_executor_arguments(parser: argparse.ArgumentParser) -> None:
    """Adds --executor and --address (where a suite's episodes run) to a command's parser."""
    parser.add_argument("--executor", choices=["process", "ray"], default="process",
                        help="process: worker processes on this machine (default); ray: a Ray cluster, or a local "
                             "Ray instance of --jobs CPUs (pip install \"armbench[ray]\")")  # fmt: skip
    parser.add_argument("--address", help="the Ray cluster to run on (ray executor; default: RAY_ADDRESS, else a "
                                          "local instance)")  # fmt: skip


def build_parser() -> argparse.ArgumentParser:
    """Returns the argument parser of the ``armbench`` command."""
    parser = _Parser(prog="armbench", description="MuJoCo testbed for robot-arm control.")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    listing = commands.add_parser("list", help="robots, controllers, tasks, scenarios and suites")
    listing.set_defaults(handler=_command_list)

    gains = commands.add_parser("gains", help="default gains of the controllers on a robot")
    gains.add_argument("robot", help="robot name (armbench list)")
    gains.add_argument("controller", nargs="?", help="one controller (default: all)")
    gains.set_defaults(handler=_command_gains)

    run = commands.add_parser("run", help="run one episode")
    _add_episode_arguments(run)
    run.add_argument("-o", "--output", help="write the MCAP log here")
    run.add_argument("--timestep", type=_POSITIVE_TIME, help="physics timestep, s (default: the model's)")
    run.add_argument("--control-period", type=_POSITIVE_TIME, help="control period, s (default: the robot's)")
    run.add_argument("--initial-noise", type=_number_type(checks.NON_NEGATIVE), default=0.0,
                     help="start perturbation half-width, joint units (default: 0)")  # fmt: skip
    run.add_argument("--json", action="store_true", help="print the result as one JSON object")
    run.add_argument("--live", action="store_true",
                     help="stream the log's topics to Foxglove over WebSocket while running (waits for a client)")
    run.add_argument("--port", type=_number_type(checks.Range(1, 65535), integer=True), default=8765,
                     help="--live: the WebSocket port (default: 8765)")
    run.add_argument("--realtime", action="store_true", help="--live: pace the run to the wall clock")
    run.set_defaults(handler=_command_run)

    viewer = commands.add_parser("view", help="watch a controller drive a robot in MuJoCo's interactive viewer")
    _add_episode_arguments(viewer)
    viewer.set_defaults(handler=_command_view)

    bench = commands.add_parser("bench", help="run a benchmark suite and write its report")
    bench.add_argument("--suite", default="default", help="a shipped suite name or a TOML file")
    bench.add_argument("--jobs", "-j", type=_JOBS, default=os.cpu_count() or 1,
                       help=f"worker processes, 1 to {MAX_JOBS} (4 per core; default: one per core)")
    bench.add_argument("--output", default="results", help="results directory (default: results/)")
    bench.add_argument("--logs", help="also write one MCAP log per episode into this directory")
    bench.add_argument("--no-progress", action="store_true", help="no progress bar")
    _add_executor_arguments(bench)
    bench.set_defaults(handler=_command_bench)

    sweep = commands.add_parser("sweep", help="graded robustness sweep of one scenario parameter, or a sweep set")
    sweep.add_argument("robot", nargs="?", help="robot name (armbench list)")
    sweep.add_argument("-c", "--controller", action="append", help="a law to compare (repeatable)")
    sweep.add_argument("-t", "--task", help="task name")
    sweep.add_argument("--vary", metavar="KIND.PARAMETER", help="the scenario parameter to vary (armbench list)")
    sweep.add_argument("--levels", metavar="START:STOP:COUNT", help="its levels, evenly spaced, ends included")
    sweep.add_argument("--seeds", type=_number_type(checks.Range(1, MAX_SEEDS), integer=True), default=5,
                       help=f"seeds per level and law, 1 to {MAX_SEEDS} (default: 5)")  # fmt: skip
    sweep.add_argument("--scenario", default="nominal", help="the condition the varied parameter adds to")
    sweep.add_argument("--metric", help="the metric judged (default: the task's headline)")
    sweep.add_argument("--threshold", type=_number_type(), help="success: metric <= threshold (default per metric)")
    sweep.add_argument("--duration", type=_POSITIVE_TIME, help="episode length, s (default: the task's)")
    sweep.add_argument("--set", help="a shipped sweep set (robustness) or a TOML file: robustness scores")
    sweep.add_argument("--jobs", "-j", type=_JOBS, default=os.cpu_count() or 1,
                       help=f"worker processes, 1 to {MAX_JOBS} (4 per core; default: one per core)")
    sweep.add_argument("--output", default="results", help="results directory (default: results/)")
    sweep.add_argument("--no-progress", action="store_true", help="no progress bar")
    _add_executor_arguments(sweep)
    sweep.set_defaults(handler=_command_sweep)

    replay = commands.add_parser("replay", help="summarise, plot, render or verify a run log")
    replay.add_argument("log", help="an MCAP file written by armbench run")
    replay.add_argument("--plot", metavar="FILE.png", help="plot q vs q_ref, error and torque per joint (.png, .pdf, "
                        ".svg, ...)")  # fmt: skip
    replay.add_argument("--video", metavar="FILE.mp4", help="render the run offscreen (.mp4 or .gif)")
    replay.add_argument("--fps", type=_number_type(checks.Range(1, MAX_FPS), integer=True), default=30,
                        help=f"video frame rate, 1 to {MAX_FPS} (default: 30)")  # fmt: skip
    replay.add_argument("--verify", action="store_true", help="re-simulate and compare with the log")
    replay.set_defaults(handler=_command_replay)

    # `overhead` was this command's name before it measured every law, the references and the suite throughput.
    perf = commands.add_parser("perf", aliases=["overhead"],
                               help="µs per control step vs bare mj_step (env, every law, episode, log), throughput")
    perf.add_argument("robots", nargs="*", help="robots to measure (default: all)")
    perf.add_argument("--steps", type=_POSITIVE_COUNT, default=5000, help="control steps per run (default: 5000)")
    perf.add_argument("--repeats", type=_POSITIVE_COUNT, default=3,
                      help="runs per figure, the fastest counts (default: 3)")
    perf.add_argument("--json", action="store_true", help="print the figures as one JSON object")
    perf.set_defaults(handler=_command_perf)

    capability = commands.add_parser(
        "capability", help="largest force along a direction (Weihmann 2011), checked in MuJoCo"
    )
    capability.add_argument("robot", help="parallel_3rrr, roboturb_planar, planar_2r or puma560")
    capability.add_argument("--variant", help="parallel_3rrr: b_actuated, 3rprr or 3rprr_b_actuated")
    capability.add_argument("--direction", type=_direction_type, metavar="DEG|X,Y,Z",
                            help="force direction: degrees from the task frame's x axis (planar robots), or a "
                                 "vector x,y,z (puma560, world frame, normalised) (default: along +x)")  # fmt: skip
    capability.add_argument("--mode", help="pin the working mode: a-h (3-RRR, or sign patterns like mmm), up/down, "
                                           "right-up-noflip etc. (puma560)")  # fmt: skip
    capability.add_argument("--free", nargs="+", action="extend", default=[], metavar="WHAT",
                            help="orientation, position, secondary_force, secondary_moment, or a length "
                                 "(rail, d1, d2, d3)")  # fmt: skip
    capability.add_argument("--box", metavar="X0:X1,Y0:Y1", help="position range with --free position, m")
    capability.add_argument("--pose", metavar="X,Y,THETA",
                            help="task pose (default: the robot's home pose), m, rad; puma560: x,y,z and the "
                                 "tool rotation matrix row by row (12 values)")  # fmt: skip
    capability.add_argument("--fix", action="append", default=[], metavar="NAME=VALUE",
                            help="pin a rail or prismatic length, m (repeatable; default: searched)")  # fmt: skip
    capability.add_argument("--plot", metavar="FILE.png", help="also write the capability polygon (all directions)")
    capability.add_argument("--json", action="store_true", help="print the result as one JSON object")
    capability.set_defaults(handler=_command_capability)

    from armbench.analysis.statistics import MAX_SAMPLES

    statistics = commands.add_parser("statistics", help="torque statistics (IP95 per joint and part), Galhano 1992")
    statistics.add_argument("robot", help="robot name (armbench list)")
    statistics.add_argument("--samples", type=_number_type(checks.Range(1, MAX_SAMPLES), integer=True), default=100_000,
                            help=f"number of draws, 1 to {MAX_SAMPLES:,} (default: 100000)")  # fmt: skip
    statistics.add_argument("--space", choices=["joint", "task"],
                            help="draw joint states, or task states through the IK (default: joint; task for a "
                                 "closed chain)")  # fmt: skip
    statistics.add_argument("--distribution", choices=["uniform", "normal"], default="uniform",
                            help="uniform over the ranges, or normal, sigma = half the range (default: uniform)")
    statistics.add_argument("--speed", help="velocity half-width(s), one or a comma list (default: speed limits)")
    statistics.add_argument("--acceleration", help="acceleration half-width(s) (default: speed / 0.5 s)")
    statistics.add_argument("--model", default="exact",
                            help="exact, or a simplified model: galhano_table_2_2, galhano_table_2_2_fitted")
    statistics.add_argument("--plot", metavar="FILE.png", help="write the histograms here")
    statistics.add_argument("--json", action="store_true", help="print the result as one JSON object")
    statistics.add_argument("--seed", type=_seed_type, default=0, help="an integer in [0, 2^63) (default: 0)")
    statistics.set_defaults(handler=_command_statistics)
    return parser


def _terminate(signum: int, frame: Any) -> None:
    """Turns SIGTERM into SystemExit so open logs are closed on the way out."""
    raise SystemExit(128 + signum)


def main(argv: list[str] | None = None) -> int:
    """Runs the command line; user errors print one line and return 2, never a traceback."""
    from armbench.record import LogReadError

    try:
        args = build_parser().parse_args(argv)
    except SystemExit as exit_:  # --help (0), or a usage error the parser printed in one line (2)
        return exit_.code if isinstance(exit_.code, int) else 2
    signal.signal(signal.SIGTERM, _terminate)
    try:
        return args.handler(args)
    except (ValueError, LogReadError, OSError) as error:
        print(f"armbench: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("armbench: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
