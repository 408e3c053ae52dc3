"""The probability of improvement of one variant over another, with its stratified bootstrap interval.

rliable's definition (Agarwal et al. 2021, "Deep RL at the edge of the statistical precipice", and
``rliable.metrics.probability_of_improvement``): on one task with runs ``x_1..x_n`` of X and ``y_1..y_m`` of Y,

    P(X > Y) = 1 / (n m) * sum_i sum_j ( [x_i > y_j] + 0.5 [x_i == y_j] ),

the chance that a random run of X scores higher than a random run of Y (ties count half); over several tasks, the
mean of the per-task values. Its interval resamples, for each task, the runs of X and the runs of Y independently
with replacement (rliable's ``StratifiedIndependentBootstrap``) and takes the 2.5th and 97.5th percentiles of the
resampled values (rliable's default ``percentile`` method). Written in numpy: rliable itself pulls in scipy,
pandas, seaborn, statsmodels and arch, none of which this package needs otherwise.

Example:
    >>> x, y = np.array([1.0, 0.5, 0.5]), np.array([0.5, 0.0])
    >>> round(probability_of_improvement([x], [y]), 4)  # 1 beats both; each 0.5 ties 0.5 (half) and beats 0: 5 / 6
    0.8333
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

N_BOOTSTRAP = 2000


def _clean(values: np.ndarray) -> np.ndarray:
    values = np.asarray(values, dtype=np.float64).reshape(-1)
    return values[~np.isnan(values)]


def _pairwise(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """P(X > Y) over the last axis of ``x`` (runs of X) and of ``y`` (runs of Y); leading axes broadcast."""
    diff = x[..., :, None] - y[..., None, :]
    return (diff > 0).mean(axis=(-2, -1)) + 0.5 * (diff == 0).mean(axis=(-2, -1))


def probability_of_improvement(xs: Sequence[np.ndarray], ys: Sequence[np.ndarray]) -> float:
    """P(X > Y) averaged over tasks: ``xs[k]`` and ``ys[k]`` are the scores of X's and Y's runs on task ``k``.

    NaN scores (runs without an evaluation) are left out; a task where either has no run left is skipped, and
    NaN is returned when no task is left.
    """
    values = [float(_pairwise(x, y)) for x, y in _tasks(xs, ys)]
    return float(np.mean(values)) if values else float("nan")


def probability_of_improvement_ci(
    xs: Sequence[np.ndarray], ys: Sequence[np.ndarray], n_boot: int = N_BOOTSTRAP, seed: int = 0
) -> tuple[float, float, float]:
    """``(P(X > Y), low, high)``: the value of :func:`probability_of_improvement` and its 95% stratified bootstrap
    interval (each task's runs of X and of Y resampled independently, ``n_boot`` times).

    >>> probability_of_improvement_ci([np.array([0.9, 1.0])], [np.array([0.0, 0.1, 0.2])])  # every pair improves
    (1.0, 1.0, 1.0)
    """
    tasks = _tasks(xs, ys)
    if not tasks:
        return float("nan"), float("nan"), float("nan")
    rng = np.random.default_rng(seed)
    boot = np.zeros(n_boot)
    for x, y in tasks:  # a loop over tasks only; the resamples of a task are one array operation
        boot += _pairwise(x[rng.integers(0, x.size, (n_boot, x.size))], y[rng.integers(0, y.size, (n_boot, y.size))])
    boot /= len(tasks)
    return probability_of_improvement(xs, ys), float(np.percentile(boot, 2.5)), float(np.percentile(boot, 97.5))


def _tasks(xs: Sequence[np.ndarray], ys: Sequence[np.ndarray]) -> list[tuple[np.ndarray, np.ndarray]]:
    if len(xs) != len(ys):
        raise ValueError(f"xs and ys need one array of runs per task each, got {len(xs)} and {len(ys)} tasks")
    pairs = [(_clean(x), _clean(y)) for x, y in zip(xs, ys)]
    return [(x, y) for x, y in pairs if x.size and y.size]
