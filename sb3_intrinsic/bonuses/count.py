"""Count-based exploration: ``beta / sqrt(N(s'))`` with exact or SimHash counts."""

from __future__ import annotations

from typing import Any, Callable

import numpy as np
import torch as th
from gymnasium import spaces

from sb3_intrinsic.batch import (
    Observation,
    TransitionBatch,
    check_key_choice,
    episode_segments,
    occurrence_rank,
    require_state_keys,
)
from sb3_intrinsic.bonuses.base import IntrinsicBonus
from sb3_intrinsic.bonuses.hashing import CountTable, combine_keys, hash_rows
from sb3_intrinsic.bonuses.networks import flatten_preprocessed, preprocess_observations
from sb3_intrinsic.bonuses.registry import register_bonus

DEFAULT_SIMHASH_BITS = 16


def _is_continuous(space: spaces.Space) -> bool:
    if isinstance(space, spaces.Dict):
        return any(_is_continuous(sub) for sub in space.spaces.values())
    return isinstance(space, spaces.Box) and np.issubdtype(space.dtype, np.floating)


@register_bonus("count")
class CountBonus(IntrinsicBonus):
    """Count bonus ``R_int = beta / sqrt(N(s'))`` on the state reached (the chapter's section 15.2.2).

    ``N(s')`` counts visits including this one, so a first visit pays ``beta``. Inside one batch the counts
    advance row by row, exactly as if the transitions had been counted one at a time, but in one vectorised
    pass; :meth:`compute` reads the counts and :meth:`update` adds the batch to them.

    :param beta: bonus scale; a larger ``beta`` pays more for novelty (the integration's ``coef`` scales again)
    :param episodic: count within the current episode of each env (reset at ``terminated`` or ``truncated``)
        instead of over the whole of training. Episodic counts keep paying for novelty within every episode;
        lifelong counts fade as the world becomes familiar.
    :param key_fn: vectorised key of the observations, ``key_fn(observations) -> array (N, ...)``; rows are
        hashed. For example the agent's position, to count positions instead of views.
    :param hash_bits: ``0``: exact counts of the observation's bytes. ``k > 0``: SimHash (Tang et al. 2017),
        the sign pattern of ``k`` random projections of the flattened observation; fewer bits merge more
        states. ``None`` (default): exact for discrete and integer observations, ``16`` bits for float ``Box``.
    :param seed: seed of the SimHash projection
    :param key: ``"observation"`` (default): count what ``key_fn`` / ``hash_bits`` make of the next observation.
        ``"state"``: count the batch's ``state_keys`` (the env's ``info["state_key"]``, e.g. from
        :class:`~sb3_intrinsic.wrappers.MiniGridStateKey`), whatever the observations: an egocentric view that
        aliases cells and changes with heading no longer decides what is new

    >>> import numpy as np
    >>> from gymnasium import spaces
    >>> from sb3_intrinsic.batch import TransitionBatch
    >>> bonus = CountBonus(spaces.Discrete(3), spaces.Discrete(2), beta=2.0)
    >>> batch = TransitionBatch(np.array([0, 1, 0, 1]), np.zeros(4), np.array([1, 0, 1, 2]),
    ...     np.zeros(4, bool), np.zeros(4, bool), np.zeros(4, int))
    >>> [round(float(r), 4) for r in bonus.compute(batch)]  # N(s') = 1, 1, 2, 1
    [2.0, 2.0, 1.4142, 2.0]
    """

    # Reference: the lifelong count of issue 11's 20-line baseline (0.01 / sqrt(N), no normalisation, no clip),
    # which solved DoorKey-8x8 by 100k steps; Tang et al. (2017) publish no code for MiniGrid.
    reference_coef = 0.01
    reference_normalize_rewards = "none"
    reference_clip_rewards = None

    def __init__(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        beta: float = 1.0,
        episodic: bool = False,
        key_fn: Callable[[Observation], np.ndarray] | None = None,
        hash_bits: int | None = None,
        seed: int = 0,
        device: str | th.device = "cpu",
        key: str = "observation",
    ):
        super().__init__(observation_space, action_space, device)
        if beta <= 0:
            raise ValueError(f"beta must be > 0, got {beta}")
        self.key = check_key_choice(key, key_fn, "count")
        if self.key == "state":
            if hash_bits:
                raise ValueError(f"count: key='state' counts state keys exactly; hash_bits must be 0 or None, got {hash_bits}")
            hash_bits = 0
        if hash_bits is None:
            hash_bits = DEFAULT_SIMHASH_BITS if (key_fn is None and _is_continuous(observation_space)) else 0
        if not 0 <= hash_bits <= 64:
            raise ValueError(f"hash_bits must be between 0 (exact counts) and 64, got {hash_bits}")
        self.beta = float(beta)
        self.episodic = bool(episodic)
        self.key_fn = key_fn
        self.hash_bits = int(hash_bits)
        self.lifelong_counts = CountTable()
        self.episodic_counts = CountTable()  # keys combined with the env index; tags hold the env index
        self.projection: np.ndarray | None = None
        if self.hash_bits:
            from sb3_intrinsic.bonuses.networks import flat_dim

            rng = np.random.default_rng(seed)
            self.projection = rng.standard_normal((flat_dim(observation_space), self.hash_bits)).astype(np.float32)

    # -- keys ----------------------------------------------------------------------------------------------------
    def keys(self, observations: Observation) -> np.ndarray:
        """One uint64 key per observation row."""
        if self.key_fn is not None:
            return hash_rows(np.asarray(self.key_fn(observations)))
        if self.projection is not None:
            features = flatten_preprocessed(preprocess_observations(observations, self.observation_space)).numpy()
            bits = (features @ self.projection) > 0
            weights = np.left_shift(np.uint64(1), np.arange(self.hash_bits, dtype=np.uint64))
            return (bits.astype(np.uint64) * weights).sum(axis=1, dtype=np.uint64)
        if isinstance(observations, dict):
            parts = [np.ascontiguousarray(observations[k]).reshape(len(observations[k]), -1).view(np.uint8) for k in sorted(observations)]
            return hash_rows(np.concatenate([p.reshape(len(p), -1) for p in parts], axis=1))
        return hash_rows(np.asarray(observations))

    def _next_keys(self, batch: TransitionBatch) -> np.ndarray:
        return require_state_keys(batch, "count") if self.key == "state" else self.keys(batch.next_observations)

    # -- recomputed at sampling time (IntrinsicReplayBuffer) -----------------------------------------------------
    def replay_keys(self, batch: TransitionBatch) -> np.ndarray:
        """The lifelong count key of each row's next state (what :meth:`update` counts), uint64 ``(N,)``: what a
        :class:`~sb3_intrinsic.integrations.replay.IntrinsicReplayBuffer` keeps to recompute the bonus later."""
        if self.episodic:
            raise ValueError("count: an episodic count cannot be recomputed in a replay buffer (the episode a "
                             "transition belonged to is over when it is sampled); use episodic=False")  # fmt: skip
        return self._next_keys(batch)

    def replay_bonus(self, keys: np.ndarray) -> np.ndarray:
        """``beta / sqrt(N(key))`` of stored keys (any shape) with the lifelong counts as they are *now*: every
        visit since the transition was stored lowers it. Changes no state.

        >>> bonus = CountBonus(spaces.Discrete(3), spaces.Discrete(2), beta=2.0)
        >>> batch = TransitionBatch(np.zeros(4), np.zeros(4), np.array([1, 1, 1, 2]), np.zeros(4, bool),
        ...     np.zeros(4, bool), np.zeros(4, int))
        >>> keys = bonus.replay_keys(batch)
        >>> _ = bonus.update(batch)  # state 1 counted 3 times, state 2 once
        >>> [round(float(r), 4) for r in bonus.replay_bonus(keys[[0, 3]])]  # 2 / sqrt(3), 2 / sqrt(1)
        [1.1547, 2.0]
        """
        keys = np.asarray(keys, dtype=np.uint64)
        counts = self.lifelong_counts.lookup(keys.reshape(-1)).reshape(keys.shape)
        # A key not counted (yet) pays as a first visit.
        return (self.beta / np.sqrt(np.maximum(counts, 1))).astype(np.float32)

    def _counts(self, batch: TransitionBatch) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """Visit counts of each row's next state, including this visit; and the keys used."""
        keys = self._next_keys(batch)
        if not self.episodic:
            return self.lifelong_counts.lookup(keys) + occurrence_rank(keys) + 1, {"keys": keys}
        segments = episode_segments(batch)
        env_keys = combine_keys(keys, batch.env_indices)
        # Only rows that continue the episode running before this batch see the stored episodic counts.
        prior = np.where(segments == 0, self.episodic_counts.lookup(env_keys), 0)
        within = occurrence_rank(combine_keys(env_keys, segments))
        return prior + within + 1, {"keys": keys, "env_keys": env_keys, "segments": segments}

    # -- the interface -------------------------------------------------------------------------------------------
    def compute(self, batch: TransitionBatch) -> np.ndarray:
        counts, _ = self._counts(batch)
        return (self.beta / np.sqrt(counts)).astype(np.float32)

    def update(self, batch: TransitionBatch) -> dict[str, float]:
        counts, parts = self._counts(batch)
        self.lifelong_counts.add(parts["keys"])
        if self.episodic:
            envs = batch.env_indices
            segments = parts["segments"]
            n_env = int(envs.max()) + 1 if len(envs) else 0
            last_segment = np.full(n_env, -1, dtype=np.int64)
            np.maximum.at(last_segment, envs, segments)
            ended = np.unique(envs[batch.dones])
            # Episodes that ended in the batch are forgotten; rows of the still-running episode are remembered.
            self.episodic_counts.remove_tags(ended)
            running = (segments == last_segment[envs]) & ~np.isin(envs, ended[self._ends_last(batch, ended)])
            self.episodic_counts.add(parts["env_keys"][running], tags=envs[running])
        return {
            "count/unique_states": float(len(self.lifelong_counts)),
            "count/mean_visit_count": float(np.mean(counts)) if len(counts) else 0.0,
        }

    @staticmethod
    def _ends_last(batch: TransitionBatch, ended: np.ndarray) -> np.ndarray:
        """For each env in ``ended``, whether its last row in the batch is an episode end."""
        last_row = np.full(int(batch.env_indices.max()) + 1, -1, dtype=np.int64)
        np.maximum.at(last_row, batch.env_indices, np.arange(len(batch)))
        return batch.dones[last_row[ended]] if len(ended) else np.zeros(0, dtype=bool)

    def reset(self, env_indices: np.ndarray | list[int] | None = None) -> None:
        if env_indices is None:
            self.episodic_counts = CountTable()
        else:
            self.episodic_counts.remove_tags(np.asarray(env_indices, dtype=np.int64))

    def _extra_state(self) -> dict[str, Any]:
        return {"projection": None if self.projection is None else self.projection.copy()}

    def _load_extra_state(self, state: dict[str, Any]) -> None:
        projection = None if state["projection"] is None else np.asarray(state["projection"])
        shape = None if self.projection is None else self.projection.shape
        if (None if projection is None else projection.shape) != shape:
            raise ValueError(
                f"SimHash projection of shape {None if projection is None else projection.shape} does not fit this "
                f"bonus's {shape} (hash_bits={self.hash_bits})"
            )
        self.projection = projection
