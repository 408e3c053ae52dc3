"""Prediction-error curiosity: ``1/2 ||f(s, a) - s'||^2`` on normalised observations."""

from __future__ import annotations

import torch as th
from gymnasium import spaces

from sb3_intrinsic.batch import TransitionBatch
from sb3_intrinsic.bonuses.learned import (
    COMPUTE_CHUNK,
    DEFAULT_OPTIMIZER,
    LearnedBonus,
    ObservationNormalizer,
    OptimizerKwargs,
    Unpack,
    seeded,
)
from sb3_intrinsic.bonuses.networks import (
    ObservationEncoder,
    action_dim,
    flat_dim,
    flatten_preprocessed,
    mlp,
    preprocess_actions,
)
from sb3_intrinsic.bonuses.registry import register_bonus

REDUCTIONS = ("sum", "mean")


@register_bonus("forward")
class ForwardModelBonus(LearnedBonus):
    """Forward-model curiosity ``R_int = 1/2 ||f(s, a) - s'||^2`` (the chapter's section 15.2.1).

    ``f`` is an MLP on ``[encoder(s), action encoding]`` that predicts the whole next observation, preprocessed
    (images scaled to [0, 1], codes and discrete values one-hot), flattened and normalised element by element
    with a running mean and std (clipped to ``[-clip_obs, clip_obs]``). Normalising keeps one large-valued
    coordinate from dominating the error; the encoder reads the observation normalised the same way. The
    statistics are those of the next observations given to :meth:`update`, updated there before its gradient
    steps; :meth:`compute` uses them frozen. The training loss is the batch mean of the reward itself.

    Predicting raw observations rewards anything unpredictable, including noise the agent cannot control (the
    "noisy TV"); :class:`~sb3_intrinsic.bonuses.icm.ICMBonus` predicts learned features instead.

    :param features_dim: size of the encoding of ``s``
    :param hidden_dim: width of the hidden layers
    :param reduction: ``"sum"`` (default): the chapter's squared norm over all elements, so the reward grows with
        the observation's size; ``"mean"``: divided by the number of elements, so its scale does not
    :param clip_obs: clip of the normalised observation (``None``: no clip)
    :param optimizer: the keywords of :class:`~sb3_intrinsic.bonuses.learned.OptimizerKwargs` (``lr``, ``batch_size``,
        ``n_epochs``, ``max_grad_norm``, ``seed``, ``device``); here ``lr`` defaults to 1e-3 (larger makes a transition
        familiar, and its bonus fade, sooner), the others to those of
        :data:`~sb3_intrinsic.bonuses.learned.DEFAULT_OPTIMIZER`

    >>> import numpy as np
    >>> from sb3_intrinsic.batch import TransitionBatch
    >>> bonus = ForwardModelBonus(spaces.Box(-5.0, 5.0, (2,)), spaces.Discrete(2), features_dim=8, hidden_dim=16,
    ...     seed=1)
    >>> batch = TransitionBatch(np.array([[0.0, 1.0], [1.0, 2.0]]), np.array([0, 1]),
    ...     np.array([[1.0, 2.0], [3.0, 0.0]]), np.zeros(2, bool), np.zeros(2, bool), np.zeros(2, int))
    >>> with th.no_grad():  # a silent model f = 0: the reward is 1/2 ||s'||^2 while no statistics are known
    ...     _ = bonus.head[-1].weight.zero_(), bonus.head[-1].bias.zero_()
    >>> [round(float(r), 3) for r in bonus.compute(batch)]  # 1/2 (1 + 4) and 1/2 (9 + 0)
    [2.5, 4.5]
    >>> metrics = [bonus.update(batch) for _ in range(100)]
    >>> bool(metrics[-1]["forward/loss"] < 0.1 * metrics[0]["forward/loss"])
    True
    """

    # No reference implementation: the project's earlier defaults (coef 0.01, no normalisation, no clip).
    reference_coef = 0.01
    reference_normalize_rewards = "none"
    reference_clip_rewards = None
    optimizer_defaults = {**DEFAULT_OPTIMIZER, "lr": 1e-3}

    def __init__(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        *,
        features_dim: int = 128,
        hidden_dim: int = 256,
        reduction: str = "sum",
        clip_obs: float | None = 5.0,
        **optimizer: Unpack[OptimizerKwargs],
    ):
        super().__init__(observation_space, action_space, **optimizer)
        if reduction not in REDUCTIONS:
            raise ValueError(f"reduction must be one of {REDUCTIONS}, got {reduction!r}")
        if features_dim < 1 or hidden_dim < 1:
            raise ValueError(f"features_dim and hidden_dim must be >= 1, got {features_dim} and {hidden_dim}")
        self.reduction = reduction
        self.obs_normalizer = ObservationNormalizer(observation_space, clip=clip_obs).to(self.device)
        in_dim = features_dim + action_dim(action_space)

        def build() -> tuple[ObservationEncoder, th.nn.Sequential]:
            encoder = ObservationEncoder(observation_space, features_dim, hidden_dim)
            return encoder, mlp(in_dim, flat_dim(observation_space), hidden_dim, n_hidden=2)

        encoder, head = seeded(self.seed, build)
        self.encoder = encoder.to(self.device)
        self.head = head.to(self.device)
        self._make_optimizer(self.encoder, self.head)

    def prediction_error(self, batch: TransitionBatch) -> th.Tensor:
        """``1/2 ||f(s, a) - s'||^2`` per transition (``(n,)``, differentiable); changes no state."""
        x = self.obs_normalizer(self._obs(batch.observations))
        target = flatten_preprocessed(self.obs_normalizer(self._obs(batch.next_observations)))
        actions = preprocess_actions(batch.actions, self.action_space, self.device)
        # ReLU on the encoding only: a Box action in [-1, 1] must reach f with its sign.
        prediction = self.head(th.cat([th.relu(self.encoder(x)), actions], dim=1))
        squared = (prediction - target).pow(2)
        return 0.5 * (squared.sum(dim=1) if self.reduction == "sum" else squared.mean(dim=1))

    def _rewards(self, batch: TransitionBatch) -> th.Tensor:
        return self.prediction_error(batch)

    def _observe(self, batch: TransitionBatch) -> None:
        for rows in self._chunks(len(batch), COMPUTE_CHUNK):
            self.obs_normalizer.update(self._obs(batch[rows].next_observations))

    def _loss(self, batch: TransitionBatch) -> tuple[th.Tensor, dict[str, float]]:
        loss = self.prediction_error(batch).mean()
        return loss, {"forward/loss": float(loss.detach())}
