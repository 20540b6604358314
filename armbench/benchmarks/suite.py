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

from armbench.benchmarks.episode import RunConfig
from armbench.benchmarks.results import check_name
from armbench.controllers import controller_names, get_controller_class
from armbench.dynamics import SIMPLIFIED_MODELS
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
        ValueError: for an unknown suite, a malformed file, or unknown names inside it; the message
            says which value is wrong and lists the valid choices.
    """
    path = Path(name_or_path)
    if not path.suffix:
        path = SUITES_DIR / f"{name_or_path}.toml"
        if not path.exists():
            raise ValueError(f"unknown suite {name_or_path!r}; shipped suites: {', '.join(suite_names())}")
    if not path.exists():
        raise ValueError(f"suite file {str(path)!r} does not exist")
    try:
        raw = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as error:
        raise ValueError(f"suite file {str(path)!r} is not valid TOML: {error}") from error
    return parse_suite(raw, default_name=path.stem)


def _names(raw: Any, key: str, valid: list[str]) -> tuple[str, ...]:
    """Returns the list under ``key``, "all" expanded, each name checked against ``valid``."""
    if raw == "all":
        return tuple(valid)
    if isinstance(raw, str) or not isinstance(raw, list):
        raise ValueError(f"suite key {key!r} must be \"all\" or a list, got {raw!r}")
    unknown = [name for name in raw if name not in valid]
    if unknown:
        raise ValueError(f"unknown {key} {unknown} in suite; valid {key}: {', '.join(valid)}")
    return tuple(raw)


def parse_suite(raw: Mapping[str, Any], default_name: str = "suite") -> Suite:
    """Returns the suite described by a parsed TOML table (see the module docstring)."""
    unknown = sorted(set(raw) - _SUITE_KEYS)
    if unknown:
        raise ValueError(f"unknown suite key(s) {unknown}; valid keys: {sorted(_SUITE_KEYS)}")
    robots = _names(raw.get("robots", "all"), "robots", list(ROBOTS))
    tasks = None if raw.get("tasks", "all") == "all" else _names(raw["tasks"], "tasks", list(TASKS))
    scenarios = tuple(raw.get("scenarios", ["nominal"]))
    for scenario in scenarios:
        get_scenario(scenario)
    seeds = tuple(int(seed) for seed in raw.get("seeds", DEFAULT_SEEDS))
    if not seeds or any(seed < 0 for seed in seeds):
        raise ValueError(f"suite key 'seeds' must be a non-empty list of integers >= 0, got {raw.get('seeds')!r}")
    scenario_tasks = {}
    for scenario, names in raw.get("scenario_tasks", {}).items():
        if scenario not in scenarios:
            raise ValueError(
                f"scenario_tasks names {scenario!r}, which is not in the suite's scenarios {list(scenarios)}"
            )
        scenario_tasks[scenario] = _names(names, f"tasks of scenario {scenario!r}", list(TASKS))
    controllers = _controller_entries(raw.get("controllers", "all"))
    baseline = raw.get("baseline", "pd_gravity" if any(e.name == "pd_gravity" for e in controllers) else None)
    if baseline is not None and baseline not in [entry.name for entry in controllers]:
        raise ValueError(
            f"suite baseline {baseline!r} is not one of the suite's controllers {[e.name for e in controllers]}"
        )
    initial_noise = float(raw.get("initial_noise", 0.0))
    if not (initial_noise >= 0 and initial_noise < float("inf")):
        raise ValueError(f"suite key 'initial_noise' must be a finite number >= 0, got {raw['initial_noise']!r}")
    scenario_robots = _scenario_robots(raw.get("scenario_robots", {}), robots, scenarios)
    robot_tasks = {}
    for robot, names in raw.get("robot_tasks", {}).items():
        if robot not in robots:
            raise ValueError(f"robot_tasks names {robot!r}, which is not in the suite's robots {list(robots)}")
        robot_tasks[robot] = _names(names, f"tasks of robot {robot!r}", supported_tasks(robot))
    return Suite(
        name=check_name(str(raw.get("name", default_name))),
        description=str(raw.get("description", "")),
        robots=robots,
        tasks=tasks,
        scenarios=scenarios,
        seeds=seeds,
        controllers=controllers,
        task_params=dict(raw.get("task_params", {})),
        duration=raw.get("duration"),
        scenario_tasks=scenario_tasks,
        baseline=baseline,
        initial_noise=initial_noise,
        scenario_robots=scenario_robots,
        robot_tasks=robot_tasks,
    )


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
    """Returns the controller entries of a suite ("all" = every registered controller, default gains)."""
    if raw == "all":
        raw = [{"name": name} for name in controller_names()]
    if not isinstance(raw, list):
        raise ValueError(f"suite key 'controllers' must be \"all\" or a list of tables, got {raw!r}")
    entries = []
    for table in raw:
        unknown = sorted(set(table) - _CONTROLLER_KEYS)
        if unknown:
            raise ValueError(f"unknown controller entry key(s) {unknown}; valid keys: {sorted(_CONTROLLER_KEYS)}")
        cls = get_controller_class(table["name"])
        gains = table.get("gains", {})
        bad_robots = sorted(set(gains) - set(ROBOTS))
        if bad_robots:
            raise ValueError(f"gains for unknown robot(s) {bad_robots}; valid robots: {', '.join(ROBOTS)}")
        entries.append(
            ControllerEntry(
                name=table["name"],
                label=table.get("label", table["name"]),
                description=table.get("description", cls.description),
                gains=gains,
            )
        )
    return tuple(entries)
