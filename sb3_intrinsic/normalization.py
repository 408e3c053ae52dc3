"""Running statistics for observations and intrinsic returns, safe with one env and constant inputs."""

from __future__ import annotations

from typing import Any, Union

import numpy as np
import torch as th

#: Smallest std observation and feature normalisers divide by. An element that was (nearly) constant so far
#: would otherwise be divided by ``sqrt(1e-8)``: its first variation of 0.01 would read as 100 std, and a
#: network fed such inputs pays bonuses of 1e4 and more. Preprocessed observations live on a scale of 1 (images
#: in [0, 1], one-hot codes), so 1e-2 leaves every element that varies by more than 1% alone.
DEFAULT_MIN_STD = 1e-2


class RunningMeanStd(th.nn.Module):
    """Running mean and variance over the leading dimension (Chan et al. parallel update).

    A module, so its buffers travel with the bonus's ``state_dict``. :meth:`normalize` never updates the
    statistics; :meth:`update` is the only call that does.

    :param shape: shape of one sample
    :param epsilon: initial pseudo-count, so the first normalisation is finite

    >>> rms = RunningMeanStd(shape=(1,))
    >>> rms.update(th.tensor([[1.0], [3.0]]))
    >>> round(rms.mean.item(), 3), round(rms.var.item(), 3)
    (2.0, 1.0)
    >>> rms.update(th.tensor([[2.0], [6.0]]), weights=th.tensor([3, 1]))  # as [[2], [2], [2], [6]]: mean 3, var 3
    >>> round(rms.mean.item(), 3), round(rms.var.item(), 3)  # six samples 1, 3, 2, 2, 2, 6
    (2.667, 2.556)
    """

    def __init__(self, shape: tuple[int, ...] = (), epsilon: float = 1e-4):
        super().__init__()
        self.register_buffer("mean", th.zeros(shape, dtype=th.float64))
        self.register_buffer("var", th.ones(shape, dtype=th.float64))
        self.register_buffer("count", th.tensor(epsilon, dtype=th.float64))

    @th.no_grad()
    def update(self, x: th.Tensor, weights: th.Tensor | None = None) -> None:
        """Add the rows of ``x`` to the statistics; ``weights`` (one count per row) adds row ``i`` ``weights[i]``
        times: the same statistics as repeating it, for the cost of one row (a rollout's distinct observations)."""
        x = x.detach().to(th.float64)
        if x.shape[0] == 0:
            return
        if weights is not None:
            w = weights.detach().to(device=x.device, dtype=th.float64).reshape(-1, *([1] * (x.dim() - 1)))
            batch_count = float(w.sum())
            if batch_count <= 0:
                return
            batch_mean = (w * x).sum(dim=0) / batch_count
            batch_var = (w * (x - batch_mean).pow(2)).sum(dim=0) / batch_count
        else:
            batch_mean = x.mean(dim=0)
            # A batch of one has no variance of its own: count it as zero, never NaN.
            batch_var = x.var(dim=0, unbiased=False) if x.shape[0] > 1 else th.zeros_like(batch_mean)
            batch_count = x.shape[0]
        delta = batch_mean - self.mean
        total = self.count + batch_count
        new_mean = self.mean + delta * batch_count / total
        m2 = self.var * self.count + batch_var * batch_count + delta.pow(2) * self.count * batch_count / total
        self.mean.copy_(new_mean)
        self.var.copy_(m2 / total)
        self.count.copy_(total)

    def normalize(
        self, x: th.Tensor, clip: float | None = None, epsilon: float = 1e-8, min_std: float = 0.0
    ) -> th.Tensor:
        """``(x - mean) / max(sqrt(var + epsilon), min_std)``, clipped to ``[-clip, clip]``; changes no state.

        >>> rms = RunningMeanStd(shape=(1,))
        >>> rms.update(th.zeros(1000, 1))  # a constant stream: var about 1e-7
        >>> [round(v, 1) for v in (rms.normalize(th.tensor([[0.5]]), min_std=0.01).item(), rms.normalize(th.tensor([[0.5]])).item())]
        [50.0, 1507.6]
        """
        std = th.sqrt(self.var.to(x.dtype) + epsilon)
        if min_std > 0:
            std = std.clamp_min(min_std)
        out = (x - self.mean.to(x.dtype)) / std
        if clip is not None:
            out = out.clamp(-clip, clip)
        return out


class IntrinsicReturnNormalizer:
    """Divide intrinsic rewards by a running std of their discounted return (Burda et al. 2018, RND).

    The return is non-episodic, as in the RND paper: it does not restart at episode ends, because novelty does
    not stop at a game over. Rewards are divided, never centred, so they stay non-negative.

    :param n_envs: number of parallel envs (one running return each)
    :param gamma: discount of the intrinsic return

    >>> norm = IntrinsicReturnNormalizer(n_envs=1, gamma=0.0)
    >>> out = norm(np.array([[2.0], [4.0]], dtype=np.float32))  # (T, n_envs); with gamma=0 returns are rewards
    >>> [round(float(v), 2) for v in out.ravel()]  # std of {2, 4} is 1 (with a tiny prior)
    [2.0, 4.0]
    """

    def __init__(self, n_envs: int, gamma: float = 0.99, epsilon: float = 1e-8):
        self.gamma = gamma
        self.epsilon = epsilon
        self.returns = np.zeros(n_envs, dtype=np.float64)
        self.rms = RunningMeanStd(shape=())

    def __call__(self, rewards: np.ndarray, update: bool = True) -> np.ndarray:
        """Normalise rewards of shape ``(T, n_envs)`` (time-major) and, by default, update the statistics."""
        rewards = np.asarray(rewards, dtype=np.float64)
        if rewards.ndim == 1:
            rewards = rewards[None, :]
        if update:
            returns = np.empty_like(rewards)
            running = self.returns
            # A loop over time steps (not transitions): each step is one vector op over all envs.
            for t in range(rewards.shape[0]):
                running = running * self.gamma + rewards[t]
                returns[t] = running
            self.returns = running
            self.rms.update(th.from_numpy(returns.reshape(-1)))
        var = float(self.rms.var)
        # Until two returns have been seen the variance means nothing; a zero variance must not divide by zero.
        std = np.sqrt(var + self.epsilon) if self.rms.count >= 2 and var > 0 else 1.0
        return (rewards / std).astype(np.float32)

    def state_dict(self) -> dict[str, Any]:
        return {"returns": self.returns.copy(), "rms": self.rms.state_dict(), "gamma": self.gamma}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.returns = np.array(state["returns"], dtype=np.float64)
        self.rms.load_state_dict(state["rms"])
        self.gamma = state["gamma"]


class RewardStdNormalizer:
    """Divide intrinsic rewards by the running std of the rewards themselves (E3B, RLLTE's ``"rms"``).

    E3B (``src/algos/e3b.py``, ``reward_norm='int'``) updates running moments with each batch of intrinsic
    rewards and then divides that batch by the running std; rllte's ``rwd_norm_type="rms"`` does the same. The
    rewards are divided, never centred, so they stay non-negative. Compared with
    :class:`IntrinsicReturnNormalizer` the same rewards come out roughly ``1 / (1 - gamma)`` times larger (no
    return accumulates in the divisor), so coefficients from E3B or rllte carry over.

    :param epsilon: added to the variance before the square root

    >>> norm = RewardStdNormalizer()
    >>> out = norm(np.array([[1.0, 3.0]], dtype=np.float32))  # one step of two envs: std of {1, 3} is 1
    >>> [round(float(v), 3) for v in out.ravel()]
    [1.0, 3.0]
    >>> [float(v) for v in RewardStdNormalizer()(np.full((4, 1), 3.0)).ravel()]  # no spread: divided by 1
    [3.0, 3.0, 3.0, 3.0]
    """

    def __init__(self, epsilon: float = 1e-8):
        self.epsilon = epsilon
        # Exact running moments (Chan et al.), with no pseudo-count prior: a prior's variance would make a constant
        # bonus's std tiny instead of 0 (a constant 3 came out as 190), where the guard below keeps it at 1.
        self.count = 0
        self.mean = 0.0
        self.m2 = 0.0

    @property
    def std(self) -> float:
        """The current divisor (1 until two rewards have been seen, or while their variance is 0)."""
        var = self.m2 / self.count if self.count else 0.0
        # Until two rewards have been seen the variance means nothing; a zero variance must not divide by zero.
        return float(np.sqrt(var + self.epsilon)) if self.count >= 2 and var > 0 else 1.0

    def __call__(self, rewards: np.ndarray, update: bool = True) -> np.ndarray:
        """Normalise rewards of shape ``(T, n_envs)`` and, by default, first update the statistics with them."""
        rewards = np.asarray(rewards, dtype=np.float64)
        if update and rewards.size:
            n, mean = rewards.size, float(rewards.mean())
            m2 = float(np.sum(np.square(rewards - mean)))
            total = self.count + n
            delta = mean - self.mean
            self.m2 += m2 + delta * delta * self.count * n / total
            self.mean += delta * n / total
            self.count = total
        return (rewards / self.std).astype(np.float32)

    def state_dict(self) -> dict[str, Any]:
        return {"count": self.count, "mean": self.mean, "m2": self.m2}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.count, self.mean, self.m2 = int(state["count"]), float(state["mean"]), float(state["m2"])


class RewardStandardizer:
    """``(r - mean) / std`` with exponential moving averages of the rewards' mean and variance (DEIR).

    As DEIR's rollout buffer (``ppo_buffer.py`` ``compute_intrinsic_rewards`` with ``int_rew_norm=1`` and
    ``RunningMeanStd(momentum=0.9)`` in ``running_mean_std.py``): once per call, that is per rollout,
    ``mean <- m * mean + (1 - m) * mean(r)``, then ``var <- m * var + (1 - m) * mean((r - mean)^2)`` with the
    *new* mean, starting from ``mean = 0``, ``var = 1``; the rewards are then ``(r - mean) / (sqrt(var) + eps)``.
    Centred rewards can be negative: below-average novelty becomes a cost.

    :param momentum: weight of the old statistics in each update (DEIR: 0.9); larger adapts more slowly
    :param epsilon: added to the std

    >>> norm = RewardStandardizer(momentum=0.5)
    >>> out = norm(np.array([[2.0], [6.0]], dtype=np.float32))  # mean 0.5*0 + 0.5*4 = 2; var 0.5*1 + 0.5*8 = 4.5
    >>> [round(float(v), 4) for v in out.ravel()]  # (r - 2) / sqrt(4.5)
    [0.0, 1.8856]
    """

    def __init__(self, momentum: float = 0.9, epsilon: float = 1e-8):
        if not 0.0 <= momentum < 1.0:
            raise ValueError(f"momentum must be in [0, 1), got {momentum}")
        self.momentum = momentum
        self.epsilon = epsilon
        self.mean = 0.0
        self.var = 1.0

    @property
    def std(self) -> float:
        """The current divisor without ``epsilon`` (1 if the variance has collapsed to 0 or is not finite)."""
        return float(np.sqrt(self.var)) if np.isfinite(self.var) and self.var > 0 else 1.0

    def __call__(self, rewards: np.ndarray, update: bool = True) -> np.ndarray:
        """Standardise rewards of shape ``(T, n_envs)`` and, by default, first update the averages with them."""
        rewards = np.asarray(rewards, dtype=np.float64)
        if update and rewards.size:
            m = self.momentum
            self.mean = m * self.mean + (1.0 - m) * float(rewards.mean())
            # DEIR measures the batch's spread around the *updated* mean; one env and one step stay finite.
            self.var = m * self.var + (1.0 - m) * float(np.mean(np.square(rewards - self.mean)))
        return ((rewards - self.mean) / (self.std + self.epsilon)).astype(np.float32)

    def state_dict(self) -> dict[str, Any]:
        return {"mean": self.mean, "var": self.var, "momentum": self.momentum}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.mean, self.var, self.momentum = float(state["mean"]), float(state["var"]), float(state["momentum"])


#: ``normalize_rewards`` schemes, by name.
NORMALIZE_SCHEMES = ("none", "return", "reward", "standardize")

RewardNormalizer = Union[IntrinsicReturnNormalizer, RewardStdNormalizer, RewardStandardizer]


def normalize_scheme(value: str | bool, name: str = "normalize_rewards") -> str:
    """The scheme name of ``value``: a name of :data:`NORMALIZE_SCHEMES`, or a bool (``True``: ``"return"``).

    >>> normalize_scheme(True), normalize_scheme(False), normalize_scheme("Reward")
    ('return', 'none', 'reward')
    >>> normalize_scheme("std")
    Traceback (most recent call last):
    ...
    ValueError: normalize_rewards must be one of 'none', 'return', 'reward', 'standardize' (or true/false), got 'std'
    """
    if isinstance(value, (bool, np.bool_)):
        return "return" if value else "none"  # the meaning the flag had before schemes had names
    if isinstance(value, str) and value.lower() in NORMALIZE_SCHEMES:
        return value.lower()
    choices = ", ".join(repr(s) for s in NORMALIZE_SCHEMES)
    raise ValueError(f"{name} must be one of {choices} (or true/false), got {value!r}")


def make_normalizer(scheme: str | bool, n_envs: int, gamma: float = 0.99) -> RewardNormalizer | None:
    """The normaliser of a scheme (``None`` for ``"none"``).

    :param scheme: see :func:`normalize_scheme`
    :param n_envs: number of envs (for the running returns of ``"return"``)
    :param gamma: discount of the intrinsic return of ``"return"``
    """
    scheme = normalize_scheme(scheme)
    if scheme == "return":
        return IntrinsicReturnNormalizer(n_envs, gamma)
    if scheme == "reward":
        return RewardStdNormalizer()
    if scheme == "standardize":
        return RewardStandardizer()
    return None
