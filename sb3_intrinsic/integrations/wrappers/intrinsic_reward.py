"""``IntrinsicReward``: a Gymnasium wrapper that adds a bonus to a single env's reward."""

from __future__ import annotations

from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium.core import ActType, ObsType

from sb3_intrinsic.batch import TransitionBatch, state_keys_from_infos
from sb3_intrinsic.bonuses.base import IntrinsicBonus
from sb3_intrinsic.integrations.common import BonusScaler, build_bonus, copy_obs, preset_settings, reference_settings
from sb3_intrinsic.integrations.schedules import CoefLike
from sb3_intrinsic.integrations.wrappers.bonus_adder import (
    BonusAdder,
    BonusAdderAccess,
    check_schedule_horizon,
    default_update_every,
)


def _as_row(obs: Any) -> Any:
    if isinstance(obs, dict):
        return {key: np.asarray(value)[None] for key, value in obs.items()}
    return np.asarray(obs)[None]


class IntrinsicReward(gym.Wrapper[ObsType, ActType, ObsType, ActType], gym.utils.RecordConstructorArgs, BonusAdderAccess):
    """Add ``coef * R_int(s, a, s')`` to a Gymnasium env's reward; for any Gymnasium user.

    ``info`` gets ``extrinsic_reward`` and ``intrinsic_reward``. Wrap *above* ``Monitor`` so recorded episode
    returns stay extrinsic. One bonus evaluation per step: for vectorised training prefer
    :class:`~sb3_intrinsic.wrappers.VecIntrinsicReward` or the callback.

    :param env: the env to wrap
    :param bonus: a registry name or an :class:`IntrinsicBonus`
    :param coef: lambda of ``J = J_ext + lambda * J_int``; ``None``: the bonus's ``reference_coef``
    :param bonus_kwargs: keyword arguments of the bonus when ``bonus`` is a name
    :param normalize_rewards: ``"none"``, ``"return"``, ``"reward"`` or ``"standardize"`` (see
        :class:`~sb3_intrinsic.IntrinsicRewardCallback`; ``True`` is ``"return"``); ``None``: the bonus's reference
    :param gamma_int: discount of the intrinsic return of ``"return"``
    :param update_every: steps between bonus updates (default 1 without networks, 128 with)
    :param clip_rewards: clip the total reward (extrinsic plus scaled intrinsic) to ``[-c, c]``; ``False``: no
        clipping; ``None``: the bonus's ``reference_clip_rewards``
    :param coef_schedule: ``constant``, ``linear`` or ``exponential`` decay from ``coef`` to ``final_coef`` over
        ``total_timesteps`` steps of this env
    :param final_coef: the coefficient at ``total_timesteps``
    :param total_timesteps: horizon of the schedule (needed unless ``coef_schedule="constant"``)
    :param preset: tuned settings by name for a bonus given by name (see
        :class:`~sb3_intrinsic.IntrinsicRewardCallback`): they fill what is left at ``None``; a value given wins

    ``training``, ``save``/``load`` and ``last_stats`` work as in
    :class:`~sb3_intrinsic.wrappers.VecIntrinsicReward`; inside a VecEnv (rl-zoo3's ``env_wrapper:``) the
    statistics reach SB3's logger through :class:`~sb3_intrinsic.IntrinsicLoggingCallback`.

    Example:
        >>> import gymnasium as gym
        >>> env = IntrinsicReward(gym.make("FrozenLake-v1", is_slippery=False), "count", coef=2.0,
        ...     bonus_kwargs={"beta": 0.5, "episodic": True})
        >>> _ = env.reset(seed=0)
        >>> _, reward, _, _, info = env.step(2)   # right: a new state, N = 1
        >>> float(reward), info["extrinsic_reward"], info["intrinsic_reward"]
        (1.0, 0.0, 1.0)
        >>> _, reward, _, _, _ = env.step(0)       # back left to the start: first visit as a next state
        >>> _, reward, _, _, _ = env.step(2)       # right again: N = 2, 2 * 0.5 / sqrt(2)
        >>> round(float(reward), 4)
        0.7071
    """

    def __init__(
        self,
        env: gym.Env[ObsType, ActType],
        bonus: str | IntrinsicBonus,
        coef: CoefLike | None = None,
        bonus_kwargs: dict[str, Any] | None = None,
        normalize_rewards: str | bool | None = None,
        gamma_int: float = 0.99,
        update_every: int | None = None,
        clip_rewards: float | bool | None = None,
        coef_schedule: str = "constant",
        final_coef: float = 0.0,
        total_timesteps: int | None = None,
        preset: str | None = None,
    ):
        gym.utils.RecordConstructorArgs.__init__(
            self, bonus=bonus, coef=coef, bonus_kwargs=bonus_kwargs, normalize_rewards=normalize_rewards,
            gamma_int=gamma_int, update_every=update_every, clip_rewards=clip_rewards, coef_schedule=coef_schedule,
            final_coef=final_coef, total_timesteps=total_timesteps, preset=preset,
        )  # fmt: skip
        gym.Wrapper.__init__(self, env)
        coef, normalize_rewards, clip_rewards, bonus_kwargs = preset_settings(
            bonus, preset, coef, normalize_rewards, clip_rewards, bonus_kwargs
        )
        self.bonus = build_bonus(bonus, env.observation_space, env.action_space, bonus_kwargs)
        check_schedule_horizon(coef_schedule, total_timesteps)
        coef, scheme, clip = reference_settings(self.bonus, coef, normalize_rewards, clip_rewards)
        self.scaler = BonusScaler(1, coef, coef_schedule, final_coef, scheme, gamma_int, clip)
        self.adder = BonusAdder(self.bonus, self.scaler, 1, default_update_every(self.bonus, update_every), total_timesteps)
        self._last_obs: Any = None

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[ObsType, dict[str, Any]]:
        obs, info = self.env.reset(seed=seed, options=options)
        self._last_obs = copy_obs(obs)  # type: ignore[arg-type]
        self.bonus.reset([0])
        return obs, info

    def step(self, action: ActType) -> tuple[ObsType, SupportsFloat, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        batch = TransitionBatch(
            observations=_as_row(self._last_obs), actions=np.asarray(action)[None],
            next_observations=_as_row(obs), terminated=np.array([terminated]), truncated=np.array([truncated]),
            env_indices=np.zeros(1, dtype=np.int64), state_keys=state_keys_from_infos([info]),
        )  # fmt: skip
        total, intrinsic = self.adder.add(batch, np.array([float(reward)]))  # total: clipped when clip_rewards is set
        info = dict(info, extrinsic_reward=float(reward), intrinsic_reward=float(intrinsic[0]))
        self._last_obs = copy_obs(obs)  # type: ignore[arg-type]
        return obs, float(total[0]), terminated, truncated, info
