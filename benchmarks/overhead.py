"""Steps per second of PPO and DQN with each bonus against plain SB3, base and bonus alternated in pairs.

Each pair is a plain SB3 run and a run with one bonus, one after the other in this process, with the same seed;
the pair's ratio is the bonus run's steps per second over the plain run's, so load from other processes that
drifts over the benchmark hits both halves of a pair alike. A bonus's figure is the median of its pairs' ratios
(``--repeats`` pairs, 3 by default). Two clocks: wall time, and the process's CPU time (one torch thread, envs in
process), which other processes on a shared machine disturb far less; on a quiet machine the two agree.

Every bonus runs at its reference training volume, its constructor's defaults (RND: 4 epochs over every row of
a rollout; ICM: 1), with ``coef=0.01`` and no reward normalisation or clip (those would change only what is
added, not what is timed). The tabular ``empowerment`` and ``info_gain`` are left out: they model discrete state
spaces, not MiniGrid views. Configurations (every combination of ``--policy`` and ``--obs``, except
``minigrid`` on ``flat``, which has no grid to read):

- ``--policy mlp``: SB3's ``MlpPolicy``, the cheapest policy (the bonus's share of the time is largest);
  ``--policy minigrid``: ``CnnPolicy`` with this package's ``MiniGridExtractor``;
- ``--obs image``: ``ImgObsWrapper``'s 7x7x3 grid of codes; ``--obs flat``: ``FlatObsWrapper``'s 2,835-long vector.

``--atari ENV_ID`` times Atari frames instead (and nothing else): SB3's ``make_atari_env`` (84x84 grey frames, frame
skip 4) with 4 frames stacked, SB3's ``CnnPolicy`` (NatureCNN), the bonuses of issue 15's Atari targets (rnd, icm,
ngu) unless ``--bonuses`` names others; it needs ``pip install -e ".[atari]"`` (ale-py, whose wheel carries the
ROMs) and writes ``overhead_atari.{md,json}``.

PPO: MiniGrid-DoorKey-8x8, 8 ``DummyVecEnv`` envs, ``n_steps`` 128, batch 256, 4 epochs. DQN (``--dqn-bonuses``,
``rnd`` by default): ``train_freq`` 4, 1 gradient step, batch 64.

    python benchmarks/overhead.py                 # the full table: 3 configurations x 11 bonuses x 3 pairs, + DQN
    python benchmarks/overhead.py --quick         # 1 short pair each: a smoke test, and the full run's wall time
    python benchmarks/overhead.py --policy mlp --obs flat --bonuses rnd icm --repeats 5
    python benchmarks/overhead.py --atari ALE/MontezumaRevenge-v5 --n-envs 4 --steps 2048   # CnnPolicy on frames

Writes ``benchmarks/results/overhead/overhead.{md,json}`` (``--quick``: ``overhead_quick.{md,json}``) with the
command, the machine, torch threads and the commit. Run it from the repository root with ``PYTHONPATH=.`` so
that this checkout's ``sb3_intrinsic`` is the one timed.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shlex
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import _common  # benchmarks/_common.py: this script's folder is on sys.path
import gymnasium as gym
import minigrid  # noqa: F401  (registers the MiniGrid envs)
import torch as th
from stable_baselines3 import DQN, PPO
from stable_baselines3.common.env_util import make_vec_env

import sb3_intrinsic as si
from sb3_intrinsic.integrations.wrappers import FloatReward

RESULTS = Path(__file__).resolve().parent / "results" / "overhead"
SKIP = ("empowerment", "info_gain")  # tabular bonuses for discrete state spaces, not MiniGrid views
#: Issue 15's targets (ratio to plain SB3, median of the pairs); the rest of the family keeps issue 5's 0.80.
TARGETS: dict[tuple[str, str], float] = {("ppo", name): 0.80 for name in ("disagreement", "forward", "pseudo_count", "re3")}
TARGETS.update({("ppo", "count"): 0.97, ("dqn", "rnd"): 0.85})
TARGETS.update({("ppo", name): 0.90 for name in ("rnd", "icm", "noveld", "e3b", "ngu", "ride")})
#: On Atari frames with SB3's CnnPolicy (issue 15), where PPO's own network is larger.
ATARI_TARGETS = {("ppo", "rnd"): 0.85, ("ppo", "icm"): 0.80, ("ppo", "ngu"): 0.80}
ATARI_STACK = 4
N_STEPS = 128  # PPO rollout length per env; the warm-up is one rollout
QUICK = dict(steps=2048, repeats=1)


def make_env(env_id: str, obs: str, n_envs: int, seed: int):
    if obs == "atari":
        import ale_py  # the `atari` extra: a missing install fails here, before any timing
        from stable_baselines3.common.env_util import make_atari_env
        from stable_baselines3.common.vec_env import VecFrameStack

        gym.register_envs(ale_py)
        return VecFrameStack(make_atari_env(env_id, n_envs=n_envs, seed=seed), n_stack=ATARI_STACK)
    wrapper = _common.minigrid_wrapper(obs)
    return make_vec_env(env_id, n_envs=n_envs, seed=seed, wrapper_class=lambda e: FloatReward(wrapper(e)))


def build(algo: str, policy: str, env, seed: int):
    if policy == "minigrid":
        name, kwargs = "CnnPolicy", {"policy_kwargs": dict(features_extractor_class=si.extractors.MiniGridExtractor, normalize_images=False)}
    elif policy == "cnn":
        name, kwargs = "CnnPolicy", {}  # SB3's NatureCNN on the stacked frames
    else:
        name, kwargs = "MlpPolicy", {}
    if algo == "ppo":
        return PPO(name, env, n_steps=N_STEPS, batch_size=256, n_epochs=4, seed=seed, **kwargs)
    return DQN(name, env, learning_starts=1000, train_freq=4, gradient_steps=1, batch_size=64, buffer_size=50_000,
               seed=seed, **kwargs)  # fmt: skip


def one_run(algo: str, policy: str, obs: str, bonus: str | None, args: argparse.Namespace, seed: int) -> dict[str, float]:
    """Steps per second (wall and CPU) of one timed ``learn``, after an untimed warm-up ``learn`` of one rollout."""
    start_all = time.perf_counter()
    env = make_env(args.atari or args.env, obs, args.n_envs, seed)
    model = build(algo, policy, env, seed)
    # Explicit settings: a bonus's reference scheme or clip would change what is added, not what is timed.
    callback = si.IntrinsicRewardCallback(bonus, coef=0.01, normalize_rewards=False, clip_rewards=False) if bonus else None
    # The first rollout (lazy allocations, DQN's learning_starts) is not timed: learn a little, then a fresh learn.
    model.learn(args.n_envs * N_STEPS, callback=callback)
    start, start_cpu = time.perf_counter(), time.process_time()
    model.learn(args.steps, callback=callback, reset_num_timesteps=False)
    wall, cpu = time.perf_counter() - start, time.process_time() - start_cpu
    env.close()
    return {"steps_per_s": args.steps / wall, "steps_per_cpu_s": args.steps / cpu, "timed_s": wall,
            "run_s": time.perf_counter() - start_all}  # fmt: skip


def configurations(args: argparse.Namespace) -> list[tuple[str, str, str, list[str]]]:
    """``(algo, policy, obs, bonuses)`` to run; ``minigrid`` needs the grid."""
    if args.atari:
        return [("ppo", "cnn", "atari", args.bonuses or sorted(name for _, name in ATARI_TARGETS))]
    every = [b for b in sorted(si.BONUS_REGISTRY) if b not in SKIP]
    combos = [(p, o) for p in args.policy for o in args.obs if not (p == "minigrid" and o == "flat")]
    out = [("ppo", p, o, args.bonuses or every) for p, o in combos] if "ppo" in args.algos else []
    if "dqn" in args.algos and args.dqn_bonuses:
        out += [("dqn", p, o, args.dqn_bonuses) for p, o in combos[:1]]  # DQN on the first configuration only
    return out


def commit() -> str:
    """This checkout's commit, ``+dirty`` when tracked files differ from it."""
    root = Path(__file__).resolve().parent.parent
    try:
        head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=root, capture_output=True, text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=root, capture_output=True, text=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return head + ("+dirty" if dirty else "")


def summarise(results: list[dict[str, Any]]) -> list[dict[str, Any]]:
    rows = []
    for r in results:
        ratios = [b["steps_per_cpu_s"] / p["steps_per_cpu_s"] for p, b in r["pairs"]]
        wall_ratios = [b["steps_per_s"] / p["steps_per_s"] for p, b in r["pairs"]]
        target = (ATARI_TARGETS if r["obs"] == "atari" else TARGETS).get((r["algo"], r["bonus"]))
        rows.append({**{k: r[k] for k in ("algo", "policy", "obs", "bonus")}, "target": target,
                     "ratios": ratios, "ratio": statistics.median(ratios),
                     "wall_ratios": wall_ratios, "wall_ratio": statistics.median(wall_ratios),
                     "plain_steps_per_s": statistics.median(p["steps_per_s"] for p, _ in r["pairs"]),
                     "steps_per_s": statistics.median(b["steps_per_s"] for _, b in r["pairs"]),
                     "pairs": r["pairs"]})  # fmt: skip
    return rows


def table(rows: list[dict[str, Any]], header: str) -> str:
    lines = [header, "",
             "| algo | policy | obs | bonus | ratio per pair (CPU) | median | median (wall) | plain steps/s | bonus steps/s | target |",
             "|---|---|---|---|---|---:|---:|---:|---:|---|"]  # fmt: skip
    for row in rows:
        target = "" if row["target"] is None else f">= {row['target']:.2f}" + (" ok" if row["ratio"] >= row["target"] else " MISSED")
        per_pair = ", ".join(f"{v:.2f}" for v in row["ratios"])
        lines.append(f"| {row['algo']} | {row['policy']} | {row['obs']} | {row['bonus']} | {per_pair} | {row['ratio']:.2f} | "
                     f"{row['wall_ratio']:.2f} | {row['plain_steps_per_s']:.0f} | {row['steps_per_s']:.0f} | {target} |")  # fmt: skip
    return "\n".join(lines)


def full_run_estimate(results: list[dict[str, Any]], args: argparse.Namespace, full: argparse.Namespace) -> float:
    """Seconds the run with ``full``'s steps and repeats would take, from this run's rates and per-run overheads."""
    total = 0.0
    warmup = args.n_envs * N_STEPS
    for r in results:
        for pair in r["pairs"]:
            for run in pair:
                overhead = run["run_s"] - run["timed_s"] - warmup / run["steps_per_s"]  # building, env start
                total += (overhead + (warmup + full.steps) / run["steps_per_s"]) * full.repeats / len(r["pairs"])
    return total


def parser(quick: bool = False) -> argparse.ArgumentParser:
    """The options; with ``quick``, ``--steps`` and ``--repeats`` default to :data:`QUICK` (given ones still win)."""
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--env", default="MiniGrid-DoorKey-8x8-v0")
    p.add_argument("--atari", metavar="ENV_ID", help="time PPO + CnnPolicy on this Atari env's stacked frames instead")
    p.add_argument("--n-envs", type=int, default=8)
    p.add_argument("--policy", nargs="+", default=["mlp", "minigrid"], choices=["mlp", "minigrid"])
    p.add_argument("--obs", nargs="+", default=["image", "flat"], choices=_common.OBS_WRAPPERS)
    p.add_argument("--steps", type=int, default=6144, help="timed env steps per run (after a one-rollout warm-up)")
    p.add_argument("--repeats", type=int, default=3, help="base/bonus pairs per bonus and configuration")
    p.add_argument("--algos", nargs="+", default=["ppo", "dqn"], choices=["ppo", "dqn"])
    p.add_argument("--bonuses", nargs="+", default=None, help=f"PPO bonuses (default: every registered one but {', '.join(SKIP)})")
    p.add_argument("--dqn-bonuses", nargs="*", default=["rnd"], help="DQN bonuses, on the first configuration only")
    p.add_argument("--threads", type=int, default=1, help="torch threads")
    p.add_argument("--quick", action="store_true", help=f"{QUICK['repeats']} pair of {QUICK['steps']} steps per bonus "
                   "(unless given); prints the estimated wall time of the same command without --quick")  # fmt: skip
    p.add_argument("--out", type=Path, default=RESULTS)
    if quick:
        p.set_defaults(**QUICK)
    return p


def main() -> None:
    args = parser(quick="--quick" in sys.argv[1:]).parse_args()
    full = parser().parse_args([a for a in sys.argv[1:] if a != "--quick"])  # what the run without --quick does
    if args.repeats < 1 or args.steps < 1:
        raise SystemExit(f"--repeats and --steps must be >= 1, got {args.repeats} and {args.steps}")
    th.set_num_threads(args.threads)
    print(f"sb3_intrinsic from {Path(si.__file__).parent}, commit {commit()}", flush=True)
    results = []
    started = time.perf_counter()
    for algo, policy, obs, bonuses in configurations(args):
        for bonus in bonuses:
            pairs = []
            for repeat in range(args.repeats):
                plain = one_run(algo, policy, obs, None, args, seed=repeat)
                with_bonus = one_run(algo, policy, obs, bonus, args, seed=repeat)
                pairs.append((plain, with_bonus))
                print(f"{algo} {policy:8s} {obs:5s} {bonus:12s} pair {repeat}: plain {plain['steps_per_s']:6.0f}, "
                      f"bonus {with_bonus['steps_per_s']:6.0f} steps/s wall; CPU ratio "
                      f"{with_bonus['steps_per_cpu_s'] / plain['steps_per_cpu_s']:.2f}", flush=True)  # fmt: skip
            results.append({"algo": algo, "policy": policy, "obs": obs, "bonus": bonus, "pairs": pairs})
    elapsed = time.perf_counter() - started

    rows = summarise(results)
    machine = (f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
               f"torch {th.__version__}, {th.get_num_threads()} torch thread(s)")  # fmt: skip
    command = "python " + " ".join(shlex.quote(a) for a in [os.path.relpath(__file__), *sys.argv[1:]])
    env = f"{args.atari} ({ATARI_STACK} stacked 84x84 frames, SB3 CnnPolicy)" if args.atari else args.env
    header = (f"`{command}` at commit {commit()}: {env}, {args.n_envs} envs (DummyVecEnv), {args.steps} timed steps "
              f"per run, {args.repeats} base/bonus pair(s) per row, {elapsed / 60:.1f} min; {machine}. Ratio: the bonus "
              f"run's steps per CPU-second over the plain run's of the same pair.")  # fmt: skip
    text = table(rows, header)
    print("\n" + text)
    estimate = full_run_estimate(results, args, full)
    print(f"\nestimated wall time of `{command.replace(' --quick', '')}` ({full.steps} steps, {full.repeats} pairs): "
          f"{estimate / 60:.1f} min at this run's rates")  # fmt: skip
    args.out.mkdir(parents=True, exist_ok=True)
    stem = "overhead" + ("_atari" if args.atari else "") + ("_quick" if args.quick else "")
    record = {"command": command, "commit": commit(), "machine": machine, "threads": th.get_num_threads(),
              "elapsed_s": elapsed, "full_run_estimate_s": estimate, "args": vars(args) | {"out": str(args.out)},
              "rows": rows}  # fmt: skip
    (args.out / f"{stem}.json").write_text(json.dumps(record, indent=1) + "\n")
    (args.out / f"{stem}.md").write_text(text + "\n")


if __name__ == "__main__":
    gym.logger.min_level = 40
    main()
