"""Training steps per second of the MiniGrid policy candidates (issue 11's "a baseline worth beating"), side by side.

The policy sweep (``configs/sweeps/baseline_doorkey8x8_count_state.yaml``) measures success at equal steps; this
measures what a step costs. Each variant is a config (the base file plus dotted overrides, as the sweep's variants),
built by the CLI's own code (``sb3_intrinsic.experiments.envs_factory``), trained for ``--steps`` steps without
evaluation, the variants interleaved ``--repeats`` times in one process so that load from other processes hits
each alike; the figure is the median over repeats, of wall time and of this process's CPU time (one torch thread).

    python benchmarks/policy_throughput.py                      # DoorKey-8x8, 3 repeats of 16,384 steps
    python benchmarks/policy_throughput.py --steps 4096 --repeats 1 --out /tmp/pt   # a quick check

Writes ``<out>/policy_throughput.json`` and ``policy_throughput.md``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

import torch as th

from sb3_intrinsic.experiments.config import load_config
from sb3_intrinsic.experiments.envs_factory import build_model, intrinsic_callback, make_env

ROOT = Path(__file__).resolve().parent.parent
BASE = ROOT / "configs" / "doorkey8x8_count_state.yaml"
# The policy sweep's variants (its file says why each); both with the state count the sweep trains.
VARIANTS = {
    "flat_mlp": [],
    "image_extractor": [
        "env.minigrid_obs=image", "algo.kwargs.batch_size=256", "algo.kwargs.n_epochs=4", "algo.kwargs.learning_rate=7.0e-4",
    ],
    "flat_mlp_4epochs_batch256": ["algo.kwargs.batch_size=256", "algo.kwargs.n_epochs=4"],
    "flat_mlp_per_tensor_adam": ["algo.fused_adam=false"],  # SB3's own Adam: what fused_adam saves
}  # fmt: skip


def train_once(base: Path, overrides: list[str], steps: int, seed: int) -> dict[str, float]:
    config = load_config(base, [*overrides, f"train.seed={seed}", "logging.tensorboard=false", "logging.progress_bar=false"])
    env = make_env(config.env, seed=seed)
    model = build_model(config, env)
    callback = intrinsic_callback(config)
    wall, cpu = time.perf_counter(), time.process_time()
    model.learn(total_timesteps=steps, callback=callback)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    env.close()
    return {"steps": int(model.num_timesteps), "wall_s": wall, "cpu_s": cpu}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--base", type=Path, default=BASE)
    p.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    p.add_argument("--steps", type=int, default=16384)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "results" / "baseline" / "policy_throughput")
    args = p.parse_args()
    th.set_num_threads(1)
    records: dict[str, list[dict[str, float]]] = {v: [] for v in args.variants}
    for repeat in range(args.repeats):
        for variant in args.variants:
            r = train_once(args.base, VARIANTS[variant], args.steps, seed=repeat)
            records[variant].append(r)
            print(f"repeat {repeat} {variant}: {r['steps'] / r['wall_s']:.0f} steps/s wall, {r['steps'] / r['cpu_s']:.0f} per CPU s", flush=True)
    rows = {}
    for variant, rs in records.items():
        rows[variant] = {
            "steps_per_wall_s": statistics.median(r["steps"] / r["wall_s"] for r in rs),
            "steps_per_cpu_s": statistics.median(r["steps"] / r["cpu_s"] for r in rs),
            "runs": rs,
        }
    first = args.variants[0]
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True).stdout.strip()
    meta = {"command": "python benchmarks/policy_throughput.py " + " ".join(sys.argv[1:]), "commit": commit,
            "machine": f"{platform.machine()}, {os.cpu_count()} CPUs, torch {th.__version__}, 1 torch thread",
            "base": str(args.base.relative_to(ROOT)) if args.base.is_relative_to(ROOT) else str(args.base),
            "steps": args.steps, "repeats": args.repeats, "load_average_at_end": os.getloadavg()}  # fmt: skip
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "policy_throughput.json").write_text(json.dumps({"meta": meta, "variants": rows}, indent=1) + "\n")
    lines = [f"# Training throughput of the MiniGrid policy candidates ({args.steps} steps x {args.repeats} repeats, interleaved)", "",
             f"`{meta['command']}` at commit {commit}; {meta['machine']}; base `{meta['base']}` (state count on); "
             f"load average at the end {meta['load_average_at_end'][0]:.2f}.", "",
             "| variant | overrides | steps/s (wall, median) | steps per CPU s (median) | ratio to " + first + " (CPU) |",
             "|---|---|---|---|---|"]  # fmt: skip
    for variant, row in rows.items():
        ratio = row["steps_per_cpu_s"] / rows[first]["steps_per_cpu_s"]
        lines.append(f"| {variant} | {', '.join(VARIANTS[variant]) or '(the base)'} | {row['steps_per_wall_s']:.0f} "
                     f"| {row['steps_per_cpu_s']:.0f} | {ratio:.2f} |")  # fmt: skip
    (args.out / "policy_throughput.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
