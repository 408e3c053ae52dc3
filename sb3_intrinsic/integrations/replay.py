"""A replay buffer that pays each sampled transition the bonus of its state *now*: :class:`IntrinsicReplayBuffer`."""

from __future__ import annotations

from typing import Any, Callable

import numpy as np
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.type_aliases import ReplayBufferSamples
from stable_baselines3.common.vec_env import VecNormalize


class IntrinsicReplayBuffer(ReplayBuffer):
    """SB3's :class:`~stable_baselines3.common.buffers.ReplayBuffer` whose sampled rewards are
    ``r_ext + coef * bonus(now)``: the bonus is recomputed at training time, not frozen at storage.

    A transition stored in a large buffer otherwise keeps the novelty it had when it was stored: a state visited
    a thousand times since still pays its first-visit bonus whenever it is replayed. Here ``rewards`` keeps the
    environment's reward only, ``bonus_keys`` keeps each transition's key (a count key: the bonus must be cheap
    to recompute from it), and :meth:`sample` adds ``relabel(keys)`` of the sampled rows, in one batched call.
    :class:`~sb3_intrinsic.IntrinsicRewardCallback` with ``recompute_replay=True`` writes the keys and sets
    ``relabel``; without it the buffer is SB3's.

    Pass it as ``DQN(..., replay_buffer_class=IntrinsicReplayBuffer)``. SB3 then uses it instead of its n-step
    buffer: the targets are one-step (``n_steps`` > 1 is not supported with it).

    >>> from gymnasium import spaces
    >>> buffer = IntrinsicReplayBuffer(4, spaces.Discrete(3), spaces.Discrete(2), device="cpu")
    >>> for s in (0, 1, 1):
    ...     buffer.add(np.array([s]), np.array([s]), np.array([0]), np.array([1.0]), np.array([False]), [{}])
    >>> buffer.bonus_keys[:3, 0] = [7, 8, 8]  # the callback writes them
    >>> buffer.relabel = lambda keys: np.where(keys == 8, 0.5, 0.25).astype(np.float32)
    >>> buffer._get_samples(np.array([0, 1, 2])).rewards.flatten().tolist()  # 1 + bonus now; rewards keep 1
    [1.25, 1.5, 1.5]
    >>> buffer.rewards[:3, 0].tolist()
    [1.0, 1.0, 1.0]
    """

    def __init__(self, *args: Any, **kwargs: Any):
        super().__init__(*args, **kwargs)
        self.bonus_keys = np.zeros((self.buffer_size, self.n_envs), dtype=np.uint64)
        # Sampled rows are written here, then read by SB3's own sampling (which draws the env of each row).
        self._relabelled = np.zeros_like(self.rewards)
        self.relabel: Callable[[np.ndarray], np.ndarray] | None = None

    def _get_samples(self, batch_inds: np.ndarray, env: VecNormalize | None = None) -> ReplayBufferSamples:
        if self.relabel is None:
            return super()._get_samples(batch_inds, env)
        bonus = np.asarray(self.relabel(self.bonus_keys[batch_inds]), dtype=np.float32)
        self._relabelled[batch_inds] = self.rewards[batch_inds] + bonus
        extrinsic, self.rewards = self.rewards, self._relabelled
        try:  # SB3's sampling, unchanged, reading the relabelled rows (every row it reads is one of batch_inds)
            return super()._get_samples(batch_inds, env)
        finally:
            self.rewards = extrinsic

    def __getstate__(self) -> dict[str, Any]:
        # `relabel` belongs to the callback (and its bonus): a saved buffer keeps the keys, not the function.
        state = dict(self.__dict__)
        state["relabel"] = None
        return state
