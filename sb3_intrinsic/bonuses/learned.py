"""What every bonus that trains a network shares: :class:`LearnedBonus` and :class:`ObservationNormalizer`.

:class:`LearnedBonus` is a template: :meth:`~LearnedBonus.compute` runs the subclass's ``_rewards`` hook in eval
mode without gradients, chunk by chunk; :meth:`~LearnedBonus.update` runs ``_observe`` once on the whole batch
(running statistics), then ``n_epochs`` shuffled passes of mini-batch gradient steps on the ``_loss`` hook.
Networks are built under a forked torch RNG seeded with ``seed``, so two bonuses built with the same seed are
identical and building one leaves the global RNG alone.

What keeps a rollout cheap (issue 15), each the same numbers as the plain computation, within float rounding:

- rollouts revisit states (a random policy on MiniGrid-DoorKey-8x8 shows about 150 distinct views in 1,024 steps), so
  :meth:`LearnedBonus._encode_rows` runs an encoder once per distinct observation of a mini-batch and gathers the
  rows; gradients flow back through the gather, summed over the rows that share an observation, exactly as
  they would through repeated forward passes (the encoders here are row-wise: no batch normalisation);
- Adam runs its fused kernel where torch has one (CPU, CUDA): one pass over the parameters, not one per tensor;
- :meth:`LearnedBonus.compute` runs under ``torch.inference_mode``: no autograd bookkeeping at all.
"""

from __future__ import annotations

import difflib
import sys
from collections.abc import Callable, Iterator
from typing import Any, ClassVar, TypedDict, TypeVar

import numpy as np
import torch as th
from gymnasium import spaces
from torch import nn

if sys.version_info >= (3, 11):
    from typing import Unpack
else:  # pragma: no cover - Python 3.10
    from typing_extensions import Unpack  # a dependency of torch

from sb3_intrinsic.batch import Observation, TransitionBatch, concat_observations, index_observations, observation_count
from sb3_intrinsic.bonuses.base import IntrinsicBonus, as_reward_array
from sb3_intrinsic.bonuses.episodic import score_distinct, unique_observations
from sb3_intrinsic.bonuses.inverse_dynamics import InverseDynamicsModel
from sb3_intrinsic.bonuses.networks import Tensors, observation_kind, preprocess_actions, preprocess_observations
from sb3_intrinsic.normalization import DEFAULT_MIN_STD, RunningMeanStd

#: Rows per forward pass in :meth:`LearnedBonus.compute`: bounds memory on large image rollouts.
COMPUTE_CHUNK = 4096

T = TypeVar("T")


class OptimizerKwargs(TypedDict, total=False):
    """The keywords every learned bonus takes for its optimiser and its update loop, declared once.

    A learned bonus's constructor takes them as ``**optimizer: Unpack[OptimizerKwargs]`` and its defaults are its
    :attr:`LearnedBonus.optimizer_defaults`; users still write each one as a keyword (``RNDBonus(..., lr=1e-4)``,
    ``bonus.kwargs: {lr: 1.0e-4}`` in a config), and the config checks read this declaration, so a typo such as
    ``lrr`` is refused with the nearest name.
    """

    lr: float
    """Adam learning rate; larger learns the familiar faster, so the bonus fades faster"""
    batch_size: int
    """transitions per gradient step in :meth:`LearnedBonus.update`"""
    n_epochs: int
    """passes over each batch given to :meth:`LearnedBonus.update`; more passes make novelty fade faster"""
    max_grad_norm: float | None
    """clip the global gradient norm (``None``: no clipping)"""
    seed: int
    """seeds the initial weights and the shuffling of :meth:`LearnedBonus.update`; equal seeds give identical
    bonuses"""
    device: str | th.device
    """torch device of the networks (CPU is usually fastest for these small models)"""


#: The keys of :class:`OptimizerKwargs`, in their order.
OPTIMIZER_KEYS: tuple[str, ...] = tuple(OptimizerKwargs.__annotations__)

#: Defaults of :class:`OptimizerKwargs`; a bonus's :attr:`LearnedBonus.optimizer_defaults` changes what differs.
DEFAULT_OPTIMIZER: OptimizerKwargs = {
    "lr": 3e-4, "batch_size": 256, "n_epochs": 1, "max_grad_norm": None, "seed": 0, "device": "cpu",
}  # fmt: skip


def _example_observation(space: spaces.Space) -> Observation:
    """A batch of one valid observation of ``space`` (only its shapes are used; ``space.sample()`` would seed
    the space's own RNG behind the user's back)."""
    if isinstance(space, spaces.Dict):
        return {key: _example_observation(sub) for key, sub in space.spaces.items()}
    if isinstance(space, spaces.Discrete):
        return np.array([space.start], dtype=space.dtype)
    shape = np.shape(space.nvec) if isinstance(space, spaces.MultiDiscrete) else space.shape
    return np.zeros((1, *shape), dtype=space.dtype)


class ObservationNormalizer(nn.Module):
    """Per-element running mean/std of preprocessed observations, keeping their structure (dict per key).

    Statistics move only in :meth:`update`; :meth:`forward` normalises and clips (Burda et al. 2018 clip the
    normalised observation to [-5, 5], so an element that was constant so far cannot explode). The std is
    floored at ``min_std``: with ``clip=None`` that floor alone bounds what a change of a constant element reads
    as (a change of ``d`` reads at most ``d / min_std``), and with a clip it keeps a tiny jitter from saturating it.

    :param space: observation space (see :func:`~sb3_intrinsic.bonuses.networks.preprocess_observations`)
    :param clip: clip normalised values to ``[-clip, clip]``; ``None`` does not clip
    :param min_std: smallest std divided by (see :data:`~sb3_intrinsic.normalization.DEFAULT_MIN_STD`)

    >>> norm = ObservationNormalizer(spaces.Box(-10.0, 10.0, (2,)), clip=5.0)
    >>> norm.update(th.tensor([[0.0, 1.0], [2.0, 1.0]]))
    >>> norm(th.tensor([[3.0, 2.0]])).round(decimals=2).tolist()  # (3 - 1) / 1 and (2 - 1) / 0.01 -> clipped
    [[2.0, 5.0]]
    >>> norm(th.tensor([[1.0, 1.02]])).round(decimals=2).tolist()  # (1.02 - 1) / max(std, 0.01)
    [[0.0, 2.0]]
    """

    def __init__(self, space: spaces.Space, clip: float | None = 5.0, min_std: float = DEFAULT_MIN_STD):
        super().__init__()
        if clip is not None and clip <= 0:
            raise ValueError(f"clip must be > 0 or None, got {clip}")
        if min_std < 0:
            raise ValueError(f"min_std must be >= 0, got {min_std}")
        self.clip = clip
        self.min_std = float(min_std)
        observation_kind(space)  # a ValueError naming any space no network here handles
        example = preprocess_observations(_example_observation(space), space)
        if isinstance(example, dict):
            self.stats: nn.Module = nn.ModuleDict(
                {key: RunningMeanStd(tuple(v.shape[1:])) for key, v in example.items()}
            )
        else:
            self.stats = RunningMeanStd(tuple(example.shape[1:]))

    def update(self, x: Tensors, weights: th.Tensor | None = None) -> None:
        """Add rows to the statistics, row ``i`` ``weights[i]`` times (``None``: once each)."""
        if isinstance(x, dict):
            for key, value in x.items():
                self.stats[key].update(value, weights)  # type: ignore[index]
        else:
            self.stats.update(x, weights)  # type: ignore[operator]

    def forward(self, x: Tensors) -> Tensors:
        if isinstance(x, dict):
            return {key: self.stats[key].normalize(value, self.clip, min_std=self.min_std) for key, value in x.items()}  # type: ignore[index]
        return self.stats.normalize(x, self.clip, min_std=self.min_std)  # type: ignore[operator]


def seeded(seed: int, build: Callable[[], T]) -> T:
    """``build()`` under a forked CPU RNG seeded with ``seed``: reproducible, and the global RNG is untouched."""
    with th.random.fork_rng(devices=[]):
        th.manual_seed(seed)
        return build()


class LearnedBonus(IntrinsicBonus):
    """Base class of bonuses that train networks by mini-batch gradient steps in :meth:`update`.

    Subclasses build their networks (with :func:`seeded`), call :meth:`_make_optimizer`, and write
    ``_rewards(batch) -> Tensor (n,)`` and ``_loss(batch) -> (loss, metrics)``; optionally ``_observe(batch)``.

    :param optimizer: the keywords of :class:`OptimizerKwargs` (``lr``, ``batch_size``, ``n_epochs``,
        ``max_grad_norm``, ``seed``, ``device``); those not given take the class's :attr:`optimizer_defaults`
    """

    trains_network = True
    #: This bonus's defaults of :class:`OptimizerKwargs` (a subclass overrides the ones that differ, e.g. ``lr``).
    optimizer_defaults: ClassVar[OptimizerKwargs] = DEFAULT_OPTIMIZER

    def __init__(
        self, observation_space: spaces.Space, action_space: spaces.Space, **optimizer: Unpack[OptimizerKwargs]
    ):
        unknown = [name for name in optimizer if name not in OPTIMIZER_KEYS]
        if unknown:
            close = difflib.get_close_matches(unknown[0], OPTIMIZER_KEYS, n=1, cutoff=0.6)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise TypeError(f"{type(self).__name__}() got an unexpected keyword argument {unknown[0]!r}{hint}")
        settings: OptimizerKwargs = {**DEFAULT_OPTIMIZER, **self.optimizer_defaults, **optimizer}
        lr, batch_size, n_epochs = settings["lr"], settings["batch_size"], settings["n_epochs"]
        max_grad_norm = settings["max_grad_norm"]
        super().__init__(observation_space, action_space, settings["device"])
        if not lr > 0:
            raise ValueError(f"lr must be > 0, got {lr}")
        if batch_size < 1:
            raise ValueError(f"batch_size must be >= 1, got {batch_size}")
        if n_epochs < 1:
            raise ValueError(f"n_epochs must be >= 1, got {n_epochs}")
        if max_grad_norm is not None and not max_grad_norm > 0:
            raise ValueError(f"max_grad_norm must be > 0 or None, got {max_grad_norm}")
        self.lr = float(lr)
        self.batch_size = int(batch_size)
        self.n_epochs = int(n_epochs)
        self.max_grad_norm = max_grad_norm
        self.seed = int(settings["seed"])
        # CPU generator for shuffles and masks: saved with the bonus, so a reloaded bonus continues exactly.
        self.generator = th.Generator().manual_seed(self.seed)

    def _make_optimizer(self, *modules: nn.Module) -> None:
        self._trained_parameters = [p for m in modules for p in m.parameters() if p.requires_grad]
        # The fused kernel is the same Adam update in one pass over all parameters (3x faster per step on CPU for
        # these small networks); torch has it for CPU and CUDA only.
        fused = th.device(self.device).type in ("cpu", "cuda")
        self.optimizer = th.optim.Adam(self._trained_parameters, lr=self.lr, fused=fused or None)

    # -- hooks ---------------------------------------------------------------------------------------------------
    def _rewards(self, batch: TransitionBatch) -> th.Tensor:
        raise NotImplementedError

    def _loss(self, batch: TransitionBatch) -> tuple[th.Tensor | None, dict[str, float]]:
        """Loss of one mini-batch (``None``: no gradient step) and its metrics (averaged over the update)."""
        raise NotImplementedError

    def _observe(self, batch: TransitionBatch) -> None:
        """Update running statistics with the whole batch, before its gradient steps."""

    # -- helpers -------------------------------------------------------------------------------------------------
    def _obs(self, observations: Observation) -> Tensors:
        return preprocess_observations(observations, self.observation_space, self.device)

    def _encode_rows(self, encoder: nn.Module, observations: Observation) -> th.Tensor:
        """``encoder(observations)``, differentiable, with ``encoder`` run once per distinct observation.

        The rows are gathered from the distinct ones, so the backward pass sums the gradients of rows that share
        an observation: the same numbers and gradients as encoding every row (``encoder`` must treat rows
        independently, as every encoder here does), at the cost of the distinct rows only. Without repeats the
        rows are encoded as they are."""
        distinct, inverse = unique_observations(observations)
        if len(inverse) == observation_count(distinct):
            return encoder(self._obs(observations))
        return encoder(self._obs(distinct))[th.as_tensor(inverse, device=self.device)]

    def _encode_pair(self, encoder: nn.Module, batch: TransitionBatch) -> tuple[th.Tensor, th.Tensor]:
        """``encoder(s)`` and ``encoder(s')`` of every row, in one forward pass over the distinct observations
        among both (most ``s`` are an earlier row's ``s'``): the same numbers and gradients as two passes."""
        both = self._encode_rows(encoder, concat_observations([batch.observations, batch.next_observations]))
        return both[: len(batch)], both[len(batch) :]

    def _trained_inverse_dynamics(self, features_dim: int, hidden_dim: int, with_forward: bool = False) -> InverseDynamicsModel:
        """The bonus's :class:`~sb3_intrinsic.bonuses.inverse_dynamics.InverseDynamicsModel` (ICM-style encoder phi
        trained by predicting the action), built from ``self.seed`` on ``self.device``, with the optimiser over its
        parameters: what NGU, E3B and RIDE each train."""
        model = seeded(
            self.seed,
            lambda: InverseDynamicsModel(self.observation_space, self.action_space, features_dim, hidden_dim, with_forward=with_forward),
        ).to(self.device)
        self._make_optimizer(model)
        return model

    def _inverse_dynamics_loss(self, model: nn.Module, batch: TransitionBatch) -> tuple[th.Tensor, dict[str, float]]:
        """The inverse-dynamics loss of ``model`` (an :class:`~sb3_intrinsic.bonuses.inverse_dynamics.InverseDynamicsModel`)
        on ``batch``, s and s' encoded in one pass, with ``<name>/inverse_loss`` and, for discrete actions,
        ``<name>/inverse_accuracy``: the ``_loss`` of the bonuses whose embedding is trained only this way (NGU, E3B)."""
        phi, phi_next = self._encode_pair(model, batch)
        actions = preprocess_actions(batch.actions, self.action_space, self.device)
        loss, accuracy = model.inverse_loss(phi, phi_next, actions)  # type: ignore[operator]
        metrics = {f"{self.name}/inverse_loss": float(loss.detach())}
        if accuracy is not None:
            metrics[f"{self.name}/inverse_accuracy"] = accuracy
        return loss, metrics

    @th.no_grad()
    def _encode_distinct(self, encoder: nn.Module, observations: Observation, out_dim: int) -> th.Tensor:
        """``encoder(observations)`` in eval mode, ``(N, out_dim)``: run on the distinct rows only (revisited
        states are encoded once), ``COMPUTE_CHUNK`` rows at a time."""
        encoder.train(False)
        if observation_count(observations) == 0:
            return th.zeros(0, out_dim, device=self.device)

        def encode(rows: Observation) -> th.Tensor:
            chunks = self._chunks(observation_count(rows), COMPUTE_CHUNK)
            return th.cat([encoder(self._obs(index_observations(rows, chunk))) for chunk in chunks])

        return score_distinct(encode, observations)

    @staticmethod
    def _chunks(n: int, size: int) -> Iterator[slice]:
        for start in range(0, n, size):
            yield slice(start, min(start + size, n))

    # -- the interface -------------------------------------------------------------------------------------------
    def compute(self, batch: TransitionBatch) -> np.ndarray:
        self.train(False)
        with th.inference_mode():  # the rewards leave as numpy: no tensor of this pass is ever used by autograd
            parts = [self._rewards(batch[rows]) for rows in self._chunks(len(batch), COMPUTE_CHUNK)]
        rewards = th.cat(parts) if parts else th.zeros(0)
        return as_reward_array(rewards, len(batch))

    def update(self, batch: TransitionBatch) -> dict[str, float]:
        n = len(batch)
        if n == 0:
            return {}
        self._observe(batch)
        self.train(True)
        totals: dict[str, float] = {}
        weight = 0
        for _ in range(self.n_epochs):
            order = th.randperm(n, generator=self.generator).numpy()
            for rows in self._chunks(n, self.batch_size):
                mini = batch[order[rows]]
                loss, metrics = self._loss(mini)
                if loss is not None:
                    self.optimizer.zero_grad(set_to_none=True)
                    loss.backward()
                    if self.max_grad_norm is not None:
                        nn.utils.clip_grad_norm_(self._trained_parameters, self.max_grad_norm)
                    self.optimizer.step()
                size = len(mini)
                for key, value in metrics.items():
                    totals[key] = totals.get(key, 0.0) + value * size
                weight += size
        self.train(False)
        return {key: value / weight for key, value in totals.items()}

    def _extra_state(self) -> dict[str, Any]:
        return {"generator": self.generator.get_state()}

    def _load_extra_state(self, state: dict[str, Any]) -> None:
        self.generator.set_state(state["generator"].cpu())  # load(map_location=cuda) moves it; generators are CPU
