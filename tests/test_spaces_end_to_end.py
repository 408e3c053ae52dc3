"""Every core bonus through the callback on awkward spaces: one env, uint8 images, Dict obs, Box actions."""

from __future__ import annotations

import numpy as np
import pytest
from stable_baselines3 import DQN, PPO, SAC
from stable_baselines3.common.env_util import make_vec_env

import sb3_intrinsic as si
from tests.envs import TinyDictEnv, TinyImageEnv

CORE = ["count", "forward", "icm", "rnd"]
SMALL = {"forward": {"hidden_dim": 32}, "icm": {"features_dim": 16, "hidden_dim": 32}, "rnd": {"features_dim": 16, "hidden_dim": 32}}


def _check(model, callback, n_steps):
    model.learn(n_steps, callback=callback)
    stats = callback.last_stats
    assert stats, "the callback logged nothing"
    assert all(np.isfinite(v) for v in stats.values()), stats
    assert stats["intrinsic/reward_max"] >= stats["intrinsic/reward_mean"] >= 0.0


@pytest.mark.parametrize("bonus", CORE)
def test_ppo_one_env_uint8_images(bonus):
    env = make_vec_env(TinyImageEnv, n_envs=1, seed=0)
    model = PPO("CnnPolicy", env, n_steps=16, batch_size=16, n_epochs=1, seed=0)
    callback = si.IntrinsicRewardCallback(bonus, coef=0.1, bonus_kwargs=SMALL.get(bonus), normalize_rewards=True)
    _check(model, callback, 32)
    assert np.isfinite(model.rollout_buffer.advantages).all()


@pytest.mark.parametrize("bonus", CORE)
def test_ppo_dict_observations_box_actions(bonus):
    env = make_vec_env(TinyDictEnv, n_envs=2, seed=0)
    model = PPO("MultiInputPolicy", env, n_steps=16, batch_size=32, n_epochs=1, seed=0)
    callback = si.IntrinsicRewardCallback(bonus, coef=0.1, bonus_kwargs=SMALL.get(bonus))
    _check(model, callback, 32)


@pytest.mark.parametrize("bonus", ["count", "rnd"])
def test_dqn_one_env_uint8_images(bonus):
    env = make_vec_env(TinyImageEnv, n_envs=1, seed=0)
    model = DQN("CnnPolicy", env, learning_starts=0, train_freq=4, buffer_size=200, batch_size=8, seed=0)
    callback = si.IntrinsicRewardCallback(bonus, coef=0.1, bonus_kwargs=SMALL.get(bonus), min_update_size=8, normalize_rewards=True)
    _check(model, callback, 24)
    assert np.isfinite(model.replay_buffer.rewards[: model.replay_buffer.pos]).all()


@pytest.mark.parametrize("bonus", ["forward", "icm"])
def test_sac_box_actions(bonus):
    env = make_vec_env(lambda: TinyImageEnv(continuous=True, size=8), n_envs=1, seed=0)
    model = SAC("MlpPolicy", env, learning_starts=0, train_freq=4, buffer_size=200, batch_size=8, seed=0)
    callback = si.IntrinsicRewardCallback(bonus, coef=0.1, bonus_kwargs=SMALL.get(bonus), min_update_size=8)
    _check(model, callback, 16)
