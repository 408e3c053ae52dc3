"""``python -m sb3_intrinsic.go_explore ENV_ID``: run Go-Explore phase 1 and save its archive.

    python -m sb3_intrinsic.go_explore sb3_intrinsic/DeepSea-v0 --env-kwargs '{size: 20}' --steps 20000 --out archive.pkl
    python -m sb3_intrinsic.go_explore MiniGrid-DoorKey-8x8-v0 --steps 50000 --out doorkey.pkl

Then train from the frontier with a config whose env names the reset wrapper::

    env:
      id: MiniGrid-DoorKey-8x8-v0
      wrappers:
        - sb3_intrinsic.go_explore.GoExploreResetWrapper: {archive: doorkey.pkl, start_prob: 0.5}
"""

from __future__ import annotations

import argparse
import json
import sys

import gymnasium as gym
import yaml

from sb3_intrinsic.go_explore.explorer import GoExplore


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m sb3_intrinsic.go_explore", description=__doc__.split("\n")[0])
    parser.add_argument("env_id", help="a Gymnasium id (MiniGrid ids, sb3_intrinsic/GridWorld-v0, sb3_intrinsic/DeepSea-v0)")
    parser.add_argument("--env-kwargs", default="{}", help="YAML mapping of gymnasium.make keyword arguments")
    parser.add_argument("--steps", type=int, default=20_000, help="env steps of phase 1 (replayed steps included)")
    parser.add_argument("--explore-steps", type=int, default=50, help="random steps from each chosen cell")
    parser.add_argument("--return-mode", default="auto", choices=["auto", "restore", "replay"])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", default=None, help="where to save the archive (a pickle)")
    args = parser.parse_args(argv)
    try:
        import minigrid  # noqa: F401  (registers MiniGrid ids)

        import sb3_intrinsic.envs  # noqa: F401  (registers the grid world and deep sea)

        env_kwargs = yaml.safe_load(args.env_kwargs) or {}
        if not isinstance(env_kwargs, dict):
            raise ValueError(f"--env-kwargs must be a YAML mapping, got {args.env_kwargs!r}")
        if args.steps < 1:
            raise ValueError(f"--steps must be >= 1, got {args.steps}")
        env = gym.make(args.env_id, **env_kwargs)
        explorer = GoExplore(env, return_mode=args.return_mode, explore_steps=args.explore_steps, seed=args.seed)
    except (gym.error.Error, ValueError, TypeError, yaml.YAMLError) as exc:
        print(f"python -m sb3_intrinsic.go_explore: {args.env_id}: {str(exc).splitlines()[0]}", file=sys.stderr)
        return 2
    result = explorer.run(args.steps)
    if args.out:
        explorer.archive.save(args.out)
    summary = {
        "env_id": args.env_id, "env_steps": result.env_steps, "cells": result.cells,
        "first_reward_step": result.first_reward_step, "best_score": result.best_score,
        "replay_steps": result.replay_steps, "wall_time_s": round(result.wall_time_s, 2), "archive": args.out,
    }  # fmt: skip
    print(json.dumps(summary))
    return 0


if __name__ == "__main__":
    sys.exit(main())
