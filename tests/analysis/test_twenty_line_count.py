"""benchmarks/twenty_line_count.py: the rebuilt 20-line wrapper pays coef / sqrt(N) of its state key, by hand."""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import gymnasium as gym
import minigrid  # noqa: F401  (registers the MiniGrid ids)
import pytest

REPO = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("twenty_line_count", REPO / "benchmarks" / "twenty_line_count.py")
twenty_line_count = importlib.util.module_from_spec(spec)
spec.loader.exec_module(twenty_line_count)  # type: ignore[union-attr]


def test_the_wrapper_counts_position_direction_carried_and_open_doors() -> None:
    env = twenty_line_count.StateCountBonus(gym.make("MiniGrid-DoorKey-5x5-v0"), coef=0.01)
    env.reset(seed=0)
    # The reset state is not counted: only the states that steps reach.
    rewards = [env.step(a)[1] for a in (0, 1, 0, 1, 0)]  # left, right, left, right, left
    # Headings alternate between two states of one cell: N = 1, 1, 2, 2, 3.
    assert rewards == pytest.approx([0.01, 0.01, 0.01 / math.sqrt(2), 0.01 / math.sqrt(2), 0.01 / math.sqrt(3)])
    assert len(env.counts) == 2 and sorted(env.counts.values()) == [2, 3]
    (key,) = [k for k, n in env.counts.items() if n == 3]
    assert key[2] is None and key[3] == ()  # carrying nothing, no door open


def test_an_open_door_or_a_carried_object_makes_a_new_state() -> None:
    from minigrid.core.world_object import Key

    env = twenty_line_count.StateCountBonus(gym.make("MiniGrid-DoorKey-5x5-v0"), coef=0.01)
    env.reset(seed=0)
    u = env.unwrapped
    assert env.step(0)[1] == pytest.approx(0.01) and env.step(1)[1] == pytest.approx(0.01)
    assert env.step(0)[1] == pytest.approx(0.01 / math.sqrt(2))  # the same heading again: N = 2
    (door,) = [i for i, c in enumerate(u.grid.grid) if c is not None and c.type == "door"]
    u.grid.grid[door].is_open = True
    assert env.step(1)[1] == pytest.approx(0.01)  # the start heading, but a door is open: N = 1
    u.carrying = Key("yellow")
    assert env.step(0)[1] == pytest.approx(0.01)  # the second heading, carrying a key: N = 1
    assert {k[2:] for k in env.counts} == {(None, ()), (None, (door,)), (("key", "yellow"), (door,))}
