"""``VecIntrinsicReward``: an algorithm-agnostic VecEnv wrapper that adds a bonus to every step's reward."""

from __future__ import annotations

from typing import Any

import numpy as np
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper
from stable_baselines3.common.vec_env.base_vec_env import VecEnvStepReturn

from sb3_intrinsic.batch import TransitionBatch, state_keys_from_infos
from sb3_intrinsic.bonuses.base import IntrinsicBonus
from sb3_intrinsic.integrations.common import (
    BonusScaler,
    build_bonus,
    copy_obs,
    preset_settings,
    reference_settings,
    split_dones,
    true_next_observations,
)
from sb3_intrinsic.integrations.schedules import CoefLike
from sb3_intrinsic.integrations.wrappers.bonus_adder import (
    DEFAULT_NETWORK_UPDATE_EVERY,
    BonusAdder,
    BonusAdderAccess,
    check_schedule_horizon,
    default_update_every,
)

__all__ = ["DEFAULT_NETWORK_UPDATE_EVERY", "VecIntrinsicReward"]


class VecIntrinsicReward(VecEnvWrapper, BonusAdderAccess):
    """Add ``coef * R_int(s, a, s')`` to the rewards of a VecEnv, for any algorithm.

    Each step computes the bonus of all envs in one batch; the bonus learns from the wrapper's own buffer every
    ``update_every`` steps (``n_envs * update_every`` transitions). Put it above the ``Monitor``/``VecMonitor``
    so episode returns in ``rollout/ep_rew_mean`` stay extrinsic; each info holds ``extrinsic_reward`` and
    ``intrinsic_reward`` (the added, scaled reward).

    Like SB3's ``VecNormalize``: set ``training = False`` to evaluate (the bonus is still added, but the bonus,
    the normaliser and the schedule learn nothing); ``save(path)`` / ``load(path)`` keep the bonus's and the
    normaliser's state in a small file beside the model (exact round trip; ``load`` into a wrapper built with
    the same arguments); ``get_original_reward()`` gives the last step's extrinsic rewards. The ``intrinsic/*``
    statistics reach SB3's logger through :class:`~sb3_intrinsic.IntrinsicLoggingCallback`.

    With an on-policy algorithm prefer :class:`~sb3_intrinsic.IntrinsicRewardCallback`: it computes the bonus
    once per rollout instead of once per step.

    :param venv: the VecEnv to wrap
    :param bonus: a registry name or an :class:`IntrinsicBonus`
    :param coef: lambda of ``J = J_ext + lambda * J_int``; ``None``: the bonus's ``reference_coef``
    :param bonus_kwargs: keyword arguments of the bonus when ``bonus`` is a name
    :param normalize_rewards: ``"none"``, ``"return"``, ``"reward"`` or ``"standardize"`` (see
        :class:`~sb3_intrinsic.IntrinsicRewardCallback`; ``True`` is ``"return"``); ``None``: the bonus's reference
    :param gamma_int: discount of the intrinsic return of ``"return"``
    :param update_every: steps between bonus updates; default 1 for bonuses without networks (counts), 128 for
        gradient-trained ones
    :param coef_schedule: ``constant``, ``linear`` or ``exponential`` decay to ``final_coef`` over
        ``total_timesteps`` env steps (summed over envs)
    :param final_coef: the coefficient at ``total_timesteps``
    :param total_timesteps: horizon of the schedule (needed unless ``coef_schedule="constant"``)
    :param clip_rewards: clip the total reward (extrinsic plus scaled intrinsic) to ``[-c, c]``; ``False``: no
        clipping; ``None``: the bonus's ``reference_clip_rewards``
    :param preset: tuned settings by name for a bonus given by name (see
        :class:`~sb3_intrinsic.IntrinsicRewardCallback`): they fill what is left at ``None``; a value given wins

    Example:
        >>> import numpy as np
        >>> from stable_baselines3.common.env_util import make_vec_env
        >>> venv = VecIntrinsicReward(make_vec_env("CartPole-v1", n_envs=2, seed=0), "count", coef=0.5,
        ...     bonus_kwargs={"hash_bits": 4})
        >>> _ = venv.reset()
        >>> _, rewards, _, infos = venv.step(np.array([0, 1]))
        >>> [round(float(r), 3) for r in rewards], infos[0]["extrinsic_reward"], infos[0]["intrinsic_reward"]
        ([1.5, 1.5], 1.0, 0.5)
    """

    def __init__(
        self,
        venv: VecEnv,
        bonus: str | IntrinsicBonus,
        coef: CoefLike | None = None,
        bonus_kwargs: dict[str, Any] | None = None,
        normalize_rewards: str | bool | None = None,
        gamma_int: float = 0.99,
        update_every: int | None = None,
        coef_schedule: str = "constant",
        final_coef: float = 0.0,
        total_timesteps: int | None = None,
        clip_rewards: float | bool | None = None,
        preset: str | None = None,
    ):
        super().__init__(venv)
        coef, normalize_rewards, clip_rewards, bonus_kwargs = preset_settings(
            bonus, preset, coef, normalize_rewards, clip_rewards, bonus_kwargs
        )
        self.bonus = build_bonus(bonus, venv.observation_space, venv.action_space, bonus_kwargs)
        check_schedule_horizon(coef_schedule, total_timesteps)
        coef, scheme, clip = reference_settings(self.bonus, coef, normalize_rewards, clip_rewards)
        self.scaler = BonusScaler(venv.num_envs, coef, coef_schedule, final_coef, scheme, gamma_int, clip)
        self.adder = BonusAdder(
            self.bonus, self.scaler, venv.num_envs, default_update_every(self.bonus, update_every), total_timesteps
        )
        self._last_obs: Any = None
        self._actions: np.ndarray | None = None
        self._original_rewards = np.zeros(venv.num_envs, dtype=np.float32)

    # -- VecNormalize's interface ----------------------------------------------------------------------------------
    def get_original_reward(self) -> np.ndarray:
        """The extrinsic rewards of the last step (float32), before the bonus; as ``VecNormalize``'s."""
        return self._original_rewards.copy()

    # -- VecEnv ----------------------------------------------------------------------------------------------------
    def reset(self) -> Any:
        obs = self.venv.reset()
        self._last_obs = copy_obs(obs)
        self.bonus.reset(None)  # every env starts a new episode
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions)
        self.venv.step_async(actions)

    def step_wait(self) -> VecEnvStepReturn:
        obs, rewards, dones, infos = self.venv.step_wait()
        if self._last_obs is None:
            raise RuntimeError("VecIntrinsicReward: call reset() before step()")
        terminated, truncated = split_dones(dones, infos)
        batch = TransitionBatch(
            observations=self._last_obs, actions=self._actions,  # type: ignore[arg-type]
            next_observations=true_next_observations(obs, dones, infos),
            terminated=terminated, truncated=truncated, env_indices=np.arange(self.num_envs),
            state_keys=state_keys_from_infos(infos),
        )  # fmt: skip
        self._original_rewards = np.asarray(rewards, dtype=np.float32)
        total, intrinsic = self.adder.add(batch, self._original_rewards)
        for i, info in enumerate(infos):
            info["extrinsic_reward"] = float(self._original_rewards[i])
            info["intrinsic_reward"] = float(intrinsic[i])
        self._last_obs = copy_obs(obs)
        return obs, total, dones, infos
