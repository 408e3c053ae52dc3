"""Envs and policies built from a config: MiniGrid observation wrappers the user lists, errors naming the entry."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces

from sb3_intrinsic.experiments.config import config_from_dict
from sb3_intrinsic.experiments.envs_factory import make_env, policy_and_kwargs
from sb3_intrinsic.experiments.schema import ConfigError
from sb3_intrinsic.integrations.extractors import MiniGridExtractor


def minigrid(wrappers: list, **env: object) -> dict:
    return {"env": {"id": "MiniGrid-Empty-5x5-v0", "n_envs": 1, "wrappers": wrappers, **env}}


@pytest.mark.parametrize(
    ("wrappers", "shape", "policy", "extractor"),
    [
        ([], (7, 7, 3), "CnnPolicy", MiniGridExtractor),  # ours: the grid of codes
        (["minigrid.wrappers.ImgObsWrapper"], (7, 7, 3), "CnnPolicy", MiniGridExtractor),  # the user's, not twice
        (["minigrid.wrappers.FlatObsWrapper"], (2835,), "MlpPolicy", None),
        (["minigrid.wrappers.RGBImgPartialObsWrapper"], (56, 56, 3), "CnnPolicy", None),  # pixels: NatureCNN
        (["minigrid.wrappers.RGBImgObsWrapper", "minigrid.wrappers.ImgObsWrapper"], (40, 40, 3), "CnnPolicy", None),
    ],
)
def test_a_listed_minigrid_observation_wrapper_is_not_applied_twice(wrappers, shape, policy, extractor) -> None:
    config = config_from_dict(minigrid(wrappers))
    env = make_env(config.env, seed=0)
    try:
        assert env.observation_space.shape == shape
        chosen, kwargs = policy_and_kwargs(config, env.observation_space)
        assert chosen == policy and kwargs.get("features_extractor_class") is extractor
        assert np.asarray(env.reset()).shape == (1, *shape)
    finally:
        env.close()


def test_a_listed_image_wrapper_with_minigrid_obs_flat_is_refused_naming_the_key() -> None:
    with pytest.raises(ConfigError) as caught:
        config_from_dict(minigrid(["minigrid.wrappers.ImgObsWrapper"], minigrid_obs="flat"), "run.yaml")
    assert str(caught.value) == ("run.yaml: env.minigrid_obs: is 'flat', but env.wrappers[0] (ImgObsWrapper) already makes "
                                 "the observation an image: set env.minigrid_obs: image, or drop ImgObsWrapper from env.wrappers")  # fmt: skip


class Refuses(gym.ObservationWrapper):
    def __init__(self, env: gym.Env, size: int = 3):
        super().__init__(env)
        if not isinstance(env.observation_space, spaces.Dict):
            raise AttributeError(f"'{type(env.observation_space).__name__}' object has no attribute 'spaces'")


def test_a_failing_wrapper_is_named_by_its_entry() -> None:
    config = config_from_dict(minigrid(["minigrid.wrappers.ImgObsWrapper", {f"{__name__}.Refuses": {"size": 4}}]))
    with pytest.raises(ConfigError) as caught:
        make_env(config.env, seed=0)
    assert caught.value.key == "env.wrappers[1]"
    assert caught.value.message == "Refuses failed on MiniGrid-Empty-5x5-v0: AttributeError: 'Box' object has no attribute 'spaces'"


def test_recompute_replay_gives_dqn_the_intrinsic_replay_buffer_and_the_callback_the_switch() -> None:
    from sb3_intrinsic.experiments.envs_factory import build_model, intrinsic_callback
    from sb3_intrinsic.integrations.replay import IntrinsicReplayBuffer

    data = {"env": {"id": "sb3_intrinsic/GridWorld-v0", "n_envs": 1},
            "algo": {"name": "DQN", "policy": "MlpPolicy", "kwargs": {"buffer_size": 500, "learning_starts": 10}},
            "bonus": {"name": "count", "coef": 0.1, "normalize_rewards": "none", "recompute_replay": True}}  # fmt: skip
    config = config_from_dict(data, "<test>")
    model = build_model(config, make_env(config.env, seed=0))
    callback = intrinsic_callback(config)
    assert isinstance(model.replay_buffer, IntrinsicReplayBuffer) and callback.recompute_replay
    model.learn(40, callback=callback)
    assert model.replay_buffer.relabel is not None and model.replay_buffer.bonus_keys[:40].any()
    data["algo"] = {"name": "PPO"}
    config = config_from_dict(data, "<test>")
    with pytest.raises(ConfigError, match="bonus.recompute_replay: needs an off-policy algorithm"):
        build_model(config, make_env(config.env, seed=0))
    data["bonus"]["normalize_rewards"] = "return"
    with pytest.raises(ConfigError, match="bonus.recompute_replay: needs normalize_rewards: none and no clip_rewards"):
        config_from_dict(data, "<test>")


@pytest.mark.parametrize(("algo", "kwargs", "eps"), [("PPO", {"n_steps": 32, "batch_size": 16, "n_epochs": 2}, 1e-5),
                                                     ("DQN", {"learning_starts": 8, "buffer_size": 100, "train_freq": 1}, 1e-8)])  # fmt: skip
def test_fused_adam_is_the_default_and_trains_as_the_per_tensor_adam(algo, kwargs, eps) -> None:
    from sb3_intrinsic.experiments.envs_factory import build_model

    def trained(fused: bool) -> tuple[object, list]:
        data = {"env": {"id": "CartPole-v1", "n_envs": 1}, "bonus": {"name": "none"},
                "algo": {"name": algo, "policy": "MlpPolicy", "kwargs": kwargs, "fused_adam": fused}}  # fmt: skip
        config = config_from_dict(data, "<test>")
        model = build_model(config, make_env(config.env, seed=0))
        before = [p.detach().clone() for p in model.policy.parameters()]
        model.learn(64)
        after = [p.detach().clone() for p in model.policy.parameters()]
        assert max(float((a - b).abs().max()) for a, b in zip(after, before)) > 1e-4  # it did train
        return model.policy.optimizer, after

    fused_optimizer, fused_params = trained(True)
    plain_optimizer, plain_params = trained(False)
    assert fused_optimizer.defaults["fused"] and not plain_optimizer.defaults["fused"]
    # SB3's own eps survives: 1e-5 for PPO's ActorCriticPolicy, Adam's 1e-8 for DQN.
    assert fused_optimizer.defaults["eps"] == plain_optimizer.defaults["eps"] == eps
    # Same seed, same data: the parameters after training differ by float rounding only.
    assert max(float((a - b).abs().max()) for a, b in zip(fused_params, plain_params)) < 1e-5
