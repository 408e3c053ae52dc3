"""IntrinsicReplayBuffer and the callback's recompute_replay: each sampled transition pays the bonus of now."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3 import DQN, PPO
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.env_util import make_vec_env

import sb3_intrinsic as si
from sb3_intrinsic.integrations.replay import IntrinsicReplayBuffer
from tests.envs import CounterEnv

COEF, BETA = 0.5, 2.0


def counter_dqn(n_envs: int = 1, **kwargs) -> DQN:
    # Observation = steps taken in the episode (Discrete 16); action 1 at t >= 2 ends it; reward 1 or 0.25.
    env = make_vec_env(lambda: gym.wrappers.TimeLimit(CounterEnv(terminate_at=2), 5), n_envs=n_envs, seed=0)
    return DQN("MlpPolicy", env, learning_starts=10**6, train_freq=4, buffer_size=1000, seed=0,
               replay_buffer_class=IntrinsicReplayBuffer, **kwargs)  # fmt: skip


def recompute_callback(**kwargs) -> si.IntrinsicRewardCallback:
    return si.IntrinsicRewardCallback("count", coef=COEF, bonus_kwargs={"beta": BETA}, recompute_replay=True,
                                      **kwargs)  # fmt: skip


@pytest.mark.parametrize("n_envs", [1, 2])
def test_sampled_rewards_are_extrinsic_plus_the_bonus_of_the_counts_now(n_envs):
    model = counter_dqn(n_envs)
    model.learn(24, callback=recompute_callback())
    rb = model.replay_buffer
    n = rb.pos
    actions, next_obs = rb.actions[:n, :, 0], rb.next_observations[:n, :, 0]
    # The stored rewards are the env's alone: 1 for action 1, 0.25 for action 0.
    np.testing.assert_array_equal(rb.rewards[:n], np.where(actions == 1, 1.0, 0.25))
    # Every stored s' counted by hand over the whole buffer; a sample pays r_ext + 0.5 * 2 / sqrt(N(s')).
    values, counts = np.unique(next_obs, return_counts=True)
    n_now = counts[np.searchsorted(values, next_obs)]
    rows = np.arange(n)
    np.random.seed(3)
    samples = rb._get_samples(rows)
    np.random.seed(3)
    envs = np.random.randint(0, n_envs, size=n)  # the env SB3 drew for each row
    expected = np.where(actions == 1, 1.0, 0.25) + COEF * BETA / np.sqrt(n_now)
    np.testing.assert_allclose(samples.rewards.numpy().reshape(-1), expected[rows, envs], rtol=1e-6)
    np.testing.assert_array_equal(rb.rewards[:n], np.where(actions == 1, 1.0, 0.25))  # still untouched


def test_a_transition_replayed_after_more_visits_pays_less():
    model = counter_dqn()
    callback = recompute_callback()
    model.learn(8, callback=callback)
    rb = model.replay_buffer
    first = rb.next_observations[0, 0, 0]  # s' of the very first transition: state 1
    assert first == 1
    visits_then = int((rb.next_observations[: rb.pos, 0, 0] == first).sum())
    before = float(rb._get_samples(np.array([0])).rewards)
    model.learn(40, callback=callback, reset_num_timesteps=False)
    visits_now = int((rb.next_observations[: rb.pos, 0, 0] == first).sum())
    after = float(rb._get_samples(np.array([0])).rewards)
    extrinsic = float(rb.rewards[0, 0])
    assert visits_now > visits_then >= 1
    assert before == pytest.approx(extrinsic + COEF * BETA / np.sqrt(visits_then), rel=1e-6)
    assert after == pytest.approx(extrinsic + COEF * BETA / np.sqrt(visits_now), rel=1e-6)


def test_without_relabel_the_buffer_samples_as_sb3s():
    model = counter_dqn()
    model.learn(12, callback=recompute_callback())
    rb = model.replay_buffer
    plain = ReplayBuffer(rb.buffer_size, rb.observation_space, rb.action_space, device="cpu", n_envs=rb.n_envs)
    for name in ("observations", "next_observations", "actions", "rewards", "dones", "timeouts"):
        setattr(plain, name, getattr(rb, name).copy())
    rb.relabel = None
    rows = np.array([0, 3, 3, 7])
    np.random.seed(5)
    ours = rb._get_samples(rows)
    np.random.seed(5)
    theirs = plain._get_samples(rows)
    for a, b in zip(ours, theirs):
        assert (a is None) == (b is None)
        if a is not None:
            np.testing.assert_array_equal(a.numpy(), b.numpy())


def test_recompute_replay_refuses_what_it_cannot_do():
    with pytest.raises(ValueError, match="needs replay_buffer_class=IntrinsicReplayBuffer on the algorithm, got ReplayBuffer"):
        env = make_vec_env(lambda: CounterEnv(), n_envs=1, seed=0)
        DQN("MlpPolicy", env, learning_starts=10**6, buffer_size=100).learn(4, callback=recompute_callback())
    with pytest.raises(ValueError, match="needs a lifelong count bonus"):
        counter_dqn().learn(4, callback=si.IntrinsicRewardCallback("count", bonus_kwargs={"episodic": True},
                                                                    recompute_replay=True))  # fmt: skip
    with pytest.raises(ValueError, match="needs normalize_rewards='none', got 'return'"):
        counter_dqn().learn(4, callback=recompute_callback(normalize_rewards="return"))
    with pytest.raises(ValueError, match="needs no clip_rewards, got 1.0"):
        counter_dqn().learn(4, callback=recompute_callback(clip_rewards=1.0))
    with pytest.raises(ValueError, match="is off-policy only"):
        PPO("MlpPolicy", make_vec_env(lambda: CounterEnv(), n_envs=1), n_steps=8, batch_size=8).learn(
            8, callback=recompute_callback()
        )
