"""Pieces shared by the callback and the wrappers: building the bonus, the true next observation, scaling."""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces

from sb3_intrinsic.batch import Observation
from sb3_intrinsic.bonuses.base import IntrinsicBonus
from sb3_intrinsic.bonuses.presets import apply_preset, get_preset
from sb3_intrinsic.bonuses.registry import bonus_class, make_bonus
from sb3_intrinsic.integrations.schedules import CoefLike, make_coef_schedule
from sb3_intrinsic.normalization import make_normalizer, normalize_scheme

#: Gradient-trained bonuses learn from at least this many transitions at a time (integrations' default).
DEFAULT_MIN_UPDATE_SIZE = 256


def build_bonus(
    bonus: str | IntrinsicBonus,
    observation_space: spaces.Space,
    action_space: spaces.Space,
    bonus_kwargs: dict[str, Any] | None = None,
) -> IntrinsicBonus:
    """A bonus instance from an instance (returned as it is) or a registry name / dotted path."""
    if isinstance(bonus, IntrinsicBonus):
        if bonus_kwargs:
            raise ValueError(f"bonus_kwargs {bonus_kwargs} are only used with a bonus name, got an instance {bonus!r}")
        return bonus
    if isinstance(bonus, str):
        return make_bonus(bonus, observation_space, action_space, **(bonus_kwargs or {}))
    raise TypeError(f"bonus must be a registry name or an IntrinsicBonus, got {type(bonus).__name__}: {bonus!r}")


def preset_settings(
    bonus: str | IntrinsicBonus,
    preset: str | None,
    coef: CoefLike | None = None,
    normalize_rewards: str | bool | None = None,
    clip_rewards: float | bool | None = None,
    bonus_kwargs: dict[str, Any] | None = None,
) -> tuple[CoefLike | None, str | bool | None, float | bool | None, dict[str, Any]]:
    """``(coef, normalize_rewards, clip_rewards, bonus_kwargs)`` with ``preset``'s values where these are ``None``
    (kwargs: key by key); what stays ``None`` is the bonus's reference (:func:`reference_settings`).

    A preset needs the bonus by name (it holds keyword arguments to build it with); an unknown preset is a
    ``ValueError`` that lists the presets the bonus has.
    """
    if preset is None:
        return coef, normalize_rewards, clip_rewards, dict(bonus_kwargs or {})
    if not isinstance(bonus, str):
        raise ValueError(f"preset={preset!r} applies to a bonus given by name, got an instance {bonus!r}")
    return apply_preset(get_preset(bonus_class(bonus).name, preset), coef, normalize_rewards, clip_rewards, bonus_kwargs)


def copy_obs(obs: Observation) -> Observation:
    if isinstance(obs, dict):
        return {key: np.array(value) for key, value in obs.items()}
    return np.array(obs)


def true_next_observations(new_obs: Observation, dones: np.ndarray, infos: list[dict[str, Any]]) -> Observation:
    """``new_obs`` with the rows of finished envs replaced by ``infos[i]["terminal_observation"]``.

    A VecEnv resets a finished env inside ``step``, so ``new_obs[i]`` is already the first observation of the
    next episode; the state the transition actually reached is kept in the info dict.
    """
    done_idx = np.flatnonzero(dones)
    if len(done_idx) == 0:
        return new_obs
    next_obs = copy_obs(new_obs)
    for i in done_idx:  # a loop over finished envs only, to read their info dicts
        terminal = infos[i].get("terminal_observation")
        if terminal is None:
            continue
        if isinstance(next_obs, dict):
            for key in next_obs:
                next_obs[key][i] = terminal[key]
        else:
            next_obs[i] = terminal
    return next_obs


def split_dones(dones: np.ndarray, infos: list[dict[str, Any]]) -> tuple[np.ndarray, np.ndarray]:
    """``(terminated, truncated)`` from a VecEnv's ``dones`` and SB3's ``TimeLimit.truncated`` info flag."""
    dones = np.asarray(dones, dtype=bool)
    truncated = np.array([bool(d and info.get("TimeLimit.truncated", False)) for d, info in zip(dones, infos)], dtype=bool)
    return dones & ~truncated, truncated


def check_clip(clip_rewards: float | bool | None, name: str = "clip_rewards") -> float | bool | None:
    """``clip_rewards`` as given (``None``, ``False`` or a float ``> 0``), or a one-line ``ValueError``."""
    if clip_rewards is None or clip_rewards is False:
        return clip_rewards
    if isinstance(clip_rewards, (bool, np.bool_)) or not isinstance(clip_rewards, (int, float)) or not clip_rewards > 0:
        raise ValueError(f"{name} must be a number > 0, false (no clipping) or null (the bonus's reference), got {clip_rewards!r}")
    return float(clip_rewards)


def reference_settings(
    bonus: IntrinsicBonus | type[IntrinsicBonus],
    coef: CoefLike | None = None,
    normalize_rewards: str | bool | None = None,
    clip_rewards: float | bool | None = None,
) -> tuple[CoefLike, str, float | None]:
    """``(coef, scheme, clip)`` with every ``None`` replaced by the setting the bonus's reference ran.

    Each bonus class declares ``reference_coef``, ``reference_normalize_rewards`` and ``reference_clip_rewards``
    (see its source for where they come from). An explicit value always wins; ``clip_rewards=False`` turns a
    reference's clipping off.

    >>> from sb3_intrinsic.bonuses.ride import RIDEBonus
    >>> reference_settings(RIDEBonus)
    (0.1, 'none', 1.0)
    >>> reference_settings(RIDEBonus, coef=0.02, normalize_rewards=True, clip_rewards=False)
    (0.02, 'return', None)
    """
    if coef is None:
        coef = bonus.reference_coef
    scheme = normalize_scheme(bonus.reference_normalize_rewards if normalize_rewards is None else normalize_rewards)
    clip = check_clip(bonus.reference_clip_rewards if clip_rewards is None else clip_rewards)
    return coef, scheme, (None if clip is False or clip is None else float(clip))


class BonusScaler:
    """``coef(progress) * [normalised] R_int``, the clipping of the total reward, and the statistics to log.

    :param n_envs: number of envs (for the running intrinsic returns of the normaliser)
    :param coef: lambda of ``J = J_ext + lambda * J_int``, a number or an SB3-style schedule
    :param coef_schedule: ``constant``, ``linear`` or ``exponential`` decay to ``final_coef``
    :param normalize_rewards: ``"none"`` (exactly ``coef * compute(batch)``), ``"return"`` (divide by the running
        std of the non-episodic discounted intrinsic return, RND), ``"reward"`` (divide by the running std of
        the rewards, E3B and rllte), ``"standardize"`` (``(r - mean) / std`` with moving averages of momentum
        0.9, DEIR); ``True`` is ``"return"``, ``False`` is ``"none"``
    :param gamma_int: discount of the intrinsic return used by ``"return"``
    :param clip_rewards: clip the *total* reward, extrinsic plus scaled intrinsic, to ``[-c, c]`` (RIDE, NovelD
        and ICM clip to 1); ``None`` or ``False``: no clipping
    """

    def __init__(
        self,
        n_envs: int,
        coef: CoefLike = 0.01,
        coef_schedule: str = "constant",
        final_coef: float = 0.0,
        normalize_rewards: str | bool = "none",
        gamma_int: float = 0.99,
        clip_rewards: float | bool | None = None,
    ):
        if not 0.0 <= gamma_int <= 1.0:
            raise ValueError(f"gamma_int must be in [0, 1], got {gamma_int}")
        self.coef_fn = make_coef_schedule(coef, coef_schedule, final_coef)
        self.scheme = normalize_scheme(normalize_rewards)
        clip = check_clip(clip_rewards)
        self.clip_rewards: float | None = None if clip is None or clip is False else float(clip)
        self.normalizer = make_normalizer(self.scheme, n_envs, gamma_int)

    def __call__(
        self, raw: np.ndarray, progress_remaining: float, update: bool = True
    ) -> tuple[np.ndarray, dict[str, float]]:
        """Scale raw rewards of shape ``(T, n_envs)``; return them (float32) and the logging statistics.

        ``update=False`` (a wrapper in evaluation mode) leaves the normaliser's running statistics as they are.
        """
        coef = float(self.coef_fn(progress_remaining))
        shaped = self.normalizer(raw, update=update) if self.normalizer is not None else raw.astype(np.float32)
        scaled = (coef * shaped).astype(np.float32)
        stats = {
            "intrinsic/reward_mean": float(raw.mean()),
            "intrinsic/reward_std": float(raw.std()),
            "intrinsic/reward_max": float(raw.max()),
            "intrinsic/coef": coef,
            "intrinsic/scaled_reward_mean": float(scaled.mean()),
        }
        return scaled, stats

    def total(self, extrinsic: np.ndarray, scaled: np.ndarray) -> tuple[np.ndarray, dict[str, float]]:
        """``extrinsic + scaled``, clipped to ``[-clip_rewards, clip_rewards]`` when set (float32).

        The statistics hold ``intrinsic/clipped_fraction`` (the share of rewards the clip changed) when clipping
        is on, and nothing otherwise.
        """
        total = np.asarray(extrinsic, dtype=np.float32) + scaled
        if self.clip_rewards is None:
            return total, {}
        clipped = np.clip(total, -self.clip_rewards, self.clip_rewards).astype(np.float32)
        return clipped, {"intrinsic/clipped_fraction": float(np.mean(clipped != total)) if total.size else 0.0}

    def state_dict(self) -> dict[str, Any]:
        return {"normalizer": None if self.normalizer is None else self.normalizer.state_dict(), "scheme": self.scheme}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        saved = state.get("scheme", "return" if state.get("normalizer") is not None else "none")
        if saved != self.scheme:
            raise ValueError(f"the saved normaliser is {saved!r}, this scaler's normalize_rewards is {self.scheme!r}")
        if self.normalizer is not None and state.get("normalizer") is not None:
            self.normalizer.load_state_dict(state["normalizer"])
