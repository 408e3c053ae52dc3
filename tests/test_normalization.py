"""Normalisers: each reward scheme's divisor worked out by hand, and running statistics that a constant stream
followed by ordinary data must not explode."""

from __future__ import annotations

import numpy as np
import pytest
import torch as th
from gymnasium import spaces

from sb3_intrinsic.bonuses.learned import ObservationNormalizer
from sb3_intrinsic.normalization import (
    DEFAULT_MIN_STD,
    IntrinsicReturnNormalizer,
    RewardStandardizer,
    RewardStdNormalizer,
    RunningMeanStd,
    make_normalizer,
    normalize_scheme,
)
from tests.bonus_cases import box_batch, small_bonus

# One env, three steps (time-major): the bonus sequence every scheme is tried on.
REWARDS = np.array([[1.0], [2.0], [4.0]], dtype=np.float32)


def test_return_scheme_divides_by_the_std_of_the_discounted_return():
    norm = make_normalizer("return", n_envs=1, gamma=0.5)
    assert isinstance(norm, IntrinsicReturnNormalizer)
    returns = [1.0, 0.5 * 1.0 + 2.0, 0.5 * 2.5 + 4.0]  # 1, 2.5, 5.25: the return runs on along time
    out = norm(REWARDS)
    np.testing.assert_allclose(out.ravel(), [1.0, 2.0, 4.0] / np.std(returns), rtol=1e-3)


def test_reward_scheme_divides_by_the_running_std_of_the_rewards():
    norm = make_normalizer("reward", n_envs=1, gamma=0.5)  # gamma plays no part
    assert isinstance(norm, RewardStdNormalizer)
    np.testing.assert_allclose(norm(REWARDS).ravel(), [1.0, 2.0, 4.0] / np.std([1.0, 2.0, 4.0]), rtol=1e-6)
    # The next batch updates the same running moments: now over {1, 2, 4, 4}.
    np.testing.assert_allclose(norm(np.array([[4.0]])).ravel(), [4.0 / np.std([1.0, 2.0, 4.0, 4.0])], rtol=1e-6)


def test_reward_scheme_leaves_a_single_or_constant_reward_alone():
    # No spread: the divisor stays 1 rather than dividing by a prior's tiny variance or by zero.
    assert RewardStdNormalizer()(np.array([[5.0]])).tolist() == [[5.0]]
    norm = RewardStdNormalizer()
    for _ in range(3):
        assert norm(np.full((4, 2), 3.0)).tolist() == [[3.0, 3.0]] * 4


def test_standardize_scheme_follows_deir_moving_averages():
    norm = make_normalizer("standardize", n_envs=1)
    assert isinstance(norm, RewardStandardizer) and norm.momentum == 0.9
    # Per call (a rollout): mean <- 0.9 * 0 + 0.1 * mean(r); var <- 0.9 * 1 + 0.1 * mean((r - new mean)^2).
    mean = 0.1 * (7.0 / 3.0)
    var = 0.9 + 0.1 * ((1 - mean) ** 2 + (2 - mean) ** 2 + (4 - mean) ** 2) / 3
    np.testing.assert_allclose(norm(REWARDS).ravel(), (np.array([1.0, 2.0, 4.0]) - mean) / np.sqrt(var), rtol=1e-5)
    mean2 = 0.9 * mean + 0.1 * 4.0
    var2 = 0.9 * var + 0.1 * (4.0 - mean2) ** 2
    np.testing.assert_allclose(norm(np.array([[4.0]])).ravel(), [(4.0 - mean2) / np.sqrt(var2)], rtol=1e-5)
    assert norm(np.array([[0.0]]), update=False)[0, 0] < 0  # below-average novelty becomes a cost


@pytest.mark.parametrize("scheme", ["return", "reward", "standardize"])
def test_one_env_constant_bonus_stays_finite(scheme):
    norm = make_normalizer(scheme, n_envs=1, gamma=0.99)
    for _ in range(300):  # long enough for the standardizer's variance to decay towards 0
        out = norm(np.array([[0.3]], dtype=np.float32))
        assert np.all(np.isfinite(out))
    zero = make_normalizer(scheme, n_envs=1)
    for _ in range(3):
        assert np.all(np.isfinite(zero(np.zeros((1, 1)))))


@pytest.mark.parametrize("scheme", ["return", "reward", "standardize"])
def test_state_dict_round_trip_continues_exactly(scheme):
    rng = np.random.default_rng(0)
    norm = make_normalizer(scheme, n_envs=2, gamma=0.9)
    for _ in range(3):
        norm(rng.random((4, 2)))
    restored = make_normalizer(scheme, n_envs=2, gamma=0.9)
    restored.load_state_dict(norm.state_dict())
    batch = rng.random((4, 2))
    np.testing.assert_array_equal(restored(batch), norm(batch))


def test_booleans_map_to_schemes_and_none_builds_nothing():
    assert normalize_scheme(True) == "return" and normalize_scheme(False) == "none"
    assert normalize_scheme(np.bool_(True)) == "return"
    assert normalize_scheme("STANDARDIZE") == "standardize"
    assert isinstance(make_normalizer(True, n_envs=1), IntrinsicReturnNormalizer)
    assert make_normalizer("none", n_envs=1) is None and make_normalizer(False, n_envs=1) is None


def test_a_wrong_scheme_name_lists_the_choices():
    with pytest.raises(ValueError, match=r"normalize_rewards must be one of 'none', 'return', 'reward', 'standardize'.*got 'rms'"):
        make_normalizer("rms", n_envs=1)
    with pytest.raises(ValueError, match="got 1"):
        normalize_scheme(1)  # type: ignore[arg-type]





def test_normalize_floors_the_std():
    rms = RunningMeanStd(shape=(2,))
    rms.update(th.full((500, 2), 3.0, dtype=th.float64))  # constant: the prior (mean 0, var 1, count 1e-4) is washed out
    x = th.tensor([[3.5, 2.0]], dtype=th.float64)
    np.testing.assert_allclose(rms.normalize(x, min_std=0.05).numpy(), [[10.0, -20.0]], rtol=1e-5)
    np.testing.assert_allclose(rms.normalize(x, clip=15.0, min_std=0.05).numpy(), [[10.0, -15.0]], rtol=1e-5)
    assert float(rms.normalize(x).abs().max()) > 700  # without a floor: divided by the std left, about 1.4e-3


def test_observation_normalizer_reads_a_change_of_a_constant_element_at_most_d_over_min_std():
    norm = ObservationNormalizer(spaces.Box(-1.0, 1.0, (3,)), clip=None, min_std=0.02)
    norm.update(th.tensor([[0.2, -0.1, 0.0]]).repeat(1000, 1))
    out = norm(th.tensor([[0.3, -0.1, -0.5]]))
    np.testing.assert_allclose(out.numpy(), [[0.1 / 0.02, 0.0, -0.5 / 0.02]], rtol=1e-4, atol=1e-5)
    with pytest.raises(ValueError, match="min_std must be >= 0, got -1"):
        ObservationNormalizer(spaces.Box(-1.0, 1.0, (3,)), min_std=-1)


def test_disagreement_after_a_constant_stream_stays_bounded():
    bonus = small_bonus("disagreement")
    ordinary = box_batch(64, seed=7)
    fresh = bonus.compute(ordinary)
    constant = box_batch(64)
    constant.observations[:] = 0.3
    constant.next_observations[:] = 0.3
    for _ in range(10):
        bonus.update(constant)  # the feature statistics see one feature vector 640 times
    # Each standardised feature is (phi - mean) / max(std, DEFAULT_MIN_STD): at most |phi - mean| / 0.01 (the
    # old std of about 1e-4 made it 100 times that, and the bonus of ordinary data read 4.4e3 here).
    with th.no_grad():
        raw = bonus.encoder(bonus._obs(ordinary.observations)).double()
    bound = (raw - bonus.feature_stats.mean).abs() / DEFAULT_MIN_STD
    assert bool((bonus._features(ordinary.observations).abs() <= bound.float() + 1e-4).all())
    after = bonus.compute(ordinary)
    # A measured 8.2 (fresh: 0.15). The ensemble's variance grows with the square of its inputs' scale, which
    # the floor caps 100 times below the unfloored one: up to 1e4 times smaller, so the old 4.4e3 would read
    # under 1 for an ensemble linear in its inputs; 100 leaves room for its ReLU layers and its own training.
    assert np.isfinite(after).all() and after.max() < 100.0 and fresh.max() < 1.0


def test_weighted_update_equals_repeating_each_row_its_weight_times():
    rows = th.tensor([[[1.0, -2.0]], [[4.0, 0.5]], [[-3.0, 7.0]]])  # (3, 1, 2): a multi-dimensional sample
    weights = th.tensor([3, 0, 2])
    weighted, repeated = RunningMeanStd(shape=(1, 2)), RunningMeanStd(shape=(1, 2))
    for rms in (weighted, repeated):
        rms.update(th.tensor([[[0.5, 0.5]], [[1.5, -0.5]]]))  # earlier statistics to combine with
    weighted.update(rows, weights=weights)
    repeated.update(rows.repeat_interleave(weights, dim=0))
    for name in ("mean", "var", "count"):
        th.testing.assert_close(getattr(weighted, name), getattr(repeated, name), rtol=1e-12, atol=1e-12)
    # by hand: 0.5, 1.5, 1, 1, 1, -3, -3 (first element; pseudo-count 1e-4 of mean 0 and var 1 aside)
    assert weighted.count.item() == pytest.approx(7.0001)
    assert weighted.mean[0, 0].item() == pytest.approx(-1.0 / 7.0001, rel=1e-6)
