"""Episode metrics: pure functions of sampled arrays.

Arrays are sampled at the control instants: ``t`` shape (N,), s; joint arrays shape (N, n) in joint units
(rad, or m for prismatic joints); torques shape (N, n), N m (N). Any number of joints is allowed.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np


def rms_error(q: np.ndarray, q_ref: np.ndarray) -> float:
    """Returns the root-mean-square joint error over time and joints, joint units."""
    return float(np.sqrt(np.mean((q_ref - q) ** 2)))


def max_error(q: np.ndarray, q_ref: np.ndarray) -> float:
    """Returns the largest absolute joint error over the episode, joint units."""
    return float(np.max(np.abs(q_ref - q)))


def final_error(q: np.ndarray, q_ref: np.ndarray) -> float:
    """Returns the largest absolute joint error at the last sample, joint units."""
    return float(np.max(np.abs(q_ref[-1] - q[-1])))


def rms_torque(tau: np.ndarray) -> float:
    """Returns the root-mean-square torque over time and joints, N m."""
    return float(np.sqrt(np.mean(tau**2)))


def peak_torque(tau: np.ndarray) -> float:
    """Returns the largest absolute torque, N m."""
    return float(np.max(np.abs(tau)))


def saturation_ratio(tau: np.ndarray, limit: np.ndarray) -> float:
    """Returns the fraction of samples and joints at the actuator limit (applied torques).

    Args:
        tau: applied torques, shape (N, n).
        limit: torque limits |tau_max|, shape (n,).
    """
    return float(np.mean(np.abs(tau) >= limit * (1 - 1e-12)))


def mechanical_energy(t: np.ndarray, qd: np.ndarray, tau: np.ndarray) -> float:
    """Returns the actuators' absolute mechanical work, sum over joints of the integral of |tau qd| dt, J.

    Each sample's torque is held over the following control period (zero-order hold).
    """
    dt = np.diff(t, append=t[-1] + (t[-1] - t[-2] if len(t) > 1 else 0.0))
    return float(np.sum(np.abs(tau * qd) * dt[:, None]))


def speed_violation_ratio(qd: np.ndarray, limit: np.ndarray) -> float:
    """Returns the fraction of samples and joints whose speed exceeds the joint speed limit.

    Args:
        qd: joint velocities, shape (N, n), rad/s (m/s).
        limit: speed limits, shape (n,).
    """
    return float(np.mean(np.abs(qd) > limit))


def rms_error_per_joint(q: np.ndarray, q_ref: np.ndarray) -> list[float]:
    """Returns the RMS error of each joint, in that joint's unit (rad or m)."""
    return np.sqrt(np.mean((q_ref - q) ** 2, axis=0)).tolist()


def episode_metrics(
    t: np.ndarray,
    q: np.ndarray,
    qd: np.ndarray,
    q_ref: np.ndarray,
    tau: np.ndarray,
    torque_limit: np.ndarray,
    act_time: np.ndarray,
    control_period: float,
    speed_limit: np.ndarray | None = None,
    loop_closure_error: np.ndarray | None = None,
) -> dict[str, float]:
    """Returns the standard metrics of one episode.

    Args:
        t: the control instants, shape (N,), s.
        q: joint positions, shape (N, n), rad (m for prismatic joints).
        qd: joint velocities, shape (N, n), rad/s (m/s).
        q_ref: reference joint positions, shape (N, n), rad (m).
        tau: the applied (clipped) torques, shape (N, n), N m (N).
        torque_limit: shape (n,).
        act_time: wall time of each ``controller.act`` call, shape (N,), s.
        control_period: s.
        speed_limit: joint speed limits, shape (n,), or None when the robot has none.
        loop_closure_error: the closed chain's loop gap per sample, shape (N,), m (None or NaN: none).
    """
    if len(t) == 0:
        return {}
    mean_act = float(np.mean(act_time))
    extra = {} if speed_limit is None else {"speed_violation_ratio": speed_violation_ratio(qd, speed_limit)}
    if loop_closure_error is not None and not np.isnan(loop_closure_error).all():
        extra["max_loop_closure_error"] = float(np.nanmax(loop_closure_error))
    return {
        "rms_error": rms_error(q, q_ref),
        "max_error": max_error(q, q_ref),
        "final_error": final_error(q, q_ref),
        "rms_torque": rms_torque(tau),
        "peak_torque": peak_torque(tau),
        "saturation_ratio": saturation_ratio(tau, torque_limit),
        "energy": mechanical_energy(t, qd, tau),
        "act_time_mean": mean_act,
        "act_time_max": float(np.max(act_time)),
        "act_time_ratio": mean_act / control_period,
        **extra,
    }


METRIC_UNITS: Mapping[str, str] = {
    "rms_error": "rad",
    "max_error": "rad",
    "final_error": "rad",
    "rms_torque": "N m",
    "peak_torque": "N m",
    "saturation_ratio": "-",
    "energy": "J",
    "act_time_mean": "s",
    "act_time_max": "s",
    "act_time_ratio": "-",
    "speed_violation_ratio": "-",
    "max_loop_closure_error": "m",
    # Cyclic (redundancy-resolution) tasks only: armbench.benchmarks.drift.
    "drift": "rad",
    "drift_max": "rad",
    "tracked_drift": "rad",
    "qd_dc": "rad/s",
    "mean_manipulability": "m^2",
}
