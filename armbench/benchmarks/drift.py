"""Repeatability of cyclic joint motions: drift per cycle, the DC part of qd, manipulability (Duarte 2002, ch. 4).

A redundancy-resolution task repeats its tool-point path every ``period`` seconds from ``start`` on; these
functions measure whether the joints repeat too. Arrays are sampled at the control instants: ``t`` shape
(N,), s; joint arrays shape (N, n), rad and rad/s (m, m/s for prismatic joints). The cycle instants
start + k period rarely fall on a sample, so q is read there by cubic Hermite interpolation of (q, qd),
whose error h^4 max|q''''| / 384 is ~1e-13 rad at h = 1 ms for Duarte's circles: a repeatable motion reads as
repeatable to well below 1e-9 rad.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np


def hermite_interpolate(t: np.ndarray, q: np.ndarray, qd: np.ndarray, t_query: np.ndarray) -> np.ndarray:
    """Returns q at the query times by cubic Hermite interpolation of the samples and their rates.

    Args:
        t: increasing sample times, shape (N,), s.
        q: samples, shape (N, n).
        qd: their time derivatives, shape (N, n).
        t_query: times inside [t[0], t[-1]], shape (K,), s.

    Returns:
        shape (K, n).
    """
    t_query = np.asarray(t_query, dtype=float)
    i = np.clip(np.searchsorted(t, t_query, side="right") - 1, 0, len(t) - 2)
    h = (t[i + 1] - t[i])[:, None]
    s = (t_query[:, None] - t[i][:, None]) / h
    h00, h10 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s
    h01, h11 = -2 * s**3 + 3 * s**2, s**3 - s**2
    return h00 * q[i] + h10 * h * qd[i] + h01 * q[i + 1] + h11 * h * qd[i + 1]


def cycle_instants(t: np.ndarray, period: float, start: float) -> np.ndarray:
    """Returns start + k period for k = 0, 1, ... while inside the samples, shape (K + 1,), s (K whole cycles)."""
    if len(t) < 2 or start < t[0] or start > t[-1]:
        return np.zeros(0)
    return start + period * np.arange(int(np.floor((t[-1] - start) / period + 1e-12)) + 1)


def drift_per_cycle(t: np.ndarray, q: np.ndarray, qd: np.ndarray, period: float, start: float) -> np.ndarray:
    """Returns |q(start + (k+1) period) - q(start + k period)|_2 for each whole cycle k, shape (K,), rad.

    The joint-space distance between successive passes through the same point of the path: zero for a
    repeatable motion, the drift for a non-repeatable one (Duarte's CLP).
    """
    instants = cycle_instants(t, period, start)
    if len(instants) < 2:
        return np.zeros(0)
    states = hermite_interpolate(t, q, qd, instants)
    return np.linalg.norm(np.diff(states, axis=0), axis=1)


def dc_component(t: np.ndarray, q: np.ndarray, qd: np.ndarray, period: float, start: float) -> np.ndarray:
    """Returns the zero-frequency (DC) term of each joint rate's spectrum over the whole cycles, shape (n,), rad/s.

    Over a window of K whole cycles the Fourier series' DC term of qd is its mean, (q(end) - q(start)) /
    (K period): zero when the joints repeat, the mean drift rate otherwise (Duarte's |q_dot_i(0)|, eq. 4.18,
    up to his unstated FFT normalisation). NaN when the episode holds no whole cycle.
    """
    instants = cycle_instants(t, period, start)
    if len(instants) < 2:
        return np.full(q.shape[1], np.nan)
    first, last = hermite_interpolate(t, q, qd, instants[[0, -1]])
    return (last - first) / (instants[-1] - instants[0])


def mean_over_cycles(t: np.ndarray, values: np.ndarray, period: float, start: float) -> float:
    """Returns the mean of a sampled quantity over the samples inside the whole cycles (NaN if none)."""
    instants = cycle_instants(t, period, start)
    if len(instants) < 2:
        return float("nan")
    inside = (t >= instants[0]) & (t <= instants[-1])
    return float(np.mean(values[inside]))


def drift_metrics(
    t: np.ndarray,
    q: np.ndarray,
    qd: np.ndarray,
    q_ref: np.ndarray,
    qd_ref: np.ndarray,
    period: float,
    start: float,
    manipulability: Callable[[np.ndarray], np.ndarray],
) -> dict[str, float]:
    """Returns the repeatability metrics of a cyclic task's episode (empty without two whole cycles).

    Args:
        t: control instants, shape (N,), s.
        q: the plant's joint positions, shape (N, n), rad.
        qd: its joint velocities, shape (N, n), rad/s.
        q_ref: the reference, shape (N, n), rad.
        qd_ref: its rates, shape (N, n), rad/s.
        period: the path's period, s.
        start: the instant from which the path repeats, s.
        manipulability: robot configurations, shape (N, n) -> mu, shape (N,), m^2.

    Returns:
        ``drift``: the reference's mean joint-space drift per cycle, rad; ``drift_max``: its largest, rad;
        ``tracked_drift``: the same mean for the plant's q, rad; ``qd_dc``: the largest |DC term| of the
        reference rates, rad/s; ``mean_manipulability``: mean mu of the reference over the cycles, m^2.
    """
    reference_drift = drift_per_cycle(t, q_ref, qd_ref, period, start)
    if not len(reference_drift):
        return {}
    return {
        "drift": float(np.mean(reference_drift)),
        "drift_max": float(np.max(reference_drift)),
        "tracked_drift": float(np.mean(drift_per_cycle(t, q, qd, period, start))),
        "qd_dc": float(np.max(np.abs(dc_component(t, q_ref, qd_ref, period, start)))),
        "mean_manipulability": mean_over_cycles(t, manipulability(q_ref), period, start),
    }


def plot_phase_portraits(
    t: np.ndarray,
    q: np.ndarray,
    qd: np.ndarray,
    path: str | Path,
    start: float = 0.0,
    joint_names: tuple[str, ...] | None = None,
    title: str = "",
) -> Path:
    """Writes one phase portrait (qd_i against q_i) per joint to an image file and returns its path.

    A repeatable motion draws one closed curve however many cycles are plotted; a drifting one a band of
    curves (Duarte's Figs. 4.7 and 4.41).

    Args:
        t: sample times, shape (N,), s.
        q: joint positions, shape (N, n), rad.
        qd: joint velocities, shape (N, n), rad/s.
        path: the image file (its suffix picks the format, e.g. .png).
        start: samples before this time (the ramp) are left out, s.
        joint_names: one label per joint (default q1 ... qn).
        title: the figure's title.
    """
    from matplotlib.figure import Figure  # a file, never a window: no pyplot, no backend to choose

    keep = t >= start
    n = q.shape[1]
    names = joint_names or tuple(f"q{i + 1}" for i in range(n))
    figure = Figure(figsize=(3.2 * n, 3.2))
    axes = figure.subplots(1, n, squeeze=False)
    for i, axis in enumerate(axes[0]):
        axis.plot(q[keep, i], qd[keep, i], linewidth=0.4)
        axis.set_xlabel(f"{names[i]} (rad)")
        axis.set_ylabel(f"d{names[i]}/dt (rad/s)")
    if title:
        figure.suptitle(title)
    figure.tight_layout()
    path = Path(path)
    figure.savefig(path, dpi=120)
    return path
