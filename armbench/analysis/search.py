"""Global maximisation of the capability over a few continuous posture variables.

The inner problem (the force at a fixed posture) is an LP with a certain global optimum, so the
outer search only has to cover the posture variables: a free orientation, a position box, a rail,
the three prismatic legs. Their number is small (1 to 5), their box is known, and the capability is
a continuous, piecewise-smooth function of them (the minimum of a few actuator ratios, or an LP
value), whose maxima sit at kinks or on the box. So:

- one or two variables: an exact scan on a grid (41 points; 25 x 25), then a local polish from the
  three best grid points (bounded Brent in 1-D, Nelder-Mead in 2-D) within one grid spacing. The
  scan is deterministic and sees every peak wider than its spacing (6 mm of rail, 4.5 degrees of
  orientation), which a stochastic search does not promise;
- three or more: scipy's differential evolution (Weihmann's own global method, 2011 ch. 5), seeded,
  then a Nelder-Mead polish. A grid of n^d points would need 25^3 = 15 625 LPs for the 3-RPRR legs.

The working modes are discrete and few (2 or 8): each is searched on its own, exactly.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.optimize import differential_evolution, minimize, minimize_scalar

METHODS = ("auto", "scan", "differential_evolution")
"""The outer-search methods: auto = scan for 1-2 variables, differential evolution beyond."""

_GRID = {1: 41, 2: 25}
_MAX_CANDIDATES = 3


@dataclass(frozen=True)
class SearchResult:
    """The best point of a search.

    Attributes:
        x: the variables, shape (d,).
        value: the objective there (the force, N; -inf where no point was feasible).
        evaluations: objective evaluations spent.
    """

    x: np.ndarray
    value: float
    evaluations: int


def maximise(
    objective: Callable[[np.ndarray], float],
    bounds: list[tuple[float, float]],
    method: str = "auto",
    seed: int = 0,
    points: int | None = None,
    candidates: int = 3,
) -> SearchResult:
    """Returns the global maximum of ``objective`` over the box ``bounds`` (module docstring).

    Args:
        objective: x, shape (d,) -> value; -inf where x is infeasible (an unreachable posture).
        bounds: (low, high) per variable.
        method: one of ``METHODS``.
        seed: seed of the differential evolution.
        points: grid points per variable of the scan (default 41 in 1-D, 25 in 2-D, 9 beyond).
        candidates: how many of the best grid points are polished.

    Raises:
        ValueError: for an unknown method.
    """
    if method not in METHODS:
        raise ValueError(f"unknown search method {method!r}; valid methods: {', '.join(METHODS)}")
    counted = _Counted(objective)
    dimension = len(bounds)
    if dimension == 0:
        x = np.zeros(0)
        return SearchResult(x, counted(x), counted.calls)
    if method == "scan" or (method == "auto" and dimension <= 2):
        starts = _scan(counted, bounds, points)[:candidates]
    else:
        starts = [_evolve(counted, bounds, seed)]
    best = max((_polish(counted, bounds, x, step) for x, step in starts), key=lambda pair: pair[1])
    return SearchResult(best[0], best[1], counted.calls)


class _Counted:
    """Wraps the objective, counting calls and remembering the best point seen."""

    def __init__(self, objective: Callable[[np.ndarray], float]) -> None:
        self.objective, self.calls = objective, 0

    def __call__(self, x: np.ndarray) -> float:
        self.calls += 1
        return float(self.objective(np.atleast_1d(np.asarray(x, dtype=float))))

    def loss(self, x: np.ndarray) -> float:
        """Returns -value for minimisers; an infeasible point is worse than any feasible one (>= 0)."""
        value = self(x)
        return 1.0 if value == -math.inf else -value


def _scan(
    counted: _Counted, bounds: list[tuple[float, float]], points: int | None
) -> list[tuple[np.ndarray, np.ndarray]]:
    """Returns the best grid points as (x, grid spacing) starts for the polish."""
    n = points or _GRID.get(len(bounds), 9)
    axes = [np.linspace(low, high, n) for low, high in bounds]
    points = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(bounds))
    values = np.array([counted(x) for x in points])
    spacing = np.array([(high - low) / (n - 1) for low, high in bounds])
    order = np.argsort(-values, kind="stable")[:_MAX_CANDIDATES]
    return [(points[i], spacing) for i in order if values[i] > -math.inf] or [(points[0], spacing)]


def _evolve(counted: _Counted, bounds: list[tuple[float, float]], seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Returns the differential-evolution optimum as a start for the polish."""
    result = differential_evolution(
        counted.loss, bounds, seed=seed, popsize=12, tol=1e-7, maxiter=300, polish=False, init="sobol"
    )
    return result.x, np.array([(high - low) / 50 for low, high in bounds])


def _polish(
    counted: _Counted, bounds: list[tuple[float, float]], start: np.ndarray, step: np.ndarray
) -> tuple[np.ndarray, float]:
    """Returns (x, value) after a local polish from ``start`` that stays in the box."""
    start = np.asarray(start, dtype=float)
    start_value = counted(start)
    if start_value == -math.inf or step.max() == 0.0:
        return start, start_value
    if len(bounds) == 1:
        low = max(bounds[0][0], start[0] - step[0])
        high = min(bounds[0][1], start[0] + step[0])
        result = minimize_scalar(counted.loss, bounds=(low, high), method="bounded", options={"xatol": 1e-9})
        x = np.array([result.x])
    else:
        simplex = np.vstack([start, start + np.diag(np.where(start + step <= [b[1] for b in bounds], step, -step))])
        result = minimize(
            counted.loss,
            start,
            method="Nelder-Mead",
            bounds=bounds,
            options={"initial_simplex": simplex, "xatol": 1e-10, "fatol": 1e-10, "maxiter": 600},
        )
        x = result.x
    value = counted(x)
    return (x, value) if value >= start_value else (start, start_value)
