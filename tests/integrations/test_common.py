"""BonusScaler's clipping of the total reward, and each bonus's reference settings."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3 import PPO

import sb3_intrinsic as si
from sb3_intrinsic.bonuses import CountBonus, presets
from sb3_intrinsic.bonuses.registry import bonus_class
from sb3_intrinsic.integrations.common import BonusScaler, reference_settings
from sb3_intrinsic.integrations.wrappers import IntrinsicReward, VecIntrinsicReward
from tests.envs import CounterEnv
from tests.integrations.test_callback import counter_venv


def test_clip_rewards_clips_extrinsic_plus_scaled_and_reports_the_share():
    scaler = BonusScaler(n_envs=3, coef=2.0, clip_rewards=1.0)
    scaled, _ = scaler(np.array([[0.15, -0.35, 0.05]]), 1.0)  # 2 * raw: 0.3, -0.7, 0.1
    total, stats = scaler.total(np.array([[0.9, -0.5, 0.2]]), scaled)
    np.testing.assert_allclose(total, [[1.0, -1.0, 0.3]], rtol=1e-6)
    assert stats == {"intrinsic/clipped_fraction": pytest.approx(2 / 3)}


def test_no_clip_adds_and_logs_nothing_new():
    scaler = BonusScaler(n_envs=2, coef=1.0, clip_rewards=False)
    total, stats = scaler.total(np.array([[5.0, -3.0]]), np.array([[1.0, 1.0]], dtype=np.float32))
    assert total.tolist() == [[6.0, -2.0]] and stats == {}


@pytest.mark.parametrize("bad", [0.0, -1.0, True, "1"])
def test_clip_rewards_must_be_positive(bad):
    with pytest.raises(ValueError, match="clip_rewards must be a number > 0"):
        BonusScaler(n_envs=1, clip_rewards=bad)


@pytest.mark.parametrize(
    "name, expected",
    [
        ("count", (0.01, "none", None)),
        ("ride", (0.1, "none", 1.0)),
        ("noveld", (0.05, "none", 1.0)),
        ("icm", (0.01, "none", 1.0)),
        ("e3b", (1.0, "reward", None)),
        ("rnd", (0.5, "return", None)),
        ("ngu", (1e-3, "standardize", None)),
        ("info_gain", (0.01, "none", None)),  # no reference: the earlier defaults
    ],
)
def test_none_means_the_bonus_reference(name, expected):
    assert reference_settings(bonus_class(name)) == expected


def test_an_explicit_value_always_wins():
    ride = bonus_class("ride")
    assert reference_settings(ride, coef=0.0, normalize_rewards="standardize", clip_rewards=5) == (0.0, "standardize", 5.0)
    assert reference_settings(ride, normalize_rewards=False, clip_rewards=False) == (0.1, "none", None)
    assert reference_settings(bonus_class("e3b"), normalize_rewards=True) == (1.0, "return", None)


# -- presets: explicit > preset > reference, in the callback and both wrappers ----------------------------------------
@pytest.fixture
def hand_presets(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(presets, "PRESETS", {
        ("count", "hand"): presets.BonusPreset("count", "hand", coef=0.3, normalize_rewards="none", clip_rewards=0.7,
                                               kwargs={"beta": 0.5, "episodic": True}),
        ("noveld", "coef_only"): presets.BonusPreset("noveld", "coef_only", coef=0.2),
    })  # fmt: skip


def _settings(holder) -> tuple:
    return holder.scaler.coef_fn(1.0), holder.scaler.scheme, holder.scaler.clip_rewards


def test_the_callback_takes_a_preset_and_explicit_values_win(hand_presets) -> None:
    model = PPO("MlpPolicy", counter_venv(box_obs=True), n_steps=8, batch_size=16, n_epochs=1, seed=0)
    callback = si.IntrinsicRewardCallback("count", preset="hand")
    callback.init_callback(model)
    assert _settings(callback) == (0.3, "none", 0.7) and (callback.bonus.beta, callback.bonus.episodic) == (0.5, True)
    explicit = si.IntrinsicRewardCallback("count", coef=0.05, clip_rewards=False, bonus_kwargs={"beta": 2.0}, preset="hand")
    explicit.init_callback(model)
    assert _settings(explicit) == (0.05, "none", None) and (explicit.bonus.beta, explicit.bonus.episodic) == (2.0, True)
    # What the preset leaves out is the bonus's reference: NovelD's normaliser "none" and clip 1.
    partial = si.IntrinsicRewardCallback("noveld", preset="coef_only")
    partial.init_callback(model)
    assert _settings(partial) == (0.2, "none", 1.0)


def test_the_wrappers_add_the_preset_bonus(hand_presets) -> None:
    venv = VecIntrinsicReward(counter_venv(n_envs=2), "count", preset="hand")
    venv.reset()
    _, rewards, _, infos = venv.step(np.array([0, 1]))
    # s' = 1 is new in each env's episode: 0.3 * 0.5 / sqrt(1) = 0.15; 0.25 + 0.15 kept, 1.0 + 0.15 clipped to 0.7
    np.testing.assert_allclose(rewards, [0.4, 0.7], rtol=1e-6)
    assert infos[0]["intrinsic_reward"] == pytest.approx(0.15)
    env = IntrinsicReward(gym.wrappers.TimeLimit(CounterEnv(), 4), "count", coef=0.8, preset="hand")
    env.reset(seed=0)
    # coef 0.8 given, beta 0.5 and clip 0.7 the preset's: 0.25 + 0.4 kept, then 1.0 + 0.4 clipped
    assert env.step(0)[1] == pytest.approx(0.65) and env.step(1)[1] == pytest.approx(0.7)


def test_an_unknown_preset_or_one_for_an_instance_fails_at_construction(hand_presets) -> None:
    with pytest.raises(ValueError, match=r"unknown preset 'minigrid' for bonus 'count' \(presets of count: hand\)"):
        si.IntrinsicRewardCallback("count", preset="minigrid")
    with pytest.raises(ValueError, match=r"unknown preset 'hand' for bonus 'rnd' \(rnd has no presets yet\)"):
        VecIntrinsicReward(counter_venv(), "rnd", preset="hand")
    with pytest.raises(ValueError, match="preset='hand' applies to a bonus given by name"):
        si.IntrinsicRewardCallback(CountBonus(gym.spaces.Discrete(4), gym.spaces.Discrete(2)), preset="hand")
