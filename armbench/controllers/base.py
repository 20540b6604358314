"""The Controller protocol, the registry of laws, and how a controller is made for a robot."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from importlib import metadata
from typing import Any, ClassVar, Protocol, runtime_checkable

import numpy as np

from armbench import checks
from armbench.controllers.gains import GainContext
from armbench.dynamics import DynamicsModel

ENTRY_POINT_GROUP = "armbench.controllers"

Observation = Mapping[str, np.ndarray]


@runtime_checkable
class Controller(Protocol):
    """A control law, called once per control period.

    A controller is a dataclass whose fields are its gains. It holds only its own state (integrators,
    estimates); the env applies saturation and noise, the recorder keeps the history.
    """

    name: ClassVar[str]
    description: ClassVar[str]

    def reset(self, model: DynamicsModel, period: float) -> None:
        """Starts an episode: the controller's belief about the robot and the control period, s."""

    def act(self, obs: Observation) -> np.ndarray:
        """Returns the joint torques, shape (n,), N m (N for prismatic joints), from the observation.

        Args:
            obs: ``q``, ``qd`` (measured) and ``q_ref``, ``qd_ref``, ``qdd_ref``, each shape (n,).
        """

    def signals(self) -> dict[str, float | np.ndarray]:
        """Returns the internal quantities worth logging after the last ``act`` (fixed keys)."""


_REGISTRY: dict[str, type] = {}


def register_controller(name: str) -> Callable[[type], type]:
    """Returns a class decorator that registers a controller under ``name`` (also set as ``cls.name``)."""

    def decorator(cls: type) -> type:
        if name in _REGISTRY and _REGISTRY[name] is not cls:
            raise ValueError(f"a controller named {name!r} is already registered ({_REGISTRY[name]})")
        cls.name = name
        _REGISTRY[name] = cls
        return cls

    return decorator


def _load_entry_points() -> None:
    """Registers the controllers third-party packages declare in the ``armbench.controllers`` group.

    Each entry point maps a name to a controller class: ``my_law = "my_package.laws:MyLaw"``.
    """
    for entry_point in metadata.entry_points(group=ENTRY_POINT_GROUP):
        if entry_point.name in _REGISTRY:
            continue
        try:
            cls = entry_point.load()
        except Exception as error:  # a broken plug-in must say which one it is
            raise RuntimeError(
                f"cannot load controller {entry_point.name!r} from entry point {entry_point.value!r}: {error}"
            ) from error
        register_controller(entry_point.name)(cls)


def controller_names() -> list[str]:
    """Returns the names of all registered controllers, built-in and plug-in."""
    _load_entry_points()
    return list(_REGISTRY)


def get_controller_class(name: str) -> type:
    """Returns the controller class registered as ``name``.

    Raises:
        ValueError: for an unknown name; the message lists the valid ones.
    """
    if not isinstance(name, str):
        raise ValueError(f"unknown controller {name!r}; valid controllers: {', '.join(controller_names())}")
    if name not in _REGISTRY:
        _load_entry_points()
    if name not in _REGISTRY:
        raise ValueError(f"unknown controller {name!r}; valid controllers: {', '.join(controller_names())}")
    return _REGISTRY[name]


def gain_names(cls: type) -> list[str]:
    """Returns the names of a controller's gains (its dataclass fields)."""
    return [field.name for field in dataclasses.fields(cls) if field.init]


def gain_ranges(cls: type) -> dict[str, checks.Range]:
    """Returns the valid interval of each gain of a controller class, finite numbers for an undeclared one.

    A law declares what its equations need in a ``gain_ranges`` class attribute (gain name -> ``Range``);
    a subclass's table adds to (and overrides) its bases'.
    """
    ranges: dict[str, checks.Range] = {}
    for base in reversed(cls.__mro__):
        ranges.update(base.__dict__.get("gain_ranges", {}))
    return {name: ranges.get(name, checks.FINITE) for name in gain_names(cls)}


def resolve_gains(
    cls: type, n_joints: int, defaults: Mapping[str, Any] | None, overrides: Mapping[str, Any] | None
) -> dict[str, Any]:
    """Returns the gains of a controller: robot defaults updated by the user's overrides, each checked.

    A scalar gain given for a per-joint field (one listed in the class's ``per_joint`` tuple) is broadcast to
    all joints. Any other field takes one number, unless its dataclass default is a sequence (a plug-in's
    vector gain), then a list of numbers. Every value must be a finite number in the interval the law declares
    for it (``gain_ranges``).

    Raises:
        ValueError: for an unknown gain name (the message lists the valid ones), a value that is not a finite
            number (or list of them), one out of its range, or a wrong length; the message names the gain.
    """
    valid = gain_names(cls)
    merged = {**checks.table(defaults or {}, "gains"), **checks.table(overrides or {}, "gains")}
    unknown = sorted(set(merged) - set(valid))
    if unknown:
        raise ValueError(f"unknown gain(s) {unknown} for controller {cls.name!r}; valid gains: {valid}")
    per_joint = set(getattr(cls, "per_joint", ()))
    vectors = {f.name for f in dataclasses.fields(cls) if isinstance(_default(f), (list, tuple, np.ndarray))}
    ranges = gain_ranges(cls)
    gains: dict[str, Any] = {}
    for key, value in merged.items():
        name = f"gain {key!r} of {cls.name!r}"
        if key in per_joint:
            gains[key] = checks.numbers(value, name, ranges[key], n_joints)
        elif key in vectors:
            gains[key] = checks.numbers(value, name, ranges[key])
        else:
            gains[key] = checks.number(value, name, ranges[key])
    return gains


def _default(field: dataclasses.Field) -> Any:
    """Returns a dataclass field's default value (None when it has none)."""
    if field.default is not dataclasses.MISSING:
        return field.default
    if field.default_factory is not dataclasses.MISSING:
        return field.default_factory()
    return None


def make_controller(
    name: str,
    robot: Any,
    gains: Mapping[str, Any] | None = None,
    model: DynamicsModel | None = None,
    period: float | None = None,
) -> Any:
    """Returns controller ``name`` with its default gains for the robot (updated by ``gains``), reset and ready.

    The default gains are designed from the model the controller is given (its belief), never from the
    true plant: under a model-error study the gains are as wrong as the model.

    Args:
        name: a registered controller name.
        robot: an ``ArmEnv`` (or a Gymnasium wrapper of one); its robot spec supplies the gain design's
            bandwidth and the robot's gain overrides, and its control period the sampling period.
        gains: overrides, e.g. ``{"kp": 100.0}`` or ``{"kd": [5.0, 1.0]}``.
        model: the controller's model of the robot; default: the env's exact model (``env.robot_model()``).
        period: the control period, s; default: the env's.

    Raises:
        ValueError: for an unknown law, a bad gain (``resolve_gains``) or a period that is not a finite time > 0.
    """
    env = getattr(robot, "unwrapped", robot)
    cls = get_controller_class(name)
    period = checks.number(period, "period", checks.POSITIVE, "s") if period is not None else env.control_period
    model = model if model is not None else env.robot_model()
    defaults = dict(designed_gains(cls, env, model, period))
    defaults.update(env.robot.default_gains.get(name, {}))
    controller = cls(**resolve_gains(cls, env.n_joints, defaults, gains))
    controller.reset(model, period)
    return controller


def designed_gains(cls: type, env: Any, model: DynamicsModel, period: float) -> dict[str, Any]:
    """Returns the gains a law designs for the env's robot from ``model`` (empty if the law has no ``design_gains``)."""
    design = getattr(cls, "design_gains", None)
    if design is None:
        return {}
    context = GainContext(
        inertia=np.diag(model.mass_matrix(env.home_configuration)).copy(),
        bandwidth=env.robot.bandwidth,
        control_period=period,
        torque_limit=env.torque_limit,
    )
    return design(context)
