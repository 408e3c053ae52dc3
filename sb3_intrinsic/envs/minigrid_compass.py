"""``MiniGridCompass``: the agent's heading, which MiniGrid observes and its image wrappers drop, kept in the view."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np


class MiniGridCompass(gym.ObservationWrapper, gym.utils.RecordConstructorArgs):
    """Write ``obs["direction"]`` (0 east, 1 south, 2 west, 3 north) into the agent's own cell of ``obs["image"]``.

    MiniGrid observes the agent's heading (the ``"direction"`` entry of its dict observation), but ``FlatObsWrapper``
    and ``ImgObsWrapper`` keep only the egocentric 7x7 view, in which every heading looks alike: a memoryless policy
    cannot tell the room's east wall from its north one, so in DoorKey-16x16, where the goal is always in the
    bottom-right corner, it searches for it. This wrapper puts the heading into the state code (third channel) of
    the agent's cell (the view's bottom-centre cell, which holds the carried object or nothing, state code 0),
    so the observation the policy gets holds what MiniGrid already gives, and its shape does not change. Put it in
    ``env.wrappers`` (below the observation wrapper the CLI adds). The flat observation reads the code as one
    number; :class:`~sb3_intrinsic.integrations.extractors.MiniGridExtractor` one-hots state codes 0-2 only
    (MiniGrid's door states), so on the image policy north would read as west: use it with ``minigrid_obs: flat``.

    :param env: a MiniGrid env with its dict observation (``image``, ``direction``, ``mission``)

    Example:
        >>> import gymnasium as gym
        >>> import minigrid  # registers the MiniGrid ids
        >>> env = MiniGridCompass(gym.make("MiniGrid-Empty-5x5-v0"))
        >>> obs, _ = env.reset(seed=0)
        >>> int(obs["direction"]), int(obs["image"][3, 6, 2])  # the view is 7x7; the agent sits at (3, 6)
        (0, 0)
        >>> obs, *_ = env.step(1)  # turn right: now facing south
        >>> int(obs["direction"]), int(obs["image"][3, 6, 2])
        (1, 1)
    """

    def __init__(self, env: gym.Env):
        gym.utils.RecordConstructorArgs.__init__(self)
        gym.ObservationWrapper.__init__(self, env)
        space = env.observation_space
        if not isinstance(space, gym.spaces.Dict) or "image" not in space.spaces or "direction" not in space.spaces:
            raise ValueError(f"MiniGridCompass needs MiniGrid's dict observation with 'image' and 'direction', got {space}; list it before any observation wrapper")
        view = space["image"].shape[0]
        self._agent_cell = (view // 2, view - 1)  # MiniGrid's gen_obs puts the agent at the bottom centre of its view

    def observation(self, observation: dict[str, Any]) -> dict[str, Any]:
        image = np.array(observation["image"], copy=True)  # the env may reuse its array: never write into it
        image[self._agent_cell][2] = int(observation["direction"])
        return {**observation, "image": image}
