"""Statistics over seeds: means with 95 % confidence intervals and paired comparisons of two laws.

A suite cell with randomness (sensor noise, a model-error draw, ...) runs several seeds; its value is the
mean over them with a Student-t 95 % interval. Two laws run on the same seeds (the same noise, the same wrong
model) are compared pairwise: tracking errors span orders of magnitude, so the comparison is the geometric
mean of the per-seed ratio law / baseline with the t-interval of the mean log ratio, and the win rate is the
fraction of seeds on which the law's value is lower.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import stats

CONFIDENCE = 0.95


@dataclass(frozen=True)
class Interval:
    """A mean and its confidence interval.

    Attributes:
        mean: the sample mean.
        half_width: half the 95 % interval's width (NaN with fewer than two samples).
        count: the number of samples.
    """

    mean: float
    half_width: float
    count: int

    @property
    def low(self) -> float:
        """Returns mean - half_width."""
        return self.mean - self.half_width

    @property
    def high(self) -> float:
        """Returns mean + half_width."""
        return self.mean + self.half_width


def mean_interval(values: np.ndarray) -> Interval:
    """Returns the mean of the finite values and its Student-t 95 % confidence interval.

    Raises:
        ValueError: when there is no finite value.
    """
    values = np.asarray(values, dtype=float)
    values = values[np.isfinite(values)]
    if not len(values):
        raise ValueError("no finite value to average")
    if len(values) < 2:
        return Interval(float(values[0]), float("nan"), 1)
    half = stats.t.ppf(0.5 + CONFIDENCE / 2, len(values) - 1) * values.std(ddof=1) / np.sqrt(len(values))
    return Interval(float(values.mean()), float(half), len(values))


@dataclass(frozen=True)
class PairedComparison:
    """A law against a baseline on the same seeds.

    Attributes:
        ratio: geometric mean of law / baseline over the seeds (below 1: the law is better).
        ratio_low, ratio_high: its 95 % interval (NaN with one seed).
        win_rate: fraction of seeds on which the law's value is lower than the baseline's.
        count: the number of paired seeds.
    """

    ratio: float
    ratio_low: float
    ratio_high: float
    win_rate: float
    count: int


def paired_comparison(law: np.ndarray, baseline: np.ndarray) -> PairedComparison:
    """Returns the paired comparison of two arrays of positive values, entry i of each from the same seed.

    Pairs where either value is not a positive finite number are left out.

    Raises:
        ValueError: for arrays of different lengths, or no usable pair.
    """
    law, baseline = np.asarray(law, dtype=float), np.asarray(baseline, dtype=float)
    if law.shape != baseline.shape:
        raise ValueError(f"paired values need equal lengths, got {law.shape} and {baseline.shape}")
    usable = np.isfinite(law) & np.isfinite(baseline) & (law > 0) & (baseline > 0)
    if not usable.any():
        raise ValueError("no pair of positive finite values to compare")
    logs = mean_interval(np.log(law[usable] / baseline[usable]))
    win_rate = float(np.mean(law[usable] < baseline[usable]))
    return PairedComparison(
        float(np.exp(logs.mean)), float(np.exp(logs.low)), float(np.exp(logs.high)), win_rate, logs.count
    )
