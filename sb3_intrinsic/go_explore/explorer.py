"""Go-Explore phase 1 (Ecoffet et al. 2021, "First return, then explore", Nature 590): return to an archived
cell, explore from it, archive what is new; and the random-exploration baseline it is measured against."""

from __future__ import annotations

import copy
import time
from dataclasses import dataclass, field
from typing import Any, Callable

import gymnasium as gym
import numpy as np

from sb3_intrinsic.go_explore.archive import Archive, Cell
from sb3_intrinsic.go_explore.cells import CellFn, as_key, default_cell_fn
from sb3_intrinsic.go_explore.state import get_env_state, set_env_state, supports_state

RETURN_MODES = ("auto", "restore", "replay")


@dataclass
class ExplorationResult:
    """What an exploration run found, in env steps (every ``env.step`` call, replayed ones included)."""

    env_steps: int
    cells: int
    first_reward_step: int | None
    best_score: float
    wall_time_s: float
    #: ``(env steps, cells found)`` after each iteration or episode
    curve: list[tuple[int, int]] = field(default_factory=list)
    #: env steps spent returning to cells by replay (0 when restoring states)
    replay_steps: int = 0


class RandomActions:
    """Uniformly random actions, repeating the previous one with probability ``repeat_prob`` (the paper's 0.95
    on Atari, where one frame does little; on grids a lower value, the default 0, explores better)."""

    def __init__(self, action_space: gym.Space, rng: np.random.Generator, repeat_prob: float = 0.0):
        if not 0 <= repeat_prob < 1:
            raise ValueError(f"repeat_prob must be in [0, 1), got {repeat_prob}")
        self.action_space, self.rng, self.repeat_prob = action_space, rng, repeat_prob
        self.previous: Any = None

    def reset(self) -> None:
        self.previous = None

    def __call__(self, observation: Any) -> Any:
        if self.previous is None or self.rng.random() >= self.repeat_prob:
            if isinstance(self.action_space, gym.spaces.Discrete):
                self.previous = int(self.action_space.start + self.rng.integers(self.action_space.n))
            else:
                self.previous = self.action_space.sample()
        return self.previous


class GoExplore:
    """Phase 1 of Go-Explore: repeatedly pick a cell from the archive, return to it, explore from it.

    Each iteration selects a cell by the archive's count weights, returns to it and takes up to
    ``explore_steps`` exploratory actions, archiving every cell reached whose entry is new or improved (higher
    score, or same score by a shorter trajectory). Returning is free of exploration: the paper's point is that
    an agent which must re-discover a promising state each episode "detaches" from it; restoring the state (or
    replaying the recorded actions in a deterministic env) never does.

    Return modes: ``"restore"`` resets the env (so wrappers restart) and then restores the cell's saved state
    through :func:`~sb3_intrinsic.go_explore.state.set_env_state` (``get_state()``/``set_state(state)`` on the
    unwrapped env, MiniGrid by its adapter); ``"replay"`` resets with ``reset_seed`` and replays the cell's
    actions, which costs env steps (counted in the budget) and needs a deterministic env (a replay that ends
    elsewhere raises); ``"auto"`` restores where the env allows it and replays otherwise.

    The step budget counts every ``env.step`` call, replayed ones included. Trajectories never exceed
    ``max_episode_steps`` (default: the env spec's), so what the archive holds is reachable in one episode.

    :param env: the env to explore (deterministic for ``replay``; MiniGrid layouts: fix them with ``reset_seed``)
    :param cell_fn: ``cell_fn(env, observation) -> key`` (see :mod:`~sb3_intrinsic.go_explore.cells`); by
        default :func:`~sb3_intrinsic.go_explore.cells.default_cell_fn`
    :param return_mode: ``"auto"``, ``"restore"`` or ``"replay"``
    :param explore_steps: exploratory steps per iteration; longer explores further from each cell and returns
        less often
    :param policy: ``policy(observation) -> action`` to explore with; default :class:`RandomActions`
    :param repeat_action_prob: the random explorer's probability of repeating its previous action
    :param archive: an archive to continue (default: a new :class:`~sb3_intrinsic.go_explore.archive.Archive`)
    :param max_episode_steps: longest trajectory kept; ``None`` takes ``env.spec.max_episode_steps``
    :param reset_seed: seed of every ``env.reset`` (fixes a MiniGrid layout; replay needs the same start)
    :param seed: seed of cell selection and random actions

    >>> from sb3_intrinsic.envs import DeepSeaEnv
    >>> explorer = GoExplore(DeepSeaEnv(size=10), explore_steps=10, seed=0)
    >>> result = explorer.run(total_steps=2000)
    >>> result.cells, result.first_reward_step, round(explorer.archive.best().score, 3)  # 65: every cell
    (65, 363, 0.99)
    >>> random_exploration(DeepSeaEnv(size=10), total_steps=2000).first_reward_step is None  # 2^-10 a try
    True
    """

    def __init__(
        self,
        env: gym.Env,
        cell_fn: CellFn | None = None,
        return_mode: str = "auto",
        explore_steps: int = 50,
        policy: Callable[[Any], Any] | None = None,
        repeat_action_prob: float = 0.0,
        archive: Archive | None = None,
        max_episode_steps: int | None = None,
        reset_seed: int | None = 0,
        seed: int = 0,
    ):
        if return_mode not in RETURN_MODES:
            raise ValueError(f"return_mode must be one of {RETURN_MODES}, got {return_mode!r}")
        if return_mode == "restore" and not supports_state(env):
            raise ValueError(
                f"return_mode='restore' needs get_state()/set_state(state) on {type(env.unwrapped).__name__}"
            )
        if explore_steps < 1:
            raise ValueError(f"explore_steps must be >= 1, got {explore_steps}")
        self.env = env
        self.cell_fn = cell_fn if cell_fn is not None else default_cell_fn(env)
        self.return_mode = ("restore" if supports_state(env) else "replay") if return_mode == "auto" else return_mode
        self.explore_steps = int(explore_steps)
        self.rng = np.random.default_rng(seed)
        self.random_actions = RandomActions(env.action_space, self.rng, repeat_action_prob)
        self.policy = policy if policy is not None else self.random_actions
        self.archive = archive if archive is not None else Archive()
        spec_limit = env.spec.max_episode_steps if env.spec is not None else None
        self.max_episode_steps = max_episode_steps if max_episode_steps is not None else spec_limit
        self.reset_seed = reset_seed
        self.env_steps = 0
        self.replay_steps = 0
        self.first_reward_step: int | None = None

    def _state_fn(self) -> Callable[[], Any] | None:
        return (lambda: get_env_state(self.env)) if self.return_mode == "restore" else None

    def _return_to(self, cell: Cell, budget: int) -> Any | None:
        """Put the env at ``cell``; its observation, or ``None`` when a replay would exceed the budget."""
        obs, _ = self.env.reset(seed=self.reset_seed)
        if self.return_mode == "restore":
            if cell.state is not None:
                set_env_state(self.env, cell.state)
                obs = copy.deepcopy(cell.observation)
            return obs
        if self.env_steps + len(cell.trajectory) > budget:
            return None
        for action in cell.trajectory:
            obs, _, terminated, truncated, _ = self.env.step(action)
            self.env_steps += 1
            self.replay_steps += 1
            if terminated or truncated:
                break
        if as_key(self.cell_fn(self.env, obs)) != cell.key:
            raise RuntimeError(
                f"replaying the trajectory of cell {cell.key} ended in another cell: the env is not "
                "deterministic (fix its reset_seed, or return by restoring states)"
            )
        return obs

    def _start(self) -> None:
        obs, _ = self.env.reset(seed=self.reset_seed)
        self.archive.visit(self.cell_fn(self.env, obs), 0.0, (), obs, False, self.env_steps, self._state_fn())

    def run(self, total_steps: int, stop_on_reward: bool = False) -> ExplorationResult:
        """Explore until ``total_steps`` env steps in all (this and earlier runs), or the first reward."""
        if total_steps < 1:
            raise ValueError(f"total_steps must be >= 1, got {total_steps}")
        start_time = time.perf_counter()
        if len(self.archive) == 0:
            self._start()
        curve: list[tuple[int, int]] = []
        while self.env_steps < total_steps:
            cell = self.archive.select(self.rng)
            obs = self._return_to(cell, total_steps)
            if obs is None:
                break
            trajectory, score = list(cell.trajectory), cell.score
            self.random_actions.reset()
            found_new = False
            for _ in range(self.explore_steps):
                if self.env_steps >= total_steps:
                    break
                if self.max_episode_steps is not None and len(trajectory) >= self.max_episode_steps:
                    break
                action = self.policy(obs)
                obs, reward, terminated, truncated, _ = self.env.step(action)
                self.env_steps += 1
                trajectory.append(int(action) if np.isscalar(action) else action)
                score += float(reward)
                if reward > 0 and self.first_reward_step is None:
                    self.first_reward_step = self.env_steps
                done = bool(terminated or truncated)
                status = self.archive.visit(
                    self.cell_fn(self.env, obs),
                    score,
                    trajectory,
                    obs,
                    done,
                    self.env_steps,
                    self._state_fn(),
                )
                found_new |= status == "new"
                if done:
                    break
            if found_new:
                self.archive.found_new(cell.key)
            curve.append((self.env_steps, len(self.archive)))
            if stop_on_reward and self.first_reward_step is not None:
                break
        return ExplorationResult(
            env_steps=self.env_steps,
            cells=len(self.archive),
            first_reward_step=self.first_reward_step,
            best_score=self.archive.best().score,
            wall_time_s=time.perf_counter() - start_time,
            curve=curve,
            replay_steps=self.replay_steps,
        )


def random_exploration(
    env: gym.Env,
    total_steps: int,
    cell_fn: CellFn | None = None,
    repeat_action_prob: float = 0.0,
    reset_seed: int | None = 0,
    seed: int = 0,
) -> ExplorationResult:
    """The baseline: episodes of random actions from the env's reset, counting the cells Go-Explore would.

    Same budget and cells as :class:`GoExplore`, no archive and no return: each episode starts over.
    """
    if total_steps < 1:
        raise ValueError(f"total_steps must be >= 1, got {total_steps}")
    cell_fn = cell_fn if cell_fn is not None else default_cell_fn(env)
    rng = np.random.default_rng(seed)
    actions = RandomActions(env.action_space, rng, repeat_action_prob)
    start_time = time.perf_counter()
    obs, _ = env.reset(seed=reset_seed)
    cells = {as_key(cell_fn(env, obs))}
    steps, first_reward, best, score = 0, None, 0.0, 0.0
    curve: list[tuple[int, int]] = []
    actions.reset()
    while steps < total_steps:
        obs, reward, terminated, truncated, _ = env.step(actions(obs))
        steps += 1
        score += float(reward)
        cells.add(as_key(cell_fn(env, obs)))
        if reward > 0 and first_reward is None:
            first_reward = steps
        if terminated or truncated:
            best = max(best, score)
            curve.append((steps, len(cells)))
            obs, _ = env.reset(seed=reset_seed)
            actions.reset()
            score = 0.0
    return ExplorationResult(steps, len(cells), first_reward, best, time.perf_counter() - start_time, curve)
