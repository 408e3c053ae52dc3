"""The probability of improvement (rliable's definition) and its stratified bootstrap, on values worked out by hand."""

from __future__ import annotations

import numpy as np
import pytest

from sb3_intrinsic.analysis.improvement import probability_of_improvement, probability_of_improvement_ci


def test_pairs_count_wins_and_half_the_ties() -> None:
    x, y = np.array([0.2, 0.6, 1.0]), np.array([0.2, 0.4])
    # (0.2, 0.2) tie: 0.5; (0.2, 0.4): 0; 0.6 and 1.0 beat both: 4. Total 4.5 over 6 pairs.
    assert probability_of_improvement([x], [y]) == pytest.approx(0.75)
    assert probability_of_improvement([y], [x]) == pytest.approx(0.25)  # P(X > Y) + P(Y > X) = 1 with ties halved
    # Over tasks: the mean of each task's value, whatever its number of runs.
    assert probability_of_improvement([x, np.array([0.0, 0.0])], [y, np.array([1.0])]) == pytest.approx(0.375)
    # Runs without a score are left out; a task with no run left is skipped.
    assert probability_of_improvement([np.array([0.2, np.nan, 0.6, 1.0]), np.array([np.nan])], [y, np.array([1.0])]) == pytest.approx(0.75)
    assert np.isnan(probability_of_improvement([np.array([np.nan])], [y]))
    with pytest.raises(ValueError, match="one array of runs per task each, got 2 and 1 tasks"):
        probability_of_improvement([x, x], [y])


def test_the_bootstrap_resamples_each_task_runs_independently() -> None:
    # Task 1: x = (0, 1) vs y = (0.5): a resample of x is (0, 0), mixed or (1, 1): P = 0, 0.5, 1 with odds 1/4, 1/2, 1/4.
    value, low, high = probability_of_improvement_ci([np.array([0.0, 1.0])], [np.array([0.5])], n_boot=4000)
    assert (value, low, high) == (0.5, 0.0, 1.0)
    # With task 2 always 1 (x = 1 beats y = 0), the mean over tasks is 0.5, 0.75 or 1.0 (1/4, 1/2, 1/4): [0.5, 1.0].
    value, low, high = probability_of_improvement_ci([np.array([0.0, 1.0]), np.array([1.0])], [np.array([0.5]), np.array([0.0])], n_boot=4000)
    assert (value, low, high) == (0.75, 0.5, 1.0)
    # A resample of y alone moves it too: x = (0.5) vs y = (0, 1).
    assert probability_of_improvement_ci([np.array([0.5])], [np.array([0.0, 1.0])], n_boot=4000) == (0.5, 0.0, 1.0)
    # Same seed, same interval; no task: NaN.
    x, y = np.array([0.1, 0.5, 0.7, 0.9, 1.0]), np.array([0.0, 0.3, 0.6, 0.6, 0.8])
    assert probability_of_improvement_ci([x], [y], seed=3) == probability_of_improvement_ci([x], [y], seed=3)
    assert all(np.isnan(probability_of_improvement_ci([np.array([])], [y])))


def test_agrees_with_rliable_on_three_tasks() -> None:
    # rliable 1.2.0 (installed beside our numpy in a throwaway venv, with pandas < 3: its arch 7.2 does not import
    # under pandas 3) on these runs x tasks: metrics.probability_of_improvement -> 0.5, and
    # library.get_interval_estimates(..., reps=20000) -> [0.3, 0.69333]. Ours, with its own resamples:
    x = [[0.5, 1.0, 1.0, 0.25, 0.25], [0.5, 0.0, 1.0, 1.0, 1.0], [0.75, 0.0, 0.25, 0.5, 0.25]]
    y = [[0.5, 0.0, 0.75, 1.0, 0.75], [0.75, 0.0, 1.0, 0.25, 0.0], [0.5, 1.0, 0.5, 0.5, 0.25]]
    value, low, high = probability_of_improvement_ci([np.array(t) for t in x], [np.array(t) for t in y], n_boot=20000)
    assert value == 0.5 and low == pytest.approx(0.3, abs=0.02) and high == pytest.approx(0.69333, abs=0.02)
