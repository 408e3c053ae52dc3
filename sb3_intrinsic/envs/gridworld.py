"""The founding chapter's grid world (section 15.3): sparse reward at the far corner of a square grid."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from sb3_intrinsic.envs.rendering import grid_image

# Row and column change of each action. Ours are 0..3, the chapter's R code numbers the same actions 1..4:
# 0 = up (chapter 1), 1 = right (chapter 2), 2 = down (chapter 3), 3 = left (chapter 4).
ACTION_DELTAS = np.array([[-1, 0], [0, 1], [1, 0], [0, -1]], dtype=np.int64)
ACTION_NAMES = ("up", "right", "down", "left")
OBSERVATION_MODES = ("index", "one_hot", "xy")


class GridWorldEnv(gym.Env):
    """The chapter's ``size`` x ``size`` grid world: start top-left, goal bottom-right, reward only at the goal.

    Dynamics are exactly those of the chapter's ``get_next_state``: an action that would leave the grid keeps
    the agent where it is. Entering the goal pays ``goal_reward`` (the chapter's 10) and terminates; any other
    step pays 0. After ``max_steps`` steps (the chapter's 100) without reaching the goal the episode is
    truncated (``truncated=True``, not a terminal state), so no ``TimeLimit`` wrapper is needed and
    :meth:`set_state` can restore the step counter too.

    Positions are zero-based ``(row, col)`` with row 0 at the top. Actions: ``0`` up, ``1`` right, ``2`` down,
    ``3`` left; the chapter numbers the same actions ``1..4``, so ours are the chapter's minus one.

    :param size: side of the grid (the chapter's ``grid_size``, 8); at least 2
    :param max_steps: steps before truncation (the chapter's ``max_steps``, 100)
    :param goal_reward: reward for entering the goal (the chapter's 10)
    :param observation: ``"index"``: ``Discrete(size * size)``, the state id ``row * size + col`` (zero-based;
        the chapter's 1-based ``encode_state`` is ``(row - 1) * grid_size + col`` for 1-based row and column,
        which is our id plus one). ``"one_hot"``: that id one-hot, a float ``Box`` of ``size * size``.
        ``"xy"``: the position scaled to [0, 1], float ``(row, col) / (size - 1)``, the input of the chapter's
        feature encoder ``get_features``.
    :param render_mode: ``"ansi"`` (text) or ``"rgb_array"`` (8 pixels a cell), or ``None``

    Every step's ``info`` holds ``agent_pos`` (``(row, col)`` after the step) and ``is_success`` (the goal was
    entered; SB3 averages it at episode ends into ``rollout/success_rate``).

    Save and restore (for Go-Explore-style "return, then explore"): :meth:`get_state` returns a small hashable
    tuple ``(row, col, steps)``; :meth:`set_state` puts the env back into it and returns the observation. The
    env has no randomness, so nothing else needs restoring.

    Example:
        >>> env = GridWorldEnv(size=3, max_steps=5)
        >>> obs, info = env.reset(seed=0)
        >>> int(obs), info["agent_pos"].tolist()
        (0, [0, 0])
        >>> steps = [env.step(a) for a in (0, 1, 2, 1, 2)]  # up at the wall stays put
        >>> [int(s[0]) for s in steps]
        [0, 1, 4, 5, 8]
        >>> steps[-1][1:4]  # goal on the last allowed step: reward 10, terminated, not truncated
        (10.0, True, False)
        >>> env.get_state()
        (2, 2, 5)
    """

    metadata = {"render_modes": ["ansi", "rgb_array"], "render_fps": 4}

    def __init__(
        self,
        size: int = 8,
        max_steps: int = 100,
        goal_reward: float = 10.0,
        observation: str = "index",
        render_mode: str | None = None,
    ):
        if int(size) != size or size < 2:
            raise ValueError(f"size must be an integer >= 2, got {size}")
        if int(max_steps) != max_steps or max_steps < 1:
            raise ValueError(f"max_steps must be an integer >= 1, got {max_steps}")
        if observation not in OBSERVATION_MODES:
            raise ValueError(f"observation must be one of {OBSERVATION_MODES}, got {observation!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or None, got {render_mode!r}")
        self.size = int(size)
        self.max_steps = int(max_steps)
        self.goal_reward = float(goal_reward)
        self.observation = observation
        self.render_mode = render_mode
        self.goal = np.array([self.size - 1, self.size - 1], dtype=np.int64)
        self.action_space = spaces.Discrete(4)
        n_states = self.size * self.size
        if observation == "index":
            self.observation_space: spaces.Space = spaces.Discrete(n_states)
        elif observation == "one_hot":
            self.observation_space = spaces.Box(0.0, 1.0, shape=(n_states,), dtype=np.float32)
        else:
            self.observation_space = spaces.Box(0.0, 1.0, shape=(2,), dtype=np.float32)
        self.agent_pos = np.zeros(2, dtype=np.int64)
        self.steps = 0

    @property
    def grid_shape(self) -> tuple[int, int]:
        """``(rows, cols)`` of the grid, for visitation heatmaps."""
        return self.size, self.size

    def state_id(self, row: int, col: int) -> int:
        """Zero-based state id ``row * size + col`` (the chapter's ``encode_state`` minus one)."""
        return int(row) * self.size + int(col)

    def _obs(self) -> Any:
        row, col = int(self.agent_pos[0]), int(self.agent_pos[1])
        if self.observation == "index":
            return np.int64(self.state_id(row, col))
        if self.observation == "one_hot":
            obs = np.zeros(self.size * self.size, dtype=np.float32)
            obs[self.state_id(row, col)] = 1.0
            return obs
        return (self.agent_pos / (self.size - 1)).astype(np.float32)

    def _info(self, success: bool = False) -> dict[str, Any]:
        return {"agent_pos": self.agent_pos.copy(), "is_success": bool(success)}

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[Any, dict[str, Any]]:
        super().reset(seed=seed)
        self.agent_pos = np.zeros(2, dtype=np.int64)
        self.steps = 0
        return self._obs(), self._info()

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        action = int(action)
        if not 0 <= action < 4:
            raise ValueError(f"action must be 0 (up), 1 (right), 2 (down) or 3 (left), got {action}")
        # Moving into a wall keeps the agent in place (the chapter's max(1, .) / min(grid_size, .)).
        self.agent_pos = np.clip(self.agent_pos + ACTION_DELTAS[action], 0, self.size - 1)
        self.steps += 1
        at_goal = bool(np.array_equal(self.agent_pos, self.goal))
        reward = self.goal_reward if at_goal else 0.0
        truncated = (self.steps >= self.max_steps) and not at_goal
        return self._obs(), reward, at_goal, truncated, self._info(at_goal)

    # -- save / restore ------------------------------------------------------------------------------------------
    def get_state(self) -> tuple[int, int, int]:
        """The env's whole state: ``(row, col, steps taken in this episode)``."""
        return int(self.agent_pos[0]), int(self.agent_pos[1]), int(self.steps)

    def set_state(self, state: tuple[int, int, int]) -> Any:
        """Restore a state from :meth:`get_state` and return its observation."""
        row, col, steps = (int(v) for v in state)
        if not (0 <= row < self.size and 0 <= col < self.size):
            raise ValueError(f"state position must lie inside the {self.size}x{self.size} grid, got {(row, col)}")
        if not 0 <= steps <= self.max_steps:
            raise ValueError(f"state steps must be between 0 and max_steps={self.max_steps}, got {steps}")
        self.agent_pos = np.array([row, col], dtype=np.int64)
        self.steps = steps
        return self._obs()

    # -- rendering -----------------------------------------------------------------------------------------------
    def render(self) -> str | np.ndarray | None:
        if self.render_mode == "ansi":
            cells = np.full((self.size, self.size), ".", dtype="<U1")
            cells[tuple(self.goal)] = "G"
            cells[tuple(self.agent_pos)] = "A"
            return "\n".join("".join(row) for row in cells) + "\n"
        if self.render_mode == "rgb_array":
            return grid_image((self.size, self.size), tuple(self.goal), tuple(self.agent_pos))
        return None
