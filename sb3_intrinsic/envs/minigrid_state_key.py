"""``MiniGridStateKey``: the key of MiniGrid's full state in ``info["state_key"]``, for state-keyed counts."""

from __future__ import annotations

import functools
from typing import Any, Sequence

import gymnasium as gym

from sb3_intrinsic.batch import STATE_KEY_INFO
from sb3_intrinsic.bonuses.hashing import hash_int_row

#: The parts of the state a key can be made of; the default key holds all but ``doors`` and ``objects`` (which
#: ``grid`` covers).
STATE_FIELDS = ("position", "direction", "carrying", "grid", "doors", "objects")
FULL_STATE = ("position", "direction", "carrying", "grid")

#: How many states' keys a process remembers (least recently used go first). An entry holds the state's values, the
#: grid's as bytes: at this size at most about 9 MB on KeyCorridorS3R3's 7x7 grid, 37 MB on MultiRoom-N6's 25x25.
STATE_KEY_MEMO_SIZE = 1 << 14


@functools.lru_cache(maxsize=STATE_KEY_MEMO_SIZE)
def _key_of(state: tuple[int | bytes, ...]) -> int:
    """``hash_int_row`` of a state's values, the grid's bytes expanded to their codes.

    A pure function of the values, so one memo serves every wrapper of the process: most steps revisit a state, and
    encoding the grid and hashing its 3 * width * height codes in Python ints was a sixth of a NovelD run's time on
    KeyCorridorS3R3 (py-spy).
    """
    row: list[int] = []
    for value in state:
        if isinstance(value, bytes):
            row.extend(value)
        else:
            row.append(value)
    return hash_int_row(row)


def _doors_x_major(grid: Any) -> list[Any]:
    """The grid's doors in ``grid.encode()``'s order (x outer, y inner), without encoding every cell."""
    width, height, cells = grid.width, grid.height, grid.grid
    return [cell for i in range(width) for j in range(height) if (cell := cells[j * width + i]) is not None and cell.type == "door"]


def _grid_codes(grid: Any) -> bytes:
    """``grid.encode().tobytes()`` (every cell's object, colour and state, x outer, y inner) without numpy's
    per-cell assignments: about nine times faster on MultiRoom-N6's 25x25 grid, the same bytes."""
    from minigrid.core.constants import OBJECT_TO_IDX

    empty = (OBJECT_TO_IDX["empty"], 0, 0)
    width, height, cells = grid.width, grid.height, grid.grid
    codes: list[int] = []
    for i in range(width):
        for j in range(height):
            cell = cells[j * width + i]
            codes.extend(empty if cell is None else cell.encode())
    return bytes(codes)


def _objects_x_major(grid: Any) -> list[int]:
    """``x, y, type`` of each object that can be picked up (keys, balls, boxes), in ``grid.encode()``'s order."""
    from minigrid.core.constants import OBJECT_TO_IDX

    width, height, cells = grid.width, grid.height, grid.grid
    out: list[int] = []
    for i in range(width):
        for j in range(height):
            cell = cells[j * width + i]
            if cell is not None and cell.can_pickup():
                out.extend((i, j, OBJECT_TO_IDX[cell.type]))
    return out


class MiniGridStateKey(gym.Wrapper, gym.utils.RecordConstructorArgs):
    """Write an integer key of MiniGrid's state into ``info["state_key"]`` on ``reset`` and ``step``.

    Counts keyed on the egocentric 7x7 view alias distinct cells and change with the agent's heading; RIDE's and
    NovelD's authors count the full grid instead. This wrapper reads the state from ``env.unwrapped`` and hashes
    the chosen ``fields`` into one 64-bit integer (splitmix64 of the values' bytes, so equal states give equal keys
    in every process, unlike Python's salted ``hash``); integrations put it into
    :attr:`~sb3_intrinsic.batch.TransitionBatch.state_keys`, and ``key="state"`` bonuses count it. The info of
    a step describes the state reached, also at an episode end. Put it below the observation wrapper
    (``ImgObsWrapper`` / ``FlatObsWrapper``); an int in ``info`` travels through ``SubprocVecEnv``.

    :param env: a MiniGrid env (any wrapper stack above a ``MiniGridEnv``)
    :param fields: what the key is made of, from ``"position"`` (agent x, y), ``"direction"`` (0-3),
        ``"carrying"`` (the carried object's type and colour, or none), ``"grid"`` (``grid.encode()``: every
        cell's object, colour and state, so doors, keys, balls and boxes, and where they are), ``"doors"``
        (only the open/closed/locked state of each door, in grid order) and ``"objects"`` (where each object that
        can be picked up lies, and its type, not its colour: a key put down somewhere new is a new state). The
        default is the full state; coarser keys merge more states, e.g. ``("position", "direction", "carrying",
        "doors")`` ignores where a dropped key lies, and adding ``"objects"`` to it does not.

    Example:
        >>> import gymnasium as gym
        >>> import minigrid  # registers the MiniGrid ids
        >>> env = MiniGridStateKey(gym.make("MiniGrid-Empty-5x5-v0"))
        >>> _, info = env.reset(seed=0)
        >>> start = info["state_key"]
        >>> _, _, _, _, info = env.step(0)  # turn left: same cell, another heading
        >>> info["state_key"] == start
        False
        >>> _, _, _, _, info = env.step(1)  # turn right: back to the start state
        >>> info["state_key"] == start, type(start).__name__
        (True, 'int')
    """

    def __init__(self, env: gym.Env, fields: Sequence[str] = FULL_STATE):
        gym.utils.RecordConstructorArgs.__init__(self, fields=tuple(fields))
        gym.Wrapper.__init__(self, env)
        fields = tuple(fields)
        unknown = [f for f in fields if f not in STATE_FIELDS]
        if unknown or not fields or len(set(fields)) != len(fields):
            raise ValueError(f"fields must be distinct names from {STATE_FIELDS}, got {fields}")
        if not hasattr(env.unwrapped, "grid") or not hasattr(env.unwrapped, "agent_dir"):
            raise ValueError(f"MiniGridStateKey needs a MiniGrid env, got {env.unwrapped!r}")
        self.fields = fields

    def state_key(self) -> int:
        """The key of the current state (an int in ``[0, 2**64)``)."""
        from minigrid.core.constants import COLOR_TO_IDX, OBJECT_TO_IDX

        env: Any = self.env.unwrapped
        values: list[int | bytes] = []
        for field in self.fields:  # in the order given: the fields are part of what the key means
            if field == "position":
                values.extend(int(v) for v in env.agent_pos)
            elif field == "direction":
                values.append(int(env.agent_dir))
            elif field == "carrying":
                carried = env.carrying
                values.extend([OBJECT_TO_IDX[carried.type], COLOR_TO_IDX[carried.color]] if carried is not None else [-1, -1])
            elif field == "grid":
                values.append(_grid_codes(env.grid))  # expanded to its codes by _key_of, unless it remembers the key
            elif field == "doors":  # their states (0 open, 1 closed, 2 locked), in grid.encode()'s (x, y) order
                values.extend(int(door.encode()[2]) for door in _doors_x_major(env.grid))
            else:  # objects
                values.extend(_objects_x_major(env.grid))
            values.append(-7)  # a separator, so fields of varying length cannot collide
        # Hashing one short row in Python ints costs a few microseconds; numpy's per-call overhead was ~0.4 ms a step.
        return _key_of(tuple(values))  # the grid's bytes are its uint8 codes: the same state, the same tuple

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[Any, dict[str, Any]]:
        obs, info = self.env.reset(seed=seed, options=options)
        return obs, {**info, STATE_KEY_INFO: self.state_key()}

    def step(self, action: Any) -> tuple[Any, Any, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        return obs, reward, terminated, truncated, {**info, STATE_KEY_INFO: self.state_key()}
