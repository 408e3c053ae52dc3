"""bsuite's "deep sea" (Osband et al. 2019, arXiv:1908.03568): the exploration chain that random search needs
on the order of ``2^N`` episodes to solve."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from sb3_intrinsic.envs.rendering import grid_image

OBSERVATION_MODES = ("grid", "one_hot", "index")


class DeepSeaEnv(gym.Env):
    """Deep sea of size ``N``: an ``N`` x ``N`` grid the agent falls through, one row per step, from the top-left.

    Each step the agent moves one row down and one column right or left (clipped at the walls); after ``N``
    steps the episode terminates. Which of the two actions means "right" is drawn per cell, once, from
    ``mapping_seed`` (``RandomState(mapping_seed).binomial(1, 0.5, (N, N))``, exactly bsuite's draw, so the same
    seed gives bsuite's map); action ``a`` in cell ``(row, col)`` moves right iff ``a == mapping[row, col]``.
    Every "right" costs ``unscaled_move_cost / N``; "right" from the last column pays ``1``, which only the
    all-right path reaches (bottom-right cell). The best return is therefore ``1 - unscaled_move_cost``
    (``0.99``), every other episode returns at most 0, and uniformly random actions find the treasure with
    probability ``2^-N`` per episode.

    :param size: ``N``, the grid side and episode length; at least 2
    :param mapping_seed: seed of the per-cell action map; ``None`` draws an unseeded one (bsuite's default)
    :param randomize_actions: ``False`` makes action 1 "right" everywhere (bsuite's debugging mode, no longer
        deep sea: a constant policy solves it)
    :param unscaled_move_cost: cost of "right" times ``N``; bsuite's 0.01
    :param deterministic: ``False`` is bsuite's stochastic variant: "right" succeeds with probability
        ``1 - 1/N`` and the two bottom corners add ``N(0, 1)`` reward noise (drawn from the env's ``np_random``)
    :param observation: ``"grid"``: bsuite's float ``(N, N)`` one-hot of the position; ``"one_hot"``: the same,
        flattened to ``(N * N,)``; ``"index"``: ``Discrete(N * N + 1)``, ``row * N + col``. After the last step
        the position is below the grid and the observation is bsuite's null one: all zeros (``"index"``:
        ``N * N``).
    :param render_mode: ``"ansi"`` (text), ``"rgb_array"`` (8 pixels a cell) or ``None``

    ``info`` holds ``agent_pos`` (``(row, col)``; ``row == N`` after the last step), ``is_success`` (the treasure
    was collected this step) and, at the end, ``bad_episode`` (the agent left the all-right diagonal, bsuite's
    regret proxy). :meth:`get_state` / :meth:`set_state` save and restore ``(row, col, bad_episode)`` (the
    action map is fixed by the constructor; the stochastic variant's RNG is not part of the state).

    Example:
        >>> env = DeepSeaEnv(size=4, mapping_seed=3)
        >>> obs, info = env.reset(seed=0)
        >>> obs.shape, env.action_mapping[0].tolist()
        ((4, 4), [1, 1, 0, 1])
        >>> total = 0.0
        >>> for _ in range(4):
        ...     obs, reward, terminated, truncated, info = env.step(env.right_action())
        ...     total += reward
        >>> round(total, 6), terminated, info["is_success"], float(obs.sum())
        (0.99, True, True, 0.0)
    """

    metadata = {"render_modes": ["ansi", "rgb_array"], "render_fps": 4}

    def __init__(
        self,
        size: int = 10,
        mapping_seed: int | None = 0,
        randomize_actions: bool = True,
        unscaled_move_cost: float = 0.01,
        deterministic: bool = True,
        observation: str = "grid",
        render_mode: str | None = None,
    ):
        if int(size) != size or size < 2:
            raise ValueError(f"size must be an integer >= 2, got {size}")
        if unscaled_move_cost < 0:
            raise ValueError(f"unscaled_move_cost must be >= 0, got {unscaled_move_cost}")
        if observation not in OBSERVATION_MODES:
            raise ValueError(f"observation must be one of {OBSERVATION_MODES}, got {observation!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or None, got {render_mode!r}")
        self.size = int(size)
        self.mapping_seed = mapping_seed
        self.unscaled_move_cost = float(unscaled_move_cost)
        self.deterministic = bool(deterministic)
        self.observation = observation
        self.render_mode = render_mode
        if randomize_actions:
            self.action_mapping = np.random.RandomState(mapping_seed).binomial(1, 0.5, (self.size, self.size))
        else:
            self.action_mapping = np.ones((self.size, self.size), dtype=np.int64)
        self.action_mapping = self.action_mapping.astype(np.int64)
        # Best expected return: bsuite's optimal_no_cost - unscaled_move_cost.
        no_cost = 1.0 if self.deterministic else (1 - 1 / self.size) ** (self.size - 1)
        self.optimal_return = no_cost - self.unscaled_move_cost
        self.action_space = spaces.Discrete(2)
        n = self.size
        if observation == "grid":
            self.observation_space: spaces.Space = spaces.Box(0.0, 1.0, shape=(n, n), dtype=np.float32)
        elif observation == "one_hot":
            self.observation_space = spaces.Box(0.0, 1.0, shape=(n * n,), dtype=np.float32)
        else:
            self.observation_space = spaces.Discrete(n * n + 1)
        self.row, self.col, self.bad_episode = 0, 0, False

    @property
    def grid_shape(self) -> tuple[int, int]:
        """``(rows, cols)`` of the grid, for visitation heatmaps."""
        return self.size, self.size

    @property
    def agent_pos(self) -> np.ndarray:
        """``(row, col)``; ``row == size`` once the episode has ended."""
        return np.array([self.row, self.col], dtype=np.int64)

    def right_action(self) -> int:
        """The action that moves right from the current cell (the optimal action)."""
        return int(self.action_mapping[min(self.row, self.size - 1), self.col])

    def _obs(self) -> Any:
        n = self.size
        inside = self.row < n
        if self.observation == "index":
            return np.int64(self.row * n + self.col if inside else n * n)
        grid = np.zeros((n, n), dtype=np.float32)
        if inside:
            grid[self.row, self.col] = 1.0
        return grid if self.observation == "grid" else grid.reshape(-1)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[Any, dict[str, Any]]:
        super().reset(seed=seed)
        self.row, self.col, self.bad_episode = 0, 0, False
        return self._obs(), {"agent_pos": self.agent_pos, "is_success": False}

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        action = int(action)
        if action not in (0, 1):
            raise ValueError(f"action must be 0 or 1, got {action}")
        if self.row >= self.size:
            raise RuntimeError("step() called after the episode terminated; call reset()")
        n = self.size
        right = action == self.action_mapping[self.row, self.col]
        reward, success = 0.0, False
        if self.col == n - 1 and right:  # only reachable from the bottom-right cell
            reward += 1.0
            success = True
        if not self.deterministic and self.row == n - 1 and self.col in (0, n - 1):
            reward += float(self.np_random.standard_normal())
        if right:
            if self.deterministic or self.np_random.random() > 1 / n:
                self.col = min(self.col + 1, n - 1)
            reward -= self.unscaled_move_cost / n
        else:
            if self.row == self.col:  # left the optimal diagonal
                self.bad_episode = True
            self.col = max(self.col - 1, 0)
        self.row += 1
        terminated = self.row == n
        info: dict[str, Any] = {"agent_pos": self.agent_pos, "is_success": success}
        if terminated:
            info["bad_episode"] = self.bad_episode
        return self._obs(), reward, terminated, False, info

    def get_state(self) -> tuple[int, int, bool]:
        """``(row, col, bad_episode)``."""
        return self.row, self.col, self.bad_episode

    def set_state(self, state: tuple[int, int, bool]) -> Any:
        """Restore a state from :meth:`get_state` and return its observation."""
        row, col, bad = int(state[0]), int(state[1]), bool(state[2])
        if not (0 <= row <= self.size and 0 <= col < self.size):
            raise ValueError(
                f"state (row, col) must satisfy 0 <= row <= {self.size} and 0 <= col < {self.size}, got {(row, col)}"
            )
        self.row, self.col, self.bad_episode = row, col, bad
        return self._obs()

    def render(self) -> str | np.ndarray | None:
        if self.render_mode == "ansi":
            cells = np.full((self.size, self.size), ".", dtype="<U1")
            cells[:, -1][-1] = "T"  # treasure
            if self.row < self.size:
                cells[self.row, self.col] = "A"
            return "\n".join("".join(r) for r in cells) + "\n"
        if self.render_mode == "rgb_array":
            agent = (self.row, self.col) if self.row < self.size else None  # below the grid after the last step
            return grid_image((self.size, self.size), (self.size - 1, self.size - 1), agent)
        return None
