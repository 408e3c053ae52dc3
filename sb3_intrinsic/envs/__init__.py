"""Environments of the founding chapter's experiments, registered with Gymnasium on import.

- ``sb3_intrinsic/GridWorld-v0``: :class:`GridWorldEnv`, the chapter's 8x8 grid world (section 15.3).
- ``sb3_intrinsic/DeepSea-v0``: :class:`DeepSeaEnv`, bsuite's deep sea exploration benchmark.

Both end their own episodes (no ``TimeLimit`` wrapper), expose ``agent_pos`` ``(row, col)`` and ``grid_shape``
for visitation heatmaps, and save/restore their state with ``get_state()`` / ``set_state(state)``.

Example:
    >>> import gymnasium as gym
    >>> import sb3_intrinsic.envs  # noqa: F401  (registers the ids)
    >>> env = gym.make("sb3_intrinsic/GridWorld-v0", size=4)
    >>> env.observation_space, env.unwrapped.grid_shape
    (Discrete(16), (4, 4))
    >>> gym.make("sb3_intrinsic/DeepSea-v0", size=12).observation_space.shape
    (12, 12)
"""

from __future__ import annotations

import gymnasium as gym

from sb3_intrinsic.envs.deep_sea import DeepSeaEnv
from sb3_intrinsic.envs.gridworld import GridWorldEnv

GRIDWORLD_ID = "sb3_intrinsic/GridWorld-v0"
DEEP_SEA_ID = "sb3_intrinsic/DeepSea-v0"


def register_envs() -> None:
    """Register the ids with Gymnasium (idempotent: a second import does not re-register and warn)."""
    if GRIDWORLD_ID not in gym.registry:
        gym.register(id=GRIDWORLD_ID, entry_point="sb3_intrinsic.envs.gridworld:GridWorldEnv")
    if DEEP_SEA_ID not in gym.registry:
        gym.register(id=DEEP_SEA_ID, entry_point="sb3_intrinsic.envs.deep_sea:DeepSeaEnv")


register_envs()

__all__ = ["DEEP_SEA_ID", "GRIDWORLD_ID", "DeepSeaEnv", "GridWorldEnv", "register_envs"]
