"""The Intrinsic Curiosity Module (Pathak et al. 2017): forward-model error in inverse-model features."""

from __future__ import annotations

import torch as th
from gymnasium import spaces
from torch import nn
from torch.nn import functional as F

from sb3_intrinsic.batch import TransitionBatch
from sb3_intrinsic.bonuses.learned import DEFAULT_OPTIMIZER, LearnedBonus, OptimizerKwargs, Unpack, seeded
from sb3_intrinsic.bonuses.networks import ObservationEncoder, action_dim, mlp, preprocess_actions
from sb3_intrinsic.bonuses.registry import register_bonus


@register_bonus("icm")
class ICMBonus(LearnedBonus):
    """ICM curiosity ``R_int = eta/2 ||f(phi(s), a) - phi(s')||^2`` (the chapter's 15.2.1; Pathak et al. 2017).

    Three networks: an encoder ``phi``, an inverse model ``g(phi(s), phi(s'))`` that predicts the action, and a
    forward model ``f(phi(s), a)`` that predicts ``phi(s')``. They minimise ``(1 - beta) L_inverse + beta
    L_forward`` (the paper's equation 7, ``beta = 0.2`` as in its code). Because ``phi`` is shaped by the inverse
    loss, it keeps what the agent's actions change and drops what they cannot (the "noisy TV").

    ``L_inverse`` is the cross-entropy of the action for ``Discrete``, the sum of one cross-entropy per component
    for ``MultiDiscrete``, the sum of one binary cross-entropy per bit for ``MultiBinary``, and the mean squared
    error of the action rescaled to [-1, 1] for ``Box``. ``L_forward`` is the batch mean of
    ``1/2 ||f - phi(s')||^2`` summed over features, as in the official code (``0.5 * mean * 288``, 288 features),
    so the reward is ``eta`` times the forward loss of each transition.

    :param eta: reward scale; the official code uses 0.01 where we leave scaling to the integration's ``coef``
    :param beta: weight of the forward loss against the inverse loss, in [0, 1]; larger lets the forward loss
        shape ``phi`` more (``beta = 1`` drops the inverse model and ``phi`` can collapse)
    :param features_dim: size of ``phi``
    :param hidden_dim: width of the hidden layers (256 in the paper)
    :param detach_target: stop gradients of ``L_forward`` through the target ``phi(s')``. The official TF code
        (pathak22/noreward-rl, ``src/model.py``: ``0.5 * mean(square(f - phi2)) * 288``, no stop-gradient) does
        not, hence the default ``False``; its popular PyTorch ports do. Detaching removes the forward loss's pull
        to shrink ``phi(s')`` and with it the reward's scale (measured on random-action DoorKey-8x8 rollouts, 120
        updates: mean reward 5.7 detached against 0.25, with the same inverse accuracy, 0.61 and 0.63).
    :param optimizer: the keywords of :class:`~sb3_intrinsic.bonuses.learned.OptimizerKwargs` (``lr``, ``batch_size``,
        ``n_epochs``, ``max_grad_norm``, ``seed``, ``device``); here ``lr`` defaults to 1e-3 (the official code's
        predictor runs at 10 x 1e-4 = 1e-3; it also clips ``max_grad_norm`` at 40, which defaults to ``None`` here), the
        others to those of :data:`~sb3_intrinsic.bonuses.learned.DEFAULT_OPTIMIZER`

    >>> import numpy as np
    >>> from sb3_intrinsic.batch import TransitionBatch
    >>> bonus = ICMBonus(spaces.Discrete(5), spaces.Discrete(2), eta=2.0, lr=3e-3, features_dim=8,
    ...     hidden_dim=16, seed=0)
    >>> states = np.array([1, 2, 3, 1, 2, 3])
    >>> actions = np.array([0, 0, 0, 1, 1, 1])  # 0: left, 1: right on a chain; the step reveals the action
    >>> batch = TransitionBatch(states, actions, states + 2 * actions - 1,
    ...     np.zeros(6, bool), np.zeros(6, bool), np.zeros(6, int))
    >>> with th.no_grad():  # a silent forward model f = 0: the reward is eta/2 ||phi(s')||^2
    ...     _ = bonus.forward_model[-1].weight.zero_(), bonus.forward_model[-1].bias.zero_()
    ...     phi = bonus.encoder(bonus._obs(batch.next_observations))
    >>> bool(np.allclose(bonus.compute(batch), phi.pow(2).sum(1).numpy()))  # 2/2 = 1 times the squared norm
    True
    >>> metrics = [bonus.update(batch) for _ in range(100)]
    >>> metrics[0]["icm/inverse_accuracy"] < 1.0, metrics[-1]["icm/inverse_accuracy"]
    (True, 1.0)
    """

    # Reference: ICM's code (pathak22/noreward-rl ``src/constants.py``) pays PREDICTION_BETA = 0.01 times the
    # forward error, without normalisation, and clips rewards at REWARD_CLIP = 1.0.
    reference_coef = 0.01
    reference_normalize_rewards = "none"
    reference_clip_rewards = 1.0
    optimizer_defaults = {**DEFAULT_OPTIMIZER, "lr": 1e-3}

    def __init__(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        *,
        eta: float = 1.0,
        beta: float = 0.2,
        features_dim: int = 128,
        hidden_dim: int = 256,
        detach_target: bool = False,
        **optimizer: Unpack[OptimizerKwargs],
    ):
        super().__init__(observation_space, action_space, **optimizer)
        if not eta > 0:
            raise ValueError(f"eta must be > 0, got {eta}")
        if not 0.0 <= beta <= 1.0:
            raise ValueError(f"beta must be in [0, 1], got {beta}")
        if features_dim < 1 or hidden_dim < 1:
            raise ValueError(f"features_dim and hidden_dim must be >= 1, got {features_dim} and {hidden_dim}")
        self.eta = float(eta)
        self.beta = float(beta)
        self.detach_target = bool(detach_target)
        n_actions = action_dim(action_space)  # raises a ValueError naming an unsupported action space
        if isinstance(action_space, spaces.MultiDiscrete):
            self._sizes: list[int] = [int(k) for k in action_space.nvec.reshape(-1)]
        else:
            self._sizes = [n_actions]

        def build() -> tuple[ObservationEncoder, nn.Sequential, nn.Sequential]:
            encoder = ObservationEncoder(observation_space, features_dim, hidden_dim)
            # One hidden layer each, as in the paper's code (256 units).
            inverse = mlp(2 * features_dim, n_actions, hidden_dim, n_hidden=1)
            forward = mlp(features_dim + n_actions, features_dim, hidden_dim, n_hidden=1)
            return encoder, inverse, forward

        encoder, inverse, forward = seeded(self.seed, build)
        self.encoder = encoder.to(self.device)
        self.inverse_model = inverse.to(self.device)
        self.forward_model = forward.to(self.device)
        self._make_optimizer(self.encoder, self.inverse_model, self.forward_model)

    def _forward_errors(self, batch: TransitionBatch) -> tuple[th.Tensor, th.Tensor, th.Tensor, th.Tensor]:
        """``1/2 ||f(phi(s), a) - phi(s')||^2`` per row, and ``phi(s)``, ``phi(s')``, the action encoding."""
        phi, phi_next = self._encode_pair(self.encoder, batch)
        actions = preprocess_actions(batch.actions, self.action_space, self.device)
        predicted = self.forward_model(th.cat([phi, actions], dim=1))
        target = phi_next.detach() if self.detach_target else phi_next
        return 0.5 * (predicted - target).pow(2).sum(dim=1), phi, phi_next, actions

    def _rewards(self, batch: TransitionBatch) -> th.Tensor:
        return self.eta * self._forward_errors(batch)[0]

    def _inverse_loss(self, logits: th.Tensor, actions: th.Tensor) -> tuple[th.Tensor, float | None]:
        """Inverse loss and accuracy (``None`` for ``Box``) of ``logits`` against the encoded ``actions``."""
        space = self.action_space
        if isinstance(space, spaces.Box):
            return F.mse_loss(logits, actions), None
        if isinstance(space, spaces.MultiBinary):
            loss = F.binary_cross_entropy_with_logits(logits, actions, reduction="none").sum(dim=1).mean()
            return loss, float(((logits > 0).float() == actions).float().mean())
        # Discrete / MultiDiscrete: the targets are the hot index of each one-hot block.
        losses, hits = [], []
        for block_logits, block in zip(logits.split(self._sizes, dim=1), actions.split(self._sizes, dim=1)):
            target = block.argmax(dim=1)
            losses.append(F.cross_entropy(block_logits, target))
            hits.append(block_logits.argmax(dim=1) == target)
        return th.stack(losses).sum(), float(th.stack(hits).float().mean())

    def _loss(self, batch: TransitionBatch) -> tuple[th.Tensor, dict[str, float]]:
        errors, phi, phi_next, actions = self._forward_errors(batch)
        forward_loss = errors.mean()
        inverse_loss, accuracy = self._inverse_loss(self.inverse_model(th.cat([phi, phi_next], dim=1)), actions)
        loss = (1.0 - self.beta) * inverse_loss + self.beta * forward_loss  # Pathak et al. 2017, eq. 7
        metrics = {"icm/inverse_loss": float(inverse_loss.detach()), "icm/forward_loss": float(forward_loss.detach())}
        if accuracy is not None:
            metrics["icm/inverse_accuracy"] = accuracy
        return loss, metrics
