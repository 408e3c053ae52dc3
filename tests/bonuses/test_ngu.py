"""NGUBonus: k-NN episodic novelty with the paper's kernel, times a clipped lifelong RND multiplier."""

import numpy as np
import pytest
import torch as th
from gymnasium import spaces

from sb3_intrinsic import make_bonus
from sb3_intrinsic.batch import TransitionBatch, episode_segments
from sb3_intrinsic.bonuses.ngu import NGUBonus
from tests.learned_checks import (
    OBSERVATION_SPACES,
    check_round_trip,
    check_runs_everywhere,
    check_seeding,
    random_batch,
)

th.set_num_threads(1)

ACT = spaces.Discrete(3)
RND = dict(features_dim=8, hidden_dim=16)
SMALL = dict(features_dim=8, hidden_dim=16, rnd_kwargs=RND, min_train_size=1)
KEYS = {"ngu/inverse_loss", "ngu/inverse_accuracy", "rnd/predictor_loss", "rnd/update_fraction"}


def _identity(dim: int = 1, **kwargs) -> NGUBonus:
    space = spaces.Box(-50.0, 50.0, (dim,), np.float32)
    bonus = NGUBonus(space, ACT, features_dim=dim, rnd_kwargs=RND, **{"min_train_size": 1, **kwargs})
    bonus.model.encoder = th.nn.Identity()  # f(s) = s: distances are read off the numbers
    return bonus


def _batch(next_obs, envs=None, dones=None, first=0.0):
    """Transitions whose ``s`` is the previous ``s'`` of the env, and ``first`` where none precedes in the batch."""
    next_obs = np.asarray(next_obs, np.float32).reshape(len(next_obs), -1)
    n = len(next_obs)
    envs = np.zeros(n, int) if envs is None else np.asarray(envs)
    dones = np.zeros(n, bool) if dones is None else np.asarray(dones)
    obs = np.full_like(next_obs, first)
    last: dict[int, int] = {}
    for i, env in enumerate(envs):  # test code: a loop is clearest
        if int(env) in last and not dones[last[int(env)]]:
            obs[i] = next_obs[last[int(env)]]
        last[int(env)] = i
    return TransitionBatch(obs, np.zeros(n, int), next_obs, dones, np.zeros(n, bool), envs)


def _kernel_reward(d2, mean, eps=1e-4, xi=8e-3, c=1e-3, s_m=8.0):
    kernel = eps / (np.maximum(np.asarray(d2) / mean - xi, 0.0) + eps)
    s = np.sqrt(kernel.sum()) + c
    return 0.0 if s > s_m else 1.0 / s


def test_episodic_reward_by_hand():
    bonus = _identity(k=2, cluster_distance=0.1, kernel_epsilon=0.01, c=0.5)
    # s_0 = 1 seeds the memory, then states 0, 2, 3, 0. Before k = 2 states exist, the ones there count.
    # Step 1 (0): d^2 = 1 (to s_0); d_m^2 = 1. Step 2 (2): d^2 = 1, 4; d_m^2 = 6/3 = 2.
    # Step 3 (3): d^2 = 1 (to 2), 4 (to 1); d_m^2 = 11/5. Step 4 (0): d^2 = 0, 1; d_m^2 = 12/7.
    kw = dict(eps=0.01, xi=0.1, c=0.5)
    expected = [_kernel_reward([1], 1.0, **kw), _kernel_reward([1, 4], 2.0, **kw),
                _kernel_reward([1, 4], 2.2, **kw), _kernel_reward([0, 1], 12 / 7, **kw)]  # fmt: skip
    # In numbers: step 1: K = 0.01/(1 - 0.1 + 0.01) = 0.0110, 1/(sqrt(K) + 0.5) = 1.6534;
    # step 4: 0 clusters to 0 (K = 1), K = 0.01/(7/12 - 0.1 + 0.01) = 0.0203, 1/(sqrt(1.0203) + 0.5) = 0.6622
    np.testing.assert_allclose([expected[0], expected[3]], [1.6534, 0.6622], atol=1e-4)
    np.testing.assert_allclose(bonus.episodic_rewards(_batch([0, 2, 3, 0], first=1.0)), expected, rtol=1e-5)


def test_every_step_pays_including_the_first_k_and_s0_is_in_the_memory():
    bonus = _identity(dim=2)  # the defaults: k = 10, eps = 1e-4
    rng = np.random.default_rng(0)
    points = rng.normal(0, 3, (15, 2)).astype(np.float32)
    points[0] = [3.0, 4.0]
    rewards = bonus.episodic_rewards(_batch(points, first=0.0))  # s_0 = (0, 0)
    assert np.all(np.isfinite(rewards)) and np.all(rewards > 0), rewards  # the old rule paid 0 for 10 steps
    # Step 1 has one neighbour, s_0, at d^2 = 25 = d_m^2: K = 1e-4/(1 - 0.008 + 1e-4)
    assert rewards[0] == pytest.approx(_kernel_reward([25.0], 25.0), rel=1e-5)
    bonus.update(_batch(points, first=0.0))
    assert bonus.memory[0][0].tolist() == [0.0, 0.0] and len(bonus.memory[0]) == 16  # s_0, then 15 s'


def _reference(batches, k, capacity, eps=1e-4, xi=8e-3, c=1e-3, s_m=8.0):
    """Algorithm 1 of the paper, one row at a time, with a list per env as memory."""
    memory: dict[int, list[np.ndarray]] = {}
    total, count = 0.0, 0
    out = []
    for batch in batches:
        rewards = []
        rows = zip(batch.observations.astype(np.float64), batch.next_observations.astype(np.float64),
                   batch.env_indices, batch.dones)  # fmt: skip
        for x, y, env, done in rows:
            mem = memory.setdefault(int(env), [])
            if not mem:  # an episode starts: its first observation seeds the memory
                mem.append(x)
            d2 = np.sort([np.sum((y - m) ** 2) for m in mem])[:k]  # the neighbours there are, up to k
            total, count = total + d2.sum(), count + len(d2)
            rewards.append(_kernel_reward(d2, total / count, eps, xi, c, s_m) if total > 0 else 1 / (len(d2) ** 0.5 + c))
            mem.append(y)
            del mem[:-capacity]
            if done:
                memory[int(env)] = []
        out.append(np.array(rewards))
    return out


def test_matches_algorithm_1_across_envs_episode_ends_and_batches():
    rng = np.random.default_rng(0)
    bonus = _identity(dim=2, k=3, memory_capacity=5)
    batches = []
    for _ in range(3):
        n = 60
        # A few distinct points, so that revisits (distance 0) and the clustering both occur.
        points = rng.integers(-2, 3, (n, 2)).astype(np.float32)
        batches.append(_batch(points, envs=np.tile(np.arange(3), n // 3), dones=rng.random(n) < 0.08))
    for batch, want in zip(batches, _reference(batches, k=3, capacity=5)):
        np.testing.assert_allclose(bonus.episodic_rewards(batch), want, rtol=1e-4, atol=1e-6)
        bonus.update(batch)
    assert all(len(m) <= 5 for m in bonus.memory)


def test_episode_end_and_reset_clear_only_that_envs_memory():
    bonus = _identity(k=1)
    bonus.update(_batch([0, 0, 5, 5], envs=[0, 1, 0, 1], dones=[False, False, True, False], first=9.0))
    assert [len(m) for m in bonus.memory] == [0, 3]  # env 0's episode ended; env 1 runs on: s_0, 0, 5
    probe = _batch([5, 9], envs=[0, 1], first=5.0)
    rewards = bonus.episodic_rewards(probe)
    # env 0 starts afresh from s_0 = 5: a revisit of it, K = 1; env 1 revisits its s_0 = 9: K = 1
    np.testing.assert_allclose(rewards, [1 / (1 + 1e-3)] * 2, rtol=1e-6)
    bonus.reset([1])
    assert [len(m) for m in bonus.memory] == [0, 0]
    probe = _batch([5, 9], envs=[0, 1], first=7.0)  # both start afresh from s_0 = 7: d^2 = 4 each
    rewards = bonus.episodic_rewards(probe)
    assert np.all((rewards > 1.5) & (rewards < 1 / 1e-3)), rewards  # far from a revisit, finite


def test_lifelong_modulator_by_hand():
    bonus = _identity(max_modulation=3.0)
    errors = {0.0: 1.0, 1.0: 5.0, 2.0: 13.0, 3.0: 0.0}
    bonus.rnd.novelty = lambda obs: np.array([errors[float(o[0])] for o in obs], np.float32)
    with th.no_grad():  # running error statistics: mean 3, std 2
        bonus.error_stats.mean.fill_(3.0)
        bonus.error_stats.var.fill_(4.0)
    # alpha = 1 + (err - 3)/2 = 0, 2, 6, -0.5, clipped to [1, 3]
    np.testing.assert_allclose(bonus.lifelong_modulator(_batch([0, 1, 2, 3])), [1.0, 2.0, 3.0, 1.0], rtol=1e-6)
    episodic = bonus.episodic_rewards(_batch([0, 1, 2, 3]))
    np.testing.assert_allclose(bonus.compute(_batch([0, 1, 2, 3])), episodic * [1.0, 2.0, 3.0, 1.0], rtol=1e-6)


def test_error_statistics_follow_the_rnd_errors_seen_in_update():
    bonus = _identity()
    bonus.rnd.novelty = lambda obs: np.asarray(obs, np.float32).reshape(-1) * 2.0
    bonus.update(_batch([1.0, 2.0, 3.0]))  # errors 2, 4, 6
    assert float(bonus.error_stats.mean) == pytest.approx(4.0, rel=1e-4)
    assert float(bonus.error_stats.var) == pytest.approx(8 / 3, rel=1e-3)


def test_bonus_falls_on_states_seen_often():
    space = spaces.Box(-1.0, 1.0, (3,), np.float32)
    rng = np.random.default_rng(0)
    bonus = NGUBonus(
        space, ACT, k=2, features_dim=8, hidden_dim=16, min_train_size=32,
        rnd_kwargs=dict(lr=3e-3, update_proportion=1.0, **RND),
    )  # fmt: skip
    # Episodic: a revisit has a neighbour at distance 0 (K = 1): it pays at most 1, far below a new state.
    points = rng.uniform(-1, 1, (6, 3)).astype(np.float32)
    rewards = bonus.episodic_rewards(_batch(np.concatenate([points, points[:1]])))
    assert rewards[-1] <= 1.0 and rewards[-1] < 0.2 * rewards[2:-1].min()
    # Lifelong: once RND has learnt a state, alpha drops to 1 there while an unseen state keeps alpha > 1.
    seen, unseen = points[:1], -points[1:2]
    for _ in range(40):
        bonus.update(_batch(np.repeat(seen, 32, axis=0), envs=np.arange(32) % 4, dones=np.arange(32) % 8 == 7))
    assert bonus.lifelong_modulator(_batch(seen))[0] == pytest.approx(1.0)
    assert bonus.lifelong_modulator(_batch(unseen))[0] > 1.5


@pytest.mark.parametrize("name, space", OBSERVATION_SPACES, ids=[n for n, _ in OBSERVATION_SPACES])
def test_runs_on_every_observation_space(name, space):
    bonus = make_bonus("ngu", space, ACT, k=2, memory_capacity=8, **SMALL)
    check_runs_everywhere(bonus, random_batch(space, ACT, 16), KEYS)


def test_save_load_round_trip_and_seeding():
    space = spaces.Box(-1.0, 1.0, (3,), np.float32)
    make = lambda seed: NGUBonus(space, ACT, k=2, seed=seed, **SMALL)  # noqa: E731
    check_round_trip(make, random_batch(space, ACT, 32))
    check_seeding(make)


@pytest.mark.parametrize(
    "kwargs, message",
    [({"k": 0}, "k must be >= 1, got 0"), ({"max_modulation": 0.5}, "got 0.5"), ({"memory_capacity": 3}, "got 3")],
)
def test_arguments_are_checked(kwargs, message):
    with pytest.raises(ValueError, match=message):
        NGUBonus(spaces.Discrete(3), ACT, **kwargs)


def test_step_by_step_updates_match_one_batch():
    # A wrapper computes and updates every step; the memory must follow, so the rewards equal one big batch's.
    rng = np.random.default_rng(3)
    batch = _batch(rng.integers(-2, 3, (24, 2)), envs=np.tile(np.arange(3), 8), dones=rng.random(24) < 0.1)
    whole = _identity(dim=2, k=2).episodic_rewards(batch)
    stepwise = _identity(dim=2, k=2, min_train_size=10)
    parts = []
    for t in range(8):
        step = batch[np.arange(3 * t, 3 * t + 3)]
        parts.append(stepwise.episodic_rewards(step))
        stepwise.update(step)
    np.testing.assert_allclose(np.concatenate(parts), whole, rtol=1e-5)


def test_networks_train_only_once_min_train_size_rows_came():
    space = spaces.Box(-1.0, 1.0, (3,), np.float32)
    bonus = NGUBonus(space, ACT, k=2, features_dim=8, hidden_dim=16, rnd_kwargs=RND, min_train_size=20)
    weights = [p.clone() for p in bonus.model.parameters()]
    assert bonus.update(random_batch(space, ACT, 16, seed=1)) == {}
    assert all(th.equal(a, b) for a, b in zip(weights, bonus.model.parameters()))
    assert sum(len(m) for m in bonus.memory) > 0  # the episodes advanced all the same
    assert set(bonus.update(random_batch(space, ACT, 16, seed=2))) == KEYS  # 32 queued rows: train on them
    assert not all(th.equal(a, b) for a, b in zip(weights, bonus.model.parameters()))
    assert len(bonus.pending) == 0


def test_distance_floor_by_hand():
    # s_0 = 2, then 2, 2, 2 (three exact revisits, d^2 = 0) and 3 (d^2 = 1 to its nearest). At row 4:
    # d_m^2 = (0 + 0 + 0 + 1) / 4 = 0.25, m_2 = (4 + 4 + 4 + 9) / 4 = 5.25, floor 0.1 * 5.25 = 0.525 > 0.25.
    batch = _batch([2, 2, 2, 3], first=2.0)
    kw = dict(eps=0.01, xi=0.1)
    floored = _identity(k=1, kernel_epsilon=0.01, cluster_distance=0.1, distance_floor=0.1).episodic_rewards(batch)
    plain = _identity(k=1, kernel_epsilon=0.01, cluster_distance=0.1, distance_floor=0.0).episodic_rewards(batch)
    # Revisits pay 1/(1 + c) either way; row 4: K = 0.01/(1/0.525 - 0.1 + 0.01) = 0.005510, 1/(sqrt(K) + 1e-3)
    # = 13.29 with the floor, against K = 0.01/(4 - 0.1 + 0.01), 19.39 without.
    np.testing.assert_allclose(floored, [1 / 1.001] * 3 + [_kernel_reward([1.0], 0.525, **kw)], rtol=1e-5)
    np.testing.assert_allclose(plain, [1 / 1.001] * 3 + [_kernel_reward([1.0], 0.25, **kw)], rtol=1e-5)
    np.testing.assert_allclose([floored[3], plain[3]], [13.29, 19.39], atol=0.01)
    with pytest.raises(ValueError, match="distance_floor must be >= 0, got -0.1"):
        _identity(distance_floor=-0.1)


def test_default_floor_leaves_ordinary_rewards_bit_identical():
    # A fixed random sequence of batches (episode ends, three envs, the networks training in between): the default
    # floor never binds, so every reward equals the unfloored rule's (the rule before the floor) to the bit.
    space = spaces.Box(-1.0, 1.0, (3,), np.float32)
    make = lambda **kw: NGUBonus(space, ACT, k=3, seed=4, **SMALL, **kw)  # noqa: E731
    floored, plain = make(), make(distance_floor=0.0)
    assert floored.distance_floor == 3e-3
    for seed in range(4):
        batch = random_batch(space, ACT, 48, seed=seed)
        np.testing.assert_array_equal(floored.compute(batch), plain.compute(batch))
        floored.update(batch)
        plain.update(batch)
    assert floored.norm_count == 4 * 48 and floored.norm_sum > 0


def test_payout_after_a_constant_stream_is_bounded_by_the_floor():
    # 40 updates on one repeated observation drive d_m^2 towards 0 (every k-NN distance is an exact 0); without
    # the floor, ordinary data afterwards paid several times what a fresh bonus pays on it.
    space = spaces.Box(-1.0, 1.0, (4,), np.float32)
    make = lambda floor: NGUBonus(space, ACT, k=2, seed=1, distance_floor=floor, **SMALL)  # noqa: E731
    ordinary = random_batch(space, ACT, 64, seed=7)
    fresh = make(0.0).episodic_rewards(ordinary).max()
    after, bound = {}, {}
    for floor in (0.0, 3e-3):
        bonus = make(floor)
        constant = random_batch(space, ACT, 64, seed=0)
        constant.observations[:] = 0.3
        constant.next_observations[:] = 0.3
        for _ in range(40):
            bonus.update(constant)
        assert bonus.distance_sum / bonus.distance_count < 1e-5 * bonus.norm_sum / bonus.norm_count
        after[floor] = bonus.episodic_rewards(ordinary)
        # The bound the floor gives, on rows still in the episode of the stored memory: each row's k nearest are no
        # farther than its k-th nearest stored embedding (D), and d_m^2 >= 3e-3 * m_2 >= 3e-3 * norm_sum /
        # (norm_count + 64), so K_i >= eps / (D / floor + eps).
        y = bonus.embed(ordinary.next_observations).double()
        d2 = th.stack([th.cdist(y[i : i + 1], bonus.memory[int(e)].double()).pow(2).kthvalue(2).values[0]
                       for i, e in enumerate(ordinary.env_indices)]).numpy()  # fmt: skip
        low = 3e-3 * bonus.norm_sum / (bonus.norm_count + 64)
        kernel = 1e-4 / (np.maximum(d2 / low - 8e-3, 0) + 1e-4)
        bound[floor] = 1 / (np.sqrt(2 * kernel) + 1e-3)
    first = episode_segments(ordinary) == 0
    assert first.sum() > 20 and np.all(after[3e-3][first] <= bound[3e-3][first] * (1 + 1e-4))
    assert np.any(after[0.0][first] > bound[0.0][first] * 1.5)  # the unfloored rule breaks it
    # Measured: fresh 142, unfloored 777, floored 441 (a third of the way back).
    assert after[0.0].max() > 5 * fresh and after[3e-3].max() < 0.6 * after[0.0].max(), (fresh, after)
