"""NGU's intrinsic reward (Badia et al. 2020): a k-NN episodic novelty modulated by lifelong RND novelty."""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
import torch as th
from gymnasium import spaces

from sb3_intrinsic.batch import Observation, TransitionBatch, episode_segments, index_observations, occurrence_rank
from sb3_intrinsic.bonuses.episodic import BatchMemo, PendingBatches, running_rows, score_distinct
from sb3_intrinsic.bonuses.learned import LearnedBonus, OptimizerKwargs, Unpack
from sb3_intrinsic.bonuses.registry import register_bonus
from sb3_intrinsic.bonuses.rnd import RNDBonus
from sb3_intrinsic.normalization import RunningMeanStd

#: Query rows per distance matrix against the episodic memory.
QUERY_CHUNK = 1024

#: Default ``distance_floor`` of :class:`NGUBonus`: ``d_m^2 >= DEFAULT_DISTANCE_FLOOR * m_2``.
DEFAULT_DISTANCE_FLOOR = 3e-3


class EpisodicTotals(NamedTuple):
    """The running sums behind ``d_m^2`` (squared k-NN distances) and ``m_2`` (squared embedding norms)."""

    distance_sum: float
    distance_count: int
    norm_sum: float
    norm_count: int


@register_bonus("ngu")
class NGUBonus(LearnedBonus):
    """NGU ``R_int = r_episodic(s') * min(max(alpha(s'), 1), L)`` (Badia et al. 2020, section 2 and Appendix A.1).

    **Episodic novelty.** Each env keeps a memory of the controllable embeddings of its current episode: ``f(s_0)``
    of the episode's first observation (as DEIR seeds it), then ``f(s')`` of every step (at most
    ``memory_capacity``, oldest dropped first; emptied at ``terminated`` or ``truncated``). For a new ``f(s')`` the
    squared distances ``d_i^2`` to its ``k`` nearest neighbours in the memory are divided by ``d_m^2``, the running
    mean of all such squared k-NN distances so far (lifelong, over all of training, updated with these distances
    before they are used, as in Algorithm 1; DEIR uses an exponential average, momentum 0.997, instead), floored at
    ``distance_floor * m_2`` with ``m_2`` the running mean of ``||f(s')||^2`` (kept the same way), then

        ``K_i = eps / (max(d_i^2 / d_m^2 - cluster_distance, 0) + eps)``, ``s = sqrt(sum_i K_i) + c``,
        ``r_episodic = 1 / s`` if ``s <= max_similarity`` else ``0``.

    A state close to many of the episode's states (a revisit) has ``K_i`` near 1 and pays about ``1/sqrt(k)``; a
    state far from all of them pays up to ``1/c``. With fewer than ``k`` states in the memory (the first ``k``
    steps of an episode) the neighbours there are count, as in DEIR and rllte (``.sort()[:k]``), so every step pays
    a positive, finite bonus (an earlier version paid 0 there, as the Deep RL Zoo port). The memory is searched
    with batched distance matrices, a chunk of rows at a time against the last ``memory_capacity`` embeddings of
    their episode, never row by row.

    **Why the floor.** Exact revisits add distances of 0 to ``d_m^2``. After a long stretch of one repeated observation
    (a stuck agent, a frozen screen) ``d_m^2`` is near 0, every later distance is "infinitely" far, every kernel value
    0, and every state pays near the cap ``1/c`` (measured, k = 2, after 150 updates on one observation: up to 866 on
    ordinary data, against 113 for a fresh bonus on the same data). The embeddings' own scale ``m_2`` does not collapse
    that way (a repeated observation keeps its embedding's norm), so ``d_m^2 >= distance_floor * m_2`` bounds what a
    stuck stretch does (there: 293 with the default floor). On ordinary data ``d_m^2`` stays above the floor and the
    rewards are the same to the bit: a random policy on MiniGrid-DoorKey-8x8 kept ``d_m^2 / m_2`` above 0.0128 (12
    rollouts of 8 x 128 steps), four times the default floor. ``distance_floor=0`` is the unfloored rule of the paper.

    ``f`` is an inverse-dynamics encoder (predict ``a`` from ``f(s), f(s')``), so only what the agent controls
    makes a state new.

    **Lifelong modulation.** ``alpha = 1 + (err(s') - mu_err) / sigma_err`` with ``err`` the RND error of
    :class:`~sb3_intrinsic.bonuses.rnd.RNDBonus` (held as ``self.rnd``, trained in :meth:`update`) and running
    mean and std of the errors seen by :meth:`update`; clipped to ``[1, L]`` it multiplies the episodic reward by
    up to ``L`` in states that are new over the whole of training.

    :param k: neighbours (10 in the paper)
    :param kernel_epsilon: ``eps`` of the kernel (1e-4 as rllte's ``kernel_epsilon`` and DEIR; the paper's main
        text writes 1e-3); smaller makes the kernel sharper, so only near-revisits count as similar
    :param cluster_distance: ``xi``: normalised squared distances below it count as the same state (8e-3)
    :param c: pseudo-count constant (1e-3); caps the reward at ``1/c``
    :param distance_floor: smallest ``d_m^2`` as a fraction of the running mean squared embedding norm (above);
        larger bounds the payout after a stretch of one repeated observation more tightly, but once it exceeds
        ``d_m^2 / m_2`` of normal use it changes every reward (more states read as revisits); 0 turns it off
    :param max_similarity: ``s_m`` (8): a state similar to this much of the memory pays nothing
    :param max_modulation: ``L`` (5), the largest lifelong multiplier
    :param memory_capacity: embeddings kept per env (30000 in the paper); bounds memory and search time
    :param features_dim: size of ``f`` (32 in the paper)
    :param hidden_dim: width of the hidden layers
    :param rnd_kwargs: keyword arguments of the :class:`~sb3_intrinsic.bonuses.rnd.RNDBonus` (its seed is
        ``seed + 1`` unless given)
    :param min_train_size: the networks train once this many transitions have been given to :meth:`update`
        (the episodic state advances on every call; see :class:`~sb3_intrinsic.bonuses.episodic.PendingBatches`)
    :param optimizer: the keywords of :class:`~sb3_intrinsic.bonuses.learned.OptimizerKwargs` (``lr``, ``batch_size``,
        ``n_epochs``, ``max_grad_norm``, ``seed``, ``device``); all default to
        :data:`~sb3_intrinsic.bonuses.learned.DEFAULT_OPTIMIZER` (``lr`` 3e-4, of the embedding network; the RND part
        takes its own in ``rnd_kwargs``)

    >>> from sb3_intrinsic.batch import TransitionBatch
    >>> bonus = NGUBonus(spaces.Box(-5.0, 5.0, (1,)), spaces.Discrete(2), k=1, features_dim=1)
    >>> bonus.model.encoder = th.nn.Identity()  # f(s) = s
    >>> nxt = np.array([[0.0], [1.0], [1.0]], np.float32)
    >>> batch = TransitionBatch(np.zeros((3, 1), np.float32), np.zeros(3), nxt, np.zeros(3, bool), np.zeros(3, bool),
    ...     np.zeros(3, int))
    >>> # memory: f(s_0) = 0. step 1: d^2 = 0 to s_0, d_m^2 = 0: K = 1, 1/(1 + c)
    >>> # step 2: d^2 = 1, d_m^2 = (0 + 1)/2, K = 1e-4/(2 - 8e-3 + 1e-4), 1/(sqrt(K) + c); step 3: a revisit, 1/(1 + c)
    >>> [round(float(r), 3) for r in bonus.episodic_rewards(batch)]
    [0.999, 123.685, 0.999]
    """

    # Reference: the NGU paper has no public code; DEIR's NGU on MiniGrid (swan-utokyo/deir scripts, DoorKey-8x8:
    # ``--int_rew_coef=1e-3``, rewards standardised in ``ppo_buffer.py``; its NGU scripts set the momentum to 0.0
    # where "standardize" keeps DEIR's default 0.9).
    reference_coef = 1e-3
    reference_normalize_rewards = "standardize"
    reference_clip_rewards = None

    #: Integrations must call :meth:`update` after every :meth:`compute`, so that the episodic state is never
    #: stale; the networks still train on batches of ``min_train_size`` (see ``PendingBatches``).
    trains_network = False

    def __init__(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        *,
        k: int = 10,
        kernel_epsilon: float = 1e-4,
        cluster_distance: float = 8e-3,
        c: float = 1e-3,
        distance_floor: float = DEFAULT_DISTANCE_FLOOR,
        max_similarity: float = 8.0,
        max_modulation: float = 5.0,
        memory_capacity: int = 30000,
        features_dim: int = 32,
        hidden_dim: int = 128,
        rnd_kwargs: dict[str, Any] | None = None,
        min_train_size: int = 256,
        **optimizer: Unpack[OptimizerKwargs],
    ):
        super().__init__(observation_space, action_space, **optimizer)
        self.pending = PendingBatches(min_train_size)
        if k < 1:
            raise ValueError(f"k must be >= 1, got {k}")
        for name, value in (("kernel_epsilon", kernel_epsilon), ("c", c), ("max_similarity", max_similarity)):
            if not value > 0:
                raise ValueError(f"{name} must be > 0, got {value}")
        for name, value in (("cluster_distance", cluster_distance), ("distance_floor", distance_floor)):
            if not value >= 0:
                raise ValueError(f"{name} must be >= 0, got {value}")
        if not max_modulation >= 1:
            raise ValueError(f"max_modulation must be >= 1, got {max_modulation}")
        if memory_capacity < k:
            raise ValueError(f"memory_capacity must be >= k ({k}), got {memory_capacity}")
        self.k = int(k)
        self.kernel_epsilon = float(kernel_epsilon)
        self.cluster_distance = float(cluster_distance)
        self.c = float(c)
        self.distance_floor = float(distance_floor)
        self.max_similarity = float(max_similarity)
        self.max_modulation = float(max_modulation)
        self.memory_capacity = int(memory_capacity)
        self.features_dim = int(features_dim)
        self.model = self._trained_inverse_dynamics(features_dim, hidden_dim)
        rnd_kwargs = {"seed": self.seed + 1, **(rnd_kwargs or {})}
        self.rnd = RNDBonus(observation_space, action_space, device=self.device, **rnd_kwargs)
        self.error_stats = RunningMeanStd(shape=()).to(self.device)
        # Per env: the embeddings of the running episode, oldest first, (length, features_dim).
        self.memory: list[th.Tensor] = []
        # Running mean d_m^2 of squared k-NN distances, as a float64 sum and count.
        self.distance_sum = 0.0
        self.distance_count = 0
        # Running mean m_2 of ||f(s')||^2 (the scale of the floor), as a float64 sum; its count is the rows seen.
        self.norm_sum = 0.0
        self.norm_count = 0
        self.memo = BatchMemo()

    # -- embeddings ----------------------------------------------------------------------------------------------
    @th.no_grad()
    def embed(self, observations: Observation) -> th.Tensor:
        """The controllable embedding ``f(s)`` of observation rows, ``(N, features_dim)``, in eval mode."""
        return self._encode_distinct(self.model, observations, self.features_dim).float()

    def _env_memory(self, env: int) -> th.Tensor:
        if env < len(self.memory):
            return self.memory[env]
        return th.zeros(0, self.features_dim, device=self.device)

    # -- episodic novelty ----------------------------------------------------------------------------------------
    def episode_starts(self, batch: TransitionBatch) -> np.ndarray:
        """Rows that start an episode, bool ``(N,)``: the first row after an episode end in the batch, or an env's
        first row when its memory is empty (a new env, an episode that ended with the last batch, a reset)."""
        segments = episode_segments(batch)
        first = occurrence_rank(batch.env_indices * (int(segments.max()) + 1) + segments) == 0
        stored = np.array([len(self._env_memory(int(e))) for e in range(int(batch.env_indices.max()) + 1)])
        return first & ((segments > 0) | (stored[batch.env_indices] == 0))

    @th.no_grad()
    def _knn(
        self, batch: TransitionBatch, y: th.Tensor, x0: th.Tensor, starts: np.ndarray
    ) -> tuple[th.Tensor, list[th.Tensor]]:
        """Squared distances ``(N, k)`` to the (up to) k nearest earlier states of each row's episode, ``inf``
        where there are fewer, and each env's memory after the batch. ``x0`` holds ``f(s_0)`` of the rows in
        ``starts``, stored before their ``f(s')``. Changes no state."""
        n, k, capacity = len(batch), self.k, self.memory_capacity
        envs = batch.env_indices
        segments = episode_segments(batch)
        keep = running_rows(batch, segments)
        knn = th.full((n, k), float("inf"), device=self.device)
        n_envs = max(len(self.memory), int(envs.max()) + 1 if n else 0)
        new_memory = [self._env_memory(e) for e in range(n_envs)]
        x0_of = np.cumsum(starts) - 1  # row -> its row in x0 (for the rows in starts)
        for env in np.unique(envs):  # a loop over envs; inside, batched distance matrices
            rows = np.flatnonzero(envs == env)
            memory = self._env_memory(int(env))
            stored = len(memory)
            first = starts[rows]
            # Sequence: the stored memory, then per row f(s_0) (episode starts only) and f(s').
            y_pos = stored + np.cumsum(1 + first.astype(np.int64)) - 1
            seq = th.empty(y_pos[-1] + 1, self.features_dim, device=self.device)
            seq[:stored] = memory
            seq[th.as_tensor(y_pos, device=self.device)] = y[rows]
            if first.any():
                seq[th.as_tensor(y_pos[first] - 1, device=self.device)] = x0[x0_of[rows[first]]]
            seg_np = np.zeros(len(seq), dtype=np.int64)
            seg_np[y_pos] = segments[rows]
            seg_np[y_pos[first] - 1] = segments[rows[first]]
            seg = th.as_tensor(seg_np, device=self.device)
            # First position of each position's episode (segments are non-decreasing along the sequence).
            episode_start = np.searchsorted(seg_np, seg_np, side="left")
            for c in range(0, len(rows), QUERY_CHUNK):
                qpos = y_pos[c : c + QUERY_CHUNK]
                a, b = int(qpos[0]), int(qpos[-1]) + 1
                w0 = max(0, a - capacity, int(episode_start[a]))
                # Exact differences, not the matrix-product shortcut: a revisit must be at distance 0.
                d2 = th.cdist(seq[qpos], seq[w0:b], compute_mode="donot_use_mm_for_euclid_dist").pow(2)
                q = th.as_tensor(qpos, device=self.device)[:, None]
                j = th.arange(w0, b, device=self.device)[None, :]
                valid = (j < q) & (q - j <= capacity) & (seg[j] == seg[q])
                d2 = d2.masked_fill(~valid, float("inf"))
                kk = min(k, d2.shape[1])
                knn[th.as_tensor(rows[c : c + QUERY_CHUNK], device=self.device), :kk] = d2.topk(
                    kk, dim=1, largest=False
                ).values
            running = keep[rows]
            if not running.any():
                new_memory[env] = th.zeros(0, self.features_dim, device=self.device)
            else:
                # The running episode is the tail of the sequence (with its f(s_0) if it started in this batch).
                r = int(np.flatnonzero(running)[0])
                start = 0 if running.all() else int(y_pos[r]) - int(first[r])
                new_memory[env] = seq[max(start, len(seq) - capacity) :].clone()
        return knn, new_memory

    @th.no_grad()
    def _episodic(self, batch: TransitionBatch) -> tuple[th.Tensor, list[th.Tensor], EpisodicTotals]:
        starts = self.episode_starts(batch)
        x0 = self.embed(index_observations(batch.observations, np.flatnonzero(starts)))
        y = self.embed(batch.next_observations)
        knn, new_memory = self._knn(batch, y, x0, starts)
        found = th.isfinite(knn)
        safe_knn = th.where(found, knn.double(), th.zeros_like(knn, dtype=th.float64))
        # d_m^2 and m_2 after each row has added its own distances and norm (rows in time-major order).
        running_sum = self.distance_sum + th.cumsum(safe_knn.sum(dim=1), dim=0)
        running_count = self.distance_count + th.cumsum(found.sum(dim=1), dim=0)
        norm_sum = self.norm_sum + th.cumsum(y.double().pow(2).sum(dim=1), dim=0)
        norm_count = self.norm_count + th.arange(1, len(y) + 1, device=self.device)
        mean = th.where(running_count > 0, running_sum / running_count.clamp_min(1), th.zeros_like(running_sum))
        mean = th.maximum(mean, self.distance_floor * norm_sum / norm_count)  # the floor (class docstring)
        normalised = th.where(mean[:, None] > 0, safe_knn / mean.clamp_min(1e-300)[:, None], th.zeros_like(safe_knn))
        normalised = (normalised - self.cluster_distance).clamp_min(0.0)
        kernel = th.where(found, self.kernel_epsilon / (normalised + self.kernel_epsilon), 0.0)
        similarity = kernel.sum(dim=1).sqrt() + self.c
        reward = th.where(similarity <= self.max_similarity, 1.0 / similarity, th.zeros_like(similarity))
        if len(knn) == 0:
            kept = (self.distance_sum, self.distance_count, self.norm_sum, self.norm_count)
            return reward, new_memory, EpisodicTotals(*kept)
        last = (float(running_sum[-1]), int(running_count[-1]), float(norm_sum[-1]), int(norm_count[-1]))
        return reward, new_memory, EpisodicTotals(*last)

    # compute() works these out and update() of the same batch reuses them (see BatchMemo): exact, since nothing
    # trains in between, and it halves the network passes of a rollout.
    def _episodic_of(self, batch: TransitionBatch) -> tuple[th.Tensor, list[th.Tensor], EpisodicTotals]:
        return self.memo.get(batch, "episodic", lambda: self._episodic(batch))

    def _errors_of(self, batch: TransitionBatch) -> th.Tensor:
        """RND errors of the next observations, float64 ``(N,)``, with the predictor as it is now."""

        def errors() -> th.Tensor:
            novelty = score_distinct(self.rnd.novelty, batch.next_observations)
            return th.as_tensor(novelty, dtype=th.float64, device=self.device)

        return self.memo.get(batch, "rnd_errors", errors)

    def episodic_rewards(self, batch: TransitionBatch) -> np.ndarray:
        """``r_episodic`` of each row; changes no state."""
        if len(batch) == 0:
            return np.zeros(0, dtype=np.float32)
        reward, _, _ = self._episodic_of(batch)
        return reward.cpu().numpy().astype(np.float32)

    def lifelong_modulator(self, batch: TransitionBatch) -> np.ndarray:
        """``min(max(alpha, 1), L)`` of each row; changes no state."""
        alpha = 1.0 + self.error_stats.normalize(self._errors_of(batch))
        return alpha.clamp(1.0, self.max_modulation).cpu().numpy().astype(np.float32)

    # -- the interface -------------------------------------------------------------------------------------------
    def compute(self, batch: TransitionBatch) -> np.ndarray:
        if len(batch) == 0:
            return np.zeros(0, dtype=np.float32)
        return (self.episodic_rewards(batch) * self.lifelong_modulator(batch)).astype(np.float32)

    def _advance(self, batch: TransitionBatch) -> None:
        _, self.memory, totals = self._episodic_of(batch)
        self.distance_sum, self.distance_count, self.norm_sum, self.norm_count = totals

    def _observe(self, batch: TransitionBatch) -> None:
        # The errors before the RND predictor trains on this batch (it trains after the embedding, in update).
        self.error_stats.update(self._errors_of(batch))

    def update(self, batch: TransitionBatch) -> dict[str, float]:
        if len(batch) == 0:
            return {}
        try:
            self._advance(batch)  # every batch, before the next compute: the episodes must not lag
            ready = self.pending.push(batch)
            if ready is None:
                return {}
            metrics = super().update(ready)  # _observe (error statistics), then the embedding's gradient steps
            metrics.update(self.rnd.update(ready))
            return metrics
        finally:
            self.memo.clear()  # the memory and the networks have moved on

    def _loss(self, batch: TransitionBatch) -> tuple[th.Tensor, dict[str, float]]:
        return self._inverse_dynamics_loss(self.model, batch)

    def reset(self, env_indices: np.ndarray | list[int] | None = None) -> None:
        self.memo.clear()
        envs = range(len(self.memory)) if env_indices is None else np.asarray(env_indices, dtype=np.int64)
        for env in envs:
            if env < len(self.memory):
                self.memory[int(env)] = th.zeros(0, self.features_dim, device=self.device)

    def _extra_state(self) -> dict[str, Any]:
        return {
            **super()._extra_state(),
            "memory": [m.clone() for m in self.memory],
            "distance_sum": self.distance_sum,
            "distance_count": self.distance_count,
            "norm_sum": self.norm_sum,
            "norm_count": self.norm_count,
        }

    def _load_extra_state(self, state: dict[str, Any]) -> None:
        super()._load_extra_state(state)
        self.memo.clear()
        self.memory = [m.to(self.device).clone() for m in state["memory"]]
        self.distance_sum = float(state["distance_sum"])
        self.distance_count = int(state["distance_count"])
        # Checkpoints written before the distance floor have no m_2: it restarts from the next batch.
        self.norm_sum = float(state.get("norm_sum", 0.0))
        self.norm_count = int(state.get("norm_count", 0))
