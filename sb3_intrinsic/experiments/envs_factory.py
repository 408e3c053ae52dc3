"""VecEnvs, models and callbacks built from a :class:`~sb3_intrinsic.experiments.schema.Config`.

Wrapper order, innermost first: ``Monitor`` (so the episode returns it logs are the task's, never the bonus),
the config's ``env.wrappers``, MiniGrid's observation wrapper, then :class:`~sb3_intrinsic.wrappers.FloatReward`
(MiniGrid rewards are Python ints, which a ``SubprocVecEnv`` stacks into an int64 array).
"""

from __future__ import annotations

import pickle
from typing import Any, Callable

import gymnasium as gym
from gymnasium import spaces
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecEnv, VecNormalize

from sb3_intrinsic.bonuses.registry import bonus_class
from sb3_intrinsic.experiments.resolve import (
    algorithm_class,
    callable_params,
    import_dotted,
    minigrid_observation,
    resolve_class_values,
    wrapper_spec,
)
from sb3_intrinsic.experiments.schema import Config, ConfigError, EnvConfig
from sb3_intrinsic.integrations.wrappers import FloatReward

# Evaluation envs are seeded away from the training ones so they never replay the same layouts in lockstep.
EVAL_SEED_OFFSET = 10_000


def env_wrapper(env_config: EnvConfig) -> Callable[[gym.Env], gym.Env]:
    """The function ``make_vec_env`` applies above ``Monitor`` to each env."""
    wrappers = [wrapper_spec(spec, f"env.wrappers[{i}]") for i, spec in enumerate(env_config.wrappers)]
    obs_wrapper = minigrid_observation(env_config)[1]

    def wrap(env: gym.Env) -> gym.Env:
        for i, (wrapper, kwargs) in enumerate(wrappers):
            try:
                env = wrapper(env, **kwargs)
            except Exception as exc:  # the user's wrapper or its kwargs: say which entry
                message = " ".join(f"{type(exc).__name__}: {exc}".split())
                raise ConfigError(f"env.wrappers[{i}]", f"{getattr(wrapper, '__name__', wrapper)} failed on {env_config.id}: {message}") from exc
        if obs_wrapper is not None:
            env = obs_wrapper(env)
        return FloatReward(env)

    return wrap


def make_env(
    env_config: EnvConfig, seed: int, n_envs: int | None = None, monitor_dir: str | None = None, append: bool = False
) -> VecEnv:
    """The VecEnv of ``env_config`` (``n_envs`` copies), with Monitor CSVs in ``monitor_dir`` when given.

    :param append: keep existing Monitor CSVs and add to them (a resumed run)
    """
    vec_env_cls = SubprocVecEnv if env_config.vec_env_class == "subproc" else DummyVecEnv
    try:
        return make_vec_env(
            env_config.id,
            n_envs=n_envs or env_config.n_envs,
            seed=seed,
            env_kwargs=dict(env_config.env_kwargs),
            monitor_dir=monitor_dir,
            monitor_kwargs={"override_existing": not append},
            wrapper_class=env_wrapper(env_config),
            vec_env_cls=vec_env_cls,
        )
    except ConfigError:
        raise
    except (TypeError, ValueError, AssertionError) as exc:
        raise ConfigError("env.env_kwargs", f"cannot build {env_config.id!r} with env_kwargs {env_config.env_kwargs}: {exc}") from None


def normalize_env(config: Config, env: VecEnv, saved: bytes | None = None, evaluation: bool = False) -> VecEnv:
    """``env`` wrapped in ``VecNormalize`` when ``env.normalize`` is on (``env`` itself otherwise).

    :param saved: a pickled ``VecNormalize`` (a checkpoint's ``vecnormalize.pkl``) whose statistics to continue
    :param evaluation: frozen statistics and the raw reward, for evaluation envs (statistics are copied from the
        training env before each evaluation)
    """
    if not config.env.normalize:
        return env
    if saved is not None:
        normalized = pickle.loads(saved)
        normalized.set_venv(env)
    else:
        kwargs = {"gamma": config.algo.kwargs.get("gamma", 0.99), **config.env.normalize_kwargs}
        try:
            normalized = VecNormalize(env, **kwargs)
        except TypeError as exc:
            raise ConfigError("env.normalize_kwargs", f"VecNormalize rejected {config.env.normalize_kwargs}: {exc}") from None
    if evaluation:
        normalized.training, normalized.norm_reward = False, False
    return normalized


def policy_and_kwargs(config: Config, observation_space: spaces.Space) -> tuple[str | type, dict[str, Any]]:
    """The policy (``auto`` resolved) and its keyword arguments with class names resolved."""
    kwargs = resolve_class_values(config.algo.policy_kwargs)
    policy: str | type = config.algo.policy
    observation = minigrid_observation(config.env)[0]
    minigrid_image = observation == "image"
    if policy == "auto":
        if observation in ("image", "pixels"):
            policy = "CnnPolicy"
        elif isinstance(observation_space, spaces.Dict):
            policy = "MultiInputPolicy"
        else:
            policy = "MlpPolicy"
    elif "." in policy:
        policy = import_dotted(policy)
    if minigrid_image and policy == "CnnPolicy" and "features_extractor_class" not in kwargs:
        from sb3_intrinsic.integrations.extractors import MiniGridExtractor

        # NatureCNN needs 36x36 pixels; MiniGrid's 7x7 grid holds codes, which must not be divided by 255.
        kwargs.update(features_extractor_class=MiniGridExtractor, normalize_images=False)
    return policy, kwargs


def with_fused_adam(cls: type, policy_kwargs: dict[str, Any]) -> dict[str, Any]:
    """``policy_kwargs`` with ``optimizer_kwargs`` that select torch's fused Adam for PPO (and its subclasses) and DQN,
    keeping the keyword arguments SB3 would pass (``eps=1e-5`` for PPO's ActorCriticPolicy, none for DQN); unchanged
    for other algorithms and for a policy whose optimizer is set (torch has had a fused CPU Adam since 2.4).

    >>> from stable_baselines3 import PPO
    >>> with_fused_adam(PPO, {"net_arch": [64]})
    {'net_arch': [64], 'optimizer_kwargs': {'eps': 1e-05, 'fused': True}}
    >>> with_fused_adam(PPO, {"optimizer_kwargs": {"eps": 1e-8}})
    {'optimizer_kwargs': {'eps': 1e-08}}
    """
    import torch as th
    from stable_baselines3 import DQN, PPO

    if "optimizer_kwargs" in policy_kwargs or policy_kwargs.get("optimizer_class", th.optim.Adam) is not th.optim.Adam:
        return policy_kwargs
    if issubclass(cls, PPO):
        defaults: dict[str, Any] = {"eps": 1e-5}  # ActorCriticPolicy's own choice for Adam
    elif issubclass(cls, DQN):
        defaults = {}
    else:  # A2C's RMSprop, SAC's and TD3's several optimizers: left as SB3 builds them
        return policy_kwargs
    return {**policy_kwargs, "optimizer_kwargs": {**defaults, "fused": True}}


def build_model(config: Config, env: VecEnv, tensorboard_log: str | None = None) -> BaseAlgorithm:
    """A fresh algorithm from the config, on ``env``."""
    cls = algorithm_class(config.algo.name)
    policy, policy_kwargs = policy_and_kwargs(config, env.observation_space)
    if config.algo.fused_adam:
        policy_kwargs = with_fused_adam(cls, policy_kwargs)
    algo_kwargs = dict(config.algo.kwargs)
    if bonus_in_algorithm(config):
        # IntrinsicPPO takes the bonus itself (its own value head); bonus.coef is its int_coef unless algo sets it.
        if config.bonus.name == "none":
            raise ConfigError("bonus.name", "IntrinsicPPO needs a bonus, got 'none' (use algo.name: PPO for no bonus)")
        algo_kwargs.update(bonus=config.bonus.name, bonus_kwargs=bonus_kwargs(config))
        # null coef / normalize_rewards: IntrinsicPPO's own defaults (RND's int_coef 1 with ext_coef 2, "return").
        if config.bonus.coef is not None:
            algo_kwargs.setdefault("int_coef", config.bonus.coef)
        algo_kwargs.setdefault("gamma_int", config.bonus.gamma_int)
        if config.bonus.normalize_rewards is not None:
            algo_kwargs.setdefault("normalize_intrinsic", config.bonus.normalize_rewards)
        if config.bonus.clip_rewards not in (None, False):
            raise ConfigError("bonus.clip_rewards", f"IntrinsicPPO keeps the bonus in its own reward stream and does not clip it, got {config.bonus.clip_rewards}")
    if config.bonus.recompute_replay:
        from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm

        from sb3_intrinsic.integrations.replay import IntrinsicReplayBuffer

        if not issubclass(cls, OffPolicyAlgorithm):
            raise ConfigError("bonus.recompute_replay", f"needs an off-policy algorithm (DQN, SAC, TD3), got {cls.__name__}")
        algo_kwargs.setdefault("replay_buffer_class", IntrinsicReplayBuffer)
    try:
        return cls(
            policy, env, seed=config.train.seed, verbose=config.logging.verbose, device=config.train.device,
            tensorboard_log=tensorboard_log, policy_kwargs=policy_kwargs, **algo_kwargs,
        )  # fmt: skip
    except AssertionError as exc:  # SB3 asserts the action space it supports
        raise ConfigError("algo.name", f"{cls.__name__} cannot run on {config.env.id}: {exc}") from None
    except (TypeError, ValueError) as exc:
        raise ConfigError("algo", f"{cls.__name__} rejected the config: {exc}") from None


def bonus_kwargs(config: Config) -> dict[str, Any]:
    """The bonus's keyword arguments, callables named by dotted path imported."""
    kwargs = dict(config.bonus.kwargs)
    if config.bonus.name == "none":
        return kwargs
    for name in callable_params(bonus_class(config.bonus.name).__init__) & set(kwargs):
        if isinstance(kwargs[name], str):
            kwargs[name] = import_dotted(kwargs[name])
    return kwargs


def bonus_in_algorithm(config: Config) -> bool:
    """Whether the algorithm takes the bonus itself (``IntrinsicPPO``) instead of through the callback."""
    return str(config.algo.name).lower() == "intrinsicppo"


def intrinsic_callback(config: Config) -> Any:
    """The :class:`~sb3_intrinsic.IntrinsicRewardCallback` of ``config.bonus`` (``None`` for ``none``, and for
    ``IntrinsicPPO``, which computes its bonus itself: a callback too would count it twice)."""
    if config.bonus.name == "none" or bonus_in_algorithm(config):
        return None
    from sb3_intrinsic.integrations.callback import IntrinsicRewardCallback

    bonus = config.bonus
    return IntrinsicRewardCallback(
        bonus.name, coef=bonus.coef, bonus_kwargs=bonus_kwargs(config), coef_schedule=bonus.schedule,
        final_coef=bonus.final_coef, normalize_rewards=bonus.normalize_rewards, gamma_int=bonus.gamma_int,
        min_update_size=bonus.min_update_size, verbose=config.logging.verbose, clip_rewards=bonus.clip_rewards,
        recompute_replay=bonus.recompute_replay,
    )  # fmt: skip


def visitation_callback(config: Config, env: VecEnv) -> Any:
    """The :class:`~sb3_intrinsic.analysis.visitation.VisitationHeatmapCallback` of ``logging.visitation_heatmap``, or
    ``None``; a ``ConfigError`` now, not at the first step, when ``env`` has no grid to draw."""
    if not config.logging.visitation_heatmap:
        return None
    from sb3_intrinsic.analysis.visitation import VisitationHeatmapCallback, grid_shape_of

    try:
        grid_shape = grid_shape_of(env)
    except ValueError:
        raise ConfigError("logging.visitation_heatmap", f"{config.env.id} has no grid of cells to draw (grid world, "
                          "deep sea and MiniGrid envs have one)") from None  # fmt: skip
    return VisitationHeatmapCallback(log_freq=config.logging.visitation_freq, grid_shape=grid_shape)
