"""E3B (Henaff et al. 2022): an elliptical episodic bonus on inverse-dynamics features."""

from __future__ import annotations

from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces

from sb3_intrinsic.batch import Observation, TransitionBatch
from sb3_intrinsic.bonuses.episodic import BatchMemo, PendingBatches, step_order
from sb3_intrinsic.bonuses.learned import DEFAULT_OPTIMIZER, LearnedBonus, OptimizerKwargs, Unpack
from sb3_intrinsic.bonuses.registry import register_bonus


@register_bonus("e3b")
class E3BBonus(LearnedBonus):
    """E3B ``R_int(s_t, a_t, s_{t+1}) = phi(s_t)^T C_t^{-1} phi(s_t)``, ``C_t = ridge I + sum_{i<t} phi(s_i) phi(s_i)^T``.

    Henaff et al. 2022 (Algorithm 1): ``C`` starts at ``ridge * I`` at every episode start of each env, the bonus
    of a state is read before its own ``phi`` is added, and ``C^{-1}`` follows each step by the Sherman-Morrison
    rank-one update ``C^{-1} - u u^T / (1 + phi^T u)``, ``u = C^{-1} phi``. The bonus is an elliptical (count-like)
    measure of how new a state is relative to everything the episode has shown: it equals
    ``exp(log det C_{t+1} - log det C_t) - 1``, generalising ``1/N`` counts to continuous features.

    As in the authors' code (facebookresearch/e3b ``minihack/src/utils.py``, the actor loop), the state scored on a
    transition is the one it leaves, ``s_t``, encoded before the step, so the episode's first observation ``s_0``
    enters ``C``, and the first transition of every episode pays 0 (``if step == 0: b = 0``: against
    ``C_0 = ridge I`` every state would look maximally new). The terminal observation is never scored.
    ``score_next_observation=True`` scores ``s_{t+1}`` instead and pays the first step (this project's earlier
    rule: ``s_0`` is then never in ``C``).

    ``phi`` is the encoder of an inverse-dynamics model (predict ``a`` from ``phi(s), phi(s')``; cross-entropy,
    or the losses of :func:`~sb3_intrinsic.bonuses.inverse_dynamics.inverse_dynamics_loss` for other action spaces), so it
    keeps what the agent controls. The recursion runs over time steps, one batched operation per step over all envs
    (``C^{-1}`` is held in float64 per env, so long episodes keep it symmetric positive definite).
    :meth:`update` carries each env's ``C^{-1}`` past the batch at once (with the encoder as it was in
    :meth:`compute`) and trains the encoder once ``min_train_size`` transitions have come in.

    :param ridge: ``lambda`` of ``C_0 = lambda I`` (0.1 in the paper); smaller makes the first visits pay more
        (a fresh episode pays ``||phi||^2 / lambda``) and the bonus fall faster with repeats
    :param features_dim: size of ``phi`` (and of ``C``); more features keep more states apart and make a long
        episode exhaust the elliptical budget later. The authors use 1024 (``--hidden_dim``), rllte 128 (the
        default here). The recursion costs ``features_dim ** 2`` per step and env: compute + update of a 1,024-row
        MiniGrid rollout (8 envs) took 0.22 s at 64, 0.28 s at 128, 0.40 s at 256 and 3.5 s at 1024 (one core,
        ``benchmarks/bonus_update_cost.py``), against about 0.2 s for PPO to collect and train on it
    :param hidden_dim: width of the hidden layers
    :param score_next_observation: score ``phi(s_{t+1})`` and pay the first step (see above); ``False``: the
        authors' ``phi(s_t)``, 0 at each episode's first step
    :param min_train_size: the networks train once this many transitions have been given to :meth:`update`
        (the episodic state advances on every call; see :class:`~sb3_intrinsic.bonuses.episodic.PendingBatches`)
    :param optimizer: the keywords of :class:`~sb3_intrinsic.bonuses.learned.OptimizerKwargs` (``lr``, ``batch_size``,
        ``n_epochs``, ``max_grad_norm``, ``seed``, ``device``); here ``lr`` defaults to 1e-4 (the inverse-dynamics
        model's; the authors' ``predictor_learning_rate``), the others to those of
        :data:`~sb3_intrinsic.bonuses.learned.DEFAULT_OPTIMIZER`

    >>> from sb3_intrinsic.batch import TransitionBatch
    >>> bonus = E3BBonus(spaces.Box(-1.0, 1.0, (2,)), spaces.Discrete(2), ridge=0.5, features_dim=2)
    >>> bonus.model.encoder = th.nn.Identity()  # phi(s) = s, to read the numbers
    >>> obs = np.array([[1.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 0.0]], np.float32)
    >>> batch = TransitionBatch(obs, np.zeros(4), np.zeros((4, 2), np.float32),
    ...     terminated=[False, False, True, False], truncated=np.zeros(4, bool), env_indices=np.zeros(4, int))
    >>> [round(float(r), 4) for r in bonus.compute(batch)]  # first step: 0; 1/(0.5 + 1); 1/0.5; new episode: 0
    [0.0, 0.6667, 2.0, 0.0]
    """

    # Reference: E3B's code (facebookresearch/e3b ``src/algos/e3b.py:81-86``, ``reward_norm='int'``) divides by the
    # running std of the intrinsic rewards, with intrinsic_reward_coef 1.0 (``sweep_slurm_neurips_2022.py``).
    reference_coef = 1.0
    reference_normalize_rewards = "reward"
    reference_clip_rewards = None
    optimizer_defaults = {**DEFAULT_OPTIMIZER, "lr": 1e-4}

    #: Integrations must call :meth:`update` after every :meth:`compute`, so that the episodic state is never
    #: stale; the networks still train on batches of ``min_train_size`` (see ``PendingBatches``).
    trains_network = False

    def __init__(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        *,
        ridge: float = 0.1,
        features_dim: int = 128,
        hidden_dim: int = 128,
        min_train_size: int = 256,
        score_next_observation: bool = False,
        **optimizer: Unpack[OptimizerKwargs],
    ):
        super().__init__(observation_space, action_space, **optimizer)
        self.pending = PendingBatches(min_train_size)
        if not ridge > 0:
            raise ValueError(f"ridge must be > 0, got {ridge}")
        self.ridge = float(ridge)
        self.features_dim = int(features_dim)
        self.score_next_observation = bool(score_next_observation)
        self.model = self._trained_inverse_dynamics(features_dim, hidden_dim)
        # C^{-1} of the episode each env is running, (n_envs, d, d); grown when a new env index shows up.
        self.inverse_covariance = th.zeros(
            0, self.features_dim, self.features_dim, dtype=th.float64, device=self.device
        )
        # Whether each env's next row is the first step of an episode (paid 0 unless score_next_observation).
        self.episode_start = th.zeros(0, dtype=th.bool, device=self.device)
        self.memo = BatchMemo()

    # -- features and the elliptical recursion ---------------------------------------------------------------------
    @th.no_grad()
    def embed(self, observations: Observation) -> th.Tensor:
        """``phi(s)`` of observation rows, ``(N, features_dim)``, in eval mode."""
        return self._encode_distinct(self.model, observations, self.features_dim)

    def _fresh(self, n: int) -> th.Tensor:
        eye = th.eye(self.features_dim, dtype=th.float64, device=self.device) / self.ridge
        return eye.expand(n, -1, -1).clone()

    def _grown(self, n_envs: int) -> th.Tensor:
        """A copy of the stored ``C^{-1}``, with fresh episodes for env indices not seen before."""
        have = len(self.inverse_covariance)
        return (
            th.cat([self.inverse_covariance, self._fresh(max(0, n_envs - have))])
            if n_envs > have
            else self.inverse_covariance.clone()
        )

    def _grown_starts(self, n_envs: int) -> th.Tensor:
        """A copy of the stored episode-start flags; env indices not seen before start an episode."""
        fresh = th.ones(max(0, n_envs - len(self.episode_start)), dtype=th.bool, device=self.device)
        return th.cat([self.episode_start, fresh])

    @th.no_grad()
    def _elliptical(self, batch: TransitionBatch, phi: th.Tensor) -> tuple[th.Tensor, th.Tensor, th.Tensor]:
        """Bonus of each row, each env's ``C^{-1}`` and episode-start flag after the batch; changes no state."""
        n = len(batch)
        n_envs = int(batch.env_indices.max()) + 1 if n else 0
        cinv = self._grown(n_envs)
        starts = self._grown_starts(max(n_envs, len(cinv)))
        bonus = th.zeros(n, dtype=th.float64, device=self.device)
        phi = phi.to(th.float64)
        fresh = self._fresh(1)[0]
        all_envs = np.arange(len(cinv))
        # A loop over time steps is inherent to the recursion; each step is one batched update of all its envs.
        for rows_np in step_order(batch.env_indices):
            envs_np = batch.env_indices[rows_np]
            every_env = len(envs_np) == len(all_envs) and bool((envs_np == all_envs).all())
            rows = th.as_tensor(rows_np, device=self.device)
            e = None if every_env else th.as_tensor(envs_np, device=self.device)
            c = cinv if every_env else cinv[e]  # a full time-major step works in place, without a gather
            f = phi[rows]
            u = th.bmm(c, f.unsqueeze(-1)).squeeze(-1)
            b = (f * u).sum(dim=1)
            envs = th.as_tensor(envs_np, device=self.device)
            # The authors' `if step == 0: b = 0`; C still takes in phi(s_0) below, with the unclipped b.
            paid = b if self.score_next_observation else b.masked_fill(starts[envs], 0.0)
            bonus[rows] = paid
            # Sherman-Morrison: C^{-1} - u u^T / (1 + b), as one batched rank-one update with v = u / sqrt(1 + b)
            v = u / th.sqrt(1.0 + b).unsqueeze(1)
            c.baddbmm_(v.unsqueeze(2), v.unsqueeze(1), alpha=-1.0)
            ended = batch.dones[rows_np]
            starts[envs] = th.as_tensor(ended, device=self.device)
            if ended.any():
                c[th.as_tensor(ended, device=self.device)] = fresh  # C_0 = ridge * I for the env's next episode
            if not every_env:
                cinv[e] = c
        return bonus, cinv, starts

    # -- the interface -------------------------------------------------------------------------------------------
    def compute(self, batch: TransitionBatch) -> np.ndarray:
        if len(batch) == 0:
            return np.zeros(0, dtype=np.float32)
        bonus, _, _ = self._elliptical_of(batch)
        return bonus.cpu().numpy().astype(np.float32)

    def _elliptical_of(self, batch: TransitionBatch) -> tuple[th.Tensor, th.Tensor, th.Tensor]:
        # Worked out by compute() and reused by update() of the same batch (see BatchMemo): nothing trains between.
        scored = batch.next_observations if self.score_next_observation else batch.observations
        return self.memo.get(batch, "elliptical", lambda: self._elliptical(batch, self.embed(scored)))

    def _advance(self, batch: TransitionBatch) -> None:
        _, self.inverse_covariance, self.episode_start = self._elliptical_of(batch)

    def update(self, batch: TransitionBatch) -> dict[str, float]:
        if len(batch) == 0:
            return {}
        try:
            self._advance(batch)  # every batch, before the next compute: the episodes must not lag
            ready = self.pending.push(batch)
            return super().update(ready) if ready is not None else {}
        finally:
            self.memo.clear()  # the episodes and the features have moved on

    def _loss(self, batch: TransitionBatch) -> tuple[th.Tensor, dict[str, float]]:
        return self._inverse_dynamics_loss(self.model, batch)

    def reset(self, env_indices: np.ndarray | list[int] | None = None) -> None:
        self.memo.clear()
        if env_indices is None:
            self.inverse_covariance = self.inverse_covariance[:0].clone()
            self.episode_start = self.episode_start[:0].clone()
            return
        idx = th.as_tensor(np.asarray(env_indices, dtype=np.int64), device=self.device)
        known = idx[idx < len(self.inverse_covariance)]
        self.inverse_covariance[known] = self._fresh(len(known))
        self.episode_start[idx[idx < len(self.episode_start)]] = True

    def _extra_state(self) -> dict[str, Any]:
        return {
            **super()._extra_state(),
            "inverse_covariance": self.inverse_covariance.clone(),
            "episode_start": self.episode_start.clone(),
        }

    def _load_extra_state(self, state: dict[str, Any]) -> None:
        super()._load_extra_state(state)
        self.memo.clear()
        self.inverse_covariance = state["inverse_covariance"].to(self.device, th.float64).clone()
        self.episode_start = state["episode_start"].to(self.device, th.bool).clone()
