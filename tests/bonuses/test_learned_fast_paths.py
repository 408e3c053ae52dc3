"""LearnedBonus's fast paths (issue 15) against the straightforward computation they replace.

Each fast path must give the same rewards, metrics and trained weights (within float rounding) as the plain
one: every row through the networks, plain (unfused) Adam, the from-scratch RND loss. The reference bonus here
is the same bonus with those plain paths put back, built with the same seed and fed the same batches.
"""

from __future__ import annotations

import types

import numpy as np
import pytest
import torch as th
from gymnasium import spaces

from sb3_intrinsic import make_bonus
from sb3_intrinsic.batch import TransitionBatch
from sb3_intrinsic.bonuses.base import IntrinsicBonus
from sb3_intrinsic.bonuses.learned import LearnedBonus
from sb3_intrinsic.bonuses.rnd import RNDBonus
from tests.learned_checks import MINIGRID, random_batch

th.set_num_threads(1)

FLAT = spaces.Box(0, 255, (30,), np.uint8)  # a FlatObsWrapper-like uint8 vector
ACTIONS = spaces.Discrete(3)
#: Non-default, small settings; min_train_size below the batch so that every update trains.
KWARGS = {
    "rnd": dict(features_dim=8, hidden_dim=16, lr=1e-3, batch_size=16, n_epochs=3, update_proportion=0.5),
    "icm": dict(features_dim=8, hidden_dim=16, lr=1e-3, batch_size=16, n_epochs=2),
    "ride": dict(features_dim=8, hidden_dim=16, lr=1e-3, batch_size=16, n_epochs=2, min_train_size=20),
    "e3b": dict(features_dim=8, hidden_dim=16, lr=1e-3, batch_size=16, n_epochs=2, min_train_size=20),
    "ngu": dict(features_dim=8, hidden_dim=16, lr=1e-3, batch_size=16, min_train_size=20, k=3,
                rnd_kwargs=dict(features_dim=8, hidden_dim=16, lr=1e-3, batch_size=16, n_epochs=2)),
    "noveld": dict(min_train_size=20, rnd_kwargs=dict(features_dim=8, hidden_dim=16, lr=1e-3, batch_size=16)),
    "forward": dict(features_dim=8, hidden_dim=16, lr=1e-3, batch_size=16, n_epochs=2),
    "disagreement": dict(features_dim=8, hidden_dim=16, lr=1e-3, batch_size=16),
}  # fmt: skip


def repeating_batch(space: spaces.Space, n: int, distinct: int, seed: int) -> TransitionBatch:
    """``n`` transitions drawn from ``distinct`` random ones: observations repeat, as in a MiniGrid rollout."""
    pool = random_batch(space, ACTIONS, distinct, seed=seed)
    return pool[np.random.default_rng(seed).integers(0, distinct, n)]


def plain_paths(bonus: IntrinsicBonus) -> IntrinsicBonus:
    """Put the straightforward computation back into ``bonus`` (and the RND it holds): every row through the
    networks, RND's statistics fed every row, RND trained by ``LearnedBonus.update`` on its from-scratch loss and
    scored row by row."""
    for part in learned_parts(bonus):
        part._encode_rows = lambda encoder, obs, part=part: encoder(part._obs(obs))  # type: ignore[method-assign]
        if isinstance(part, RNDBonus):
            part.update = types.MethodType(LearnedBonus.update, part)  # type: ignore[method-assign]
            part._observe = lambda batch, part=part: part.obs_normalizer.update(part._obs(batch.next_observations))  # type: ignore[method-assign]
            part._rewards = lambda batch, part=part: part._errors(batch.next_observations)  # type: ignore[method-assign]
    return bonus


def learned_parts(bonus: IntrinsicBonus) -> list[LearnedBonus]:
    return [part for part in (bonus, getattr(bonus, "rnd", None)) if isinstance(part, LearnedBonus)]


def with_sgd(bonus: IntrinsicBonus) -> IntrinsicBonus:
    """Plain SGD instead of Adam: Adam's first steps move every weight by about ``lr`` whatever its gradient's
    size, so the rounding of a near-zero gradient would show at the scale of ``lr``; SGD keeps the comparison of
    the distinct-row paths at the scale of the gradients."""
    for part in learned_parts(bonus):
        part.optimizer = th.optim.SGD(part._trained_parameters, lr=1e-3)
    return bonus


def parameters(bonus: IntrinsicBonus) -> list[th.Tensor]:
    """Copies of every network weight of ``bonus`` and of the RND it holds."""
    modules = [m for part in (bonus, getattr(bonus, "rnd", None)) if part is not None for m in part._modules().values()]
    return [p.detach().clone() for module in modules for p in module.parameters()]


def run_side_by_side(fast: IntrinsicBonus, plain: IntrinsicBonus, space: spaces.Space) -> None:
    """Three rounds of compute + update on repeating batches: equal rewards, metrics and, at the end, weights."""
    start = parameters(fast)
    for round_ in range(3):
        batch = repeating_batch(space, 40, distinct=7, seed=round_)
        np.testing.assert_allclose(fast.compute(batch), plain.compute(batch), rtol=1e-4, atol=1e-6)
        fast_metrics, plain_metrics = fast.update(batch), plain.update(batch)
        assert fast_metrics.keys() == plain_metrics.keys()
        for key in fast_metrics:
            assert fast_metrics[key] == pytest.approx(plain_metrics[key], rel=1e-4, abs=1e-6), key
    assert any(not th.equal(a, b) for a, b in zip(parameters(fast), start))  # the weights compared below moved
    for a, b in zip(parameters(fast), parameters(plain)):
        th.testing.assert_close(a, b, rtol=1e-4, atol=1e-6)


@pytest.mark.parametrize("space", [MINIGRID, FLAT], ids=["minigrid", "flat"])
@pytest.mark.parametrize("name", sorted(KWARGS))
def test_distinct_row_paths_learn_what_every_row_learns(name: str, space: spaces.Space) -> None:
    fast = with_sgd(make_bonus(name, space, ACTIONS, seed=3, **KWARGS[name]))
    plain = with_sgd(plain_paths(make_bonus(name, space, ACTIONS, seed=3, **KWARGS[name])))
    run_side_by_side(fast, plain, space)


@pytest.mark.parametrize("name", ["rnd", "icm", "ngu"])
def test_fused_adam_learns_what_plain_adam_learns(name: str) -> None:
    fast = make_bonus(name, MINIGRID, ACTIONS, seed=3, **KWARGS[name])
    plain = make_bonus(name, MINIGRID, ACTIONS, seed=3, **KWARGS[name])
    for part in learned_parts(plain):
        part.optimizer = th.optim.Adam(part._trained_parameters, lr=part.lr, foreach=False)
    assert all(part.optimizer.param_groups[0]["fused"] is True for part in learned_parts(fast))
    run_side_by_side(fast, plain, MINIGRID)


def test_encoder_runs_once_per_distinct_observation_with_the_gradients_of_every_row() -> None:
    bonus = make_bonus("icm", MINIGRID, ACTIONS, features_dim=4, hidden_dim=8, seed=1)
    batch = repeating_batch(MINIGRID, 12, distinct=3, seed=0)
    seen: list[int] = []
    hook = bonus.encoder.register_forward_hook(lambda module, args, out: seen.append(len(out)))
    phi = bonus._encode_rows(bonus.encoder, batch.observations)
    hook.remove()
    assert seen == [len(np.unique(batch.observations.reshape(12, -1), axis=0))] and seen[0] <= 3
    weights = th.arange(12, dtype=th.float32)[:, None]  # a row-dependent loss: every row's gradient counts
    (phi * weights).sum().backward()
    fast_grads = [p.grad.clone() for p in bonus.encoder.parameters()]
    bonus.encoder.zero_grad()
    every_row = bonus.encoder(bonus._obs(batch.observations))
    th.testing.assert_close(phi, every_row)
    (every_row * weights).sum().backward()
    for fast_grad, p in zip(fast_grads, bonus.encoder.parameters()):
        th.testing.assert_close(fast_grad, p.grad)


def test_rnd_update_trains_its_predictor_on_distinct_observations_only() -> None:
    bonus = RNDBonus(FLAT, ACTIONS, features_dim=4, hidden_dim=8, batch_size=20, n_epochs=2)
    batch = repeating_batch(FLAT, 40, distinct=5, seed=0)
    seen: list[int] = []
    bonus.predictor.register_forward_hook(lambda module, args, out: seen.append(len(out)))
    bonus.update(batch)
    assert len(seen) == 4 and max(seen) <= 5  # 2 epochs x 2 mini-batches of 20 rows, at most 5 distinct each
