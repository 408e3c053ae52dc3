"""PseudoCountBonus: N_hat = rho (1 - rho') / (rho' - rho) of a factorised categorical model, beta / sqrt(N_hat + 0.01)."""

import io

import numpy as np
import pytest
from gymnasium import spaces

from sb3_intrinsic import make_bonus
from sb3_intrinsic.batch import TransitionBatch
from sb3_intrinsic.bonuses.pseudo_count import PseudoCountBonus, column_occurrence_rank
from tests.learned_checks import MINIGRID, OBSERVATION_SPACES, assert_state_equal, check_runs_everywhere, random_batch

ACT = spaces.Discrete(2)


def _batch(next_obs, env_indices=None):
    next_obs = np.asarray(next_obs)
    n = len(next_obs)
    envs = np.zeros(n, int) if env_indices is None else np.asarray(env_indices)
    return TransitionBatch(next_obs, np.zeros(n, int), next_obs, np.zeros(n, bool), np.zeros(n, bool), envs)


def test_discrete_pseudo_count_is_count_plus_prior():
    # One categorical: rho = (c + a)/(n + K a), rho' = (c + 1 + a)/(n + 1 + K a) give N_hat = c + a exactly.
    bonus = PseudoCountBonus(spaces.Discrete(3), ACT, beta=2.0, prior=1.0)
    batch = _batch([0, 0, 1, 0, 2])  # counts before each visit: 0, 1, 0, 2, 0
    n_hat, _ = bonus.pseudo_counts(batch.next_observations)
    np.testing.assert_allclose(n_hat, [1.0, 2.0, 1.0, 3.0, 1.0], rtol=1e-9)
    np.testing.assert_allclose(bonus.compute(batch), 2.0 / np.sqrt(np.array([1.01, 2.01, 1.01, 3.01, 1.01])), rtol=1e-6)
    bonus.update(batch)
    np.testing.assert_allclose(bonus.pseudo_counts(np.array([0]))[0], [4.0], rtol=1e-9)  # 3 visits + prior


def test_factorised_model_by_hand():
    # MultiDiscrete([2, 2]), prior 1. Row 1, (0, 0), empty model: rho = 1/2 * 1/2, rho' = 2/3 * 2/3, so
    # N_hat = (1/4)(5/9) / (4/9 - 1/4) = 5/7. Row 2, (0, 1), after (0, 0): rho = 2/3 * 1/3 = 2/9,
    # rho' = 3/4 * 2/4 = 3/8, N_hat = (2/9)(5/8) / (3/8 - 2/9) = 10/11.
    bonus = PseudoCountBonus(spaces.MultiDiscrete([2, 2]), ACT, beta=1.0, prior=1.0)
    batch = _batch([[0, 0], [0, 1]])
    np.testing.assert_allclose(bonus.pseudo_counts(batch.next_observations)[0], [5 / 7, 10 / 11], rtol=1e-9)
    np.testing.assert_allclose(bonus.compute(batch), 1.0 / np.sqrt(np.array([5 / 7, 10 / 11]) + 0.01), rtol=1e-6)


def test_bellemare_formula_against_the_chapters():
    # With a near-empirical model (tiny prior) Bellemare's N_hat is the count; the chapter's rho/(1-rho) n is not.
    bonus = PseudoCountBonus(spaces.Discrete(2), ACT, prior=1e-9)
    bonus.update(_batch([0] * 8 + [1] * 2))
    n_hat = bonus.pseudo_counts(np.array([0]))[0][0]
    assert n_hat == pytest.approx(8.0, rel=1e-6)
    rho = 8 / 10
    assert rho / (1 - rho) * 10 == pytest.approx(40.0)  # the chapter's formula counts a frequent state 5 times over


def test_batch_equals_one_observation_at_a_time():
    rng = np.random.default_rng(0)
    grids = np.stack([rng.integers(0, k, (30, 7, 7)) for k in (11, 6, 3)], axis=-1).astype(np.uint8)
    grids[10:20] = grids[0]  # repeats inside the batch
    one_by_one = PseudoCountBonus(MINIGRID, ACT, beta=0.5, prior=0.3)
    expected = []
    for i in range(len(grids)):
        row = _batch(grids[i : i + 1])
        expected.append(one_by_one.compute(row)[0])
        one_by_one.update(row)
    batched = PseudoCountBonus(MINIGRID, ACT, beta=0.5, prior=0.3)
    np.testing.assert_allclose(batched.compute(_batch(grids)), expected, rtol=1e-5)
    batched.update(_batch(grids))
    assert_state_equal(batched.state_dict(), one_by_one.state_dict())


def test_bonus_falls_on_a_state_seen_often():
    rng = np.random.default_rng(1)
    seen = np.stack([rng.integers(0, k, (1, 7, 7)) for k in (11, 6, 3)], axis=-1).astype(np.uint8)
    unseen = seen.copy()
    unseen[0, :3, :3, 0] = (unseen[0, :3, :3, 0] + 1) % 11  # nine cells differ
    bonus = PseudoCountBonus(MINIGRID, ACT)
    first = bonus.compute(_batch(seen))[0]
    for _ in range(5):
        bonus.update(_batch(np.repeat(seen, 20, axis=0)))
    after_seen, after_unseen = bonus.compute(_batch(seen))[0], bonus.compute(_batch(unseen))[0]
    assert after_seen < 0.2 * first
    assert after_unseen > 3 * after_seen


def test_column_occurrence_rank_matches_a_loop():
    rng = np.random.default_rng(2)
    symbols = rng.integers(0, 3, (40, 5)).astype(np.uint16)
    expected = np.array([[np.sum(symbols[:i, j] == symbols[i, j]) for j in range(5)] for i in range(40)])
    np.testing.assert_array_equal(column_occurrence_rank(symbols), expected)


def _plain_pseudo_counts(bonus: PseudoCountBonus, observations) -> tuple[np.ndarray, np.ndarray]:
    """N_hat and PG with one term per position and row, no grouping: the formula as written."""
    sym = bonus.symbols(observations)
    counts = bonus.symbol_counts[bonus.offsets + sym.astype(np.int64)] + column_occurrence_rank(sym)
    seen = (bonus.n_observations + np.arange(len(sym), dtype=np.float64))[:, None]
    a, k_a = bonus.prior, bonus.sizes * bonus.prior
    gain = (np.log1p(1.0 / (counts + a)) - np.log1p(1.0 / (seen + k_a))).sum(axis=1)
    log_recoding = (np.log(counts + 1.0 + a) - np.log(seen + 1.0 + k_a)).sum(axis=1)
    return -np.expm1(log_recoding) / np.expm1(gain), gain


@pytest.mark.parametrize("space", ["minigrid", "flat"])
def test_positions_constant_in_a_batch_are_summed_per_distinct_count(space):
    # The fast path groups the positions that hold one symbol in every row of the batch; it must give the
    # formula's values. Batches mix constant positions (a quarter of them, and the whole tail of the flat vector,
    # like FlatObsWrapper's mission) with varying ones, on a model that has already seen some of them.
    rng = np.random.default_rng(3)
    if space == "minigrid":
        obs_space = MINIGRID
        draw = lambda n: np.stack([rng.integers(0, k, (n, 7, 7)) for k in (11, 6, 3)], axis=-1).astype(np.uint8)  # noqa: E731
    else:
        obs_space = spaces.Box(0, 10, (300,), np.uint8)
        draw = lambda n: np.concatenate([rng.integers(0, 11, (n, 100)), np.zeros((n, 200), int)], axis=1).astype(np.uint8)  # noqa: E731
    bonus = PseudoCountBonus(obs_space, ACT, beta=0.5, prior=0.3)
    for _ in range(3):
        obs = draw(64)
        flat = obs.reshape(64, -1)
        flat[:, : flat.shape[1] // 4] = flat[0, : flat.shape[1] // 4]  # constant within this batch
        n_hat, gain = bonus.pseudo_counts(obs)
        expected_n_hat, expected_gain = _plain_pseudo_counts(bonus, obs)
        np.testing.assert_allclose(gain, expected_gain, rtol=1e-9)
        np.testing.assert_allclose(n_hat, expected_n_hat, rtol=1e-7)
        assert (n_hat > 0).all() and np.isfinite(n_hat).all()
        batch = _batch(obs)
        np.testing.assert_allclose(bonus.compute(batch), 0.5 / np.sqrt(expected_n_hat + 0.01), rtol=1e-6)
        bonus.update(batch)  # reuses compute's symbols of this batch object
    assert bonus.n_observations == 3 * 64
    # A batch in which every position is constant: every row the same observation, counted row after row.
    same = np.repeat(draw(1), 5, axis=0)
    np.testing.assert_allclose(bonus.pseudo_counts(same)[0], _plain_pseudo_counts(bonus, same)[0], rtol=1e-7)
    assert bonus.pseudo_counts(same[:0])[0].shape == (0,)


def test_symbols_of_images_boxes_and_dicts():
    image = PseudoCountBonus(spaces.Box(0, 255, (84, 84, 3), np.uint8), ACT, levels=4, image_size=42)
    assert image.symbols(np.full((1, 84, 84, 3), 200, np.uint8)).tolist() == [[3] * 42 * 42]  # 200 * 4 // 256
    box = PseudoCountBonus(
        spaces.Box(np.array([0.0, -np.inf], np.float32), np.array([1.0, np.inf], np.float32)), ACT, levels=4
    )
    # 0.3 of [0, 1] is bin 1; an unbounded 1.0 squashes to 0.5 in (-1, 1), i.e. 0.75 of the way: bin 3
    assert box.symbols(np.array([[0.3, 1.0]])).tolist() == [[1, 3]]
    both = PseudoCountBonus(spaces.Dict({"a": spaces.Discrete(3), "b": spaces.MultiBinary(2)}), ACT)
    assert both.symbols({"a": np.array([2]), "b": np.array([[1, 0]])}).tolist() == [[2, 1, 0]]
    assert both.sizes.tolist() == [3, 2, 2]


@pytest.mark.parametrize("name, space", OBSERVATION_SPACES, ids=[n for n, _ in OBSERVATION_SPACES])
def test_runs_on_every_observation_space(name, space):
    bonus = make_bonus("pseudo_count", space, ACT, beta=0.7)
    check_runs_everywhere(bonus, random_batch(space, ACT, 24), {"pseudo_count/n_observations"})


def test_save_load_round_trip():
    batch = random_batch(MINIGRID, ACT, 32)
    trained = PseudoCountBonus(MINIGRID, ACT, beta=0.3)
    trained.update(batch)
    buffer = io.BytesIO()
    trained.save(buffer)
    buffer.seek(0)
    fresh = PseudoCountBonus(MINIGRID, ACT, beta=0.3)
    assert not np.array_equal(fresh.compute(batch), trained.compute(batch))
    fresh.load(buffer)
    assert_state_equal(trained.state_dict(), fresh.state_dict())
    np.testing.assert_array_equal(fresh.compute(batch), trained.compute(batch))


@pytest.mark.parametrize(
    "kwargs, message",
    [({"beta": 0.0}, "beta must be > 0, got 0.0"), ({"levels": 1}, "got 1"), ({"prior": -1.0}, "got -1.0")],
)
def test_arguments_are_checked(kwargs, message):
    with pytest.raises(ValueError, match=message):
        PseudoCountBonus(spaces.Discrete(3), ACT, **kwargs)
