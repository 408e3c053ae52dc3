"""Start training episodes from Go-Explore's archive: :class:`GoExploreResetWrapper`."""

from __future__ import annotations

import copy
import os
from typing import Any

import gymnasium as gym
import numpy as np

from sb3_intrinsic.go_explore.archive import Archive
from sb3_intrinsic.go_explore.state import set_env_state, supports_state

SELECTIONS = ("archive", "uniform", "best_trajectory")


class GoExploreResetWrapper(gym.Wrapper, gym.utils.RecordConstructorArgs):
    """On reset, start the episode at a cell of a Go-Explore archive (with probability ``start_prob``).

    "Start from promising states" (Ecoffet et al. 2021, robustification; Salimans & Chen 2018's backward
    algorithm starts from states along a demonstration): PPO or DQN then learns from the frontier phase 1
    found instead of re-discovering it from the env's own start. Put ``Monitor`` **outside** this wrapper, so
    that SB3 logs the returns of the episodes as they were played (they start part-way, so are shorter).

    Each reset first resets the inner env (every wrapper restarts, ``TimeLimit`` included), then, for an archive
    start, restores the cell's saved env state and returns the observation the explorer recorded there
    (``return_mode="restore"``), or replays the cell's trajectory (``"replay"``, deterministic envs; the inner
    env is reset with ``reset_seed`` for that). The inner env must therefore be the same stack of wrappers the
    explorer ran on. Cells whose episode ended (``done``) are never chosen; the archive's counters are not
    changed. ``info`` says where the episode began: ``go_explore_cell`` (the key, or ``None`` for the env's own
    start) and ``go_explore_start_steps`` (the cell's trajectory length).

    :param env: the env (the same wrapper stack the archive was explored on)
    :param archive: a :class:`~sb3_intrinsic.go_explore.archive.Archive` filled by phase 1, or the path of one saved
        by :meth:`Archive.save` (``python -m sb3_intrinsic.go_explore --out``), so a YAML config can name it
    :param start_prob: probability that an episode starts at an archive cell; 1 starts every one there, 0 never
    :param selection: ``"archive"`` (the archive's count weights: less-visited, frontier cells), ``"uniform"``
        (any cell not ``done``), or ``"best_trajectory"``: a uniformly drawn point along the archive's best
        trajectory, reached by replaying its first actions (deterministic envs; the replayed steps are real env
        steps the agent does not see). The last is the "start from a demonstration" of Go-Explore's
        robustification phase (Salimans & Chen 2018 move the start backward along the demonstration; a uniform
        start along it is the simpler variant): where only a narrow path leads to the reward (deep sea), random
        archive cells rarely lie on it, points of the best trajectory always do.
    :param return_mode: ``"auto"`` (restore where possible), ``"restore"`` or ``"replay"``
    :param reset_seed: seed of the inner reset before a replay (the explorer's ``reset_seed``)
    :param seed: seed of the wrapper's own choices

    >>> from sb3_intrinsic.envs import DeepSeaEnv
    >>> from sb3_intrinsic.go_explore import GoExplore
    >>> explorer = GoExplore(DeepSeaEnv(size=6, observation="index"), explore_steps=6, seed=1)
    >>> _ = explorer.run(300)
    >>> env = GoExploreResetWrapper(DeepSeaEnv(size=6, observation="index"), explorer.archive, start_prob=1.0)
    >>> obs, info = env.reset(seed=0)
    >>> info["go_explore_cell"] == tuple(env.unwrapped.agent_pos.tolist()), info["go_explore_start_steps"] > 0
    (True, True)
    """

    def __init__(
        self,
        env: gym.Env,
        archive: Archive | str | os.PathLike,
        start_prob: float = 0.5,
        selection: str = "archive",
        return_mode: str = "auto",
        reset_seed: int | None = 0,
        seed: int | None = None,
    ):
        if not 0 <= start_prob <= 1:
            raise ValueError(f"start_prob must be in [0, 1], got {start_prob}")
        if selection not in SELECTIONS:
            raise ValueError(f"selection must be one of {SELECTIONS}, got {selection!r}")
        if return_mode not in ("auto", "restore", "replay"):
            raise ValueError(f"return_mode must be 'auto', 'restore' or 'replay', got {return_mode!r}")
        if return_mode == "restore" and not supports_state(env):
            raise ValueError(f"return_mode='restore' needs get_state()/set_state() on {type(env.unwrapped).__name__}")
        gym.utils.RecordConstructorArgs.__init__(
            self, start_prob=start_prob, selection=selection, return_mode=return_mode
        )
        gym.Wrapper.__init__(self, env)
        # A path (what ``python -m sb3_intrinsic.go_explore --out`` wrote) lets a YAML config name the archive.
        self.archive = archive if isinstance(archive, Archive) else Archive.load(archive)
        self.start_prob = float(start_prob)
        self.selection = selection
        self.return_mode = ("restore" if supports_state(env) else "replay") if return_mode == "auto" else return_mode
        self.reset_seed = reset_seed
        self.rng = np.random.default_rng(seed)
        #: resets so far, and how many of them started at an archive cell
        self.n_resets = 0
        self.n_archive_starts = 0

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[Any, dict[str, Any]]:
        if seed is not None:
            self.rng = np.random.default_rng(seed)
        self.n_resets += 1
        use_archive = len(self.archive) > 0 and (~self.archive.done).any() and self.rng.random() < self.start_prob
        if not use_archive:
            obs, info = self.env.reset(seed=seed, options=options)
            return obs, {**info, "go_explore_cell": None, "go_explore_start_steps": 0}
        if self.selection == "best_trajectory":
            return self._reset_on_best_trajectory(options)
        cell = self.archive.sample(self.rng, uniform=self.selection == "uniform")
        self.n_archive_starts += 1
        if self.return_mode == "restore" and cell.state is not None:
            obs, info = self.env.reset(seed=seed, options=options)
            set_env_state(self.env, cell.state)
            obs = copy.deepcopy(cell.observation)
        else:
            obs, info = self.env.reset(seed=self.reset_seed, options=options)
            for action in cell.trajectory:
                obs, _, terminated, truncated, info = self.env.step(action)
                if terminated or truncated:
                    raise RuntimeError(f"replaying cell {cell.key} ended the episode: the env is not deterministic")
        return obs, {**info, "go_explore_cell": cell.key, "go_explore_start_steps": len(cell.trajectory)}

    def _reset_on_best_trajectory(self, options: dict[str, Any] | None) -> tuple[Any, dict[str, Any]]:
        best = self.archive.best()
        obs, info = self.env.reset(seed=self.reset_seed, options=options)
        if not best.trajectory:
            return obs, {**info, "go_explore_cell": None, "go_explore_start_steps": 0}
        self.n_archive_starts += 1
        prefix = int(self.rng.integers(0, len(best.trajectory)))  # at least one action left to the agent
        for action in best.trajectory[:prefix]:
            obs, _, terminated, truncated, info = self.env.step(action)
            if terminated or truncated:
                raise RuntimeError("replaying the best trajectory ended the episode: the env is not deterministic")
        return obs, {**info, "go_explore_cell": best.key, "go_explore_start_steps": prefix}
