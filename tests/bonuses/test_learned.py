"""LearnedBonus: the optimiser keywords every learned bonus takes, declared once in OptimizerKwargs."""

import re

import numpy as np
import pytest
import torch as th

from sb3_intrinsic.bonuses import BONUS_REGISTRY
from sb3_intrinsic.bonuses.learned import DEFAULT_OPTIMIZER, OPTIMIZER_KEYS, LearnedBonus, OptimizerKwargs
from tests.bonus_cases import box_batch, small_bonus

th.set_num_threads(1)

LEARNED = sorted(name for name, cls in BONUS_REGISTRY.items() if issubclass(cls, LearnedBonus))
# Non-default values of every optimiser keyword, none equal to any bonus's default.
QUEUED = ("e3b", "ngu", "ride")
GIVEN: OptimizerKwargs = {"lr": 2.5e-3, "batch_size": 7, "n_epochs": 3, "max_grad_norm": 0.75, "seed": 11, "device": "cpu"}


def test_the_learned_bonuses_are_the_seven_that_train_networks():
    assert LEARNED == ["disagreement", "e3b", "forward", "icm", "ngu", "ride", "rnd"]
    assert OPTIMIZER_KEYS == ("lr", "batch_size", "n_epochs", "max_grad_norm", "seed", "device")


@pytest.mark.parametrize("name", LEARNED)
def test_each_optimiser_keyword_reaches_the_optimiser_and_the_update_loop(name, monkeypatch):
    queued = {"min_train_size": 1} if name in QUEUED else {}  # episodic bonuses train once this many rows came
    bonus = small_bonus(name, **GIVEN, **queued)
    assert [group["lr"] for group in bonus.optimizer.param_groups] == [2.5e-3]
    assert (bonus.lr, bonus.batch_size, bonus.n_epochs, bonus.max_grad_norm, bonus.seed) == (2.5e-3, 7, 3, 0.75, 11)
    assert bonus.device == th.device("cpu")
    # The seed seeds the weights: equal to a bonus built with seed 11, different from one built with seed 12.
    same, other = small_bonus(name, seed=11), small_bonus(name, seed=12)
    weights = lambda b: th.cat([p.detach().flatten() for p in b._trained_parameters])  # noqa: E731
    assert th.equal(weights(bonus), weights(same)) and not th.equal(weights(bonus), weights(other))
    # The clip norm reaches the gradient clipping.
    norms = []
    monkeypatch.setattr(th.nn.utils, "clip_grad_norm_", lambda params, max_norm: norms.append(max_norm))
    bonus.update(box_batch(14))
    assert norms and set(norms) == {0.75}


@pytest.mark.parametrize("name", LEARNED)
def test_defaults_come_from_the_class_and_the_docstring_says_them(name):
    cls = BONUS_REGISTRY[name]
    bonus = small_bonus(name)
    defaults = {**DEFAULT_OPTIMIZER, **cls.optimizer_defaults}
    assert (bonus.lr, bonus.batch_size, bonus.n_epochs, bonus.seed) == tuple(
        defaults[k] for k in ("lr", "batch_size", "n_epochs", "seed")
    )
    doc = " ".join(cls.__doc__.split())
    assert ":param optimizer: the keywords of :class:`~sb3_intrinsic.bonuses.learned.OptimizerKwargs`" in doc
    changed = {k: v for k, v in defaults.items() if v != DEFAULT_OPTIMIZER[k]}
    for key, value in changed.items():  # "here ``lr`` defaults to 1e-3", "``n_epochs`` to 4"
        said = re.search(rf"``{key}`` (?:defaults )?to ([0-9.e-]+)", doc)
        assert said and float(said.group(1)) == value, (key, value)
    if not changed:
        assert "all default to :data:`~sb3_intrinsic.bonuses.learned.DEFAULT_OPTIMIZER`" in doc


@pytest.mark.parametrize(
    ("kwargs", "error", "message"),
    [
        ({"lrr": 1e-3}, TypeError, "unexpected keyword argument 'lrr'; did you mean 'lr'?"),
        ({"lr": 0.0}, ValueError, "lr must be > 0, got 0.0"),
        ({"batch_size": 0}, ValueError, "batch_size must be >= 1, got 0"),
        ({"n_epochs": 0}, ValueError, "n_epochs must be >= 1, got 0"),
        ({"max_grad_norm": -1.0}, ValueError, "max_grad_norm must be > 0 or None, got -1.0"),
    ],
)
def test_optimiser_keywords_are_checked(kwargs, error, message):
    with pytest.raises(error, match=re.escape(message)):
        small_bonus("forward", **kwargs)


def test_one_update_follows_batch_size_and_n_epochs():
    # 14 rows in mini-batches of 4 (4, 4, 4, 2), three epochs: 12 optimiser steps.
    bonus = small_bonus("forward", batch_size=4, n_epochs=3)
    steps = []
    original = bonus.optimizer.step
    bonus.optimizer.step = lambda *a, **k: steps.append(1) or original(*a, **k)
    bonus.update(box_batch(14))
    assert len(steps) == 12
    assert np.isfinite(bonus.compute(box_batch(3))).all()
