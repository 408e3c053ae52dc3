"""Pseudo-counts from a density model (Bellemare et al. 2016), with a factorised categorical model in CTS's spirit."""

from __future__ import annotations

from typing import Any, Callable

import numpy as np
import torch as th
from gymnasium import spaces
from torch.nn import functional as F

from sb3_intrinsic.batch import Observation, TransitionBatch, observation_count
from sb3_intrinsic.bonuses.base import IntrinsicBonus
from sb3_intrinsic.bonuses.episodic import BatchMemo
from sb3_intrinsic.bonuses.networks import MINIGRID_CODE_SIZES, minigrid_layout, observation_kind
from sb3_intrinsic.bonuses.registry import register_bonus

Symbolizer = Callable[[np.ndarray], np.ndarray]


def column_occurrence_rank(symbols: np.ndarray) -> np.ndarray:
    """For each ``(row, column)``, how many earlier rows hold the same symbol in that column.

    One stable sort per column (a radix sort for 16-bit symbols), no loop over rows.

    >>> column_occurrence_rank(np.array([[1, 0], [1, 1], [2, 0], [1, 0]], dtype=np.uint16)).tolist()
    [[0, 0], [1, 0], [0, 1], [2, 2]]
    """
    n, p = symbols.shape
    if n == 0:
        return np.zeros((0, p), dtype=np.int64)
    cols = np.ascontiguousarray(symbols.T)  # (P, N): sort each column along its rows
    order = np.argsort(cols, axis=1, kind="stable")
    ordered = np.take_along_axis(cols, order, axis=1)
    first = np.ones_like(ordered, dtype=bool)
    first[:, 1:] = ordered[:, 1:] != ordered[:, :-1]
    index = np.broadcast_to(np.arange(n), (p, n))
    starts = np.maximum.accumulate(np.where(first, index, 0), axis=1)
    rank = np.empty((p, n), dtype=np.int64)
    np.put_along_axis(rank, order, index - starts, axis=1)
    return rank.T


def _quantize(x: np.ndarray, low: np.ndarray, high: np.ndarray, levels: int) -> np.ndarray:
    """Bin each element into ``levels`` bins of ``[low, high]``; unbounded elements are squashed to (-1, 1) first."""
    x = x.astype(np.float64)
    bounded = np.isfinite(low) & np.isfinite(high)
    span = np.where(bounded, high - low, 1.0)
    unit = np.where(
        bounded, (x - np.where(bounded, low, 0.0)) / np.maximum(span, 1e-12), (x / (1.0 + np.abs(x)) + 1.0) / 2.0
    )
    return np.clip(np.floor(unit * levels), 0, levels - 1)


def _symbolizer(space: spaces.Space, levels: int, image_size: int | None) -> tuple[Symbolizer, np.ndarray]:
    """A function ``(N, ...) observations -> (N, P)`` symbols and the alphabet size of each of the ``P`` positions."""
    if isinstance(space, spaces.Discrete):
        return (lambda x: np.asarray(x).reshape(-1, 1) - int(space.start)), np.array([int(space.n)])
    if isinstance(space, spaces.MultiDiscrete):
        start = np.asarray(space.start).reshape(-1)
        return (lambda x: np.asarray(x).reshape(len(x), -1) - start), space.nvec.reshape(-1).astype(np.int64)
    if isinstance(space, spaces.MultiBinary):
        size = int(np.prod(space.shape))
        return (lambda x: np.asarray(x).reshape(len(x), -1)), np.full(size, 2)
    if not isinstance(space, spaces.Box):
        raise ValueError(f"pseudo_count has no density model for the observation space {space}")
    kind = observation_kind(space)
    shape = space.shape
    if kind == "minigrid":
        # MiniGrid codes are categories: one categorical per (cell, channel) over that channel's codes.
        height, width, channels_first = minigrid_layout(space)  # type: ignore[misc]
        sizes = np.tile(np.array(MINIGRID_CODE_SIZES), height * width)

        def grid_symbols(x: np.ndarray) -> np.ndarray:
            x = np.asarray(x)
            if channels_first:  # SB3's VecTransposeImage: back to (N, H, W, 3) so symbols line up with sizes
                x = x.transpose(0, 2, 3, 1)
            return np.minimum(x.reshape(len(x), -1), sizes - 1)

        return grid_symbols, sizes
    if kind == "image":
        # Bellemare et al. 2016 (section 5): grey-scale, downsampled to 42x42, a few intensity levels.
        channels_first = shape[0] < shape[-1]
        height, width = (shape[1], shape[2]) if channels_first else (shape[0], shape[1])
        out = (height, width) if image_size is None else (min(height, image_size), min(width, image_size))

        def image_symbols(x: np.ndarray) -> np.ndarray:
            t = th.as_tensor(np.asarray(x)).float()
            grey = t.mean(dim=1 if channels_first else -1, keepdim=False).unsqueeze(1)  # (N, 1, H, W)
            if out != (height, width):
                grey = F.interpolate(grey, size=out, mode="area")
            return np.clip(np.floor(grey.reshape(len(x), -1).numpy() * levels / 256.0), 0, levels - 1)

        return image_symbols, np.full(out[0] * out[1], levels)
    low, high = space.low.reshape(-1).astype(np.float64), space.high.reshape(-1).astype(np.float64)
    if (
        np.issubdtype(space.dtype, np.integer)
        and np.all(np.isfinite(low) & np.isfinite(high))
        and np.all(high - low < 65536)
    ):
        return (lambda x: np.asarray(x).reshape(len(x), -1) - low.astype(np.int64)), (high - low + 1).astype(np.int64)
    return (lambda x: _quantize(np.asarray(x).reshape(len(x), -1), low, high, levels)), np.full(len(low), levels)


@register_bonus("pseudo_count")
class PseudoCountBonus(IntrinsicBonus):
    """Pseudo-count bonus ``R_int = beta / sqrt(N_hat(s') + 0.01)`` (Bellemare et al. 2016, eq. 1 and section 5).

    The density model ``rho`` is a product of independent categoricals, one per position of the observation
    (a MiniGrid cell's code, a pixel of the grey-scale image downsampled to ``image_size`` with ``levels``
    intensities, a component of a ``MultiDiscrete``; a float ``Box`` is binned into ``levels`` bins per element).
    Each categorical is a Krichevsky-Trofimov style estimator ``(count + prior) / (n + K * prior)``, as in the
    CTS model's leaves, without CTS's context tree. With ``rho(s)`` the probability before seeing ``s`` once more
    and ``rho'(s)`` (the recoding probability) after, the pseudo-count is

        ``N_hat = rho (1 - rho') / (rho' - rho) = (1 - rho') / (exp(PG) - 1)``, ``PG = log rho' - log rho``,

    computed in log space (a product of many probabilities underflows). ``N_hat`` is the count *before* this
    visit: a never-seen state has ``N_hat`` near 0 and pays about ``10 * beta``. For a single categorical
    (``Discrete``) ``N_hat`` is exactly ``count + prior``.

    **The chapter's formula.** Section 15.2.2 writes ``N = rho / (1 - rho) * n`` after ``n`` observations. For
    the empirical model ``rho = N / n``, ``rho' = (N + 1) / (n + 1)`` Bellemare's formula returns ``N`` exactly,
    whereas the chapter's returns ``N n / (n - N)``: the same for rare states (``rho`` small), too large for
    frequent ones (unbounded as ``rho -> 1``). It also needs ``n`` and an empirical model; Bellemare's formula
    needs only ``rho`` and ``rho'`` of any model that learns, which is what makes it usable with a density model
    that generalises (here: a factorised one, which credits a new state for the parts it shares with old ones).

    The model advances row by row inside a batch, as if it had been updated after every step, in one vectorised
    pass; :meth:`compute` reads it and :meth:`update` adds the batch. The bonus is lifelong (never reset).

    :param beta: bonus scale (0.05 in the paper's DQN runs); the integration's ``coef`` scales again
    :param levels: intensity levels of images and bins of float ``Box`` elements (8 in the paper); more levels
        tell more states apart but make every state rarer
    :param image_size: downsample images (``uint8`` ``Box`` of at least 8x8, not MiniGrid grids) to at most this
        size per side, grey-scale (42 in the paper); ``None`` keeps the full resolution (slower)
    :param prior: pseudo-count added to every symbol of every position (0.5: the KT estimator of CTS); larger
        smooths the model, so new symbols look less new
    :param device: unused (the model is a numpy table); accepted for a uniform signature

    >>> from sb3_intrinsic.batch import TransitionBatch
    >>> bonus = PseudoCountBonus(spaces.Discrete(3), spaces.Discrete(2), beta=1.0, prior=0.5)
    >>> batch = TransitionBatch(np.zeros(4, int), np.zeros(4), np.array([0, 0, 1, 0]),
    ...     np.zeros(4, bool), np.zeros(4, bool), np.zeros(4, int))
    >>> [round(float(r), 4) for r in bonus.compute(batch)]  # N_hat = count before + 0.5: 0.5, 1.5, 0.5, 2.5
    [1.4003, 0.8138, 1.4003, 0.6312]
    """

    # No reference implementation: the project's earlier defaults (coef 0.01, no normalisation, no clip).
    reference_coef = 0.01
    reference_normalize_rewards = "none"
    reference_clip_rewards = None

    def __init__(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        beta: float = 1.0,
        levels: int = 8,
        image_size: int | None = 42,
        prior: float = 0.5,
        device: str | th.device = "cpu",
    ):
        super().__init__(observation_space, action_space, device)
        if not beta > 0:
            raise ValueError(f"beta must be > 0, got {beta}")
        if not 2 <= levels <= 65536:
            raise ValueError(f"levels must be between 2 and 65536, got {levels}")
        if image_size is not None and image_size < 1:
            raise ValueError(f"image_size must be >= 1 or None, got {image_size}")
        if not prior > 0:
            raise ValueError(f"prior must be > 0 (a zero prior gives never-seen symbols probability 0), got {prior}")
        self.beta = float(beta)
        self.levels = int(levels)
        self.image_size = image_size
        self.prior = float(prior)
        if isinstance(observation_space, spaces.Dict):
            parts = [_symbolizer(sub, self.levels, image_size) for sub in observation_space.spaces.values()]
            keys = list(observation_space.spaces)
            self._parts: list[tuple[str | None, Symbolizer]] = [(key, fn) for key, (fn, _) in zip(keys, parts)]
            sizes = np.concatenate([size for _, size in parts])
        else:
            fn, sizes = _symbolizer(observation_space, self.levels, image_size)
            self._parts = [(None, fn)]
        self.sizes = np.asarray(sizes, dtype=np.int64)
        self.offsets = np.cumsum(self.sizes) - self.sizes
        self._symbol_dtype = np.uint16 if int(self.sizes.max()) <= 65536 else np.int64
        self.symbol_counts = np.zeros(int(self.sizes.sum()), dtype=np.float64)
        self.n_observations = 0
        # The normalising term of PG depends on a position's alphabet size only: one column per distinct size.
        self._prior_mass, self._prior_mass_positions = np.unique(self.sizes * self.prior, return_counts=True)
        self._memo = BatchMemo()  # the symbols compute found, for the update of the same batch

    # -- the density model ---------------------------------------------------------------------------------------
    def symbols(self, observations: Observation) -> np.ndarray:
        """The ``(N, P)`` symbols (one per position of the factorised model) of observation rows."""
        if observation_count(observations) == 0:  # reshape(0, -1) cannot infer P
            return np.zeros((0, len(self.sizes)), dtype=self._symbol_dtype)
        parts = [fn(observations[key] if key is not None else observations) for key, fn in self._parts]  # type: ignore[index]
        out = np.concatenate([np.asarray(p).reshape(len(p), -1) for p in parts], axis=1)
        return np.clip(out, 0, self.sizes - 1).astype(self._symbol_dtype)

    def pseudo_counts(self, observations: Observation) -> tuple[np.ndarray, np.ndarray]:
        """``(N_hat, PG)`` of each row, the model advancing row by row; changes no state."""
        return self._pseudo_counts(self.symbols(observations))

    def _pseudo_counts(self, sym: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        n_rows = len(sym)
        symbol_gain, symbol_recoding = self._symbol_terms(sym)
        # PG = log rho' - log rho = sum_i log((c+1+a)/(c+a)) - log((n+1+Ka)/(n+Ka)): log1p keeps the precision
        # that subtracting two large log-probabilities would lose. The second sum has one term per distinct K.
        seen = (self.n_observations + np.arange(n_rows, dtype=np.float64))[:, None]
        k_a, positions = self._prior_mass, self._prior_mass_positions.astype(np.float64)
        gain = symbol_gain - np.log1p(1.0 / (seen + k_a)) @ positions
        log_recoding = symbol_recoding - np.log(seen + 1.0 + k_a) @ positions
        with np.errstate(divide="ignore", over="ignore"):  # exp(PG) overflows for very new states: N_hat -> 0
            # No gain at all (every position has one symbol): the model cannot learn, the state is infinitely known.
            n_hat = np.where(gain > 0, -np.expm1(log_recoding) / np.expm1(np.maximum(gain, 1e-300)), np.inf)
        return n_hat, gain

    def _symbol_terms(self, sym: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Per row ``i``: ``sum_j log1p(1 / (c_ij + a))`` and ``sum_j log(c_ij + 1 + a)``, ``c_ij`` the count of row
        ``i``'s symbol at position ``j`` before row ``i`` (the model's count plus its earlier rows in the batch)."""
        n_rows, a = len(sym), self.prior
        gain, recoding = np.zeros(n_rows), np.zeros(n_rows)
        if n_rows == 0:
            return gain, recoding
        # Most positions hold one symbol in every row of a batch (walls, the unseen area, a flat observation's
        # mission): there c_ij is the model's count plus i, so positions with the same count give the same terms,
        # computed once per distinct count instead of once per position, with no sort.
        constant = (sym == sym[:1]).all(axis=0)
        if not constant.all():
            varying = sym[:, ~constant]
            counts = self.symbol_counts[self.offsets[~constant] + varying.astype(np.int64)] + column_occurrence_rank(varying)
            gain += np.log1p(1.0 / (counts + a)).sum(axis=1)
            recoding += np.log(counts + 1.0 + a).sum(axis=1)
        if constant.any():
            before = self.symbol_counts[self.offsets[constant] + sym[0, constant].astype(np.int64)]
            distinct, positions = np.unique(before, return_counts=True)
            counts = distinct + np.arange(n_rows, dtype=np.float64)[:, None]
            gain += np.log1p(1.0 / (counts + a)) @ positions.astype(np.float64)
            recoding += np.log(counts + 1.0 + a) @ positions.astype(np.float64)
        return gain, recoding

    # -- the interface -------------------------------------------------------------------------------------------
    def _batch_symbols(self, batch: TransitionBatch) -> np.ndarray:
        return self._memo.get(batch, "symbols", lambda: self.symbols(batch.next_observations))

    def compute(self, batch: TransitionBatch) -> np.ndarray:
        n_hat, _ = self._pseudo_counts(self._batch_symbols(batch))
        return (self.beta / np.sqrt(n_hat + 0.01)).astype(np.float32)

    def update(self, batch: TransitionBatch) -> dict[str, float]:
        sym = self._batch_symbols(batch).astype(np.int64)
        self._memo.clear()
        self.symbol_counts += np.bincount((self.offsets + sym).reshape(-1), minlength=len(self.symbol_counts))
        self.n_observations += len(sym)
        return {"pseudo_count/n_observations": float(self.n_observations)}

    def _extra_state(self) -> dict[str, Any]:
        return {"symbol_counts": self.symbol_counts.copy(), "n_observations": self.n_observations}

    def _load_extra_state(self, state: dict[str, Any]) -> None:
        counts = np.asarray(state["symbol_counts"], dtype=np.float64)
        if counts.shape != self.symbol_counts.shape:
            raise ValueError(
                f"symbol_counts of shape {counts.shape} do not fit this model's {self.symbol_counts.shape}"
            )
        self.symbol_counts = counts.copy()
        self.n_observations = int(state["n_observations"])
        self._memo.clear()
