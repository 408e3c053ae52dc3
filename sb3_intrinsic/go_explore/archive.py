"""Go-Explore's archive: one entry per cell with its best (highest-score, then shortest) trajectory."""

from __future__ import annotations

import copy
import os
import pickle
from dataclasses import dataclass
from typing import Any, Callable, Hashable, Iterator

import numpy as np

from sb3_intrinsic.go_explore.cells import as_key

#: Scores closer than this count as equal (then the shorter trajectory wins).
SCORE_TOLERANCE = 1e-9


@dataclass
class Cell:
    """What the archive keeps of one cell.

    :param key: the cell key (a tuple, see :func:`~sb3_intrinsic.go_explore.cells.as_key`)
    :param score: the extrinsic return of ``trajectory`` (the best seen to this cell)
    :param trajectory: actions from the env's reset to the cell (the shortest among those of best score)
    :param state: the env state at the cell's end (``get_state()``), or ``None`` when returning by replay
    :param observation: the observation there, as the explorer's env returned it
    :param done: the episode ended there (terminated or truncated): nothing left to explore from it
    :param found_at: env steps the explorer had taken when it first reached the cell
    """

    key: Hashable
    score: float
    trajectory: tuple[int, ...]
    state: Any
    observation: Any
    done: bool
    found_at: int


class Archive:
    """Cells with visit counts and the best trajectory to each; selection weighted toward less-visited cells.

    The selection weight is Ecoffet et al. (2019, "Go-Explore", section 2.1) count subscore, summed over three
    counters ``v``: ``w / sqrt(v + eps1) + eps2`` for times chosen (``chosen_weight``), times chosen since the
    cell last led to a new cell (``since_new_weight``) and times seen (``seen_weight``). Cells that ended their
    episode (``done``) get weight 0. Larger weights on a counter steer exploration harder toward cells that
    counter calls rare.

    A cell's entry is replaced when a trajectory reaches it with a higher score, or with the same score and
    fewer actions; the new trajectory's env state, observation and ``done`` flag come with it.

    :param chosen_weight: weight of the times-chosen counter (paper: 0.1)
    :param seen_weight: weight of the times-seen counter (paper: 0.3)
    :param since_new_weight: weight of the chosen-since-new counter (paper: 0)
    :param eps1: added to each count under the square root (paper: 0.001)
    :param eps2: added to each subscore (paper: 0.00001)

    >>> archive = Archive()
    >>> archive.visit((0,), score=0.0, trajectory=(), observation=0, done=False, step=0)
    'new'
    >>> archive.visit((1,), 0.0, (2, 2, 1), observation=1, done=False, step=3)
    'new'
    >>> archive.visit((1,), 0.0, (1,), observation=1, done=False, step=4)  # shorter: replaces
    'better'
    >>> archive[(1,)].trajectory, archive.times_seen.tolist()
    ((1,), [1, 2])
    >>> archive.weights().round(2).tolist()  # the cell seen twice weighs less
    [3.46, 3.37]
    >>> archive.select(np.random.default_rng(0)).key, archive.times_chosen.tolist()
    ((1,), [0, 1])
    >>> archive.weights().round(2).tolist()  # once chosen, much less: 0.1 / sqrt(1) instead of 0.1 / sqrt(0.001)
    [3.46, 0.31]
    """

    def __init__(
        self,
        chosen_weight: float = 0.1,
        seen_weight: float = 0.3,
        since_new_weight: float = 0.0,
        eps1: float = 1e-3,
        eps2: float = 1e-5,
    ):
        for name, value in (
            ("chosen_weight", chosen_weight),
            ("seen_weight", seen_weight),
            ("since_new_weight", since_new_weight),
        ):
            if value < 0:
                raise ValueError(f"{name} must be >= 0, got {value}")
        if chosen_weight + seen_weight + since_new_weight <= 0:
            raise ValueError("at least one of chosen_weight, seen_weight, since_new_weight must be > 0")
        if eps1 <= 0 or eps2 < 0:
            raise ValueError(f"eps1 must be > 0 and eps2 >= 0, got eps1={eps1}, eps2={eps2}")
        self.chosen_weight, self.seen_weight, self.since_new_weight = chosen_weight, seen_weight, since_new_weight
        self.eps1, self.eps2 = eps1, eps2
        self.cells: list[Cell] = []
        self._ids: dict[Hashable, int] = {}
        self.times_chosen = np.zeros(0, dtype=np.int64)
        self.times_seen = np.zeros(0, dtype=np.int64)
        self.chosen_since_new = np.zeros(0, dtype=np.int64)
        self.done = np.zeros(0, dtype=bool)

    # -- container -----------------------------------------------------------------------------------------------
    def __len__(self) -> int:
        return len(self.cells)

    def __contains__(self, key: Any) -> bool:
        return as_key(key) in self._ids

    def __getitem__(self, key: Any) -> Cell:
        return self.cells[self._ids[as_key(key)]]

    def __iter__(self) -> Iterator[Cell]:
        return iter(self.cells)

    def best(self) -> Cell:
        """The cell of highest score (the shortest trajectory among ties)."""
        if not self.cells:
            raise ValueError("the archive is empty")
        return max(self.cells, key=lambda c: (c.score, -len(c.trajectory)))

    # -- updates -------------------------------------------------------------------------------------------------
    def visit(
        self,
        key: Any,
        score: float,
        trajectory: tuple[int, ...] | list[int],
        observation: Any,
        done: bool,
        step: int,
        state_fn: Callable[[], Any] | None = None,
    ) -> str:
        """Record that ``trajectory`` reached cell ``key``; ``'new'``, ``'better'`` (entry replaced) or ``'seen'``.

        ``state_fn`` is called (to snapshot the env), and ``observation`` copied, only when the entry is created
        or replaced.
        """
        key = as_key(key)
        idx = self._ids.get(key)
        if idx is None:
            self._ids[key] = len(self.cells)
            self.cells.append(
                Cell(
                    key,
                    float(score),
                    tuple(trajectory),
                    state_fn() if state_fn else None,
                    copy.deepcopy(observation),
                    bool(done),
                    int(step),
                )
            )
            self.times_chosen = np.append(self.times_chosen, 0)
            self.times_seen = np.append(self.times_seen, 1)
            self.chosen_since_new = np.append(self.chosen_since_new, 0)
            self.done = np.append(self.done, bool(done))
            return "new"
        self.times_seen[idx] += 1
        cell = self.cells[idx]
        better = score > cell.score + SCORE_TOLERANCE or (
            abs(score - cell.score) <= SCORE_TOLERANCE and len(trajectory) < len(cell.trajectory)
        )
        if not better:
            return "seen"
        cell.score, cell.trajectory, cell.observation, cell.done = (
            float(score),
            tuple(trajectory),
            copy.deepcopy(observation),
            bool(done),
        )
        cell.state = state_fn() if state_fn else None
        self.done[idx] = bool(done)
        return "better"

    def weights(self) -> np.ndarray:
        """Selection weight of each cell (in insertion order); 0 for ``done`` cells."""

        def sub(weight: float, counts: np.ndarray) -> np.ndarray:
            return weight / np.sqrt(counts + self.eps1) + self.eps2 if weight > 0 else np.zeros(len(counts))

        total = (
            sub(self.chosen_weight, self.times_chosen)
            + sub(self.seen_weight, self.times_seen)
            + sub(self.since_new_weight, self.chosen_since_new)
        )
        return np.where(self.done, 0.0, total)

    def sample(self, rng: np.random.Generator, uniform: bool = False) -> Cell:
        """Draw a cell that is not ``done``, by :meth:`weights` (or uniformly); changes no counter."""
        weights = (~self.done).astype(np.float64) if uniform else self.weights()
        total = weights.sum()
        if total <= 0:
            raise ValueError("no cell to explore from: every cell in the archive ended its episode")
        return self.cells[int(rng.choice(len(weights), p=weights / total))]

    def select(self, rng: np.random.Generator) -> Cell:
        """Draw a cell by :meth:`weights` and count the choice."""
        cell = self.sample(rng)
        idx = self._ids[cell.key]
        self.times_chosen[idx] += 1
        self.chosen_since_new[idx] += 1
        return cell

    def found_new(self, key: Any) -> None:
        """The exploration from ``key`` reached a new cell: reset its chosen-since-new counter."""
        self.chosen_since_new[self._ids[as_key(key)]] = 0

    # -- persistence ---------------------------------------------------------------------------------------------
    def save(self, path: str | os.PathLike) -> None:
        """Pickle the archive (env states included). Load only archives you wrote: pickle runs code."""
        tmp = f"{os.fspath(path)}.tmp"
        with open(tmp, "wb") as f:
            pickle.dump(self, f)
        os.replace(tmp, path)

    @staticmethod
    def load(path: str | os.PathLike) -> Archive:
        with open(path, "rb") as f:
            archive = pickle.load(f)
        if not isinstance(archive, Archive):
            raise ValueError(f"{path} holds a {type(archive).__name__}, not an Archive")
        return archive
