"""A finished run's final model, evaluated again on more episodes, sampling its actions and acting greedily.

The run's own evaluations (``eval.csv``) use ``train.n_eval_episodes`` episodes (20 on the ladder: a standard
error of about 0.1 at a success rate of 0.5) and one choice of ``train.eval_deterministic``. This reloads
``model.zip`` with the run's ``config.yaml`` (its env, wrappers and observation wrapper, built by the library's own
env factory, no bonus: the evaluation is of the task's reward alone) and plays ``--episodes`` episodes each way, on one
env seeded ``--seed``. Runs that normalise observations (``env.normalize``) are refused: their statistics would
have to be restored too.

Example::

    python benchmarks/evaluate_run.py runs/ladder/MultiRoom-N6/variant-ngu__seed-*/ --episodes 100
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import torch as th
from stable_baselines3.common.evaluation import evaluate_policy

from sb3_intrinsic import runs
from sb3_intrinsic.experiments.config import load_config
from sb3_intrinsic.experiments.envs_factory import make_env
from sb3_intrinsic.experiments.resolve import algorithm_class


def evaluate_run(run_dir: str | Path, episodes: int = 100, seed: int = 12345) -> dict[str, dict[str, float]]:
    """``{"sampled": ..., "greedy": ...}``, each with the success rate (return above ``train.success_return``), mean
    return and mean episode length over ``episodes`` episodes."""
    run_dir = Path(run_dir)
    config = load_config(run_dir / runs.CONFIG_FILE)
    if config.env.normalize:
        raise ValueError(f"{run_dir}: env.normalize is on; its VecNormalize statistics are not restored here")
    model = algorithm_class(config.algo.name).load(run_dir / runs.MODEL_FILE, device="cpu")
    result = {}
    for name, deterministic in (("sampled", False), ("greedy", True)):
        env = make_env(config.env, seed, n_envs=1)
        with th.random.fork_rng():
            th.manual_seed(seed)
            returns, lengths = evaluate_policy(model, env, n_eval_episodes=episodes, deterministic=deterministic,
                                               return_episode_rewards=True, warn=False)  # fmt: skip
        env.close()
        returns_arr = np.asarray(returns, dtype=np.float64)
        result[name] = {"success_rate": float((returns_arr > config.train.success_return).mean()),
                        "mean_return": float(returns_arr.mean()), "mean_length": float(np.mean(lengths)), "episodes": len(returns_arr)}  # fmt: skip
    return result


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("run_dirs", nargs="+", metavar="RUN_DIR")
    p.add_argument("--episodes", type=int, default=100)
    p.add_argument("--seed", type=int, default=12345, help="the evaluation env's seed (and torch's, for sampling)")
    args = p.parse_args()
    th.set_num_threads(1)
    print("| run | sampled: success | mean length | greedy: success | mean length |")
    print("|---|---|---|---|---|")
    for run_dir in args.run_dirs:
        r = evaluate_run(run_dir, args.episodes, args.seed)
        s, g = r["sampled"], r["greedy"]
        name = Path(run_dir).resolve().name
        print(f"| {name} | {s['success_rate']:.2f} | {s['mean_length']:.1f} | {g['success_rate']:.2f} | {g['mean_length']:.1f} |")


if __name__ == "__main__":
    main()
