"""Disagreement (Pathak et al. 2019): the variance of an ensemble of forward models' predictions."""

from __future__ import annotations

import math

import torch as th
from gymnasium import spaces
from torch import nn

from sb3_intrinsic.batch import Observation, TransitionBatch
from sb3_intrinsic.bonuses.inverse_dynamics import InverseDynamicsModel
from sb3_intrinsic.bonuses.learned import COMPUTE_CHUNK, LearnedBonus, OptimizerKwargs, Unpack, seeded
from sb3_intrinsic.bonuses.networks import ObservationEncoder, action_dim, preprocess_actions
from sb3_intrinsic.bonuses.registry import register_bonus
from sb3_intrinsic.normalization import DEFAULT_MIN_STD, RunningMeanStd

FEATURES = ("random", "inverse")


class EnsembleMLP(nn.Module):
    """``n_models`` MLPs run as one: batched weights ``(n_models, in, out)``, one ``baddbmm`` per layer.

    Input ``(B, in)`` (the same rows for every member) or ``(n_models, B, in)`` (each member its own rows);
    output ``(n_models, B, out)``. Each member is initialised independently like ``nn.Linear``.

    >>> net = EnsembleMLP(3, 2, 1, hidden_dim=4, n_hidden=0)
    >>> x = th.tensor([[1.0, 2.0]])
    >>> bool(th.allclose(net(x)[1], x @ net.weights[0][1] + net.biases[0][1]))
    True
    """

    def __init__(self, n_models: int, in_dim: int, out_dim: int, hidden_dim: int = 128, n_hidden: int = 2):
        super().__init__()
        self.n_models = n_models
        dims = [in_dim] + [hidden_dim] * n_hidden + [out_dim]
        self.weights = nn.ParameterList()
        self.biases = nn.ParameterList()
        for fan_in, fan_out in zip(dims[:-1], dims[1:]):
            bound = 1.0 / math.sqrt(fan_in)  # nn.Linear's default initialisation, member by member
            self.weights.append(nn.Parameter(th.empty(n_models, fan_in, fan_out).uniform_(-bound, bound)))
            self.biases.append(nn.Parameter(th.empty(n_models, 1, fan_out).uniform_(-bound, bound)))

    def forward(self, x: th.Tensor) -> th.Tensor:
        h = x.expand(self.n_models, *x.shape) if x.dim() == 2 else x
        last = len(self.weights) - 1
        for i, (weight, bias) in enumerate(zip(self.weights, self.biases)):
            h = th.baddbmm(bias, h, weight)
            if i < last:
                h = th.relu(h)
        return h


@register_bonus("disagreement")
class DisagreementBonus(LearnedBonus):
    """Disagreement ``R_int = mean_j ||f_j(phi(s), a) - mean_i f_i(phi(s), a)||^2 / d`` (Pathak et al. 2019, eq. 3).

    An ensemble of ``n_models`` forward models predicts the ``d = features_dim`` features ``phi(s')`` of the next
    state; the reward is their variance, the population variance over members averaged over features, as the
    authors' code computes it (pathak22/exploration-by-disagreement ``rollouts.py``:
    ``np.mean(np.var(net_output, axis=0), axis=-1)``; the paper's eq. 3 writes the variance without saying how
    features are reduced). Where the agent has been often,
    every member has fitted the same data and they agree; elsewhere they extrapolate differently. Unlike a
    prediction error, irreducible noise in ``s'`` does not keep the variance up: every member learns the same
    mean.

    Each member trains on its own bootstrap of each batch (rows drawn with replacement, one draw per member and
    update), which keeps the members different where data are scarce. ``phi`` is a fixed random encoder
    (``features="random"``, the paper's main setting) or the encoder of an inverse-dynamics model trained
    alongside (``features="inverse"``); the forward models read ``phi`` without changing it.

    ``normalize_features=True`` standardises ``phi`` per feature by a running mean and std of the next states'
    features seen by :meth:`update`. The authors' code does not (its random features run with ``batchnorm=False``
    and ``layernorm=0``; it normalises the *observations* by their mean and std instead), so it is off by default.
    It helps where raw random features vary little between states, and an ensemble fitted to a few of them then
    agrees everywhere (measured on a 16-state one-hot chain: after training on 4 states the unseen ones paid as
    little as the seen ones; standardised, 400 times more).

    :param n_models: ensemble size (5 in the paper); more members give a steadier variance estimate
    :param features: ``"random"`` or ``"inverse"`` (see above)
    :param normalize_features: standardise ``phi`` with running statistics (see above; off in the authors' code)
    :param features_dim: size of ``phi``
    :param hidden_dim: width of the hidden layers
    :param optimizer: the keywords of :class:`~sb3_intrinsic.bonuses.learned.OptimizerKwargs` (``lr``, ``batch_size``,
        ``n_epochs``, ``max_grad_norm``, ``seed``, ``device``); all default to
        :data:`~sb3_intrinsic.bonuses.learned.DEFAULT_OPTIMIZER` (``lr`` 3e-4: larger makes the members agree, and the
        bonus fade, sooner); ``batch_size`` is per member, and ``seed`` also seeds the bootstraps

    >>> import numpy as np
    >>> from sb3_intrinsic.batch import Observation, TransitionBatch
    >>> bonus = DisagreementBonus(spaces.Box(-1.0, 1.0, (2,)), spaces.Discrete(2), n_models=2)
    >>> class Fixed(th.nn.Module):  # two members predicting (0, 0) and (2, 4) for every input
    ...     def forward(self, x):
    ...         return th.tensor([[0.0, 0.0], [2.0, 4.0]])[:, None, :].expand(2, len(x), 2)
    >>> bonus.ensemble = Fixed()
    >>> batch = TransitionBatch(np.zeros((1, 2), np.float32), np.zeros(1), np.zeros((1, 2), np.float32),
    ...     np.zeros(1, bool), np.zeros(1, bool), np.zeros(1, int))
    >>> bonus.compute(batch).tolist()  # mean (1, 2); per-feature variances 1 and 4, averaged
    [2.5]
    """

    # Reference: exploration-by-disagreement (``run.py`` norm_rew=1, ``cppo_agent.py:146-149``) divides by the
    # running std of the intrinsic return; it trains without the task reward, so no coefficient carries over
    # and the project's earlier 0.01 stays.
    reference_coef = 0.01
    reference_normalize_rewards = "return"
    reference_clip_rewards = None

    def __init__(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        *,
        n_models: int = 5,
        features: str = "random",
        normalize_features: bool = False,
        features_dim: int = 64,
        hidden_dim: int = 128,
        **optimizer: Unpack[OptimizerKwargs],
    ):
        super().__init__(observation_space, action_space, **optimizer)
        if n_models < 2:
            raise ValueError(f"n_models must be >= 2 (a variance needs two members), got {n_models}")
        if features not in FEATURES:
            raise ValueError(f"features must be one of {FEATURES}, got {features!r}")
        self.n_models = int(n_models)
        self.features = features
        self.normalize_features = bool(normalize_features)
        n_actions = action_dim(action_space)

        def build() -> tuple[nn.Module, EnsembleMLP]:
            if features == "random":
                encoder: nn.Module = ObservationEncoder(observation_space, features_dim, hidden_dim).requires_grad_(
                    False
                )
            else:
                encoder = InverseDynamicsModel(observation_space, action_space, features_dim, hidden_dim)
            return encoder, EnsembleMLP(n_models, features_dim + n_actions, features_dim, hidden_dim)

        encoder, ensemble = seeded(self.seed, build)
        self.encoder = encoder.to(self.device)
        self.ensemble: nn.Module = ensemble.to(self.device)
        self._make_optimizer(self.ensemble, self.encoder)
        self.feature_stats = RunningMeanStd(shape=(features_dim,)).to(self.device)

    def _features(self, observations: Observation) -> th.Tensor:
        """``phi`` of observation rows, standardised by the running statistics if ``normalize_features``."""
        with th.no_grad():
            phi = self.encoder(self._obs(observations))
            if self.normalize_features:
                phi = self.feature_stats.normalize(phi.double(), min_std=DEFAULT_MIN_STD).float()
        return phi

    def _inputs_targets(self, batch: TransitionBatch) -> tuple[th.Tensor, th.Tensor]:
        """``[phi(s), a]`` and ``phi(s')`` of each row, without gradients into ``phi``."""
        phi, phi_next = self._features(batch.observations), self._features(batch.next_observations)
        actions = preprocess_actions(batch.actions, self.action_space, self.device)
        return th.cat([phi, actions], dim=1), phi_next

    def _rewards(self, batch: TransitionBatch) -> th.Tensor:
        inputs, _ = self._inputs_targets(batch)
        predictions = self.ensemble(inputs)  # (n_models, B, features_dim)
        return predictions.var(dim=0, unbiased=False).mean(dim=1)

    def update(self, batch: TransitionBatch) -> dict[str, float]:
        n = len(batch)
        if n == 0:
            return {}
        self.train(False)
        if self.normalize_features:
            with th.no_grad():
                for rows in self._chunks(n, COMPUTE_CHUNK):
                    self.feature_stats.update(self.encoder(self._obs(batch[rows].next_observations)))
        parts = [self._inputs_targets(batch[rows]) for rows in self._chunks(n, COMPUTE_CHUNK)]
        inputs, targets = th.cat([p[0] for p in parts]), th.cat([p[1] for p in parts])
        # One bootstrap of the batch per member (Pathak et al. 2019, section 3): rows drawn with replacement.
        bootstrap = th.randint(n, (self.n_models, n), generator=self.generator).to(self.device)
        self.train(True)
        totals = {"disagreement/forward_loss": 0.0}
        steps = 0
        for _ in range(self.n_epochs):
            order = th.randperm(n, generator=self.generator).to(self.device)
            for rows in self._chunks(n, self.batch_size):
                picked = bootstrap[:, order[rows]]  # (n_models, B): each member's own rows
                errors = (self.ensemble(inputs[picked]) - targets[picked]).pow(2).sum(dim=2)
                # Sum over members of each member's mean loss: the members' gradients stay independent.
                loss = 0.5 * errors.mean(dim=1).sum()
                totals["disagreement/forward_loss"] += float(0.5 * errors.detach().mean())
                if isinstance(self.encoder, InverseDynamicsModel):
                    mini = batch[order[rows].cpu().numpy()]
                    phi, phi_next = self._encode_pair(self.encoder, mini)
                    actions = preprocess_actions(mini.actions, self.action_space, self.device)
                    inverse_loss, _ = self.encoder.inverse_loss(phi, phi_next, actions)
                    loss = loss + inverse_loss
                    totals["disagreement/inverse_loss"] = totals.get("disagreement/inverse_loss", 0.0) + float(
                        inverse_loss.detach()
                    )
                self.optimizer.zero_grad(set_to_none=True)
                loss.backward()
                if self.max_grad_norm is not None:
                    nn.utils.clip_grad_norm_(self._trained_parameters, self.max_grad_norm)
                self.optimizer.step()
                steps += 1
        self.train(False)
        return {key: value / steps for key, value in totals.items()}
