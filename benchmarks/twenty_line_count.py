"""Issue 12's bar to beat, rebuilt outside the library: a 20-line count wrapper around plain SB3 PPO.

The issue's table reports a Gymnasium wrapper of about 20 lines, written outside this project, that adds
``coef / sqrt(N)`` of a lifelong count of MiniGrid's state (position, direction, carried object, open doors) to the
reward of plain SB3 PPO (``FlatObsWrapper``, ``MlpPolicy``, 8 envs, n_steps 128, batch 64, 10 epochs, lr 2.5e-4,
ent 0.01), and its success as the share of training episodes that reached the goal. Its code is not in this
repository; :class:`StateCountBonus` below is that description written out, importing nothing of sb3_intrinsic, so
a difference between its curve and the library's count (``configs/ladder/<Task>.yaml``) on the same seeds is the
library's to explain. Each env copy keeps its own table (``make_vec_env`` wraps every copy), as such a wrapper does.

Each run writes ``<out>/<task>__seed-<seed>.json`` after every window: the share of training episodes (all envs)
with an extrinsic reward > 0 that ended in each window of ``--window`` steps, and the episodes counted.

Example::

    python benchmarks/twenty_line_count.py --env MiniGrid-KeyCorridorS3R3-v0 --seed 0 --steps 1000000
"""

from __future__ import annotations

import argparse
import collections
import json
import math
import os
import time
from typing import Any

import gymnasium as gym
import minigrid  # noqa: F401  (registers the MiniGrid ids)
import torch as th
from minigrid.wrappers import FlatObsWrapper
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.env_util import make_vec_env

PPO_KWARGS = dict(n_steps=128, batch_size=64, n_epochs=10, learning_rate=2.5e-4, ent_coef=0.01)


class StateCountBonus(gym.Wrapper):
    """``r + coef / sqrt(N(s'))``, N a lifelong count of (position, direction, carried object, open doors)."""

    def __init__(self, env: gym.Env, coef: float = 0.01):
        super().__init__(env)
        self.coef = coef
        self.counts: collections.Counter = collections.Counter()

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        u = self.env.unwrapped
        carried = None if u.carrying is None else (u.carrying.type, u.carrying.color)
        open_doors = tuple(i for i, c in enumerate(u.grid.grid) if c is not None and c.type == "door" and c.is_open)
        key = (tuple(int(v) for v in u.agent_pos), int(u.agent_dir), carried, open_doors)
        self.counts[key] += 1
        return obs, float(reward) + self.coef / math.sqrt(self.counts[key]), terminated, truncated, info


class TrainingSuccess(BaseCallback):
    """Share of finished training episodes with an extrinsic reward > 0 (Monitor sits below the bonus), per window."""

    def __init__(self, window: int, path: str, record: dict[str, Any]):
        super().__init__()
        self.window, self.path, self.record = window, path, record
        self.successes = self.episodes = 0
        self.next_edge = window
        self.start = time.monotonic()

    def _on_step(self) -> bool:
        for info in self.locals["infos"]:
            if "episode" in info:
                self.episodes += 1
                self.successes += info["episode"]["r"] > 0
        if self.num_timesteps >= self.next_edge:
            self.record["windows"].append({"steps": self.num_timesteps, "episodes": self.episodes,
                                           "success": self.successes / max(self.episodes, 1)})  # fmt: skip
            self.record["wall_s"] = round(time.monotonic() - self.start, 1)
            with open(self.path, "w") as fh:
                json.dump(self.record, fh, indent=1)
            self.successes = self.episodes = 0
            self.next_edge += self.window
        return True


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--env", default="MiniGrid-KeyCorridorS3R3-v0")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--steps", type=int, default=1_000_000)
    p.add_argument("--coef", type=float, default=0.01)
    p.add_argument("--window", type=int, default=50_000)
    p.add_argument("--out", default=os.path.join(os.path.dirname(__file__), "results", "twenty_line_count"))
    args = p.parse_args()
    th.set_num_threads(1)  # small networks on two cores run fastest so
    os.makedirs(args.out, exist_ok=True)
    task = args.env.removeprefix("MiniGrid-").removesuffix("-v0")
    path = os.path.join(args.out, f"{task}__seed-{args.seed}.json")
    record: dict[str, Any] = {"env": args.env, "seed": args.seed, "steps": args.steps, "coef": args.coef,
                              "ppo": PPO_KWARGS, "n_envs": 8, "windows": []}  # fmt: skip
    venv = make_vec_env(
        args.env, n_envs=8, seed=args.seed, wrapper_class=lambda e: StateCountBonus(FlatObsWrapper(e), args.coef)
    )
    model = PPO("MlpPolicy", venv, seed=args.seed, verbose=0, **PPO_KWARGS)
    model.learn(args.steps, callback=TrainingSuccess(args.window, path, record))
    print(path, " ".join(f"{w['success']:.2f}" for w in record["windows"]))


if __name__ == "__main__":
    main()
