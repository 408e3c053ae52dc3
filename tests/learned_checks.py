"""Checks shared by the tests of the bonuses that train networks (forward, ICM, RND)."""

from __future__ import annotations

import io
from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces

from sb3_intrinsic.batch import TransitionBatch
from sb3_intrinsic.bonuses.base import IntrinsicBonus

MINIGRID = spaces.Box(0, 255, (7, 7, 3), np.uint8)

#: Observation spaces every network bonus must handle (name, space).
OBSERVATION_SPACES = [
    ("discrete", spaces.Discrete(6, start=1)),
    ("box", spaces.Box(-2.0, 2.0, (5,), np.float32)),
    ("image_chw", spaces.Box(0, 255, (3, 40, 40), np.uint8)),
    ("image_hwc", spaces.Box(0, 255, (40, 40, 3), np.uint8)),
    ("minigrid", MINIGRID),
    ("dict", spaces.Dict({"image": MINIGRID, "direction": spaces.Discrete(4), "pos": spaces.Box(-1.0, 1.0, (2,))})),
]

#: Action spaces every network bonus must handle (name, space).
ACTION_SPACES = [
    ("discrete", spaces.Discrete(3)),
    ("multidiscrete", spaces.MultiDiscrete([3, 2])),
    ("box", spaces.Box(-2.0, 2.0, (2,), np.float32)),
]


def _observations(space: spaces.Space, n: int, rng: np.random.Generator) -> Any:
    if isinstance(space, spaces.Dict):
        return {key: _observations(sub, n, rng) for key, sub in space.spaces.items()}
    if space is MINIGRID:  # valid MiniGrid codes: object < 11, colour < 6, state < 3
        return np.stack([rng.integers(0, k, (n, 7, 7)) for k in (11, 6, 3)], axis=-1).astype(np.uint8)
    if isinstance(space, spaces.Discrete):
        return rng.integers(space.start, space.start + space.n, n)
    if space.dtype == np.uint8:
        return rng.integers(0, 256, (n, *space.shape)).astype(np.uint8)
    return rng.uniform(space.low, space.high, (n, *space.shape)).astype(np.float32)


def _actions(space: spaces.Space, n: int, rng: np.random.Generator) -> np.ndarray:
    if isinstance(space, spaces.Discrete):
        return rng.integers(space.start, space.start + space.n, n)
    if isinstance(space, spaces.MultiDiscrete):
        return np.stack([rng.integers(0, k, n) for k in space.nvec], axis=1)
    return rng.uniform(space.low, space.high, (n, *space.shape)).astype(np.float32)


def random_batch(observation_space: spaces.Space, action_space: spaces.Space, n: int, seed: int = 0) -> TransitionBatch:
    rng = np.random.default_rng(seed)
    return TransitionBatch(
        observations=_observations(observation_space, n, rng),
        actions=_actions(action_space, n, rng),
        next_observations=_observations(observation_space, n, rng),
        terminated=rng.random(n) < 0.1,
        truncated=np.zeros(n, dtype=bool),
        env_indices=np.arange(n) % 2,
    )


def assert_state_equal(a: Any, b: Any, path: str = "state") -> None:
    """Exact, recursive equality of two ``state_dict`` trees (tensors, arrays, dicts, lists, scalars)."""
    if isinstance(a, th.Tensor):
        assert isinstance(b, th.Tensor) and a.shape == b.shape and a.dtype == b.dtype, path
        assert th.equal(a, b), f"{path} differs"
    elif isinstance(a, np.ndarray):
        np.testing.assert_array_equal(a, b, err_msg=path)
    elif isinstance(a, dict):
        assert isinstance(b, dict) and set(a) == set(b), f"{path}: keys {sorted(map(str, a))} != {sorted(map(str, b))}"
        for key in a:
            assert_state_equal(a[key], b[key], f"{path}.{key}")
    elif isinstance(a, (list, tuple)):
        assert isinstance(b, (list, tuple)) and len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b)):
            assert_state_equal(x, y, f"{path}[{i}]")
    else:
        assert a == b, f"{path}: {a!r} != {b!r}"


def snapshot(bonus: IntrinsicBonus) -> dict[str, Any]:
    """A deep copy of the bonus's state (``state_dict`` returns live tensors)."""
    buffer = io.BytesIO()
    th.save(bonus.state_dict(), buffer)
    buffer.seek(0)
    return th.load(buffer, weights_only=False)


def check_runs_everywhere(bonus: IntrinsicBonus, batch: TransitionBatch, metric_keys: set[str]) -> None:
    """Finite rewards and metrics on a batch and on a batch of one; compute changes no state."""
    for part in (batch, batch[np.array([0])]):
        before = snapshot(bonus)
        rewards = bonus.compute(part)
        assert rewards.dtype == np.float32 and rewards.shape == (len(part),)
        assert np.all(np.isfinite(rewards)) and np.all(rewards >= 0), rewards
        assert_state_equal(before, bonus.state_dict())
        np.testing.assert_array_equal(rewards, bonus.compute(part))
        metrics = bonus.update(part)
        assert set(metrics) == metric_keys, sorted(metrics)
        assert all(np.isfinite(v) for v in metrics.values()), metrics
    assert np.all(np.isfinite(bonus.compute(batch)))


def check_round_trip(make: Any, batch: TransitionBatch) -> None:
    """Save/load restores everything: equal state, equal rewards, and the next update is the same in both.

    ``make(seed)`` builds a bonus; the fresh one gets another seed, so only loading can make it equal.
    """
    trained = make(0)
    for _ in range(3):
        trained.update(batch)
    buffer = io.BytesIO()
    trained.save(buffer)
    buffer.seek(0)
    fresh = make(1)
    assert not np.array_equal(fresh.compute(batch), trained.compute(batch))
    fresh.load(buffer)
    assert_state_equal(trained.state_dict(), fresh.state_dict())
    assert_state_equal(trained.optimizer.state_dict(), fresh.optimizer.state_dict())
    np.testing.assert_array_equal(trained.compute(batch), fresh.compute(batch))
    assert trained.update(batch) == fresh.update(batch)  # same shuffles and masks: the generator was restored
    assert_state_equal(trained.state_dict(), fresh.state_dict())


def check_seeding(make: Any) -> None:
    """Equal seeds build equal bonuses, other seeds other weights, and the global torch RNG is left alone."""
    rng_state = th.random.get_rng_state()
    a, b, c = make(3), make(3), make(4)
    assert th.equal(rng_state, th.random.get_rng_state())
    assert_state_equal(a.state_dict(), b.state_dict())
    weights_a = [p for m in a._modules().values() for p in m.parameters()]
    weights_c = [p for m in c._modules().values() for p in m.parameters()]
    assert any(not th.equal(x, y) for x, y in zip(weights_a, weights_c))
