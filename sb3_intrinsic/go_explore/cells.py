"""Cell representations: which states Go-Explore treats as the same place.

A cell function is ``cell_fn(env, observation) -> key``, called after every step; the key is any array-like of
numbers (made hashable by :func:`as_key`). Coarser cells mean a smaller archive and more exploration from each
cell; cells that merge states the task must tell apart (a key carried or not) stall it. Ecoffet et al. (2021)
use a down-sampled grey frame (Atari, 11x8 pixels, 8 levels) or "domain knowledge" (room, position, keys);
:func:`default_cell_fn` picks the domain-knowledge key where one is known here and a down-sampled observation
otherwise.
"""

from __future__ import annotations

from typing import Any, Callable, Hashable

import gymnasium as gym
import numpy as np

CellFn = Callable[[gym.Env, Any], Any]


def as_key(value: Any) -> Hashable:
    """A hashable archive key: a tuple of Python numbers (the flattened array)."""
    if isinstance(value, tuple) and all(isinstance(v, (int, float)) for v in value):
        return value
    return tuple(np.asarray(value).reshape(-1).tolist())


def minigrid_cell(env: gym.Env, observation: Any = None) -> tuple[int, ...]:
    """MiniGrid domain-knowledge cell: ``(x, y, carried object, carried colour, door states...)``.

    The agent's direction is left out (turning in place is not progress). Door states (0 open, 1 closed,
    2 locked, in grid order) tell a DoorKey cell before and after unlocking; moved balls and boxes are not in
    the key (an ObstructedMaze needs a key of its own).
    """
    from minigrid.core.constants import COLOR_TO_IDX, OBJECT_TO_IDX

    unwrapped = env.unwrapped
    x, y = (int(v) for v in unwrapped.agent_pos)  # type: ignore[attr-defined]
    carrying = unwrapped.carrying  # type: ignore[attr-defined]
    held = (OBJECT_TO_IDX[carrying.type], COLOR_TO_IDX[carrying.color]) if carrying is not None else (0, 0)
    doors = tuple(
        0 if obj.is_open else (2 if obj.is_locked else 1)
        for obj in unwrapped.grid.grid  # type: ignore[attr-defined]
        if obj is not None and obj.type == "door"
    )
    return (x, y, *held, *doors)


def position_cell(env: gym.Env, observation: Any = None) -> tuple[int, ...]:
    """The unwrapped env's ``agent_pos`` (the grid world and deep sea here expose it)."""
    return tuple(int(v) for v in np.asarray(env.unwrapped.agent_pos).reshape(-1))  # type: ignore[attr-defined]


class DownsampleCell:
    """Down-sampled, quantised observation (Ecoffet et al. 2021's Atari cells), for image or vector observations.

    Images ``(H, W)`` or ``(H, W, C)`` (channels last; ``C`` is averaged to grey) are block-averaged to
    ``(height, width)``; vectors are used as they are. Values, scaled by ``scale`` to ``[0, 1]``, are cut into
    ``levels`` bins.

    :param width: columns of the down-sampled image (Atari: 11)
    :param height: rows of the down-sampled image (Atari: 8)
    :param levels: grey levels kept (Atari: 8); fewer merge more states
    :param scale: the observations' maximum (255 for uint8 pixels)

    >>> cell = DownsampleCell(width=2, height=1, levels=4, scale=255)
    >>> frame = np.zeros((4, 4), np.uint8); frame[:, 2:] = 255
    >>> cell(None, frame)
    (0, 3)
    """

    def __init__(self, width: int = 11, height: int = 8, levels: int = 8, scale: float = 255.0):
        if width < 1 or height < 1:
            raise ValueError(f"width and height must be >= 1, got {(width, height)}")
        if levels < 2:
            raise ValueError(f"levels must be >= 2, got {levels}")
        if scale <= 0:
            raise ValueError(f"scale must be > 0, got {scale}")
        self.width, self.height, self.levels, self.scale = int(width), int(height), int(levels), float(scale)

    def __call__(self, env: gym.Env | None, observation: Any) -> tuple[int, ...]:
        x = np.asarray(observation, dtype=np.float64) / self.scale
        if x.ndim == 3:
            x = x.mean(axis=2)
        if x.ndim == 2:
            rows = np.array_split(np.arange(x.shape[0]), min(self.height, x.shape[0]))
            cols = np.array_split(np.arange(x.shape[1]), min(self.width, x.shape[1]))
            x = np.array([[x[np.ix_(r, c)].mean() for c in cols] for r in rows])
        bins = np.clip(np.floor(x * self.levels), 0, self.levels - 1).astype(np.int64)
        return tuple(bins.reshape(-1).tolist())


def default_cell_fn(env: gym.Env) -> CellFn:
    """:func:`minigrid_cell` for MiniGrid, :func:`position_cell` for envs with ``agent_pos``, else the raw
    observation for small discrete or vector observations and :class:`DownsampleCell` for images."""
    from sb3_intrinsic.go_explore.state import _is_minigrid

    unwrapped = env.unwrapped
    if _is_minigrid(unwrapped):
        return minigrid_cell
    if hasattr(unwrapped, "agent_pos"):
        return position_cell
    space = env.observation_space
    if isinstance(space, gym.spaces.Box) and len(space.shape) >= 2:
        return DownsampleCell(scale=255.0 if space.dtype == np.uint8 else float(np.max(space.high)))
    return lambda _env, observation: as_key(observation)
