"""CPU cost of one bonus's ``compute`` + ``update`` on a 1,024-transition MiniGrid rollout (8 envs x 128 steps).

The rollout is real: random actions on MiniGrid-DoorKey-8x8 under ``ImgObsWrapper`` (``--obs image``, the 7x7x3 grid
of codes) or ``FlatObsWrapper`` (``--obs flat``, a 2,835-long uint8 vector), built once and scored by every
variant, so two variants differ only in the bonus. Variants run interleaved (a, b, a, b, ...) so that load from
other processes hits them alike; each figure is the median over repeats of the process's CPU time, with one torch
thread. The first call of each variant (lazy allocations) is not timed.

    python benchmarks/bonus_update_cost.py --variant rnd '{}' --variant rnd_old '{"n_epochs": 1, "update_proportion": 0.25}'
    python benchmarks/bonus_update_cost.py --variant e3b64 '{"features_dim": 64}' --variant e3b1024 '{"features_dim": 1024}'

A variant's name is ``<registry name>`` or ``<registry name>_<anything>``. Writes
``benchmarks/results/bonus_update_cost/<tag>.json`` when ``--tag`` is given. Run it from the repository root with
``PYTHONPATH=.`` so that this checkout's ``sb3_intrinsic`` is the one timed (the script prints which it imported).
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

import _common  # benchmarks/_common.py: this script's folder is on sys.path
import gymnasium as gym
import minigrid  # noqa: F401  (registers the MiniGrid envs)
import numpy as np
import torch as th

import sb3_intrinsic
from sb3_intrinsic.batch import TransitionBatch
from sb3_intrinsic.bonuses import bonus_class

RESULTS = Path(__file__).resolve().parent / "results" / "bonus_update_cost"


def rollout(env_id: str, n_envs: int, n_steps: int, seed: int, obs: str = "image") -> TransitionBatch:
    """A time-major batch of random-action transitions with true terminal observations."""
    envs = [_common.minigrid_wrapper(obs)(gym.make(env_id)) for _ in range(n_envs)]
    obs = [env.reset(seed=seed + i)[0] for i, env in enumerate(envs)]
    rng = np.random.default_rng(seed)
    rows: dict[str, list] = {"obs": [], "act": [], "next": [], "term": [], "trunc": [], "env": []}
    for _ in range(n_steps):
        for i, env in enumerate(envs):
            action = int(rng.integers(env.action_space.n))
            nxt, _, term, trunc, _ = env.step(action)
            for key, value in zip(rows, (obs[i], action, nxt, term, trunc, i)):
                rows[key].append(value)
            obs[i] = env.reset()[0] if term or trunc else nxt
    return TransitionBatch(np.stack(rows["obs"]), np.array(rows["act"]), np.stack(rows["next"]),
                           np.array(rows["term"]), np.array(rows["trunc"]), np.array(rows["env"]))  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--variant", nargs=2, action="append", metavar=("NAME", "KWARGS_JSON"), required=True)
    parser.add_argument("--env", default="MiniGrid-DoorKey-8x8-v0")
    parser.add_argument("--obs", default="image", choices=_common.OBS_WRAPPERS)
    parser.add_argument("--n-envs", type=int, default=8)
    parser.add_argument("--n-steps", type=int, default=128)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--tag", default=None)
    args = parser.parse_args()
    th.set_num_threads(1)
    print(f"sb3_intrinsic from {Path(sb3_intrinsic.__file__).parent}")
    batch = rollout(args.env, args.n_envs, args.n_steps, seed=0, obs=args.obs)
    space = _common.minigrid_wrapper(args.obs)(gym.make(args.env)).observation_space
    action_space = gym.make(args.env).action_space
    bonuses = {}
    for name, kwargs in args.variant:
        bonus = bonus_class(name.split("_")[0])(space, action_space, **json.loads(kwargs))
        bonus.compute(batch)  # untimed first call
        bonus.update(batch)
        bonuses[name] = bonus
    times: dict[str, list[float]] = {name: [] for name in bonuses}
    compute_times: dict[str, list[float]] = {name: [] for name in bonuses}
    for _ in range(args.repeats):
        for name, bonus in bonuses.items():
            # A fresh batch object each time: a bonus must not reuse what it worked out for an earlier one.
            fresh = batch[np.arange(len(batch))]
            start = time.process_time()
            bonus.compute(fresh)
            computed = time.process_time()
            bonus.update(fresh)
            times[name].append(time.process_time() - start)
            compute_times[name].append(computed - start)
    rows = {name: {"median_s": statistics.median(t), "min_s": min(t), "compute_median_s": statistics.median(c),
                   "kwargs": json.loads(k), "obs": args.obs}
            for (name, k), t, c in zip(args.variant, times.values(), compute_times.values())}  # fmt: skip
    base = next(iter(rows.values()))["median_s"]
    print(f"compute+update of {len(batch)} transitions ({args.env}, --obs {args.obs}, {args.n_envs} envs x {args.n_steps}), "
          f"CPU seconds, median of {args.repeats}, 1 torch thread")  # fmt: skip
    print("| variant | kwargs | median s | of which compute | min s | ratio to first |\n|---|---|---|---|---|---|")
    for name, row in rows.items():
        print(f"| {name} | `{json.dumps(row['kwargs'])}` | {row['median_s']:.4f} | {row['compute_median_s']:.4f} | {row['min_s']:.4f} | "
              f"{row['median_s'] / base:.2f} |")  # fmt: skip
    if args.tag:
        RESULTS.mkdir(parents=True, exist_ok=True)
        (RESULTS / f"{args.tag}.json").write_text(json.dumps(rows, indent=2) + "\n")


if __name__ == "__main__":
    main()
