"""Random Network Distillation (Burda et al. 2018): the error of predicting a fixed random network."""

from __future__ import annotations

import numpy as np
import torch as th
from gymnasium import spaces
from torch import nn

from sb3_intrinsic.batch import Observation, TransitionBatch, index_observations, observation_count
from sb3_intrinsic.bonuses.base import as_reward_array
from sb3_intrinsic.bonuses.episodic import score_distinct, unique_observations
from sb3_intrinsic.bonuses.learned import (
    COMPUTE_CHUNK,
    DEFAULT_OPTIMIZER,
    LearnedBonus,
    ObservationNormalizer,
    OptimizerKwargs,
    Unpack,
    seeded,
)
from sb3_intrinsic.bonuses.networks import ObservationEncoder, Tensors
from sb3_intrinsic.bonuses.registry import register_bonus

REDUCTIONS = ("sum", "mean", "norm")


@register_bonus("rnd")
class RNDBonus(LearnedBonus):
    """RND novelty ``R_int = ||f_hat(s') - f(s')||^2`` (the chapter's 15.2.2; Burda et al. 2018).

    ``f`` is a randomly initialised network that never trains; the predictor ``f_hat`` (deeper than ``f``, as in
    the paper) learns to match it on the states seen, so the error falls where the agent has been and stays high
    elsewhere. Both read the next observation, preprocessed and normalised element by element with a running
    mean and std, clipped to ``[-clip_obs, clip_obs]`` (the paper's [-5, 5]): without it a random network's
    output hardly varies between observations. The statistics move in :meth:`update` (before its gradient steps,
    as in CleanRL's ``ppo_rnd_envpool.py``) and in :meth:`update_observation_stats` (a warm-up with a random
    policy, CleanRL's ``num_iterations_obs_norm_init``); until then they are mean 0, std 1.

    :meth:`update` trains the predictor as the authors' code does (openai/random-network-distillation
    ``run_atari.py``: ``nepochs=4``, ``nminibatches=4``, ``proportion_of_exp_used_for_predictor_update=1.0``): 4
    shuffled passes over the batch, in mini-batches of ``batch_size`` (256: 4 mini-batches of an 8 x 128 rollout),
    each step on a random ``update_proportion`` of its mini-batch. That is 4 predictor sample-updates per transition;
    CleanRL's ``ppo_rnd_envpool.py`` masks each mini-batch at 0.25 (``update_proportion=0.25``: 1 per transition),
    a device of Burda et al. to keep the predictor from learning too fast with 128 envs or more. Fewer updates make
    novelty fade more slowly. The update normalises the batch and runs the fixed target on it once, not once per
    epoch: the same numbers as recomputing them for every mini-batch, at a lower cost. Both networks run once per
    distinct observation (of the batch in :meth:`compute`, of a mini-batch's trained rows in :meth:`update`; see
    :meth:`~sb3_intrinsic.bonuses.learned.LearnedBonus._encode_rows`): the same rewards, losses and gradients.

    The predictor loss is the squared error averaged over output features (for ``reduction="norm"``: the mean
    L2 norm, the NovelD code's ``compute_rnd_loss``); the logged ``rnd/predictor_loss`` is its mean over the rows
    trained on (over all rows of a mini-batch that drew none), before the step; ``rnd/update_fraction`` is the share
    of rows trained on.

    :param features_dim: output size of the target and predictor networks (512 in the paper)
    :param hidden_dim: width of the hidden layers
    :param update_proportion: share of each mini-batch the predictor trains on, in (0, 1] (1.0 in the RND code,
        0.25 in CleanRL and the paper's 128-env runs)
    :param reduction: ``"mean"`` (default) squared error over output features, as the official code
        (openai/random-network-distillation) computes the reward; ``"sum"``: the chapter's squared norm,
        ``features_dim`` times larger (CleanRL pays half of it); ``"norm"``: the L2 norm of the error, as the
        NovelD code (``torch.norm(pred - target, dim=2)``), also its training loss
    :param clip_obs: clip of the normalised observation (``None``: no clip)
    :param optimizer: the keywords of :class:`~sb3_intrinsic.bonuses.learned.OptimizerKwargs` (``lr``, ``batch_size``,
        ``n_epochs``, ``max_grad_norm``, ``seed``, ``device``); here ``lr`` defaults to 1e-4 (the paper and CleanRL;
        larger makes novelty fade faster) and ``n_epochs`` to 4 (the RND code and CleanRL), the others to those of
        :data:`~sb3_intrinsic.bonuses.learned.DEFAULT_OPTIMIZER`; ``seed`` also seeds the update masks

    >>> from sb3_intrinsic.batch import TransitionBatch
    >>> bonus = RNDBonus(spaces.Box(-1.0, 1.0, (3,)), spaces.Discrete(2), features_dim=2, hidden_dim=8)
    >>> with th.no_grad():  # constant networks: target outputs (1, 2), predictor (0, 0)
    ...     _ = bonus.target.head[-1].weight.zero_(), bonus.target.head[-1].bias.copy_(th.tensor([1.0, 2.0]))
    ...     _ = bonus.predictor[-1].weight.zero_(), bonus.predictor[-1].bias.zero_()
    >>> [round(float(r), 3) for r in bonus.novelty(np.zeros((2, 3), np.float32))]  # (1 + 4) / 2
    [2.5, 2.5]
    >>> seen, unseen = np.full((64, 3), 0.5, np.float32), np.full((1, 3), -0.5, np.float32)
    >>> bonus = RNDBonus(spaces.Box(-1.0, 1.0, (3,)), spaces.Discrete(2), lr=1e-3, features_dim=16, hidden_dim=32,
    ...     update_proportion=1.0)
    >>> batch = TransitionBatch(seen, np.zeros(64), seen, np.zeros(64, bool), np.zeros(64, bool), np.zeros(64, int))
    >>> for _ in range(50):
    ...     _ = bonus.update(batch)  # sees the state ``seen`` 3200 times
    >>> bool(bonus.novelty(unseen)[0] > 10 * bonus.novelty(seen[:1])[0])
    True
    """

    # Reference: RND divides by the running std of the non-episodic intrinsic return (``ppo_agent.py`` rff_int,
    # Burda et al. 2018); the policy follows 2 * A_ext + 1 * A_int (``int_coef=1``, ``ext_coef=2``, also CleanRL
    # ``ppo_rnd_envpool.py``), an intrinsic-to-extrinsic ratio of 0.5.
    reference_coef = 0.5
    reference_normalize_rewards = "return"
    reference_clip_rewards = None
    optimizer_defaults = {**DEFAULT_OPTIMIZER, "lr": 1e-4, "n_epochs": 4}

    def __init__(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        *,
        features_dim: int = 128,
        hidden_dim: int = 256,
        update_proportion: float = 1.0,
        reduction: str = "mean",
        clip_obs: float | None = 5.0,
        **optimizer: Unpack[OptimizerKwargs],
    ):
        super().__init__(observation_space, action_space, **optimizer)
        if not 0.0 < update_proportion <= 1.0:
            raise ValueError(f"update_proportion must be in (0, 1], got {update_proportion}")
        if reduction not in REDUCTIONS:
            raise ValueError(f"reduction must be one of {REDUCTIONS}, got {reduction!r}")
        if features_dim < 1 or hidden_dim < 1:
            raise ValueError(f"features_dim and hidden_dim must be >= 1, got {features_dim} and {hidden_dim}")
        self.update_proportion = float(update_proportion)
        self.reduction = reduction
        self.obs_normalizer = ObservationNormalizer(observation_space, clip=clip_obs).to(self.device)

        def build() -> tuple[ObservationEncoder, nn.Sequential]:
            target = ObservationEncoder(observation_space, features_dim, hidden_dim)
            predictor = nn.Sequential(
                ObservationEncoder(observation_space, hidden_dim, hidden_dim), nn.ReLU(),
                nn.Linear(hidden_dim, hidden_dim), nn.ReLU(),
                nn.Linear(hidden_dim, features_dim),
            )  # fmt: skip
            return target, predictor

        target, predictor = seeded(self.seed, build)
        self.target = target.to(self.device).requires_grad_(False)
        self.predictor = predictor.to(self.device)
        self._make_optimizer(self.predictor)

    # -- novelty, reusable by other bonuses (NGU, NovelD) --------------------------------------------------------
    def _inputs(self, observations: Observation) -> Tensors:
        """Preprocessed, normalised and clipped observations: what both networks read."""
        return self.obs_normalizer(self._obs(observations))

    def _row_errors(self, prediction: th.Tensor, target: th.Tensor) -> th.Tensor:
        """The error of each row, ``(n,)``, by ``reduction``; differentiable in ``prediction``."""
        if self.reduction == "norm":
            return (prediction - target).norm(dim=1)
        squared = (prediction - target).pow(2)
        return squared.sum(dim=1) if self.reduction == "sum" else squared.mean(dim=1)

    def _row_loss(self, prediction: th.Tensor, target: th.Tensor) -> th.Tensor:
        """The predictor's loss of a mini-batch: squared error over rows and features, or the mean norm."""
        if self.reduction == "norm":
            return self._row_errors(prediction, target).mean()
        return (prediction - target).pow(2).mean()

    def _errors(self, observations: Observation) -> th.Tensor:
        x = self._inputs(observations)
        return self._row_errors(self.predictor(x), self.target(x))

    def novelty(self, observations: Observation) -> np.ndarray:
        """The RND error of each observation, float32 ``(n,)``; changes no state. ``compute`` is
        ``novelty(batch.next_observations)``."""
        n = observation_count(observations)
        self.train(False)
        with th.inference_mode():  # the errors leave as numpy
            parts = [self._errors(index_observations(observations, rows)) for rows in self._chunks(n, COMPUTE_CHUNK)]
        return as_reward_array(th.cat(parts) if parts else th.zeros(0), n)

    def update_observation_stats(self, observations: Observation) -> None:
        """Add observations to the normalisation statistics only (e.g. a random-policy warm-up): each distinct
        observation once, weighted by its count (the same statistics as every row, at the cost of the distinct)."""
        distinct, inverse = unique_observations(observations)
        counts = th.as_tensor(np.bincount(inverse, minlength=observation_count(distinct)), device=self.device)
        for rows in self._chunks(observation_count(distinct), COMPUTE_CHUNK):
            self.obs_normalizer.update(self._obs(index_observations(distinct, rows)), counts[rows])

    # -- the hooks -----------------------------------------------------------------------------------------------
    def _rewards(self, batch: TransitionBatch) -> th.Tensor:
        return score_distinct(self._errors, batch.next_observations)

    def _observe(self, batch: TransitionBatch) -> None:
        self.update_observation_stats(batch.next_observations)

    def update(self, batch: TransitionBatch) -> dict[str, float]:
        """:meth:`LearnedBonus.update <sb3_intrinsic.bonuses.learned.LearnedBonus.update>` with the normalised
        inputs and the target's outputs worked out once for the whole batch: neither changes during the update
        (the statistics move before the first step, the target never trains). Same shuffles, masks and steps.

        Inputs and targets are kept for the batch's distinct next observations only, and each mini-batch runs the
        predictor once per distinct observation among its trained rows (see :meth:`_minibatch_loss`)."""
        n = len(batch)
        if n == 0:
            return {}
        self._observe(batch)
        self.train(False)
        distinct, inverse = unique_observations(batch.next_observations)
        with th.no_grad():
            chunks = list(self._chunks(observation_count(distinct), COMPUTE_CHUNK))
            inputs = _concat_tensors([self._inputs(index_observations(distinct, c)) for c in chunks])
            targets = th.cat([self.target(_index_tensors(inputs, c)) for c in chunks])
        distinct_of_row = th.as_tensor(inverse, device=self.device)
        self.train(True)
        totals = {"rnd/predictor_loss": 0.0, "rnd/update_fraction": 0.0}
        for _ in range(self.n_epochs):
            order = th.randperm(n, generator=self.generator)
            for rows in self._chunks(n, self.batch_size):
                idx = distinct_of_row[order[rows].to(self.device)]
                loss, metrics = self._minibatch_loss(inputs, targets, idx)
                if loss is not None:
                    self.optimizer.zero_grad(set_to_none=True)
                    loss.backward()
                    if self.max_grad_norm is not None:
                        nn.utils.clip_grad_norm_(self._trained_parameters, self.max_grad_norm)
                    self.optimizer.step()
                for key, value in metrics.items():
                    totals[key] += value * len(idx)
        self.train(False)
        return {key: value / (n * self.n_epochs) for key, value in totals.items()}

    def _minibatch_loss(
        self, inputs: Tensors, targets: th.Tensor, rows: th.Tensor | None = None
    ) -> tuple[th.Tensor | None, dict[str, float]]:
        """The loss of the mini-batch ``inputs[rows]``, ``targets[rows]`` (``rows=None``: all of them)."""
        if rows is None:
            rows = th.arange(len(targets), device=targets.device)
        # Draw the rows first and run the predictor on those only: with update_proportion 0.25, a quarter of the cost.
        mask = th.rand(len(rows), generator=self.generator) < self.update_proportion
        fraction = float(mask.float().mean())
        if not mask.any():  # a small batch may draw no row: log its loss, take no step (no zero-gradient Adam step)
            with th.no_grad():
                loss = self._row_loss(self._predict(inputs, rows), targets[rows])
            return None, {"rnd/predictor_loss": float(loss), "rnd/update_fraction": fraction}
        trained = rows[mask.to(self.device)]
        loss = self._row_loss(self._predict(inputs, trained), targets[trained])
        return loss, {"rnd/predictor_loss": float(loss.detach()), "rnd/update_fraction": fraction}

    def _predict(self, inputs: Tensors, rows: th.Tensor) -> th.Tensor:
        """``predictor(inputs[rows])``, run once per distinct index of ``rows`` and gathered: a mini-batch repeats
        observations, and the gather's backward sums the gradients of repeated rows, as separate passes would."""
        distinct, position = th.unique(rows, return_inverse=True)
        if len(distinct) == len(rows):
            return self.predictor(_index_tensors(inputs, rows))
        return self.predictor(_index_tensors(inputs, distinct))[position]

    def _loss(self, batch: TransitionBatch) -> tuple[th.Tensor | None, dict[str, float]]:
        """The loss of one mini-batch computed from scratch (what :meth:`update` does with cached inputs)."""
        x = self._inputs(batch.next_observations)
        with th.no_grad():
            target = self.target(x)
        return self._minibatch_loss(x, target)


def _index_tensors(x: Tensors, idx: th.Tensor | slice) -> Tensors:
    return {key: value[idx] for key, value in x.items()} if isinstance(x, dict) else x[idx]


def _concat_tensors(parts: list[Tensors]) -> Tensors:
    if isinstance(parts[0], dict):
        return {key: th.cat([p[key] for p in parts]) for key in parts[0]}  # type: ignore[index]
    return th.cat(parts)  # type: ignore[arg-type]
