"""Env steps per second of a MiniGrid env with ``MiniGridStateKey`` on its full state, against the bare env.

Random actions, one process, the wrapper and the bare env interleaved per repeat so that they share the machine's
load. ``--before FILE`` also times another version of ``minigrid_state_key.py`` (for example
``git show e384f48~1:sb3_intrinsic/envs/minigrid_state_key.py > /tmp/before.py``) and checks that it writes the very
same keys::

    git show e384f48~1:sb3_intrinsic/envs/minigrid_state_key.py > /tmp/before.py
    OMP_NUM_THREADS=1 python benchmarks/state_key_cost.py --before /tmp/before.py
"""

from __future__ import annotations

import argparse
import importlib.util
import time

import gymnasium as gym
import minigrid  # noqa: F401  (registers the MiniGrid ids)
import numpy as np

from sb3_intrinsic.envs.minigrid_state_key import _key_of
from sb3_intrinsic.wrappers import MiniGridStateKey


def steps_per_second(wrapper, env_id: str, n_steps: int) -> tuple[float, list[int]]:
    """Steps per second of ``env_id`` (under ``wrapper`` unless it is ``None``) and the keys it wrote."""
    env = gym.make(env_id) if wrapper is None else wrapper(gym.make(env_id))
    _key_of.cache_clear()  # the memo is process-wide: each timing starts without the keys an earlier one found
    rng = np.random.default_rng(0)
    env.reset(seed=0)
    keys: list[int] = []
    start = time.perf_counter()
    for _ in range(n_steps):
        _, _, terminated, truncated, info = env.step(int(rng.integers(7)))
        keys.append(info.get("state_key", 0))
        if terminated or truncated:
            env.reset(seed=int(rng.integers(100)))
    return n_steps / (time.perf_counter() - start), keys


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--envs", nargs="+", default=["MiniGrid-KeyCorridorS3R3-v0", "MiniGrid-DoorKey-8x8-v0", "MiniGrid-MultiRoom-N6-v0"])
    parser.add_argument("--steps", type=int, default=3000)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--before", help="another minigrid_state_key.py to time beside this one")
    args = parser.parse_args()
    before = None
    if args.before:
        spec = importlib.util.spec_from_file_location("before_state_key", args.before)
        before = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(before)
    print("| env | repeat | bare env | with MiniGridStateKey | before |")
    print("|---|---|---|---|---|")
    for env_id in args.envs:
        for repeat in range(args.repeats):
            bare, _ = steps_per_second(None, env_id, args.steps)
            now, keys = steps_per_second(MiniGridStateKey, env_id, args.steps)
            old = ""
            if before is not None:
                rate, old_keys = steps_per_second(before.MiniGridStateKey, env_id, args.steps)
                if old_keys != keys:
                    raise SystemExit(f"{env_id}: the two versions wrote different keys")
                old = f"{rate:.0f} (same keys)"
            print(f"| {env_id} | {repeat} | {bare:.0f} | {now:.0f} | {old} |")


if __name__ == "__main__":
    main()
