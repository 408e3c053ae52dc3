"""What the ladder's periodic evaluation costs beside its training (issue 12's throughput list).

A ladder run evaluates every ``train.eval_freq`` steps (50k) on ``train.n_eval_episodes`` episodes (20) without the
bonus, in an eval env of ``min(n_envs, n_eval_episodes)`` envs built as ``run_training`` builds it. This script
builds a config's env and model with the CLI's own code, trains ``--steps`` steps (timed, no evaluation), then runs
that evaluation ``--repeats`` times: with the policy just trained (on a hard task: every episode runs to the time
limit, the worst case) and, with ``--solved RUN_DIR``, with a finished run's ``model.zip`` (short episodes, the
best case). The figure is the evaluation's time over the time of the ``eval_freq`` training steps between two
evaluations, both in this process's CPU seconds (one torch thread), so load from other processes hits both alike.

    python benchmarks/eval_cost.py configs/ladder/DoorKey-8x8.yaml
    python benchmarks/eval_cost.py configs/ladder/DoorKey-8x8.yaml --solved runs/ladder/DoorKey-8x8/variant-count__seed-0

Prints one Markdown table (and writes it with ``--out``).
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import torch as th
from stable_baselines3.common.evaluation import evaluate_policy

from sb3_intrinsic.experiments.config import load_config
from sb3_intrinsic.experiments.envs_factory import EVAL_SEED_OFFSET, build_model, intrinsic_callback, make_env


def cpu_seconds(fn) -> tuple[float, object]:
    start = time.process_time()
    out = fn()
    return time.process_time() - start, out


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("config", type=Path)
    p.add_argument("--steps", type=int, default=16_384, help="training steps timed (then scaled to eval_freq)")
    p.add_argument("--repeats", type=int, default=3, help="evaluations timed per policy (the median is reported)")
    p.add_argument("--solved", type=Path, default=None, help="a finished run folder whose model.zip to evaluate too")
    p.add_argument("--out", type=Path, default=None)
    args = p.parse_args()
    th.set_num_threads(1)
    config = load_config(args.config, ["logging.tensorboard=false", "logging.progress_bar=false"])
    train = config.train
    env = make_env(config.env, seed=train.seed)
    model = build_model(config, env)
    train_s, _ = cpu_seconds(lambda: model.learn(total_timesteps=args.steps, callback=intrinsic_callback(config)))
    per_interval = train_s * train.eval_freq / model.num_timesteps
    eval_env = make_env(config.env, train.seed + EVAL_SEED_OFFSET, n_envs=min(config.env.n_envs, train.n_eval_episodes))
    policies = {f"after {model.num_timesteps:,} training steps": model}
    if args.solved is not None:
        policies[f"finished run {args.solved.name}"] = type(model).load(args.solved / "model.zip", device="cpu")
    rows = [
        f"`{args.config}`: {train.n_eval_episodes} episodes every {train.eval_freq:,} steps; training "
        f"{model.num_timesteps / train_s:,.0f} steps per CPU s, so {per_interval:.1f} CPU s between two evaluations.",
        "", "| policy | mean episode length | evaluation, CPU s (median) | share of the interval |", "|---|---:|---:|---:|",
    ]  # fmt: skip
    for name, policy in policies.items():
        times, lengths = [], []
        for _ in range(args.repeats):
            seconds, (_, episode_lengths) = cpu_seconds(lambda policy=policy: evaluate_policy(
                policy, eval_env, n_eval_episodes=train.n_eval_episodes, deterministic=train.eval_deterministic,
                return_episode_rewards=True, warn=False,
            ))  # fmt: skip
            times.append(seconds)
            lengths.extend(episode_lengths)
        median = statistics.median(times)
        rows.append(f"| {name} | {statistics.mean(lengths):.0f} | {median:.2f} | {median / (per_interval + median):.1%} |")
    env.close()
    eval_env.close()
    table = "\n".join(rows) + "\n"
    print(table, end="")
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(table)


if __name__ == "__main__":
    main()
