"""Episode metrics: one registry of named metrics, each a function of one ``EpisodeRecord``, in honest units.

``armbench run``, the suites, the sweeps and ``armbench replay`` all call ``episode_metrics``, so an episode
has one metric set wherever it is looked at. Every metric states its unit; errors are never averaged across
units: revolute joints (rad) and prismatic joints (m) have separate headline errors, and the tool's error is
in mm (position) and rad (orientation). A metric that does not apply to an episode (a set-point metric on a
path, a prismatic error on an all-revolute arm) is absent, not zero. Per-joint metrics are lists in joint
order, each entry in its joint's unit.

The building blocks are pure, vectorised functions of arrays (shapes (N,) for times, (N, n) for joints), so
they can be checked against closed forms.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from armbench.benchmarks.episode_record import EpisodeRecord

# -- building blocks ------------------------------------------------------------------------------------


def rms(values: np.ndarray) -> float:
    """Returns the root mean square of all entries."""
    return float(np.sqrt(np.mean(np.square(values))))


def l2_norm(t: np.ndarray, error: np.ndarray) -> float:
    """Returns Whitcomb's L2 norm of a tracking error, sqrt(1/T int |e(t)|^2 dt).

    Whitcomb, Rizzi & Koditschek (1993), "Comparative experiments with a new adaptive controller for robot
    arms": the integral of the squared Euclidean norm of the error vector over the run, divided by its length,
    under the square root. Each sample is held over its control period (zero-order hold), like the torque.

    Args:
        t: sample times, shape (N,), s (uniformly spaced).
        error: the error vectors, shape (N, n), one unit.
    """
    dt = _hold_intervals(t)
    return float(np.sqrt(np.sum(np.sum(np.square(error), axis=1) * dt) / np.sum(dt)))


def _hold_intervals(t: np.ndarray) -> np.ndarray:
    """Returns how long each sample is held, shape (N,): the spacing, the last sample held like the one before."""
    if len(t) < 2:
        return np.ones(len(t))
    return np.diff(t, append=t[-1] + (t[-1] - t[-2]))


@dataclass(frozen=True)
class StepResponse:
    """The classic figures of a set-point response, per joint (NaN where they do not exist).

    Attributes:
        overshoot: largest excursion beyond the goal, in % of the step.
        rise_time: from 10 % to 90 % of the step, s.
        settling_time: from the start until the response stays within 2 % of the step of the goal, s.
        steady_state_error: |goal - mean of the last 10 % of the samples|, joint units.
    """

    overshoot: np.ndarray
    rise_time: np.ndarray
    settling_time: np.ndarray
    steady_state_error: np.ndarray


def step_response(t: np.ndarray, y: np.ndarray, start: np.ndarray, goal: np.ndarray) -> StepResponse:
    """Returns the step-response figures of each column of y moving from start to goal.

    The normalised response is s = (y - start) / (goal - start); columns with a step smaller than 1e-12 get
    NaN for overshoot, rise and settling. The 10 % and 90 % crossings are linearly interpolated between
    samples; settling is the first sample after which |s - 1| <= 0.02 for good (NaN if it never settles).

    Args:
        t: times, shape (N,), s, from the start of the step.
        y: responses, shape (N, n).
        start: where each response starts, shape (n,).
        goal: where each should end, shape (n,).
    """
    step = goal - start
    n = y.shape[1]
    overshoot, rise, settling = np.full(n, np.nan), np.full(n, np.nan), np.full(n, np.nan)
    for j in np.flatnonzero(np.abs(step) > 1e-12):
        s = (y[:, j] - start[j]) / step[j]
        overshoot[j] = max(0.0, float(s.max() - 1.0)) * 100.0
        rise[j] = _crossing(t, s, 0.9) - _crossing(t, s, 0.1)
        outside = np.flatnonzero(np.abs(s - 1.0) > 0.02)
        if not len(outside):
            settling[j] = t[0]
        elif outside[-1] < len(s) - 1:
            settling[j] = t[outside[-1] + 1]
    tail = y[-max(1, len(y) // 10):]
    return StepResponse(overshoot, rise, settling, np.abs(goal - tail.mean(axis=0)))


def _crossing(t: np.ndarray, s: np.ndarray, level: float) -> float:
    """Returns the first time s reaches level, interpolated linearly between samples (NaN if never)."""
    above = np.flatnonzero(s >= level)
    if not len(above):
        return float("nan")
    k = above[0]
    if k == 0:
        return float(t[0])
    fraction = (level - s[k - 1]) / (s[k] - s[k - 1])
    return float(t[k - 1] + fraction * (t[k] - t[k - 1]))


def total_variation_rate(t: np.ndarray, signal: np.ndarray) -> np.ndarray:
    """Returns sum_k |x_(k+1) - x_k| / duration for each column, shape (n,): how much a signal moves per second."""
    duration = float(np.sum(_hold_intervals(t)))
    return np.sum(np.abs(np.diff(signal, axis=0)), axis=0) / duration


def rotation_angles(rotation: np.ndarray, rotation_ref: np.ndarray) -> np.ndarray:
    """Returns the angle of R_ref' R per sample, shape (N,), rad: the tool's orientation error."""
    relative = np.einsum("nji,njk->nik", rotation_ref, rotation)
    cosine = (np.trace(relative, axis1=1, axis2=2) - 1.0) / 2.0
    return np.arccos(np.clip(cosine, -1.0, 1.0))


def mechanical_energy(t: np.ndarray, qd: np.ndarray, tau: np.ndarray) -> float:
    """Returns the actuators' absolute mechanical work, sum over joints of int |tau qd| dt, J (zero-order hold)."""
    return float(np.sum(np.abs(tau * qd) * _hold_intervals(t)[:, None]))


# -- the registry -----------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Metric:
    """A named metric of one episode.

    Attributes:
        name: the key in results, JSON and CSV.
        unit: its unit (``"rad"``, ``"m"``, ``"mm"``, ``"N m"``, ``"%"``, ``"s"``, ``"1/s"``, ``"J"``, ``"-"``;
            ``"rad or m"`` and ``"N m or N"`` for per-joint lists, each entry in its joint's unit).
        description: one line for listings and reports.
        compute: record -> value (a float, a per-joint list) or None when the metric does not apply.
    """

    name: str
    unit: str
    description: str
    compute: Callable[[EpisodeRecord], float | list[float] | None]


METRICS: dict[str, Metric] = {}


def metric(name: str, unit: str, description: str) -> Callable:
    """Returns a decorator that registers a function of an EpisodeRecord as a metric."""

    def register(function: Callable[[EpisodeRecord], float | list[float] | None]) -> Callable:
        if name in METRICS:
            raise ValueError(f"a metric named {name!r} is already registered")
        METRICS[name] = Metric(name, unit, description, function)
        return function

    return register


def episode_metrics(record: EpisodeRecord) -> dict[str, float | list[float]]:
    """Returns every registered metric that applies to the episode, in registry order (empty for no samples)."""
    if len(record.t) == 0:
        return {}
    values = {}
    for entry in METRICS.values():
        value = entry.compute(record)
        if value is not None:
            values[entry.name] = value
    return values


def metric_unit(name: str) -> str:
    """Returns the unit of a registered metric.

    Raises:
        ValueError: for an unknown metric; the message lists the valid ones.
    """
    if name not in METRICS:
        raise ValueError(f"unknown metric {name!r}; valid metrics: {', '.join(METRICS)}")
    return METRICS[name].unit


# -- joint errors, per unit -----------------------------------------------------------------------------


def _joint_error(record: EpisodeRecord, unit: str) -> np.ndarray | None:
    """Returns q_ref - q of the joints in ``unit``, shape (N, k), or None when the robot has none."""
    mask = np.array([u == unit for u in record.joint_units])
    return (record.q_ref - record.q)[:, mask] if mask.any() else None


def _register_joint_errors(unit: str, joints: str) -> None:
    """Registers the RMS, max, final and L2 errors of the joints in one unit."""

    def of(reduce: Callable[[EpisodeRecord, np.ndarray], float]) -> Callable[[EpisodeRecord], float | None]:
        def compute(record: EpisodeRecord) -> float | None:
            error = _joint_error(record, unit)
            return None if error is None else reduce(record, error)

        return compute

    suffix = "rad" if unit == "rad" else "m"
    metric(f"rms_error_{suffix}", unit, f"RMS error of the {joints} over time and joints")(
        of(lambda r, e: rms(e)))
    metric(f"max_error_{suffix}", unit, f"largest absolute error of a {joints[:-1]} over the episode")(
        of(lambda r, e: float(np.max(np.abs(e)))))
    metric(f"final_error_{suffix}", unit, f"largest absolute error of a {joints[:-1]} at the last sample")(
        of(lambda r, e: float(np.max(np.abs(e[-1])))))
    metric(f"l2_error_{suffix}", unit, f"Whitcomb's L2 norm sqrt(1/T int |e|^2 dt) of the {joints}' error")(
        of(lambda r, e: l2_norm(r.t, e)))  # fmt: skip


_register_joint_errors("rad", "revolute joints")
_register_joint_errors("m", "prismatic joints")


@metric("rms_error_per_joint", "rad or m", "RMS error of each joint, in its unit")
def _rms_error_per_joint(record: EpisodeRecord) -> list[float]:
    return np.sqrt(np.mean(np.square(record.q_ref - record.q), axis=0)).tolist()


# -- the tool -----------------------------------------------------------------------------------------------


def _tool_distance_mm(record: EpisodeRecord) -> np.ndarray:
    """Returns |p_tool - p_tool_ref| per sample, mm."""
    return 1e3 * np.linalg.norm(record.tool_position - record.tool_position_ref, axis=1)


@metric("tool_rms_error_mm", "mm", "RMS distance of the tool point from where the reference puts it")
def _tool_rms(record: EpisodeRecord) -> float:
    return rms(_tool_distance_mm(record))


@metric("tool_max_error_mm", "mm", "largest distance of the tool point from where the reference puts it")
def _tool_max(record: EpisodeRecord) -> float:
    return float(np.max(_tool_distance_mm(record)))


@metric("tool_final_error_mm", "mm", "distance of the tool point from the reference's at the last sample")
def _tool_final(record: EpisodeRecord) -> float:
    return float(_tool_distance_mm(record)[-1])


@metric("tool_orientation_rms_error_rad", "rad", "RMS angle between the tool's and the reference's orientation "
        "(tasks that prescribe it)")  # fmt: skip
def _orientation_rms(record: EpisodeRecord) -> float | None:
    if record.tool_rotation is None:
        return None
    return rms(rotation_angles(record.tool_rotation, record.tool_rotation_ref))


@metric("tool_orientation_max_error_rad", "rad", "largest angle between the tool's and the reference's "
        "orientation (tasks that prescribe it)")  # fmt: skip
def _orientation_max(record: EpisodeRecord) -> float | None:
    if record.tool_rotation is None:
        return None
    return float(np.max(rotation_angles(record.tool_rotation, record.tool_rotation_ref)))


# -- set points ------------------------------------------------------------------------------------------


def _step_response(record: EpisodeRecord) -> StepResponse | None:
    """Returns the joints' step response for set-point tasks (goal: the last reference sample)."""
    if not record.is_set_point:
        return None
    return step_response(record.t - record.t[0], record.q, record.q[0], record.q_ref[-1])


def _worst(values: np.ndarray) -> float | None:
    """Returns the largest value over the joints that have one (None if none has)."""
    present = values[~np.isnan(values)]
    return float(np.max(present)) if len(present) else None


@metric("overshoot", "%", "largest overshoot of a joint past its goal, in % of its step (set-point tasks)")
def _overshoot(record: EpisodeRecord) -> float | None:
    response = _step_response(record)
    return None if response is None else _worst(response.overshoot)


@metric("rise_time", "s", "slowest 10-90 % rise of a joint (set-point tasks)")
def _rise_time(record: EpisodeRecord) -> float | None:
    response = _step_response(record)
    return None if response is None else _worst(response.rise_time)


@metric("settling_time", "s", "time until every joint stays within 2 % of its step of the goal; NaN if one "
        "never does (set-point tasks)")  # fmt: skip
def _settling_time(record: EpisodeRecord) -> float | None:
    response = _step_response(record)
    if response is None:
        return None
    moving = ~np.isnan(response.overshoot)
    if not moving.any():
        return None
    settled = response.settling_time[moving]
    return float("nan") if np.isnan(settled).any() else float(np.max(settled))


def _steady_state(unit: str) -> Callable[[EpisodeRecord], float | None]:
    def compute(record: EpisodeRecord) -> float | None:
        response = _step_response(record)
        mask = np.array([u == unit for u in record.joint_units])
        if response is None or not mask.any():
            return None
        return float(np.max(response.steady_state_error[mask]))

    return compute


metric("steady_state_error_rad", "rad", "largest |goal - mean of the last 10 % of the samples| of a revolute "
       "joint (set-point tasks)")(_steady_state("rad"))  # fmt: skip
metric("steady_state_error_m", "m", "largest |goal - mean of the last 10 % of the samples| of a prismatic "
       "joint (set-point tasks)")(_steady_state("m"))  # fmt: skip


# -- effort -----------------------------------------------------------------------------------------------


def _register_efforts(joint_unit: str, name: str, unit: str, joints: str) -> None:
    """Registers the RMS and peak torques (revolute joints, N m) or forces (prismatic joints, N)."""

    def of(reduce: Callable[[np.ndarray], float]) -> Callable[[EpisodeRecord], float | None]:
        def compute(record: EpisodeRecord) -> float | None:
            mask = np.array([u == joint_unit for u in record.joint_units])
            return reduce(record.tau[:, mask]) if mask.any() else None

        return compute

    suffix = unit.replace(" ", "")
    metric(f"rms_{name}_{suffix}", unit, f"RMS {name} of the {joints}")(of(rms))
    metric(f"peak_{name}_{suffix}", unit, f"largest absolute {name} of the {joints}")(
        of(lambda tau: float(np.max(np.abs(tau)))))  # fmt: skip


_register_efforts("rad", "torque", "N m", "revolute joints")
_register_efforts("m", "force", "N", "prismatic joints")


@metric("rms_torque_per_joint", "N m or N", "RMS torque of each joint, N m (N for prismatic joints)")
def _rms_torque_per_joint(record: EpisodeRecord) -> list[float]:
    return np.sqrt(np.mean(np.square(record.tau), axis=0)).tolist()


@metric("peak_torque_per_joint", "N m or N", "largest absolute torque of each joint, N m (N)")
def _peak_torque_per_joint(record: EpisodeRecord) -> list[float]:
    return np.max(np.abs(record.tau), axis=0).tolist()


@metric("saturation_ratio", "-", "fraction of samples and joints at the actuator limit")
def _saturation(record: EpisodeRecord) -> float:
    return float(np.mean(np.abs(record.tau) >= record.torque_limit * (1 - 1e-12)))


@metric("energy", "J", "the actuators' absolute mechanical work, sum over joints of int |tau qd| dt")
def _energy(record: EpisodeRecord) -> float:
    return mechanical_energy(record.t, record.qd, record.tau)


@metric("chattering", "1/s", "mean over joints of the torque's total variation per second, in units of the "
        "joint's torque limit")  # fmt: skip
def _chattering(record: EpisodeRecord) -> float | None:
    if len(record.t) < 2:
        return None
    return float(np.mean(total_variation_rate(record.t, record.tau) / record.torque_limit))


# -- the controller -----------------------------------------------------------------------------------------


def _relative_parameter_error(record: EpisodeRecord) -> np.ndarray | None:
    """Returns the RMS over parameters of (theta_hat - theta) / scale at each sample, or None."""
    if record.true_parameters is None or "theta_hat" not in record.signals:
        return None
    error = (record.signals["theta_hat"] - record.true_parameters) / record.parameter_scale
    return np.sqrt(np.mean(np.square(error), axis=1))


@metric("parameter_error_initial", "-", "adaptive laws: RMS over parameters of (theta_hat - theta) / scale "
        "after the first step (scale: the parameter's size, floored per kind)")  # fmt: skip
def _parameter_error_initial(record: EpisodeRecord) -> float | None:
    error = _relative_parameter_error(record)
    return None if error is None else float(error[0])


@metric("parameter_error_final", "-", "adaptive laws: the same at the last step")
def _parameter_error_final(record: EpisodeRecord) -> float | None:
    error = _relative_parameter_error(record)
    return None if error is None else float(error[-1])


@metric("act_time_mean", "s", "mean wall time of the controller's act")
def _act_mean(record: EpisodeRecord) -> float | None:
    return None if np.isnan(record.act_time).all() else float(np.nanmean(record.act_time))


@metric("act_time_max", "s", "longest wall time of the controller's act")
def _act_max(record: EpisodeRecord) -> float | None:
    return None if np.isnan(record.act_time).all() else float(np.nanmax(record.act_time))


@metric("act_time_ratio", "-", "mean act time over the control period (above 1: too slow for real time)")
def _act_ratio(record: EpisodeRecord) -> float | None:
    mean = _act_mean(record)
    return None if mean is None else mean / record.control_period


# -- the plant -------------------------------------------------------------------------------------------


@metric("speed_violation_ratio", "-", "fraction of samples and joints above the joint speed limit (robots "
        "with limits)")  # fmt: skip
def _speed_violations(record: EpisodeRecord) -> float | None:
    if record.speed_limit is None:
        return None
    return float(np.mean(np.abs(record.qd) > record.speed_limit))


@metric("max_loop_closure_error", "m", "largest gap of a closed chain's loops (closed chains)")
def _loop_closure(record: EpisodeRecord) -> float | None:
    gap = record.loop_closure_error
    return None if np.isnan(gap).all() else float(np.nanmax(gap))



# -- cyclic tasks (Duarte's redundancy resolution) ---------------------------------------------------------


def _register_drift(name: str, unit: str, description: str) -> None:
    """Registers one of ``armbench.benchmarks.drift.drift_metrics``' values as a metric of cyclic tasks."""
    metric(name, unit, description)(lambda record: record.drift.get(name))


_register_drift("drift", "rad", "cyclic tasks: the reference's mean joint-space distance between successive cycles")
_register_drift("drift_max", "rad", "cyclic tasks: the reference's largest joint-space drift in one cycle")
_register_drift("tracked_drift", "rad", "cyclic tasks: the plant's mean joint-space drift per cycle")
_register_drift("qd_dc", "rad/s", "cyclic tasks: the largest DC term of a reference joint rate's spectrum")
_register_drift("mean_manipulability", "m^2", "cyclic tasks: Yoshikawa's manipulability of the reference, "
                "averaged over the cycles")  # fmt: skip

def format_metrics(metrics: dict[str, float | list[float]]) -> list[str]:
    """Returns one line per metric, ``  name  value unit``, for ``armbench run`` and ``armbench replay``."""
    lines = []
    for name, value in metrics.items():
        unit = METRICS[name].unit if name in METRICS else ""
        if isinstance(value, list):
            text = "[" + ", ".join(f"{v:.4g}" for v in value) + "]"
        else:
            text = f"{value:.6g}"
        lines.append(f"  {name:<32} {text} {'' if unit == '-' else unit}".rstrip())
    return lines
