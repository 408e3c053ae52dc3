"""IntrinsicPPO (two value heads) against PPO with the same bonus added to the reward, same seeds and budget.

Both variants see the same bonus (built by name from the model's spaces), the same intrinsic normalisation (the
running std of the intrinsic return) and the same relative weight: PPO + ``IntrinsicRewardCallback`` adds
``coef * r_int`` with ``coef = int_coef / ext_coef``, and PPO normalises advantages per minibatch, so its policy
follows ``A_ext + coef * A_int`` like IntrinsicPPO's ``ext_coef * A_ext + int_coef * A_int``. What differs is
what the issue is about: one value head on the summed return against two heads, an episodic against a
non-episodic intrinsic return, and (optionally, ``--gamma-int``) a separate intrinsic discount.

    python benchmarks/intrinsic_ppo.py                                   # DoorKey-5x5 and DeepSea-12, count
    python benchmarks/intrinsic_ppo.py --tasks deepsea --bonus rnd --steps 60000 --seeds 0 1 2 3
    python benchmarks/intrinsic_ppo.py --tasks deepsea --bonus rnd --bonus-kwargs '{"batch_size": 1024}' --name rnd_b1024

Returns are those of the training episodes (``Monitor``, below any bonus: the task's own reward). Writes
``benchmarks/results/intrinsic_ppo/<name>.json.gz`` (every run: settings, final metrics and the per-episode
curve, compact JSON, gzipped), ``<name>.md`` (the table) and ``<name>.png`` (the curves);
``--report-only --name <name>`` rebuilds the last two from the first.
"""

from __future__ import annotations

import argparse
import gzip
import json
import os
import platform
import time
import warnings
from pathlib import Path
from typing import Any

import minigrid  # noqa: F401  (registers the MiniGrid envs)
import numpy as np
import torch as th
from minigrid.wrappers import ImgObsWrapper
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from stable_baselines3.common.env_util import make_vec_env

import sb3_intrinsic as si
import sb3_intrinsic.envs  # noqa: F401  (registers DeepSea)
from sb3_intrinsic.integrations.wrappers import FloatReward

RESULTS = Path(__file__).resolve().parent / "results" / "intrinsic_ppo"
MINIGRID_POLICY = dict(features_extractor_class=si.extractors.MiniGridExtractor, normalize_images=False)
TASKS: dict[str, dict[str, Any]] = {
    "doorkey": {"id": "MiniGrid-DoorKey-5x5-v0", "kind": "minigrid"},
    "doorkey6": {"id": "MiniGrid-DoorKey-6x6-v0", "kind": "minigrid"},
    "deepsea": {"id": si.envs.DEEP_SEA_ID, "kind": "deepsea"},
}
# "PPO" (no bonus) and "IntrinsicPPO-episodic" (the intrinsic return stops at episode ends) are diagnostics.
VARIANTS = ("PPO", "PPO+callback", "IntrinsicPPO", "IntrinsicPPO-episodic")
DEFAULT_VARIANTS = ["PPO+callback", "IntrinsicPPO"]


class EpisodeLog(BaseCallback):
    """Keeps ``(timestep, return, success)`` of every finished training episode (from ``Monitor``)."""

    def __init__(self) -> None:
        super().__init__()
        self.episodes: list[tuple[int, float, bool]] = []

    def _on_step(self) -> bool:
        for info in self.locals["infos"]:
            if "episode" in info:
                ret = float(info["episode"]["r"])
                self.episodes.append((self.num_timesteps, ret, ret > 0))
        return True


def make_env(task: dict[str, Any], n_envs: int, seed: int):
    if task["kind"] == "minigrid":
        return make_vec_env(task["id"], n_envs=n_envs, seed=seed, wrapper_class=lambda e: FloatReward(ImgObsWrapper(e)))
    # One action map per seed (bsuite draws one per run); the one-hot position for an MLP.
    env_kwargs = {"size": task["deepsea_size"], "mapping_seed": seed, "observation": "one_hot", "render_mode": None}
    return make_vec_env(task["id"], n_envs=n_envs, seed=seed, env_kwargs=env_kwargs)


def build(variant: str, task: dict[str, Any], env, seed: int, args: argparse.Namespace):
    minigrid_task = task["kind"] == "minigrid"
    common = dict(
        n_steps=args.n_steps, batch_size=args.batch_size, n_epochs=4, learning_rate=2.5e-4, ent_coef=0.01,
        gamma=args.gamma, gae_lambda=0.95, seed=seed,
        policy_kwargs=MINIGRID_POLICY if minigrid_task else None,
    )  # fmt: skip
    policy = "CnnPolicy" if minigrid_task else "MlpPolicy"
    if variant.startswith("IntrinsicPPO"):
        model = si.IntrinsicPPO(policy, env, bonus=args.bonus, bonus_kwargs=args.bonus_kwargs, int_coef=args.int_coef, ext_coef=args.ext_coef,
                                gamma_int=args.gamma_int, normalize_intrinsic=True,
                                episodic_intrinsic=variant.endswith("episodic"), **common)  # fmt: skip
        return model, None
    if variant == "PPO":
        return PPO(policy, env, **common), None
    callback = si.IntrinsicRewardCallback(args.bonus, bonus_kwargs=args.bonus_kwargs, coef=args.int_coef / args.ext_coef, normalize_rewards=True,
                                          gamma_int=args.gamma_int, clip_rewards=False)  # fmt: skip
    return PPO(policy, env, **common), callback


def one_run(variant: str, task_name: str, seed: int, args: argparse.Namespace) -> dict[str, Any]:
    task = {**TASKS[task_name], "deepsea_size": args.deepsea_size}
    env = make_env(task, args.n_envs, seed)
    model, bonus_callback = build(variant, task, env, seed, args)
    log = EpisodeLog()
    callbacks = CallbackList([log, bonus_callback] if bonus_callback is not None else [log])
    start = time.perf_counter()
    model.learn(args.steps, callback=callbacks)
    elapsed = time.perf_counter() - start
    env.close()
    episodes = np.array(log.episodes, dtype=np.float64).reshape(-1, 3)
    last = episodes[episodes[:, 0] > 0.9 * args.steps]  # the last 10% of the budget
    first_success = episodes[episodes[:, 2] > 0, 0]
    return {
        "variant": variant, "task": task_name, "seed": seed, "steps": args.steps,
        "seconds": elapsed, "steps_per_second": args.steps / elapsed,
        "episodes": int(len(episodes)),
        "final_return": float(last[:, 1].mean()) if len(last) else float("nan"),
        "final_success": float(last[:, 2].mean()) if len(last) else float("nan"),
        "first_success_step": int(first_success[0]) if len(first_success) else None,
        "curve": episodes[:, :2].tolist(),
    }  # fmt: skip


def binned(curve: list[list[float]], steps: int, n_bins: int = 20) -> tuple[np.ndarray, np.ndarray]:
    data = np.asarray(curve, dtype=np.float64).reshape(-1, 2)
    edges = np.linspace(0, steps, n_bins + 1)
    index = np.clip(np.digitize(data[:, 0], edges) - 1, 0, n_bins - 1)
    sums = np.bincount(index, weights=data[:, 1], minlength=n_bins)
    counts = np.bincount(index, minlength=n_bins)
    means = np.where(counts > 0, sums / np.maximum(counts, 1), np.nan)
    return (edges[1:] + edges[:-1]) / 2, means


def summarise(runs: list[dict[str, Any]], tasks: list[str]) -> str:
    lines = [
        "| task | variant | final return (last 10%) | final success | first success (step) | steps/s |",
        "|---|---|---|---|---|---|",
    ]
    for task in tasks:
        for variant in VARIANTS:
            rs = [r for r in runs if r["task"] == task and r["variant"] == variant]
            if not rs:
                continue
            ret = np.array([r["final_return"] for r in rs])
            suc = np.array([r["final_success"] for r in rs])
            first = [r["first_success_step"] for r in rs]
            found = [f for f in first if f is not None]
            first_text = f"{int(np.median(found))} median, found in {len(found)}/{len(rs)} seeds" if found else f"never (0/{len(rs)})"
            sps = np.mean([r["steps_per_second"] for r in rs])
            lines.append(
                f"| {task} | {variant} | {ret.mean():.3f} ± {ret.std():.3f} | {suc.mean():.2f} | {first_text} | {sps:.0f} |"
            )
    return "\n".join(lines)


def plot(runs: list[dict[str, Any]], tasks: list[str], steps: int, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(tasks), figsize=(5 * len(tasks), 3.6), squeeze=False)
    for ax, task in zip(axes[0], tasks):
        for variant, color in zip(VARIANTS, ("tab:gray", "tab:blue", "tab:orange", "tab:green")):
            curves = [binned(r["curve"], steps)[1] for r in runs if r["task"] == task and r["variant"] == variant]
            if not curves:
                continue
            x = binned([], steps)[0]
            stack = np.vstack(curves)
            with warnings.catch_warnings():  # a bin without a finished episode is NaN, and stays a gap
                warnings.simplefilter("ignore", RuntimeWarning)
                mean, low, high = np.nanmean(stack, axis=0), np.nanmin(stack, axis=0), np.nanmax(stack, axis=0)
            ax.plot(x, mean, color=color, label=f"{variant} (mean of {len(curves)} seeds)")
            ax.fill_between(x, low, high, color=color, alpha=0.15)
        ax.set_title(f"{task}: training episode return")
        ax.set_xlabel("env steps")
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def store_path(name: str) -> Path:
    return RESULTS / f"{name}.json.gz"


def load_store(name: str) -> dict[str, Any]:
    """``{"args": ..., "runs": [...]}`` of ``<name>.json.gz`` (or of a ``<name>.json`` written before it)."""
    path = store_path(name)
    if path.exists():
        with gzip.open(path, "rt") as f:
            return json.load(f)
    return json.loads((RESULTS / f"{name}.json").read_text())


def this_machine() -> str:
    return f"{platform.machine()} CPU, {os.cpu_count()} cores (shared), torch threads 1, Python {platform.python_version()}"


def write_store(name: str, args: dict[str, Any], runs: list[dict[str, Any]], machine: str) -> None:
    # Compact and gzipped: the per-episode curves are ~95% of the bytes and compress ~20x.
    with gzip.GzipFile(store_path(name), "wb", mtime=0) as f:  # mtime 0: the same runs give the same bytes
        f.write(json.dumps({"args": args, "machine": machine, "runs": runs}, separators=(",", ":")).encode())


def report(name: str, args: dict[str, Any], runs: list[dict[str, Any]], machine: str) -> str:
    """Write ``<name>.md`` and ``<name>.png`` from the runs; return the markdown."""
    tasks = [t for t in TASKS if any(r["task"] == t for r in runs)]
    seeds = sorted({r["seed"] for r in runs})
    variants = [v for v in VARIANTS if any(r["variant"] == v for r in runs)]
    table = summarise(runs, tasks)
    deep_sea = f"deep sea size {args['deepsea_size']}, " if "deepsea" in tasks else ""
    bonus_kwargs = f" with `{json.dumps(args['bonus_kwargs'])}`" if args.get("bonus_kwargs") else ""
    header = (f"{', '.join(variants)}; bonus `{args['bonus']}`{bonus_kwargs}, {args['steps']} env steps, "
              f"seeds {seeds}, {args['n_envs']} envs, {deep_sea}gamma {args['gamma']}, gamma_int {args['gamma_int']}, "
              f"int_coef/ext_coef {args['int_coef']}/{args['ext_coef']} (callback coef {args['int_coef'] / args['ext_coef']}). "
              f"Training-episode returns. Machine: {machine}.")  # fmt: skip
    (RESULTS / f"{name}.md").write_text(header + "\n\n" + table + "\n")
    plot(runs, tasks, args["steps"], RESULTS / f"{name}.png")
    return header + "\n\n" + table


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--tasks", nargs="+", default=["doorkey", "deepsea"], choices=sorted(TASKS))
    parser.add_argument("--variants", nargs="+", default=DEFAULT_VARIANTS, choices=VARIANTS)
    parser.add_argument("--bonus", default="count", help="registered bonus name (count, rnd, ...)")
    parser.add_argument("--bonus-kwargs", type=json.loads, default={}, metavar="JSON",
                        help="keyword arguments of the bonus, a JSON object (for example '{\"batch_size\": 1024}')")  # fmt: skip
    parser.add_argument("--steps", type=int, default=40_000, help="env steps per run")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--deepsea-size", type=int, default=12, help="random actions succeed once in 2^size episodes")
    parser.add_argument("--n-envs", type=int, default=8)
    parser.add_argument("--n-steps", type=int, default=128)
    parser.add_argument("--batch-size", type=int, default=256)
    parser.add_argument("--gamma", type=float, default=0.99, help="PPO's gamma and IntrinsicPPO's extrinsic gamma")
    parser.add_argument("--gamma-int", type=float, default=0.99)
    parser.add_argument("--int-coef", type=float, default=1.0)
    parser.add_argument("--ext-coef", type=float, default=2.0)
    parser.add_argument("--name", default=None, help="output file stem (default: <bonus>_<steps>)")
    parser.add_argument("--append", action="store_true",
                        help="add these runs to <name>.json.gz (same budget and settings; more seeds in another run)")  # fmt: skip
    parser.add_argument("--report-only", action="store_true", help="rebuild <name>.md and .png from <name>.json.gz")
    args = parser.parse_args()
    th.set_num_threads(1)

    name = args.name or f"{args.bonus}_{args.steps}"
    if args.report_only:
        saved = load_store(name)
        # Files written before the machine was stored: the project's machine, as their .md says.
        machine = saved.get("machine", "x86_64 CPU, 2 cores (shared), torch threads 1, Python 3.11.7")
        print(report(name, saved["args"], saved["runs"], machine))
        print(f"wrote {RESULTS / name}.{{md,png}}")
        return
    runs: list[dict[str, Any]] = []
    if args.append and (store_path(name).exists() or (RESULTS / f"{name}.json").exists()):
        saved = load_store(name)
        keys = ("bonus", "steps", "n_envs", "n_steps", "batch_size", "gamma", "gamma_int", "int_coef", "ext_coef", "deepsea_size", "bonus_kwargs")
        saved["args"].setdefault("bonus_kwargs", {})  # files written before --bonus-kwargs: the bonus's defaults
        changed = {k: (saved["args"][k], vars(args)[k]) for k in keys if saved["args"][k] != vars(args)[k]}
        if changed:
            raise SystemExit(f"--append needs the same settings as {name}.json.gz; differing (saved, now): {changed}")
        runs = saved["runs"]
    # Interleaved (seed, then variant) so that load from other processes hits both variants alike.
    for task in args.tasks:
        for seed in args.seeds:
            for variant in args.variants:
                run = one_run(variant, task, seed, args)
                runs = [r for r in runs if (r["task"], r["variant"], r["seed"]) != (task, variant, seed)] + [run]
                print(f"{task:8s} seed {seed} {variant:13s} final return {run['final_return']:.3f} "
                      f"success {run['final_success']:.2f} first success {run['first_success_step']} "
                      f"({run['seconds']:.0f} s)", flush=True)  # fmt: skip

    RESULTS.mkdir(parents=True, exist_ok=True)
    machine = this_machine()
    write_store(name, vars(args), runs, machine)
    print(report(name, vars(args), runs, machine))
    print(f"wrote {RESULTS / name}.{{md,json.gz,png}}")


if __name__ == "__main__":
    main()
