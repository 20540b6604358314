"""Scenarios: what differs from the nominal plant in an episode (payload, friction, noise, delay, ...).

A scenario changes the plant (the MJCF the env simulates, what its actuators apply and what its sensors
report) and, for the model-mismatch studies, the controller's belief about the robot; it never changes the task.

Names. A scenario is written ``kind`` or ``kind(parameter=value, ...)``, and several combine with ``+``:
``model_error(size=0.5)+delay(periods=2)``. A bare kind takes each parameter's default level; the presets in
``SCENARIOS`` (``nominal``, ``friction_off``, ``sampling_22ms``, and the kinds' defaults) are names of fixed
levels. ``get_scenario`` parses a text; ``Scenario.name`` is its canonical form, so equal conditions have equal
names: kinds in ``KINDS`` order, a kind at its neutral level (the one that changes nothing) dropped, parameters
at their default omitted, a kind at a preset's levels written as the preset (``friction(scale=0)`` is
``friction_off``), each value rounded to 12 significant digits and written as its ``repr``
(``linspace(0, 0.5, 11)[3]`` gives ``model_error(size=0.15)``, the number typed). Every parameter is a level
a sweep can vary: ``scenario_parameters`` lists them, ``with_level`` sets one.

Combining. When a kind appears twice its parameters combine by their rule (``ParameterInfo.combine``):
payloads, delays and disturbance forces add, friction factors multiply, noise levels, model errors and lag
time constants take the larger, encoder resolutions the coarser, and the rest (a sampling period, a
disturbance's timing) must agree.

Adding a kind: a field on ``Scenario`` per parameter, whose default is the parameter's neutral level (or its
default, for a parameter that only qualifies others); a ``ScenarioKind`` in ``KINDS`` that names the fields;
its effect in ``ArmEnv`` or ``build_plant_spec``. A test checks that every field belongs to one kind.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, fields
from types import MappingProxyType
from typing import Any

import numpy as np

# Converts the angular noise levels and encoder resolutions to prismatic joints, m/rad: an angle error of
# 1e-3 rad at a 0.1 m lever arm moves a point by 1e-4 m, the resolution a linear encoder of the same class
# would have.
PRISMATIC_NOISE_RATIO = 0.1

# The disturbance force's unit: the weight of the robot's rated payload, m g (standard gravity, m/s^2).
STANDARD_GRAVITY = 9.80665

Levels = dict[str, dict[str, Any]]  # kind -> parameter -> value

# The simplified models a scenario can give the controller, by variant (``armbench.dynamics.SIMPLIFIED_MODELS``).
SIMPLIFIED_VARIANTS = {1: "galhano_table_2_2", 2: "galhano_table_2_2_fitted"}


@dataclass(frozen=True)
class Scenario:
    """A plant condition; build one with ``get_scenario``.

    Attributes:
        name: the canonical scenario text (see the module docstring).
        description: one line for listings and reports.
        payload_scale: multiple of the robot's rated payload (``RobotSpec.payload``) rigidly attached at
            the end effector of the plant; the controller's model does not know about it.
        friction_scale: factor on the plant's joint damping and dry friction (0 removes them).
        position_noise: standard deviation of the Gaussian noise on the measured q of a revolute joint,
            rad; a prismatic joint gets ``PRISMATIC_NOISE_RATIO`` m per rad of it.
        velocity_noise: the same for the measured qd, rad/s.
        model_error: relative error bound of the controller's model: each body's mass, inertia and
            centre-of-mass offset and each joint's armature, viscous damping and dry friction are scaled by
            1 + U(-e, e) (seeded; ``armbench.dynamics.perturbed_model``).
        control_period: the sampling period this condition imposes, s (None: the env's own).
        quantization_counts: encoder counts per revolution of the measured q (0: no quantisation); a
            prismatic joint's count is ``PRISMATIC_NOISE_RATIO`` m per rad of it.
        torque_noise: standard deviation of the Gaussian noise on the applied torque, as a fraction of each
            joint's torque limit.
        delay_periods: the torque is applied this many control periods after it is commanded.
        actuator_lag: time constant of the actuators' first-order torque response, s (0: none).
        disturbance_force: the external force at the tool, in weights of the rated payload (0: none).
        disturbance_start: when it comes on, s.
        disturbance_duration: how long it stays on, s.
        simplified_variant: the controller's belief is a simplified model of the robot instead of the exact
            one: 0 none, 1 Galhano's Table 2.2 PUMA as printed, 2 its pruned terms with the constants fitted
            to the plant (``SIMPLIFIED_VARIANTS`` names the ``armbench.dynamics.SIMPLIFIED_MODELS`` entry).
    """

    name: str
    description: str
    payload_scale: float = 0.0
    friction_scale: float = 1.0
    position_noise: float = 0.0
    velocity_noise: float = 0.0
    model_error: float = 0.0
    control_period: float | None = None
    quantization_counts: int = 0
    torque_noise: float = 0.0
    delay_periods: int = 0
    actuator_lag: float = 0.0
    disturbance_force: float = 0.0
    disturbance_start: float = 1.0
    disturbance_duration: float = 0.1
    simplified_variant: int = 0

    @property
    def simplified_model(self) -> str:
        """Returns the name of the simplified model that is the controller's belief ("" for the exact one)."""
        return SIMPLIFIED_VARIANTS.get(self.simplified_variant, "")

    @property
    def changes_plant(self) -> bool:
        """Returns True when the scenario edits the plant's MJCF (payload, friction, actuator dynamics)."""
        return self.payload_scale != 0.0 or self.friction_scale != 1.0 or self.actuator_lag != 0.0

    @property
    def changes_measurement(self) -> bool:
        """Returns True when the measured q, qd differ from the true state (noise, quantisation)."""
        return bool(self.position_noise or self.velocity_noise or self.quantization_counts)

    @property
    def is_random(self) -> bool:
        """Returns True when the condition draws random numbers, so its outcome depends on the seed."""
        return any(KINDS[kind].random for kind in levels_of(self))

    def level(self, kind_dot_parameter: str) -> Any:
        """Returns the value of one parameter, e.g. ``level("delay.periods")``.

        Raises:
            ValueError: for an unknown kind or parameter; the message lists the valid ones.
        """
        _, info = _parameter(kind_dot_parameter)
        return getattr(self, info.field)

    def measure(
        self, q: np.ndarray, qd: np.ndarray, rng: np.random.Generator, unit_scale: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Returns the sensor readings of (q, qd): noise added, then q quantised, in place.

        The reading is noisy first and quantised last, as an encoder's digital output is on its grid. Only q
        is quantised: qd stays the velocity sensor's reading (a law that differentiates q sees the steps).

        Args:
            q: true joint positions, shape (n,), modified in place.
            qd: true joint velocities, shape (n,), modified in place.
            rng: the env's seeded generator.
            unit_scale: per-joint factor on the noise and the count (1 for revolute joints), shape (n,).
        """
        if self.position_noise:
            q += self.position_noise * unit_scale * rng.standard_normal(q.shape)
        if self.velocity_noise:
            qd += self.velocity_noise * unit_scale * rng.standard_normal(qd.shape)
        if self.quantization_counts:
            count = (2.0 * math.pi / self.quantization_counts) * unit_scale
            np.multiply(np.round(q / count), count, out=q)
        return q, qd


@dataclass(frozen=True)
class ParameterInfo:
    """One scenario parameter, ``kind.parameter``: a level a sweep can vary.

    Attributes:
        field: the ``Scenario`` attribute that holds it; that field's default is the parameter's neutral
            level, the one that changes nothing.
        default: the level a bare kind name takes.
        unit: its unit, for listings and plot axes.
        low, high: the valid range, closed unless ``low_open`` / ``high_open``.
        description: one line.
        integer: whether the level is a count (integral floats such as 2.0 are accepted).
        combine: the rule when the kind is given twice: "add", "multiply", "max", "coarser" (the smaller
            non-zero count) or "equal" (different values are an error).
        qualifier: whether it only qualifies the kind's other parameters (a disturbance's start): it has no
            neutral level, and a kind whose other parameters are neutral is absent whatever its value.
        low_open, high_open: whether the range excludes ``low`` / ``high``.
    """

    field: str
    default: Any
    unit: str
    low: float
    high: float
    description: str
    integer: bool = False
    combine: str = "equal"
    qualifier: bool = False
    low_open: bool = False
    high_open: bool = False

    @property
    def neutral(self) -> Any:
        """Returns the level that changes nothing (the Scenario field's default; None for a qualifier)."""
        return None if self.qualifier else _FIELD_DEFAULTS[self.field]

    @property
    def range_text(self) -> str:
        """Returns the valid range in interval notation, e.g. ``[0, 1)``."""
        low, high = (f"{x:g}" for x in (self.low, self.high))
        return f"{'(' if self.low_open else '['}{low}, {high}{')' if self.high_open else ']'}"

    def help(self, name: str) -> str:
        """Returns ``name (unit, range, default)`` for error messages and listings."""
        integer = "integer in " if self.integer else ""
        return f"{name} ({self.unit}, {integer}{self.range_text}, default {_format(self.default)})"


_FIELD_DEFAULTS = {f.name: f.default for f in fields(Scenario)}


@dataclass(frozen=True)
class ScenarioKind:
    """A kind of plant condition and its parameters.

    Attributes:
        name: the kind's name in scenario texts.
        summary: one line, formatted with the parameters' values (``str.format``).
        parameters: parameter name -> its description, in the order names write them.
        random: whether the kind draws random numbers when present.
    """

    name: str
    summary: str
    parameters: Mapping[str, ParameterInfo]
    random: bool = False

    @property
    def defaults(self) -> dict[str, Any]:
        """Returns the levels of the bare kind name."""
        return {name: info.default for name, info in self.parameters.items()}

    def is_present(self, values: Mapping[str, Any]) -> bool:
        """Returns True when the levels change the plant: some parameter (not a qualifier) is not neutral."""
        return any(not info.qualifier and values[name] != info.neutral for name, info in self.parameters.items())

    def help(self) -> str:
        """Returns ``kind(parameter (unit, range, default), ...)``."""
        return f"{self.name}({', '.join(info.help(name) for name, info in self.parameters.items())})"


def _kind(name: str, summary: str, random: bool = False, **parameters: ParameterInfo) -> ScenarioKind:
    """Returns a kind with a read-only parameter table."""
    return ScenarioKind(name, summary, MappingProxyType(parameters), random)


P = ParameterInfo
KINDS: dict[str, ScenarioKind] = {
    kind.name: kind
    for kind in (
        _kind(
            "payload",
            "{scale:g} x the rated payload at the end effector, unknown to the controller",
            scale=P("payload_scale", 1.0, "x rated payload", 0, 100, "mass at the tool, in rated payloads",
                    combine="add"),
        ),
        _kind(
            "friction",
            "joint damping and dry friction of the plant scaled by {scale:g}",
            scale=P("friction_scale", 0.0, "factor", 0, 100, "factor on the joints' damping and dry friction",
                    combine="multiply"),
        ),
        _kind(
            "model_error",
            "controller's model parameters (masses, inertias, centres of mass, armature, friction) off by "
            "factors 1 + U(-{size:g}, {size:g}); plant exact",
            random=True,
            size=P("model_error", 0.3, "relative", 0, 1, "bound e of each model parameter's factor 1 + U(-e, e)",
                   combine="max", high_open=True),
        ),
        _kind(
            "sensor_noise",
            "Gaussian noise on the measured q ({position:g} rad) and qd ({velocity:g} rad/s)",
            random=True,
            position=P("position_noise", 1e-3, "rad", 0, 1, "std of the noise on q (0.1 m per rad on a rail)",
                       combine="max"),
            velocity=P("velocity_noise", 1e-2, "rad/s", 0, 100, "std of the noise on qd (0.1 m/s per rad/s on a "
                       "rail)", combine="max"),
        ),
        _kind(
            "quantization",
            "measured q quantised to {counts} encoder counts per revolution",
            counts=P("quantization_counts", 4096, "counts/rev", 0, 10**9, "encoder resolution (0: none; a rail "
                     "counts per 2 pi x 0.1 m)", integer=True, combine="coarser"),
        ),
        _kind(
            "torque_noise",
            "Gaussian noise on the applied torque, std {std:g} of each joint's torque limit",
            random=True,
            std=P("torque_noise", 0.01, "x torque limit", 0, 1, "std of the noise, per joint's torque limit",
                  combine="max"),
        ),
        _kind(
            "delay",
            "torque applied {periods} control period(s) after it is commanded",
            periods=P("delay_periods", 1, "control periods", 0, 10000, "transport delay of the command",
                      integer=True, combine="add"),
        ),
        _kind(
            "actuator_lag",
            "first-order torque response of the actuators, time constant {time_constant:g} s",
            time_constant=P("actuator_lag", 0.01, "s", 0, 10, "time constant of the torque response",
                            combine="max"),
        ),
        _kind(
            "disturbance",
            "external force of {force:g} rated payload weights at the tool in a seeded random direction, from "
            "{start:g} s for {duration:g} s",
            random=True,
            force=P("disturbance_force", 1.0, "x rated payload weight", 0, 1000, "magnitude, in m_payload g",
                    combine="add"),
            start=P("disturbance_start", 1.0, "s", 0, 1e6, "when the force comes on", qualifier=True),
            duration=P("disturbance_duration", 0.1, "s", 0, 1e6, "how long it stays on", qualifier=True),
        ),
        _kind(
            "simplified_model",
            "controller's model is Galhano's simplified PUMA 560 (Table 2.2), variant {variant} (1: as printed, "
            "2: constants fitted to the plant)",
            variant=P("simplified_variant", 1, "variant", 0, 2, "1: Table 2.2 as printed; 2: its pruned terms with "
                      "fitted constants", integer=True),
        ),
        _kind(
            "sampling",
            "control sampled every {period:g} s",
            period=P("control_period", 0.022, "s", 0, 10, "the control period (a multiple of the timestep)",
                     low_open=True),
        ),
    )
}  # fmt: skip
del P

SCENARIOS: dict[str, Scenario] = {
    scenario.name: scenario
    for scenario in (
        Scenario("nominal", "the plant as modelled"),
        Scenario("payload", "rated payload at the end effector, unknown to the controller", payload_scale=1.0),
        Scenario(
            "sensor_noise",
            "Gaussian noise on the measured q (1e-3 rad) and qd (1e-2 rad/s)",
            position_noise=1e-3,
            velocity_noise=1e-2,
        ),
        Scenario("friction_off", "joint damping and dry friction removed from the plant", friction_scale=0.0),
        Scenario(
            "model_error",
            "controller's model wrong by up to 30 % (masses, inertias, centres of mass, armature, friction); "
            "plant exact",
            model_error=0.3,
        ),
        Scenario(
            "sampling_22ms",
            "control sampled every 22 ms, the period of Sasaki's (1997) DSP controller",
            control_period=0.022,
        ),
        Scenario(
            "simplified_model",
            "controller's model is Galhano's (1992) Table 2.2 PUMA 560 (1 % pruning), friction as the full model's",
            simplified_variant=1,
        ),
        Scenario(
            "simplified_fit",
            "controller's model is Table 2.2's pruned terms with constants fitted to this PUMA (pruning error only)",
            simplified_variant=2,
        ),
        Scenario(
            "sampling_1ms",
            "control sampled every 1 ms (Duarte's step; Sasaki's arm, whose own period is 22 ms, 22 times faster)",
            control_period=0.001,
        ),
    )
}


# -- levels: kind -> parameter -> value ---------------------------------------------------------------------


def levels_of(scenario: Scenario) -> Levels:
    """Returns the kinds a scenario has (away from their neutral level) and their parameters' values."""
    levels = {}
    for kind, spec in KINDS.items():
        values = {name: getattr(scenario, info.field) for name, info in spec.parameters.items()}
        if spec.is_present(values):
            levels[kind] = values
    return levels


def _parameter(kind_dot_parameter: str) -> tuple[str, ParameterInfo]:
    """Returns (kind, the parameter's description) of ``kind.parameter``."""
    kind, _, parameter = str(kind_dot_parameter).partition(".")
    if kind not in KINDS or parameter not in KINDS[kind].parameters:
        valid = ", ".join(f"{k}.{p}" for k, spec in KINDS.items() for p in spec.parameters)
        raise ValueError(f"unknown scenario parameter {kind_dot_parameter!r}; valid parameters: {valid}")
    return kind, KINDS[kind].parameters[parameter]


def _format(value: Any) -> str:
    """Returns the canonical text of a level: an int as is, a float as its repr."""
    return str(value) if isinstance(value, int) or value is None else repr(float(value))


def _checked(kind: str, name: str, raw: Any) -> Any:
    """Returns a level converted and checked: a finite number in range, an integer for counts.

    Floats are rounded to 12 significant digits, so a level computed by a sweep gives the name of the
    number a user would type.

    Raises:
        ValueError: naming the bad value and the parameter's unit and valid range.
    """
    info = KINDS[kind].parameters[name]

    def bad(problem: str) -> ValueError:
        return ValueError(f"scenario parameter {kind}.{name} = {raw!r} {problem}; {kind} takes {KINDS[kind].help()}")

    if isinstance(raw, str):
        try:
            value = float(raw)
        except ValueError:
            raise bad("is not a number") from None
    elif isinstance(raw, (bool, np.bool_)) or not isinstance(raw, (int, float, np.integer, np.floating)):
        raise bad(f"has type {type(raw).__name__}, not a number")
    else:
        value = float(raw)
    if not math.isfinite(value):
        raise bad("is not finite")
    if info.integer:
        if not value.is_integer():
            raise bad("is not an integer")
        value = int(value)
    else:
        value = float(f"{value:.12g}") + 0.0  # + 0.0 turns -0.0 into 0.0: one name per level
    below = value < info.low or (info.low_open and value == info.low)
    above = value > info.high or (info.high_open and value == info.high)
    if below or above:
        raise bad(f"is outside {info.range_text}")
    return value


def _combined(kind: str, first: Mapping[str, Any], second: Mapping[str, Any]) -> dict[str, Any]:
    """Returns the levels of a kind given twice, each parameter by its rule (see ``ParameterInfo.combine``)."""
    values = {}
    for name, info in KINDS[kind].parameters.items():
        a, b = first[name], second[name]
        if info.combine == "add":
            value = a + b
        elif info.combine == "multiply":
            value = a * b
        elif info.combine == "max":
            value = max(a, b)
        elif info.combine == "coarser":
            value = min(a, b) if a and b else a or b
        elif a != b:
            raise ValueError(
                f"scenario {kind} given twice with {kind}.{name} = {_format(a)} and {_format(b)}; its "
                f"{name} must agree (the other parameters combine: payloads, delays and forces add, friction "
                f"factors multiply, noises, model errors and lags take the larger, encoders the coarser)"
            )
        else:
            value = a
        values[name] = _checked(kind, name, value)
    return values


def _merge(levels: Levels, kind: str, values: Mapping[str, Any]) -> None:
    """Adds a kind's levels to ``levels`` in place, combining with the kind's earlier levels."""
    levels[kind] = _combined(kind, levels[kind], values) if kind in levels else dict(values)


# -- scenario texts ----------------------------------------------------------------------------------------

_COMPONENT = re.compile(r"\s*([A-Za-z_]\w*)\s*(?:\((.*)\))?\s*", re.S)


def _valid_scenarios() -> str:
    """Returns the valid names and parameters, for error messages."""
    names = list(SCENARIOS) + [kind for kind in KINDS if kind not in SCENARIOS]
    kinds = "; ".join(spec.help() for spec in KINDS.values())
    return f"valid scenarios: {', '.join(names)} (kinds and their parameters: {kinds}; combine them with '+')"


def _split(text: str) -> list[str]:
    """Returns the '+'-separated components of a scenario text ('+' inside parentheses, as in 1e+3, stays)."""
    parts, depth, start = [], 0, 0
    for i, char in enumerate(text):
        depth += (char == "(") - (char == ")")
        if char == "+" and depth == 0:
            parts.append(text[start:i])
            start = i + 1
    return [*parts, text[start:]]


def _component_levels(component: str, text: str) -> Levels:
    """Returns the levels of one component, ``kind``, ``kind(parameter=value, ...)`` or a preset."""
    match = _COMPONENT.fullmatch(component)
    if match is None:
        raise ValueError(
            f"malformed scenario {component.strip()!r} in {text!r}: write kind or kind(parameter=value, ...); "
            + _valid_scenarios()
        )
    name, arguments = match.group(1), match.group(2)
    if name not in KINDS:
        if name not in SCENARIOS:
            raise ValueError(f"unknown scenario {name!r}; {_valid_scenarios()}")
        if arguments is not None and arguments.strip():
            raise ValueError(f"scenario {name!r} is a preset and takes no parameters; {_valid_scenarios()}")
        return levels_of(SCENARIOS[name])
    values = KINDS[name].defaults
    given = set()
    for argument in filter(str.strip, (arguments or "").split(",")):
        parameter, equals, value = (part.strip() for part in argument.partition("="))
        if parameter not in KINDS[name].parameters or not equals:
            raise ValueError(f"bad parameter {argument.strip()!r} of scenario {name!r}; {name} takes "
                             f"{KINDS[name].help()}")  # fmt: skip
        if parameter in given:
            raise ValueError(f"scenario parameter {name}.{parameter} given twice in {component.strip()!r}")
        given.add(parameter)
        values[parameter] = _checked(name, parameter, value)
    return {name: values}


def parse_levels(text: str) -> Levels:
    """Returns the kinds present in a scenario text and their levels (kinds at their neutral level dropped).

    Raises:
        ValueError: for a malformed text, an unknown name or parameter, a bad value or a conflict; the
            message names it and lists the valid names and parameters with their units and ranges.
    """
    if not isinstance(text, str) or not text.strip():
        raise ValueError(f"scenario must be a non-empty text, got {text!r}; {_valid_scenarios()}")
    levels: Levels = {}
    for component in _split(text):
        for kind, values in _component_levels(component, text).items():
            if KINDS[kind].is_present(values):  # a component that changes nothing cannot conflict either
                _merge(levels, kind, values)
    return levels


def canonical_name(levels: Levels) -> str:
    """Returns the canonical text of some levels (see the module docstring)."""
    parts = []
    for kind, spec in KINDS.items():
        if kind not in levels or not KINDS[kind].is_present(levels[kind]):
            continue
        values = levels[kind]
        preset = _PRESETS.get((kind, _key(values)))
        if preset is not None:
            parts.append(preset)
            continue
        changed = [f"{name}={_format(values[name])}" for name in spec.parameters if values[name] != spec.defaults[name]]
        parts.append(f"{kind}({', '.join(changed)})" if changed else kind)
    return "+".join(parts) or "nominal"


def _key(values: Mapping[str, Any]) -> tuple:
    """Returns a hashable form of a kind's levels."""
    return tuple(sorted(values.items()))


def scenario_from_levels(levels: Levels) -> Scenario:
    """Returns the scenario of some levels, with its canonical name and a description."""
    attributes, descriptions = {}, []
    for kind, spec in KINDS.items():
        if kind not in levels or not KINDS[kind].is_present(levels[kind]):
            continue
        values = levels[kind]
        attributes.update({info.field: values[name] for name, info in spec.parameters.items()})
        preset = _PRESETS.get((kind, _key(values)))
        descriptions.append(SCENARIOS[preset].description if preset else spec.summary.format(**values))
    description = "; ".join(descriptions) or SCENARIOS["nominal"].description
    return Scenario(canonical_name(levels), description, **attributes)


def get_scenario(text: str) -> Scenario:
    """Returns the scenario a text describes: ``kind``, ``kind(parameter=value, ...)``, presets, joined by '+'.

    Raises:
        ValueError: for a malformed text, an unknown name or parameter, a bad value (non-finite, out of
            range, not an integer for a count) or a kind given twice with conflicting values; the message
            names the bad part and lists the valid names and parameters with their units and ranges.
    """
    return scenario_from_levels(parse_levels(text))


def combine(first: Scenario, second: Scenario) -> Scenario:
    """Returns the scenario that applies both (parameters combine by their rules, see the module docstring)."""
    levels = levels_of(first)
    for kind, values in levels_of(second).items():
        _merge(levels, kind, values)
    return scenario_from_levels(levels)


def with_level(text: str, kind_dot_parameter: str, value: Any) -> str:
    """Returns the canonical text of a scenario with one parameter set (the kind added at its defaults if absent).

    ``with_level("nominal", "delay.periods", 3) == "delay(periods=3)"``. The result depends on the
    condition, not on how the text spells it.

    Raises:
        ValueError: for a bad text, parameter or value (see ``get_scenario``).
    """
    kind, _ = _parameter(kind_dot_parameter)
    parameter = kind_dot_parameter.partition(".")[2]
    levels = parse_levels(text)
    levels.setdefault(kind, KINDS[kind].defaults)[parameter] = _checked(kind, parameter, value)
    return canonical_name(levels)


def scenario_parameters() -> dict[str, dict[str, ParameterInfo]]:
    """Returns every kind's parameters: kind -> parameter -> default, unit, valid range, description."""
    return {kind: dict(spec.parameters) for kind, spec in KINDS.items()}


def _preset_names() -> dict[tuple[str, tuple], str]:
    """Returns (kind, levels) -> preset name of the presets that set one kind (a kind's defaults included)."""
    names = {}
    for preset in SCENARIOS.values():
        levels = levels_of(preset)
        if len(levels) == 1:
            ((kind, values),) = levels.items()
            names[(kind, _key(values))] = preset.name
    return names


_PRESETS = _preset_names()
