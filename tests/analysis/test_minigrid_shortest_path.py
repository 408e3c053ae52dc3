"""benchmarks/minigrid_shortest_path.py: the shortest path to the goal, checked by hand, by brute force and in the env."""

from __future__ import annotations

import importlib.util
import itertools
from pathlib import Path

import gymnasium as gym
import minigrid  # noqa: F401  (registers the MiniGrid ids)
import pytest
from minigrid.core.actions import Actions
from minigrid.core.grid import Grid
from minigrid.core.mission import MissionSpace
from minigrid.core.world_object import Door, Goal
from minigrid.minigrid_env import MiniGridEnv

REPO = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location(
    "minigrid_shortest_path", REPO / "benchmarks" / "minigrid_shortest_path.py"
)
shortest = importlib.util.module_from_spec(spec)
spec.loader.exec_module(shortest)  # type: ignore[union-attr]


class Corridor(MiniGridEnv):
    """A one-row corridor, x = 1..5 inside walls: the agent at x = 1, a closed door at x = 3, the goal at x = 5."""

    def __init__(self, agent_dir: int = 0, door_open: bool = False) -> None:
        self.start_dir, self.door_open = agent_dir, door_open
        super().__init__(
            mission_space=MissionSpace(mission_func=lambda: "reach the goal"), width=7, height=3, max_steps=20
        )

    def _gen_grid(self, width: int, height: int) -> None:
        self.grid = Grid(width, height)
        self.grid.wall_rect(0, 0, width, height)
        self.grid.set(3, 1, Door("yellow", is_open=self.door_open))
        self.put_obj(Goal(), 5, 1)
        self.agent_pos, self.agent_dir = (1, 1), self.start_dir


@pytest.mark.parametrize(
    ("agent_dir", "door_open", "expected"),
    [
        # Facing the goal: forward, toggle the door, forward x 3 onto the goal.
        (0, False, [Actions.forward, Actions.toggle, Actions.forward, Actions.forward, Actions.forward]),
        (0, True, [Actions.forward] * 4),  # the door already open: no toggle
        (
            3,
            False,
            [Actions.right, Actions.forward, Actions.toggle, *[Actions.forward] * 3],
        ),  # facing up: one turn right
        (2, False, 7),  # facing away: two turns (either way) first, 5 + 2
    ],
)
def test_the_corridor_by_hand(agent_dir: int, door_open: bool, expected: list[int] | int) -> None:
    env = Corridor(agent_dir, door_open)
    env.reset(seed=0)
    path = shortest.shortest_path(env)
    if isinstance(expected, int):
        assert path is not None and len(path) == expected
    else:
        assert path == [int(a) for a in expected]


def _reaches_goal(actions) -> bool:
    """Play ``actions`` in a fresh corridor (facing the goal, the door closed): did an episode end at the goal?"""
    env = Corridor(0, False)
    env.reset(seed=0)
    for action in actions:
        _, reward, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            return terminated and reward > 0
    return False


def test_no_shorter_sequence_reaches_the_goal() -> None:
    """Every sequence of one to four actions (left, right, forward, toggle: 340 of them) played in the env itself:
    none reaches the goal, which the search's five actions do."""
    env = Corridor(0, False)
    env.reset(seed=0)
    path = shortest.shortest_path(env)
    assert path is not None and len(path) == 5 and _reaches_goal(path)
    actions = [Actions.left, Actions.right, Actions.forward, Actions.toggle]
    assert not any(_reaches_goal(seq) for n in range(1, 5) for seq in itertools.product(actions, repeat=n))


@pytest.mark.parametrize("env_id", ["MiniGrid-MultiRoom-N4-S5-v1", "MiniGrid-MultiRoom-N6-v0"])
def test_the_path_found_on_multiroom_reaches_the_goal_when_played(env_id: str) -> None:
    for seed in range(3):
        env = gym.make(env_id)
        env.reset(seed=seed)
        path = shortest.shortest_path(env)
        assert path is not None
        for i, action in enumerate(path):
            _, reward, terminated, truncated, _ = env.step(action)
            assert terminated == (i == len(path) - 1) and not truncated
        assert reward > 0


def test_keys_and_locked_doors_are_refused() -> None:
    env = gym.make("MiniGrid-DoorKey-5x5-v0")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="keys and locked doors are out of scope"):
        shortest.shortest_path(env)
