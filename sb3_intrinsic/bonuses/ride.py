"""RIDE (Raileanu and Rocktaschel 2020): impact in ICM-style features over the root of the episodic count."""

from __future__ import annotations

from typing import Callable

import numpy as np
import torch as th
from gymnasium import spaces

from sb3_intrinsic.batch import Observation, TransitionBatch, check_key_choice, require_state_keys
from sb3_intrinsic.bonuses.episodic import EpisodicCounts, PendingBatches, observation_keys
from sb3_intrinsic.bonuses.hashing import hash_rows
from sb3_intrinsic.bonuses.learned import COMPUTE_CHUNK, LearnedBonus, OptimizerKwargs, Unpack
from sb3_intrinsic.bonuses.networks import preprocess_actions
from sb3_intrinsic.bonuses.registry import register_bonus


@register_bonus("ride")
class RIDEBonus(LearnedBonus):
    """RIDE ``R_int = ||phi(s') - phi(s)||_2 / sqrt(N_ep(s'))`` (Raileanu and Rocktaschel 2020, eq. 2).

    The reward is the *impact* of a transition, how far it moves the state in a learned feature space, discounted
    by how often the episode has already reached ``s'`` (``N_ep`` includes this visit, so a first visit pays the
    full impact, as in the authors' code). ``phi`` is trained as in ICM with an inverse model (predict ``a``) and
    a forward model (predict ``phi(s')`` from ``phi(s), a``), with the authors' loss
    ``forward_coef * mean ||f(phi(s), a) - phi(s')||_2 + inverse_coef * cross-entropy`` (10 and 0.1 in
    facebookresearch/impact-driven-exploration).

    Episodic counts are exact counts of the next observation's bytes (or of ``key_fn``), per env, reset at every
    ``terminated`` or ``truncated``, carried across batches; :meth:`update` advances them at once and trains ``phi`` once ``min_train_size``
    transitions have come in.

    :param forward_coef: weight of the forward loss; larger makes ``phi`` more predictable from ``(phi(s), a)``
    :param inverse_coef: weight of the inverse loss; larger keeps ``phi`` to what the actions control
    :param detach_target: stop the forward loss's gradient through the target ``phi(s')``. The authors' code does
        not (``compute_forward_dynamics_loss(pred_next_state_emb, next_state_emb)``), hence the default ``False``.
        With its 100:1 weighting the forward loss (a norm, whose gradient does not fade near 0) then shrinks
        ``phi``, and with it every impact: on a toy chain at lr 1e-2 to a constant (mean impact 1e-4 and the
        inverse model at chance after 400 updates, against 0.8 and 100% detached); on random-action DoorKey-8x8
        rollouts at the default lr, 120 updates, mean impact 4e-4 against 1.3e-2, with the same spread relative to
        the mean (std/mean 1.75 and 1.6), which a reward normaliser divides out. ``True`` keeps ``phi``'s scale.
    :param features_dim: size of ``phi``
    :param hidden_dim: width of the hidden layers
    :param key_fn: vectorised key of observations for the episodic counts, ``key_fn(obs) -> (N, ...)`` (e.g. the
        agent's position); ``None`` counts whole observations
    :param key: ``"observation"`` (default): episodic counts of the next observation (or ``key_fn``);
        ``"state"``: of the batch's ``state_keys``, as the authors' code counts the full grid (``FullyObsWrapper``
        frame) while ``phi`` reads the partial view; needs an env writing ``info["state_key"]``
        (:class:`~sb3_intrinsic.wrappers.MiniGridStateKey`)
    :param min_train_size: the networks train once this many transitions have been given to :meth:`update`
        (the episodic state advances on every call; see :class:`~sb3_intrinsic.bonuses.episodic.PendingBatches`)
    :param optimizer: the keywords of :class:`~sb3_intrinsic.bonuses.learned.OptimizerKwargs` (``lr``, ``batch_size``,
        ``n_epochs``, ``max_grad_norm``, ``seed``, ``device``); all default to
        :data:`~sb3_intrinsic.bonuses.learned.DEFAULT_OPTIMIZER` (``lr`` 3e-4; the authors clip ``max_grad_norm`` at 40,
        which defaults to ``None`` here)

    >>> from sb3_intrinsic.batch import TransitionBatch
    >>> bonus = RIDEBonus(spaces.Box(-5.0, 5.0, (2,)), spaces.Discrete(2), features_dim=2)
    >>> bonus.model.encoder = th.nn.Identity()  # phi(s) = s: the impact is the distance moved
    >>> obs = np.array([[0.0, 0.0], [3.0, 4.0], [0.0, 0.0]], np.float32)
    >>> nxt = np.array([[3.0, 4.0], [0.0, 0.0], [3.0, 4.0]], np.float32)
    >>> batch = TransitionBatch(obs, np.zeros(3), nxt, np.zeros(3, bool), np.zeros(3, bool), np.zeros(3, int))
    >>> [round(float(r), 4) for r in bonus.compute(batch)]  # impact 5 each; N_ep(s') = 1, 1, 2
    [5.0, 5.0, 3.5355]
    """

    # Reference: RIDE's code (facebookresearch/impact-driven-exploration) does not normalise, clamps the total
    # reward to [-1, 1] (``src/algos/ride.py:108``) and uses intrinsic_reward_coef 0.1 on MiniGrid (README).
    reference_coef = 0.1
    reference_normalize_rewards = "none"
    reference_clip_rewards = 1.0

    #: Integrations must call :meth:`update` after every :meth:`compute`, so that the episodic state is never
    #: stale; the networks still train on batches of ``min_train_size`` (see ``PendingBatches``).
    trains_network = False

    def __init__(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        *,
        forward_coef: float = 10.0,
        inverse_coef: float = 0.1,
        detach_target: bool = False,
        features_dim: int = 64,
        hidden_dim: int = 128,
        key_fn: Callable[[Observation], np.ndarray] | None = None,
        min_train_size: int = 256,
        key: str = "observation",
        **optimizer: Unpack[OptimizerKwargs],
    ):
        super().__init__(observation_space, action_space, **optimizer)
        self.pending = PendingBatches(min_train_size)
        if forward_coef < 0 or inverse_coef < 0 or forward_coef + inverse_coef == 0:
            raise ValueError(
                f"forward_coef and inverse_coef must be >= 0 and not both 0, got {forward_coef} and {inverse_coef}"
            )
        self.forward_coef = float(forward_coef)
        self.inverse_coef = float(inverse_coef)
        self.detach_target = bool(detach_target)
        self.key_fn = key_fn
        self.key = check_key_choice(key, key_fn, "ride")
        self.model = self._trained_inverse_dynamics(features_dim, hidden_dim, with_forward=True)
        self.episodic_counts = EpisodicCounts()

    def keys(self, observations: Observation) -> np.ndarray:
        """One uint64 key per observation row for the episodic counts."""
        if self.key_fn is not None:
            return hash_rows(np.asarray(self.key_fn(observations)))
        return observation_keys(observations)

    def episode_keys(self, batch: TransitionBatch) -> np.ndarray:
        """The key of each row's next state for the episodic counts (``key`` decides which)."""
        return require_state_keys(batch, "ride") if self.key == "state" else self.keys(batch.next_observations)

    def impact(self, batch: TransitionBatch) -> th.Tensor:
        """``||phi(s') - phi(s)||_2`` per row, in eval mode, without gradients."""
        self.model.train(False)
        parts = []
        with th.no_grad():
            for rows in self._chunks(len(batch), COMPUTE_CHUNK):
                phi, phi_next = self._encode_pair(self.model, batch[rows])
                parts.append((phi_next - phi).norm(dim=1))
        return th.cat(parts) if parts else th.zeros(0, device=self.device)

    # -- the interface -------------------------------------------------------------------------------------------
    def compute(self, batch: TransitionBatch) -> np.ndarray:
        if len(batch) == 0:
            return np.zeros(0, dtype=np.float32)
        counts = self.episodic_counts.counts(batch, self.episode_keys(batch))
        return (self.impact(batch).cpu().numpy() / np.sqrt(counts)).astype(np.float32)

    def _advance(self, batch: TransitionBatch) -> None:
        self.episodic_counts.commit(batch, self.episode_keys(batch))

    def update(self, batch: TransitionBatch) -> dict[str, float]:
        if len(batch) == 0:
            return {}
        self._advance(batch)  # every batch, before the next compute: the episodes must not lag
        ready = self.pending.push(batch)
        return super().update(ready) if ready is not None else {}

    def _loss(self, batch: TransitionBatch) -> tuple[th.Tensor, dict[str, float]]:
        phi, phi_next = self._encode_pair(self.model, batch)
        actions = preprocess_actions(batch.actions, self.action_space, self.device)
        inverse_loss, accuracy = self.model.inverse_loss(phi, phi_next, actions)
        target = phi_next.detach() if self.detach_target else phi_next
        forward_loss = self.model.forward_errors(phi, target, actions).mean()
        metrics = {"ride/inverse_loss": float(inverse_loss.detach()), "ride/forward_loss": float(forward_loss.detach())}
        if accuracy is not None:
            metrics["ride/inverse_accuracy"] = accuracy
        return self.forward_coef * forward_loss + self.inverse_coef * inverse_loss, metrics

    def reset(self, env_indices: np.ndarray | list[int] | None = None) -> None:
        self.episodic_counts.reset(env_indices)
