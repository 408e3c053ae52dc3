"""The SB3 callback that adds an intrinsic bonus to PPO, A2C, DQN, SAC and TD3 rollouts."""

from __future__ import annotations

import io
import os
import warnings
from typing import Any

import numpy as np
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.on_policy_algorithm import OnPolicyAlgorithm

from sb3_intrinsic.batch import TransitionBatch, concat_observations, stack_state_keys, state_keys_from_infos
from sb3_intrinsic.bonuses.base import IntrinsicBonus
from sb3_intrinsic.bonuses.registry import bonus_class
from sb3_intrinsic.checkpoints import (
    CheckpointError,
    check_checkpoint_meta,
    checkpoint_source,
    read_checkpoint,
    write_checkpoint,
)
from sb3_intrinsic.integrations.common import (
    DEFAULT_MIN_UPDATE_SIZE,
    BonusScaler,
    build_bonus,
    check_clip,
    preset_settings,
    reference_settings,
    split_dones,
    true_next_observations,
)  # fmt: skip
from sb3_intrinsic.integrations.replay import IntrinsicReplayBuffer
from sb3_intrinsic.integrations.schedules import CoefLike
from sb3_intrinsic.normalization import normalize_scheme

#: Off-policy ``intrinsic/reward_*`` statistics cover at most this many of the latest transitions (a run whose
#: logs are rarely or never dumped would otherwise keep every bonus).
STATS_WINDOW = 100_000
#: Keys of the off-policy statistics aggregated since the last logger dump.
_WINDOW_KEYS = ("intrinsic/reward_mean", "intrinsic/reward_std", "intrinsic/reward_max", "intrinsic/scaled_reward_mean")


class IntrinsicRewardCallback(BaseCallback):
    """Add ``coef * R_int`` to the rewards an SB3 algorithm learns from.

    **On-policy (PPO, A2C).** Each step's transition is recorded in ``_on_step`` (with the terminal observation
    at episode ends, never the reset one). At rollout end the bonus of the whole rollout is computed in one
    batch, added to ``rollout_buffer.rewards``, and returns and advantages are computed again: SB3 computes GAE
    *before* ``on_rollout_end``, so changing rewards alone would change nothing PPO trains on. Then the bonus
    learns from the same batch.

    **Off-policy (DQN, SAC, TD3).** Each collection phase (``train_freq`` steps) is recorded the same way; at its
    end, before the algorithm trains, the bonus is computed in one batch and added to the rewards already stored
    in the replay buffer at those positions (so n-step returns and ``VecNormalize`` reward scaling see it too).
    Gradient-trained bonuses then learn once at least ``min_update_size`` new transitions are pending: on the
    algorithm's cadence and on batches, never once per env step. A collection phase is short (DQN's
    ``train_freq=4`` with one env: 4 transitions), so the logged ``intrinsic/reward_mean``, ``_std``, ``_max``
    and ``intrinsic/scaled_reward_mean`` are those of every bonus computed since SB3 last dumped its logs (at
    most the last :data:`STATS_WINDOW`); on-policy they are those of the rollout.

    :param bonus: a registry name (``"count"``, ``"rnd"``, ...) or an :class:`IntrinsicBonus`
    :param coef: lambda of ``J = J_ext + lambda * J_int`` (or an SB3 schedule of progress remaining). Larger
        values explore longer and can drown the task reward. ``None``: the bonus's ``reference_coef``, the
        coefficient its reference ran (e.g. RIDE 0.1, NovelD 0.05, E3B 1.0).
    :param bonus_kwargs: keyword arguments of the bonus when ``bonus`` is a name
    :param coef_schedule: ``constant``, ``linear`` or ``exponential`` decay from ``coef`` to ``final_coef``
    :param final_coef: the coefficient at the end of ``learn``
    :param normalize_rewards: ``"none"``: the added reward is exactly ``coef * bonus.compute(batch)``;
        ``"return"``: divide by the running std of the non-episodic discounted intrinsic return (RND);
        ``"reward"``: divide by the running std of the rewards (E3B, rllte), which leaves them about
        ``1 / (1 - gamma_int)`` times larger than ``"return"``; ``"standardize"``: ``(r - mean) / std`` with
        moving averages of momentum 0.9 (DEIR), so below-average novelty is a cost. ``True`` is ``"return"``,
        ``False`` is ``"none"``; ``None``: the bonus's ``reference_normalize_rewards``.
    :param gamma_int: discount of the intrinsic return used by ``"return"``
    :param clip_rewards: clip the *total* reward, extrinsic plus scaled intrinsic, to ``[-c, c]`` (RIDE, NovelD
        and ICM clip to 1). SB3's timeout bootstrap ``gamma * V(terminal)`` is never clipped. ``False``: no
        clipping; ``None``: the bonus's ``reference_clip_rewards``.
    :param min_update_size: off-policy only: gradient-trained bonuses learn from at least this many transitions
    :param recompute_replay: off-policy only: instead of adding the bonus to the replay buffer at storage, keep
        each transition's extrinsic reward and count key, and pay every sampled batch ``r_ext + coef * bonus(now)``
        at training time, so a transition replayed after its state was visited more pays the smaller bonus. Needs
        ``replay_buffer_class=IntrinsicReplayBuffer`` on the algorithm (which turns SB3's n-step returns off), a
        bonus with ``replay_keys`` / ``replay_bonus`` (the lifelong ``count``), ``normalize_rewards="none"`` and
        no ``clip_rewards``
    :param verbose: verbosity
    :param preset: tuned settings by name (``"minigrid"``, see :func:`sb3_intrinsic.presets`) for a bonus given by
        name: they replace the ``None`` of ``coef``, ``normalize_rewards`` and ``clip_rewards`` and fill the
        ``bonus_kwargs`` keys not given; a value given here wins, and what neither sets is the bonus's reference

    Usable from an rl-zoo3 hyperparameter file by dotted path::

        callback:
          - sb3_intrinsic.IntrinsicRewardCallback:
              bonus: count
              coef: 0.005

    Example:
        >>> import gymnasium as gym
        >>> from stable_baselines3 import PPO
        >>> import sb3_intrinsic as si
        >>> model = PPO("MlpPolicy", "CartPole-v1", n_steps=64, batch_size=64, n_epochs=1, seed=0)
        >>> callback = si.IntrinsicRewardCallback("count", coef=0.1, bonus_kwargs={"hash_bits": 8})
        >>> _ = model.learn(128, callback=callback)
        >>> callback.bonus.name, callback.last_stats["intrinsic/coef"]
        ('count', 0.1)
    """

    def __init__(
        self,
        bonus: str | IntrinsicBonus,
        coef: CoefLike | None = None,
        bonus_kwargs: dict[str, Any] | None = None,
        coef_schedule: str = "constant",
        final_coef: float = 0.0,
        normalize_rewards: str | bool | None = None,
        gamma_int: float = 0.99,
        min_update_size: int = DEFAULT_MIN_UPDATE_SIZE,
        verbose: int = 0,
        clip_rewards: float | bool | None = None,
        preset: str | None = None,
        recompute_replay: bool = False,
    ):
        super().__init__(verbose)
        coef, normalize_rewards, clip_rewards, bonus_kwargs = preset_settings(
            bonus, preset, coef, normalize_rewards, clip_rewards, bonus_kwargs
        )
        self.preset = preset
        if coef is not None and not callable(coef) and float(coef) < 0:
            raise ValueError(f"coef must be >= 0, got {coef}")
        if min_update_size < 1:
            raise ValueError(f"min_update_size must be >= 1, got {min_update_size}")
        if normalize_rewards is not None:
            normalize_scheme(normalize_rewards)
        check_clip(clip_rewards)
        self._bonus_spec = bonus
        self.bonus_kwargs = dict(bonus_kwargs or {})
        self._requested = (coef, normalize_rewards, clip_rewards)
        self._scaler_kwargs = dict(coef_schedule=coef_schedule, final_coef=final_coef, gamma_int=gamma_int)
        # Validate the schedule now, so a mistake fails at construction, not at the first rollout end.
        BonusScaler(1, coef=1.0 if coef is None else coef, **self._scaler_kwargs)  # type: ignore[arg-type]
        self.min_update_size = min_update_size
        self.recompute_replay = bool(recompute_replay)
        self.bonus: IntrinsicBonus | None = bonus if isinstance(bonus, IntrinsicBonus) else None
        self.scaler: BonusScaler | None = None
        self.last_stats: dict[str, float] = {}
        self._steps: list[dict[str, Any]] = []
        self._pending: list[TransitionBatch] = []
        self._pending_state: dict[str, Any] | None = None
        self._pending_checkpoint: tuple[dict[str, Any], str] | None = None  # (file contents, file) loaded early
        self._window: list[tuple[np.ndarray, np.ndarray]] = []  # off-policy (raw, scaled) since the last dump
        self._warned_int_rewards = False

    # -- set-up ----------------------------------------------------------------------------------------------------
    def _init_callback(self) -> None:
        model: BaseAlgorithm = self.model
        if not isinstance(model, (OnPolicyAlgorithm, OffPolicyAlgorithm)):
            raise TypeError(f"IntrinsicRewardCallback supports on- and off-policy SB3 algorithms, got {type(model).__name__}")
        self.on_policy = isinstance(model, OnPolicyAlgorithm)
        if self.bonus is None:
            self.bonus = build_bonus(self._bonus_spec, model.observation_space, model.action_space, self.bonus_kwargs)
        if self.scaler is None:
            coef, scheme, clip = reference_settings(self.bonus, *self._requested)
            self.scaler = BonusScaler(
                model.n_envs, coef=coef, normalize_rewards=scheme, clip_rewards=clip, **self._scaler_kwargs  # type: ignore[arg-type]
            )
        if self.recompute_replay:
            self._connect_replay()
        if self._pending_checkpoint is not None:
            contents, source = self._pending_checkpoint
            self._pending_checkpoint = None
            check_checkpoint_meta(contents, self.bonus.checkpoint_meta(), source)
            self._apply_checked(contents["state"], source)
        if self._pending_state is not None:
            self._apply_state(self._pending_state)
            self._pending_state = None

    def _connect_replay(self) -> None:
        """Check what ``recompute_replay`` needs, once, and let the replay buffer ask for the bonus of its keys."""
        assert self.bonus is not None and self.scaler is not None
        replay = getattr(self.model, "replay_buffer", None)
        if self.on_policy:
            why = "is off-policy only (DQN, SAC, TD3)"
        elif not isinstance(replay, IntrinsicReplayBuffer):
            why = f"needs replay_buffer_class=IntrinsicReplayBuffer on the algorithm, got {type(replay).__name__}"
        elif not callable(getattr(self.bonus, "replay_bonus", None)) or getattr(self.bonus, "episodic", False):
            why = f"needs a lifelong count bonus (episodic=False), got {self.bonus.name!r}"
        elif self.scaler.scheme != "none":
            why = f"needs normalize_rewards='none', got {self.scaler.scheme!r}"
        elif self.scaler.clip_rewards is not None:
            why = f"needs no clip_rewards, got {self.scaler.clip_rewards}"
        else:
            replay.relabel = self._replay_bonus
            return
        raise ValueError(f"recompute_replay {why}")

    def _replay_bonus(self, keys: np.ndarray) -> np.ndarray:
        """``coef * bonus(now)`` of stored keys, for :class:`IntrinsicReplayBuffer` at sampling time."""
        assert self.scaler is not None
        coef = float(self.scaler.coef_fn(self._progress_remaining()))
        return coef * self.bonus.replay_bonus(keys)  # type: ignore[union-attr]

    def _on_training_start(self) -> None:
        # `learn` has reset the env (or kept it, with reset_num_timesteps=False) inside `_setup_learn`, before any
        # callback runs: that first s_0 exists only as the model's `_last_obs`. This is the one private attribute
        # read (pinned by tests/integrations/test_callback.py::test_sb3_internals_the_callback_relies_on); after it the
        # callback carries s_t itself, as SB3 does: s_{t+1} is the step's `new_obs` (a reset obs at episode ends).
        self._obs = self.model._last_obs
        # `learn`'s own `total_timesteps` (already offset by num_timesteps when reset_num_timesteps=False): the
        # same horizon SB3's `_update_current_progress_remaining` uses.
        self._total_timesteps = int(self.locals["total_timesteps"])

    def _progress_remaining(self) -> float:
        """SB3's ``_current_progress_remaining`` at rollout end, from public numbers.

        On-policy SB3 updates it after ``collect_rollouts`` returns (so at rollout end it still holds the value
        of the rollout's start); off-policy after every step.
        """
        timesteps = self._rollout_start_timesteps if self.on_policy else self.num_timesteps
        return 1.0 - timesteps / self._total_timesteps

    # -- collection ------------------------------------------------------------------------------------------------
    def _on_rollout_start(self) -> None:
        self._steps = []
        self._rollout_start_timesteps = self.num_timesteps
        if not self.on_policy:
            self._start_pos = self.model.replay_buffer.pos  # type: ignore[attr-defined]

    def _on_step(self) -> bool:
        locals_ = self.locals
        new_obs, dones, infos = locals_["new_obs"], locals_["dones"], locals_["infos"]
        # The action the env executed: PPO's clipped/unscaled action; off-policy algorithms pass it as `actions`.
        actions = locals_.get("clipped_actions", locals_["actions"]) if self.on_policy else locals_["actions"]
        rewards = locals_["rewards"]
        if not self._warned_int_rewards and np.issubdtype(np.asarray(rewards).dtype, np.integer):
            self._warned_int_rewards = True
            warnings.warn(
                "the env returns integer rewards (MiniGrid through SubprocVecEnv does): SB3's timeout bootstrap "
                "is then truncated to an integer. Cast rewards to float32 below the VecEnv "
                "(sb3_intrinsic.wrappers.FloatReward).",
                stacklevel=2,
            )
        terminated, truncated = split_dones(dones, infos)
        self._steps.append(
            {
                "observations": self._obs,  # s_t: the previous step's new_obs
                # The env's own reward: SB3 adds its timeout bootstrap to this array (in place) after on_step.
                "rewards": np.array(rewards, dtype=np.float32),
                "actions": np.asarray(actions),
                "next_observations": true_next_observations(new_obs, dones, infos),
                "terminated": terminated,
                "truncated": truncated,
                # The info of a step is the state reached's, also at an episode end (the reset info is elsewhere).
                "state_keys": state_keys_from_infos(infos),
            }
        )
        self._obs = new_obs
        return True

    def _rollout_batch(self) -> TransitionBatch:
        """The recorded steps as one time-major batch: rows ``t * n_envs + i``."""
        n_steps, n_envs = len(self._steps), self.model.n_envs

        def stack(key: str) -> Any:
            return concat_observations([step[key] for step in self._steps])

        return TransitionBatch(
            observations=stack("observations"),
            actions=stack("actions"),
            next_observations=stack("next_observations"),
            terminated=np.concatenate([s["terminated"] for s in self._steps]),
            truncated=np.concatenate([s["truncated"] for s in self._steps]),
            env_indices=np.tile(np.arange(n_envs), n_steps),
            state_keys=stack_state_keys([s["state_keys"] for s in self._steps]),
        )

    def _on_rollout_end(self) -> None:
        if not self._steps:
            return
        assert self.bonus is not None and self.scaler is not None
        batch = self._rollout_batch()
        n_steps, n_envs = len(self._steps), self.model.n_envs
        raw = self.bonus.compute(batch).reshape(n_steps, n_envs)
        scaled, stats = self.scaler(raw, self._progress_remaining())

        if self.on_policy:
            buffer = self.model.rollout_buffer  # type: ignore[attr-defined]
            if self.scaler.clip_rewards is None:
                buffer.rewards[:n_steps] += scaled
            else:
                # Clip the env's reward plus the bonus; the timeout bootstrap (buffer - env reward) stays whole.
                extrinsic = np.stack([step["rewards"] for step in self._steps])
                total, clip_stats = self.scaler.total(extrinsic, scaled)
                buffer.rewards[:n_steps] = total + (buffer.rewards[:n_steps] - extrinsic)
                stats.update(clip_stats)
            # SB3 computed GAE before on_rollout_end: do it again so the bonus reaches advantages and returns.
            buffer.compute_returns_and_advantage(last_values=self.locals["values"], dones=self.locals["dones"])
            stats.update(self.bonus.update(batch))
        else:
            replay = self.model.replay_buffer  # type: ignore[attr-defined]
            positions = (self._start_pos + np.arange(n_steps)) % replay.buffer_size
            if self.recompute_replay:
                # The rewards stay the env's; the sampled batches get coef * bonus(now) of these keys.
                replay.bonus_keys[positions] = self.bonus.replay_keys(batch).reshape(n_steps, n_envs)  # type: ignore[attr-defined]
            elif self.scaler.clip_rewards is None:
                replay.rewards[positions] += scaled
            else:
                # Off-policy rewards hold no bootstrap; with VecNormalize they are the original rewards (SB3-NOTES).
                total, clip_stats = self.scaler.total(replay.rewards[positions], scaled)
                replay.rewards[positions] = total
                stats.update(clip_stats)
            self._pending.append(batch)
            pending_size = sum(len(b) for b in self._pending)
            if not self.bonus.trains_network or pending_size >= self.min_update_size:
                stats.update(self.bonus.update(TransitionBatch.concatenate(self._pending)))
                self._pending = []
            stats.update(self._since_last_dump(raw, scaled))
        self.last_stats = stats
        for key, value in stats.items():
            self.logger.record(key, value)
        self._steps = []

    def _since_last_dump(self, raw: np.ndarray, scaled: np.ndarray) -> dict[str, float]:
        """Off-policy statistics of every bonus computed since the logger last dumped (SB3's ``_dump_logs``)."""
        # SB3's Logger empties name_to_value at each dump: our key missing means the window logged so far is out.
        if "intrinsic/reward_mean" not in getattr(self.logger, "name_to_value", {}):
            self._window = []
        self._window.append((raw.reshape(-1), scaled.reshape(-1)))
        size = sum(len(r) for r, _ in self._window)
        while size - len(self._window[0][0]) >= STATS_WINDOW:
            size -= len(self._window.pop(0)[0])
        all_raw = np.concatenate([r for r, _ in self._window])[-STATS_WINDOW:]
        all_scaled = np.concatenate([s for _, s in self._window])[-STATS_WINDOW:]
        values = (all_raw.mean(), all_raw.std(), all_raw.max(), all_scaled.mean())
        return {key: float(value) for key, value in zip(_WINDOW_KEYS, values)}

    # -- state -----------------------------------------------------------------------------------------------------
    def state_dict(self) -> dict[str, Any]:
        """Bonus state and the normaliser's running statistics (use beside ``model.save``)."""
        if self.bonus is None or self.scaler is None:
            raise RuntimeError("the callback has no bonus yet: call save after model.learn has started")
        return {"bonus": self.bonus.state_dict(), "scaler": self.scaler.state_dict()}

    def _apply_state(self, state: dict[str, Any]) -> None:
        assert self.bonus is not None and self.scaler is not None
        self.bonus.load_state_dict(state["bonus"])
        self.scaler.load_state_dict(state["scaler"])

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Restore the state; before ``learn`` it is applied when the bonus is built."""
        if self.bonus is None or self.scaler is None:
            self._pending_state = state
        else:
            self._apply_state(state)

    def _apply_checked(self, state: dict[str, Any], source: str) -> None:
        assert self.bonus is not None and self.scaler is not None
        self.bonus.load_state_checked(state["bonus"], source)
        try:
            self.scaler.load_state_dict(state["scaler"])
        except Exception as exc:
            raise CheckpointError(source, f"the normaliser state does not fit: {exc}") from None

    def save(self, path: str | os.PathLike | io.BufferedIOBase) -> None:
        """Write :meth:`state_dict` with a checksum, the bonus class and the spaces (atomically to a file name)."""
        state = self.state_dict()
        assert self.bonus is not None
        write_checkpoint(path, {"kind": "callback", **self.bonus.checkpoint_meta()}, state)

    def load(self, path: str | os.PathLike | io.BufferedIOBase) -> IntrinsicRewardCallback:
        """Restore what :meth:`save` wrote, or raise one :class:`~sb3_intrinsic.checkpoints.CheckpointError` naming
        the file (empty, not a checkpoint, corrupt, another bonus or space). Before ``learn`` the file is checked
        now and the state applied (with the space check) when the bonus is built."""
        contents = read_checkpoint(path, "callback", map_location=None if self.bonus is None else self.bonus.device)
        source = checkpoint_source(path)
        if self.bonus is not None and self.scaler is not None:
            check_checkpoint_meta(contents, self.bonus.checkpoint_meta(), source)
            self._apply_checked(contents["state"], source)
            return self
        if isinstance(self._bonus_spec, str):
            check_checkpoint_meta(contents, {"class": bonus_class(self._bonus_spec).__name__}, source)
        elif self.bonus is not None:
            check_checkpoint_meta(contents, {"class": type(self.bonus).__name__}, source)
        self._pending_checkpoint = (contents, source)
        self._pending_state = None
        return self

