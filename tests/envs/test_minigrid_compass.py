"""MiniGridCompass: the agent's heading in its own cell of the view, the rest of the observation untouched."""

from __future__ import annotations

import gymnasium as gym
import minigrid  # noqa: F401  (registers the MiniGrid ids)
import numpy as np
import pytest
from minigrid.core.constants import OBJECT_TO_IDX
from minigrid.wrappers import FlatObsWrapper, ImgObsWrapper

from sb3_intrinsic.envs.minigrid_compass import MiniGridCompass

LEFT, RIGHT, PICKUP = 0, 1, 3
DOORKEY = "MiniGrid-DoorKey-5x5-v0"  # seed 0: the agent at (1, 3) facing west (2), the key in the cell north of it
AGENT = (3, 6)  # the agent's cell of the 7x7 egocentric view (x, y): bottom centre


def test_the_agent_cell_holds_the_heading_and_nothing_else_changes() -> None:
    plain, compass = gym.make(DOORKEY), MiniGridCompass(gym.make(DOORKEY))
    headings = []
    for obs, ref in zip(_observations(compass), _observations(plain)):
        headings.append(int(obs["image"][AGENT][2]))
        assert int(obs["direction"]) == headings[-1]
        changed = np.argwhere(obs["image"] != ref["image"])
        # Only the agent cell's state code may differ; it is 0 in the plain view (empty cell, or the carried key).
        assert all(tuple(c) == (*AGENT, 2) for c in changed) and ref["image"][AGENT][2] == 0
    # reset facing west (2); right -> north (3); right -> east (0); right -> south (1); left -> east (0)
    assert headings == [2, 3, 0, 1, 0]


def _observations(env: gym.Env) -> list[dict]:
    obs = [env.reset(seed=0)[0]]
    for action in (RIGHT, RIGHT, RIGHT, LEFT):
        obs.append(env.step(action)[0])
    return obs


def test_a_carried_key_stays_in_view_beside_the_heading() -> None:
    env = MiniGridCompass(gym.make(DOORKEY))
    env.reset(seed=0)
    env.step(RIGHT)  # face north: the key at (1, 2) is in front
    obs = env.step(PICKUP)[0]
    assert env.unwrapped.carrying is not None
    # the agent cell shows the carried key (object code 5) and the heading north (3) as its state code
    assert (int(obs["image"][AGENT][0]), int(obs["image"][AGENT][2])) == (OBJECT_TO_IDX["key"], 3)


def test_it_goes_below_the_flat_and_image_wrappers_and_refuses_an_array() -> None:
    flat = FlatObsWrapper(MiniGridCompass(gym.make(DOORKEY)))
    obs, _ = flat.reset(seed=0)
    assert obs.shape == (7 * 7 * 3 + 96 * 28,) and obs[(AGENT[0] * 7 + AGENT[1]) * 3 + 2] == 2  # west, in the flat row
    image = ImgObsWrapper(MiniGridCompass(gym.make(DOORKEY)))
    assert image.reset(seed=0)[0][AGENT][2] == 2
    with pytest.raises(ValueError, match="MiniGridCompass needs MiniGrid's dict observation"):
        MiniGridCompass(ImgObsWrapper(gym.make(DOORKEY)))
