"""Where a DoorKey policy's episodes spend their steps: the step it holds the key, the step the door is open, the
step it reaches the goal.

A success rate says whether a policy reaches the goal, not which leg of the task it is slow on. This reloads a run's
model (its final ``model.zip``, or a checkpoint's with ``--checkpoint``) with the run's ``config.yaml`` (the library's
own env factory, no bonus), plays ``--episodes`` episodes sampling its actions on one env seeded ``--seed``, and
reads the state from the unwrapped MiniGrid env after each step. It found the DoorKey-16x16 count's slow leg: at its
peak (seed 1, 1.25M) the policy held the key by step 24 and opened the door by step 172, then took until step 603
to find the goal (medians of the 20, 18 and 15 episodes that got there), which led to ``MiniGridCompass``.

Example::

    python benchmarks/doorkey_stages.py runs/ladder/DoorKey-16x16/variant-count__seed-1 --checkpoint step_000001250304
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np
import torch as th

from sb3_intrinsic import runs
from sb3_intrinsic.experiments.config import load_config
from sb3_intrinsic.experiments.envs_factory import make_env
from sb3_intrinsic.experiments.resolve import algorithm_class

STAGES = ("key", "door", "goal")


def _door_open(env: Any) -> bool:
    return any(cell is not None and cell.type == "door" and cell.is_open for cell in env.grid.grid)


def doorkey_stages(run_dir: str | Path, checkpoint: str | None = None, episodes: int = 20, seed: int = 12345) -> dict[str, Any]:
    """``{stage: (episodes that reached it, median step it was first reached there)}`` for ``key`` (carrying an
    object), ``door`` (a door open) and ``goal`` (a positive reward at the episode's end); the median is ``None`` where
    no episode reached the stage. ``episodes`` and ``mean_entropy`` (of the action distribution over every step)
    come with it."""
    run_dir = Path(run_dir)
    config = load_config(run_dir / runs.CONFIG_FILE)
    model_dir = run_dir if checkpoint is None else run_dir / runs.CHECKPOINTS / checkpoint
    model = algorithm_class(config.algo.name).load(model_dir / runs.MODEL_FILE, device="cpu")
    env = make_env(config.env, seed, n_envs=1)
    reached: dict[str, list[int]] = {stage: [] for stage in STAGES}
    entropies: list[float] = []
    with th.random.fork_rng():
        th.manual_seed(seed)
        obs, step, first = env.reset(), 0, {}
        while len(reached["goal"]) < episodes:  # every finished episode adds one entry to each stage
            with th.no_grad():
                obs_tensor = model.policy.obs_to_tensor(obs)[0]
                distribution = model.policy.get_distribution(obs_tensor)
                entropies.append(float(distribution.entropy().mean()))
                action = distribution.get_actions(deterministic=False).cpu().numpy()
            obs, reward, done, _ = env.step(action)
            step += 1
            if done[0]:  # the VecEnv has reset the env: record the episode from what was seen before this step
                if reward[0] > 0:
                    first["goal"] = step
                for stage in STAGES:
                    reached[stage].append(first.get(stage, -1))
                step, first = 0, {}
                continue
            state = env.envs[0].unwrapped
            if "key" not in first and state.carrying is not None:
                first["key"] = step
            if "door" not in first and _door_open(state):
                first["door"] = step
    env.close()
    out: dict[str, Any] = {"episodes": episodes, "mean_entropy": float(np.mean(entropies))}
    for stage in STAGES:
        steps = [s for s in reached[stage] if s >= 0]
        out[stage] = (len(steps), float(np.median(steps)) if steps else None)
    return out


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("run_dirs", nargs="+", metavar="RUN_DIR")
    p.add_argument("--checkpoint", action="append", default=None,
                   help="a folder under the run's checkpoints/ (repeatable); the final model.zip when left out")  # fmt: skip
    p.add_argument("--episodes", type=int, default=20)
    p.add_argument("--seed", type=int, default=12345, help="the env's seed (and torch's, for sampling)")
    args = p.parse_args()
    th.set_num_threads(1)
    print("| run | model | key: episodes, median step | door open | goal | mean entropy |")
    print("|---|---|---|---|---|---|")
    for run_dir in args.run_dirs:
        for checkpoint in args.checkpoint or [None]:
            r = doorkey_stages(run_dir, checkpoint, args.episodes, args.seed)
            cells = [f"{n}/{r['episodes']}, {'-' if m is None else f'{m:.0f}'}" for n, m in (r[s] for s in STAGES)]
            print(f"| {Path(run_dir).resolve().name} | {checkpoint or 'final'} | {' | '.join(cells)} | {r['mean_entropy']:.2f} |")


if __name__ == "__main__":
    main()
