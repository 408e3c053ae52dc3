"""Where a DoorKey or KeyCorridor policy's episodes spend their steps: the step it holds the key, the step the locked
door is open, the step it has put the key down after that, the step it reaches the goal.

A success rate says whether a policy reaches the goal, not which leg of the task it is slow on. This reloads a run's
model (its final ``model.zip``, or a checkpoint's with ``--checkpoint``) with the run's ``config.yaml`` (the library's
own env factory, no bonus), plays ``--episodes`` episodes sampling its actions on one env seeded ``--seed``, and
reads the state from the unwrapped MiniGrid env after each step. It found the DoorKey-16x16 count's slow leg: at its
peak (seed 1, 1.25M) the policy held the key by step 24 and opened the door by step 172, then took until step 603
to find the goal (medians of the 20, 18 and 15 episodes that got there), which led to ``MiniGridCompass``. On
KeyCorridor the ball can be picked up only with empty hands, so ``drop`` (nothing carried after the locked door
opened) is a leg of its own there; on DoorKey nothing needs dropping.

``--actions`` adds the policy's mean action probabilities in each situation (door locked or open, hands empty or
holding, an empty cell ahead or not: only there can ``drop`` put something down). :class:`StageLog` reads the same
stages from the training episodes themselves, in the run, as an env wrapper (see its docstring).

Example::

    python benchmarks/doorkey_stages.py runs/ladder/DoorKey-16x16/variant-count__seed-1 --checkpoint step_000001250304
    python benchmarks/doorkey_stages.py --training-log runs/stages --n-envs 8   # the files of a StageLog run
"""

from __future__ import annotations

import argparse
import collections
import dataclasses
import itertools
import os
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch as th
from minigrid.core.actions import Actions

from sb3_intrinsic import runs
from sb3_intrinsic.experiments.config import load_config
from sb3_intrinsic.experiments.envs_factory import make_env
from sb3_intrinsic.experiments.resolve import algorithm_class

STAGES = ("key", "door", "drop", "goal")


def locked_doors(env: Any) -> list[Any]:
    """The doors locked at reset (DoorKey's one door, KeyCorridor's door to the ball): read them right after it."""
    return [cell for cell in env.grid.grid if cell is not None and cell.type == "door" and cell.is_locked]


def record_stages(env: Any, doors: list[Any], step: int, first: dict[str, int]) -> None:
    """Write into ``first`` the step each stage is first reached at, from the unwrapped env after ``step`` steps:
    ``key`` (carrying an object), ``door`` (a door of ``doors`` open), ``drop`` (carrying nothing, after ``door``)."""
    if "key" not in first and env.carrying is not None:
        first["key"] = step
    if "door" not in first and any(door.is_open for door in doors):
        first["door"] = step
    if "door" in first and "drop" not in first and env.carrying is None:
        first["drop"] = step


def situation(env: Any, doors: list[Any]) -> str:
    """Where the agent stands, in the words of ``--actions``' table."""
    door = "door open" if any(d.is_open for d in doors) else "door locked"
    hands = "holding" if env.carrying is not None else "empty hands"
    ahead = "empty cell ahead" if env.grid.get(*env.front_pos) is None else "something ahead"
    return f"{door}, {hands}, {ahead}"


class StageLog(gym.Wrapper):
    """Appends one line per finished episode to ``<out_dir>/<pid>-<n>.csv``, ``n`` the wrapper's creation index for
    that folder in its process: the step each stage of :func:`record_stages` was first reached (-1: never), the step of a positive
    reward (``goal``), the episode's length. Put it first in a config's ``env.wrappers`` (so the reward it sees is
    the env's own) with ``PYTHONPATH=benchmarks``; the run's training envs are created first (``n`` from 0 to
    ``env.n_envs - 1``), its evaluation envs after. One run per ``out_dir``. :func:`training_stages` reads the
    files back.

    >>> import minigrid, tempfile
    >>> out = tempfile.mkdtemp()
    >>> env = StageLog(gym.make("MiniGrid-KeyCorridorS3R3-v0", max_steps=3), out)
    >>> _ = env.reset(seed=0)
    >>> for _ in range(3):
    ...     _ = env.step(0)  # turn left three times: the episode ends at max_steps
    >>> [open(os.path.join(out, f)).read() for f in os.listdir(out)]
    ['-1,-1,-1,-1,3\\n']
    """

    _created: dict[str, itertools.count] = {}

    def __init__(self, env: gym.Env, out_dir: str = "stage_log"):
        super().__init__(env)
        os.makedirs(out_dir, exist_ok=True)
        index = next(StageLog._created.setdefault(os.path.abspath(out_dir), itertools.count()))
        self.path = os.path.join(out_dir, f"{os.getpid()}-{index}.csv")
        self.doors: list[Any] = []
        self.first: dict[str, int] = {}
        self.steps = 0

    def reset(self, **kwargs: Any) -> Any:
        out = self.env.reset(**kwargs)
        self.doors, self.first, self.steps = locked_doors(self.env.unwrapped), {}, 0
        return out

    def step(self, action: Any) -> Any:
        obs, reward, terminated, truncated, info = self.env.step(action)
        self.steps += 1
        record_stages(self.env.unwrapped, self.doors, self.steps, self.first)
        if reward > 0 and "goal" not in self.first:
            self.first["goal"] = self.steps
        if terminated or truncated:
            with open(self.path, "a") as fh:
                fh.write(",".join(str(self.first.get(s, -1)) for s in STAGES) + f",{self.steps}\n")
        return obs, reward, terminated, truncated, info


def training_stages(out_dir: str | Path, n_envs: int, window: int) -> list[dict[str, Any]]:
    """Per ``window`` of training steps (the summed lengths of the training envs' episodes, in each env's order,
    windows of ``window / n_envs`` steps per env): the episodes that ended in it and the share of them that reached
    each stage. Reads the files of :class:`StageLog` with creation index below ``n_envs``, of one process."""
    files = sorted(Path(out_dir).glob("*-*.csv"))
    pids = {f.stem.split("-")[0] for f in files}
    if len(pids) != 1:
        raise ValueError(f"{out_dir}: expected the files of one process, found pids {sorted(pids)}")
    by_window: dict[int, list[list[int]]] = collections.defaultdict(list)  # window index -> episodes' stage steps
    for f in files:
        if int(f.stem.split("-")[1]) >= n_envs:
            continue  # an evaluation env
        done = 0
        for line in f.read_text().splitlines():
            values = [int(v) for v in line.split(",")]
            done += values[-1]
            by_window[done * n_envs // window].append(values[:-1])
    out = []
    for index, episodes in sorted(by_window.items()):
        reached = np.array(episodes) >= 0
        out.append({"steps": (index + 1) * window, "episodes": len(episodes),
                    **{s: float(reached[:, i].mean()) for i, s in enumerate(STAGES)}})  # fmt: skip
    return out


def doorkey_stages(run_dir: str | Path, checkpoint: str | None = None, episodes: int = 20, seed: int = 12345) -> dict[str, Any]:
    """``{stage: (episodes that reached it, median step it was first reached there)}`` for the stages of
    :func:`record_stages` and ``goal`` (a positive reward at the episode's end); the median is ``None`` where no
    episode reached the stage. ``episodes`` and ``mean_entropy`` (of the action distribution over every step)
    come with it, and ``actions``: ``{situation: (steps seen, mean probability of each action)}``."""
    run_dir = Path(run_dir)
    config = load_config(run_dir / runs.CONFIG_FILE)
    # A run that logged its stages with StageLog would log this replay's episodes into its files too: drop it here.
    wrappers = [w for w in config.env.wrappers if "StageLog" not in (w if isinstance(w, str) else next(iter(w)))]
    config = dataclasses.replace(config, env=dataclasses.replace(config.env, wrappers=wrappers))
    model_dir = run_dir if checkpoint is None else run_dir / runs.CHECKPOINTS / checkpoint
    model = algorithm_class(config.algo.name).load(model_dir / runs.MODEL_FILE, device="cpu")
    env = make_env(config.env, seed, n_envs=1)
    reached: dict[str, list[int]] = {stage: [] for stage in STAGES}
    entropies: list[float] = []
    probabilities: dict[str, list[np.ndarray]] = {}
    with th.random.fork_rng():
        th.manual_seed(seed)
        obs, step, first = env.reset(), 0, {}
        doors = locked_doors(env.envs[0].unwrapped)
        while len(reached["goal"]) < episodes:  # every finished episode adds one entry to each stage
            with th.no_grad():
                obs_tensor = model.policy.obs_to_tensor(obs)[0]
                distribution = model.policy.get_distribution(obs_tensor)
                entropies.append(float(distribution.entropy().mean()))
                where = situation(env.envs[0].unwrapped, doors)
                probabilities.setdefault(where, []).append(distribution.distribution.probs[0].cpu().numpy())
                action = distribution.get_actions(deterministic=False).cpu().numpy()
            obs, reward, done, _ = env.step(action)
            step += 1
            if done[0]:  # the VecEnv has reset the env: record the episode from what was seen before this step
                if reward[0] > 0:
                    first["goal"] = step
                for stage in STAGES:
                    reached[stage].append(first.get(stage, -1))
                step, first = 0, {}
                doors = locked_doors(env.envs[0].unwrapped)
                continue
            record_stages(env.envs[0].unwrapped, doors, step, first)
    env.close()
    out: dict[str, Any] = {"episodes": episodes, "mean_entropy": float(np.mean(entropies))}
    out["actions"] = {where: (len(p), np.mean(p, axis=0)) for where, p in sorted(probabilities.items())}
    for stage in STAGES:
        steps = [s for s in reached[stage] if s >= 0]
        out[stage] = (len(steps), float(np.median(steps)) if steps else None)
    return out


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("run_dirs", nargs="*", metavar="RUN_DIR")
    p.add_argument("--checkpoint", action="append", default=None,
                   help="a folder under the run's checkpoints/ (repeatable); the final model.zip when left out")  # fmt: skip
    p.add_argument("--episodes", type=int, default=20)
    p.add_argument("--seed", type=int, default=12345, help="the env's seed (and torch's, for sampling)")
    p.add_argument("--actions", action="store_true", help="also the mean action probabilities per situation")
    p.add_argument("--training-log", metavar="DIR", help="instead: read StageLog's files of a run's training envs")
    p.add_argument("--n-envs", type=int, default=8, help="with --training-log: the run's env.n_envs")
    p.add_argument("--window", type=int, default=25_000, help="with --training-log: training steps per row")
    args = p.parse_args()
    if args.training_log:
        print("| training steps | episodes | " + " | ".join(STAGES) + " |")
        print("|---|---|" + "---|" * len(STAGES))
        for row in training_stages(args.training_log, args.n_envs, args.window):
            print(f"| {row['steps']:,} | {row['episodes']} | " + " | ".join(f"{row[s]:.2f}" for s in STAGES) + " |")
        return
    if not args.run_dirs:
        p.error("give a RUN_DIR, or --training-log DIR")
    th.set_num_threads(1)
    tables = []
    print("| run | model | key: episodes, median step | locked door open | key dropped after | goal | mean entropy |")
    print("|---|---|---|---|---|---|---|")
    for run_dir in args.run_dirs:
        for checkpoint in args.checkpoint or [None]:
            r = doorkey_stages(run_dir, checkpoint, args.episodes, args.seed)
            cells = [f"{n}/{r['episodes']}, {'-' if m is None else f'{m:.0f}'}" for n, m in (r[s] for s in STAGES)]
            print(f"| {Path(run_dir).resolve().name} | {checkpoint or 'final'} | {' | '.join(cells)} | {r['mean_entropy']:.2f} |")
            tables.append((Path(run_dir).resolve().name, checkpoint or "final", r["actions"]))
    if args.actions:
        names = [a.name for a in Actions]
        print("\n| run | model | situation | steps | " + " | ".join(names) + " |")
        print("|---|---|---|---|" + "---|" * len(names))
        for name, model, actions in tables:
            for where, (n, mean) in actions.items():
                print(f"| {name} | {model} | {where} | {n} | " + " | ".join(f"{v:.3f}" for v in mean) + " |")


if __name__ == "__main__":
    main()
