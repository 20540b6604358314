"""Benchmark suites: a TOML file that names robots x controllers x tasks x scenarios x seeds.

```toml
name = "default"
description = "..."
robots = "all"            # or a list of robot names
tasks = "all"             # "all" = every task the robot supports
scenarios = ["nominal"]
seeds = [0, 1, 2, 3, 4]   # cells with randomness run every seed; deterministic cells only the first
baseline = "pd_gravity"   # the law the others are compared with, pairwise on the same seeds
controllers = "all"       # or a list of tables:

[[controllers]]
name = "pd_gravity"       # a registered controller
label = "PD+g (stiff)"    # optional display name (default: the name)
description = "..."       # optional one line (default: the controller's)
[controllers.gains.planar_2r]   # optional per-robot gain overrides
kp = [100.0, 20.0]

[task_params.circle]      # optional per-task parameter overrides, for every robot
radius = 0.05

[scenario_tasks]          # optional: a scenario runs only these tasks (default: the suite's tasks)
payload = ["sinusoid", "circle"]

[scenario_robots]         # optional: a scenario runs only on these robots (default: the suite's robots)
simplified_model = ["puma560"]
[robot_tasks]             # optional: a robot runs these tasks instead of the suite's
planar_3r = ["clp_circle", "olm_circle"]
```

A scenario that gives the controller a simplified model (``Scenario.simplified_model``) must be limited to
the robots that model describes.
"""

from __future__ import annotations

import sys
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from armbench import checks
from armbench.benchmarks.episode import RunConfig
from armbench.benchmarks.results import check_name
from armbench.controllers import controller_names, get_controller_class
from armbench.controllers.base import resolve_gains
from armbench.dynamics import SIMPLIFIED_MODELS
from armbench.envs.arguments import episode_steps
from armbench.envs.arm_env import ArmEnv
from armbench.envs.robots import ROBOTS, get_robot
from armbench.envs.scenarios import get_scenario
from armbench.envs.tasks import TASKS, task_is_supported

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

SUITES_DIR = Path(__file__).resolve().parent / "suites"
_SUITE_KEYS = {"name", "description", "robots", "tasks", "scenarios", "seeds", "controllers", "task_params",
               "duration", "scenario_tasks", "scenario_robots", "robot_tasks", "baseline", "initial_noise"}  # fmt: skip
DEFAULT_SEEDS = (0, 1, 2, 3, 4)
_CONTROLLER_KEYS = {"name", "label", "description", "gains"}


@dataclass(frozen=True)
class ControllerEntry:
    """A controller in a suite: the law, its display metadata and per-robot gain overrides."""

    name: str
    label: str
    description: str
    gains: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)


@dataclass(frozen=True)
class Episode:
    """One episode of a suite: its configuration and the label of its controller entry."""

    config: RunConfig
    label: str


@dataclass(frozen=True)
class Suite:
    """A parsed suite file."""

    name: str
    description: str
    robots: tuple[str, ...]
    tasks: tuple[str, ...] | None  # None: every task each robot supports
    scenarios: tuple[str, ...]
    seeds: tuple[int, ...]
    controllers: tuple[ControllerEntry, ...]
    task_params: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    duration: float | None = None
    scenario_tasks: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    baseline: str | None = None
    initial_noise: float = 0.0
    scenario_robots: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    robot_tasks: Mapping[str, tuple[str, ...]] = field(default_factory=dict)

    def episodes(self) -> list[Episode]:
        """Returns every episode of the cross product, in a stable order.

        A cell (robot, task, scenario, controller) runs every seed when something in it is random (the
        scenario draws noise or a wrong model, or the start is perturbed), else only the first seed: the
        other seeds would repeat it bit for bit.
        """
        episodes = []
        for robot in self.robots:
            for task in self.robot_tasks.get(robot) or self.tasks or supported_tasks(robot):
                for scenario in self.scenarios:
                    if scenario in self.scenario_tasks and task not in self.scenario_tasks[scenario]:
                        continue
                    seeds = self.seeds if cell_is_random(scenario, self.initial_noise) else self.seeds[:1]
                    if scenario in self.scenario_robots and robot not in self.scenario_robots[scenario]:
                        continue
                    for entry in self.controllers:
                        for seed in seeds:
                            config = RunConfig(
                                robot=robot,
                                controller=entry.name,
                                task=task,
                                scenario=scenario,
                                seed=seed,
                                gains=dict(entry.gains.get(robot, {})),
                                task_params=dict(self.task_params.get(task, {})),
                                duration=self.duration,
                                initial_noise=self.initial_noise,
                            )
                            episodes.append(Episode(config, entry.label))
        return episodes


def cell_is_random(scenario: str, initial_noise: float = 0.0) -> bool:
    """Returns True when episodes of a scenario (and start perturbation) differ from seed to seed."""
    return initial_noise > 0 or get_scenario(scenario).is_random


def supported_tasks(robot: str) -> list[str]:
    """Returns the tasks a robot can run (Cartesian paths need a task space, redundancy tasks a planar chain)."""
    spec = get_robot(robot)
    return [name for name, cls in TASKS.items() if task_is_supported(cls, spec.task_space)]


def suite_names() -> list[str]:
    """Returns the names of the suites shipped with armbench."""
    return sorted(path.stem for path in SUITES_DIR.glob("*.toml"))


def load_suite(name_or_path: str) -> Suite:
    """Returns a shipped suite by name, or a suite file by path.

    Raises:
        ValueError: for an unknown suite, a path that is not a regular file, a malformed file, or a bad
            value inside it; the message says which key and value are wrong and lists the valid choices.
    """
    path = Path(name_or_path)
    if not path.suffix:
        path = SUITES_DIR / f"{name_or_path}.toml"
        if not path.exists():
            raise ValueError(f"unknown suite {name_or_path!r}; shipped suites: {', '.join(suite_names())}")
    return parse_suite(read_toml(path, "suite file"), default_name=path.stem)


def read_toml(path: Path, what: str) -> dict[str, Any]:
    """Returns a TOML file's table; only a regular file is read (a FIFO or device would block or never end).

    Raises:
        ValueError: for a missing or non-regular file, text that is not UTF-8 or not TOML, or nesting too deep.
    """
    if not path.is_file():
        raise ValueError(f"{what} {str(path)!r} does not exist or is not a regular file")
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as error:
        raise ValueError(f"{what} {str(path)!r} is not valid TOML: {error}") from error
    except RecursionError:
        raise ValueError(f"{what} {str(path)!r} nests its arrays or tables too deeply") from None


def _names(raw: Any, key: str, valid: list[str]) -> tuple[str, ...]:
    """Returns the list under ``key``, "all" expanded, each name checked against ``valid`` (no repeats)."""
    if raw == "all":
        return tuple(valid)
    if isinstance(raw, str) or not isinstance(raw, list):
        raise ValueError(f"suite key {key!r} must be \"all\" or a list, got {raw!r}")
    names = checks.names(raw, f"suite key {key!r}")
    unknown = [name for name in names if name not in valid]
    if unknown:
        raise ValueError(f"unknown {key} {unknown} in suite; valid {key}: {', '.join(valid)}")
    return names


def _scenarios(raw: Any) -> tuple[str, ...]:
    """Returns the suite's scenarios: distinct valid scenario texts, no two of them the same condition."""
    scenarios = checks.names(raw, "suite key 'scenarios'")
    canonical: dict[str, str] = {}
    for scenario in scenarios:
        name = get_scenario(scenario).name
        if name in canonical:
            raise ValueError(f"suite key 'scenarios' names one condition twice: {canonical[name]!r} and {scenario!r}")
        canonical[name] = scenario
    if not scenarios:
        raise ValueError("suite key 'scenarios' must name at least one scenario")
    return scenarios


def _seeds(raw: Any) -> tuple[int, ...]:
    """Returns the suite's seeds: a non-empty list of distinct integers in [0, 2^63)."""
    if not isinstance(raw, (list, tuple)) or not raw:
        raise ValueError(f"suite key 'seeds' must be a non-empty list of integers >= 0, got {raw!r}")
    seeds = tuple(checks.seed(seed, "suite key 'seeds': each seed") for seed in raw)
    if len(set(seeds)) != len(seeds):
        raise ValueError(f"suite key 'seeds' repeats a seed: {list(raw)}")
    return seeds


def parse_suite(raw: Mapping[str, Any], default_name: str = "suite") -> Suite:
    """Returns the suite described by a parsed TOML table (see the module docstring).

    Every value is checked here, before an episode runs: types, names, ranges, and the gains and task
    parameters against the laws' and tasks' rules on each robot that runs them.

    Raises:
        ValueError: naming the key and the bad value.
    """
    checks.table(raw, "a suite")
    unknown = sorted(set(raw) - _SUITE_KEYS)
    if unknown:
        raise ValueError(f"unknown suite key(s) {unknown}; valid keys: {sorted(_SUITE_KEYS)}")
    robots = _names(raw.get("robots", "all"), "robots", list(ROBOTS))
    tasks = None if raw.get("tasks", "all") == "all" else _names(raw["tasks"], "tasks", list(TASKS))
    scenarios = _scenarios(raw.get("scenarios", ["nominal"]))
    seeds = _seeds(raw.get("seeds", DEFAULT_SEEDS))
    scenario_tasks = {}
    for scenario, names in checks.table(raw.get("scenario_tasks", {}), "suite key 'scenario_tasks'").items():
        if scenario not in scenarios:
            raise ValueError(
                f"scenario_tasks names {scenario!r}, which is not in the suite's scenarios {list(scenarios)}"
            )
        scenario_tasks[scenario] = _names(names, f"tasks of scenario {scenario!r}", list(TASKS))
    controllers = _controller_entries(raw.get("controllers", "all"))
    default_baseline = "pd_gravity" if any(e.name == "pd_gravity" for e in controllers) else None
    baseline = raw.get("baseline", default_baseline)
    if baseline is not None and baseline not in [entry.name for entry in controllers]:
        raise ValueError(
            f"suite baseline {baseline!r} is not one of the suite's controllers {[e.name for e in controllers]}"
        )
    initial_noise = checks.number(raw.get("initial_noise", 0.0), "suite key 'initial_noise'", checks.NON_NEGATIVE)
    duration = checks.optional_number(raw.get("duration"), "suite key 'duration'", checks.POSITIVE, "s")
    scenario_robots = _scenario_robots(
        checks.table(raw.get("scenario_robots", {}), "suite key 'scenario_robots'"), robots, scenarios
    )
    task_params = _task_params(raw.get("task_params", {}), robots)
    check_episode_length(duration, robots, scenarios)
    _check_gains(controllers, robots)
    robot_tasks = {}
    for robot, names in checks.table(raw.get("robot_tasks", {}), "suite key 'robot_tasks'").items():
        if robot not in robots:
            raise ValueError(f"robot_tasks names {robot!r}, which is not in the suite's robots {list(robots)}")
        robot_tasks[robot] = _names(names, f"tasks of robot {robot!r}", supported_tasks(robot))
    return Suite(
        name=check_name(checks.text(raw.get("name", default_name), "suite key 'name'")),
        description=checks.text(raw.get("description", ""), "suite key 'description'"),
        robots=robots,
        tasks=tasks,
        scenarios=scenarios,
        seeds=seeds,
        controllers=controllers,
        task_params=task_params,
        duration=duration,
        scenario_tasks=scenario_tasks,
        baseline=baseline,
        initial_noise=initial_noise,
        scenario_robots=scenario_robots,
        robot_tasks=robot_tasks,
    )


def check_episode_length(duration: float | None, robots: tuple[str, ...], scenarios: tuple[str, ...]) -> None:
    """Checks that an episode of ``duration`` s stays within the episode length limit on every robot and scenario.

    Raises:
        ValueError: the limit's message (``armbench.envs.arguments.episode_steps``), before any episode runs.
    """
    if duration is None:
        return
    for robot in robots:
        for scenario in scenarios:
            episode_steps(duration, get_scenario(scenario).control_period or get_robot(robot).control_period)


def _task_params(raw: Any, robots: tuple[str, ...]) -> dict[str, dict[str, Any]]:
    """Returns the ``task_params`` table, each task's parameters checked by its rules on every robot of the suite."""
    table = {}
    for task, params in checks.table(raw, "suite key 'task_params'").items():
        if task not in TASKS:
            raise ValueError(f"task_params names the unknown task {task!r}; valid tasks: {', '.join(TASKS)}")
        table[task] = dict(checks.table(params, f"task_params.{task}"))
        for robot in robots:
            if task not in supported_tasks(robot):
                continue
            try:  # on the robot's own model and home: a redundancy task's circle is checked against its reach
                ArmEnv(robot, task=task, task_params=table[task], duration=get_robot(robot).control_period).close()
            except ValueError as error:
                raise ValueError(f"task_params.{task} on {robot}: {error}") from None
    return table


def _check_gains(controllers: tuple[ControllerEntry, ...], robots: tuple[str, ...]) -> None:
    """Checks each entry's gain overrides by its law's rules on each robot (the names, ranges, lengths).

    Raises:
        ValueError: naming the entry, the robot and the gain.
    """
    for entry in controllers:
        cls = get_controller_class(entry.name)
        for robot, gains in entry.gains.items():
            checks.table(gains, f"gains of controller entry {entry.label!r} for {robot}")
            try:
                resolve_gains(cls, len(get_robot(robot).joints), None, gains)
            except ValueError as error:
                raise ValueError(f"controller entry {entry.label!r}, gains for {robot}: {error}") from None


def _scenario_robots(
    raw: Mapping[str, Any], robots: tuple[str, ...], scenarios: tuple[str, ...]
) -> dict[str, tuple[str, ...]]:
    """Returns the ``scenario_robots`` table, checked: a simplified model's scenario runs only on its robot."""
    table = {}
    for scenario, names in raw.items():
        if scenario not in scenarios:
            raise ValueError(
                f"scenario_robots names {scenario!r}, which is not in the suite's scenarios {list(scenarios)}"
            )
        table[scenario] = _names(names, f"robots of scenario {scenario!r}", list(ROBOTS))
    for scenario in scenarios:
        simplified = get_scenario(scenario).simplified_model
        if not simplified:
            continue
        described = SIMPLIFIED_MODELS[simplified][0]
        wrong = sorted(set(robots) & set(table.get(scenario, robots)) - {described})
        if wrong:
            raise ValueError(f"scenario {scenario!r} gives the controller a model of {described} only, but the "
                             f"suite runs it on {wrong}; add scenario_robots.{scenario} = ['{described}']")
    return table


def _controller_entries(raw: Any) -> tuple[ControllerEntry, ...]:
    """Returns the controller entries of a suite ("all" = every registered controller, default gains).

    Raises:
        ValueError: for an entry that is not a table, has no ``name``, an unknown key or law, a value of the
            wrong type, or a label another entry has.
    """
    if raw == "all":
        raw = [{"name": name} for name in controller_names()]
    if not isinstance(raw, list) or not raw:
        raise ValueError(f"suite key 'controllers' must be \"all\" or a non-empty list of tables, got {raw!r}")
    entries = []
    for number, table in enumerate(raw, start=1):
        where = f"controller entry {number}"
        checks.table(table, where)
        unknown = sorted(set(table) - _CONTROLLER_KEYS)
        if unknown:
            raise ValueError(f"unknown {where} key(s) {unknown}; valid keys: {sorted(_CONTROLLER_KEYS)}")
        if "name" not in table:
            raise ValueError(f"{where} has no 'name' (a registered controller: {', '.join(controller_names())})")
        name = checks.text(table["name"], f"{where}: 'name'")
        cls = get_controller_class(name)
        gains = checks.table(table.get("gains", {}), f"{where}: 'gains'")
        bad_robots = sorted(set(gains) - set(ROBOTS))
        if bad_robots:
            raise ValueError(f"gains for unknown robot(s) {bad_robots}; valid robots: {', '.join(ROBOTS)}")
        entries.append(
            ControllerEntry(
                name=name,
                label=checks.text(table.get("label", name), f"{where}: 'label'"),
                description=checks.text(table.get("description", cls.description), f"{where}: 'description'"),
                gains=gains,
            )
        )
    labels = [entry.label for entry in entries]
    twice = sorted({label for label in labels if labels.count(label) > 1})
    if twice:
        raise ValueError(f"suite key 'controllers': the label(s) {twice} name more than one entry; give each a "
                         "distinct 'label'")
    return tuple(entries)
