"""Steps per second of PPO + RND and PPO + ICM here and in RLLTE 1.0.1 against plain SB3, in one run (issue 15).

Each group is one plain SB3 PPO run and, one after the other in this process with the same seed, a run with this
package's bonus through :class:`sb3_intrinsic.IntrinsicRewardCallback` and a run with RLLTE's module of the same
name through the SB3 callback of RLLTE's own example (``watch`` on every step, ``compute`` on the whole rollout at
its end, which also trains the module). A variant's figure is the median over ``--repeats`` groups of its steps
per CPU-second over the plain run's of the same group, the clock of ``benchmarks/overhead.py``.

What each side trains per 1,024-transition rollout (8 envs x 128 steps), every module at its defaults:

- ``rnd``: ours at its reference volume, 4 epochs over every row in mini-batches of 256 (16 optimiser steps,
  lr 1e-4); RLLTE one pass over every row in mini-batches of 256 (``update_proportion=1.0``: 4 steps, lr 1e-3).
  ``rnd_1epoch`` is ours at RLLTE's volume (``n_epochs=1``: 4 steps), so the two codes are also compared per step.
- ``icm``: both one pass in mini-batches of 256 (4 steps).

Env and policy: MiniGrid-DoorKey-8x8 behind ``FlatObsWrapper`` (RLLTE builds an MLP encoder for a vector; its
convolutional encoder expects an image of 3+ channels first, not MiniGrid's 7x7x3 grid), SB3 ``MlpPolicy``, PPO
``n_steps`` 128, batch 256, 4 epochs, 8 ``DummyVecEnv`` envs, one torch thread. RLLTE's constructor of RND (with
its default observation normalisation) first steps the envs 2,560 times with random actions; that and the warm-up
rollout are not timed. RLLTE's recipe adds the bonus to the buffer's advantages and returns after GAE (the first
trap of the project's SB3 notes); that costs the same as doing it right, and only the time is compared here.

RLLTE pins old packages (matplotlib 3.6.0, huggingface-hub 0.14.1, ...) that its reward modules do not import, so
it lives in a virtual environment of its own, installed without its pins: ``make rllte-venv`` (torch 2.13.0 from
``constraints.txt``, this package, ``rllte-core==1.0.1 --no-deps``, and the two modules its import needs), then

    .venv-rllte/bin/python benchmarks/rllte_overhead.py --repeats 3 --steps 4096

Writes ``benchmarks/results/overhead/rllte.{md,json}`` with the command, machine, versions and commit.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shlex
import statistics
import sys
import time
from importlib.metadata import version
from pathlib import Path
from typing import Any

import gymnasium as gym
import overhead  # benchmarks/overhead.py: the env, PPO settings and commit of the main overhead table
import torch as th
from stable_baselines3.common.callbacks import BaseCallback

import sb3_intrinsic as si

try:
    from rllte.xplore.reward import ICM, RND
except ImportError as error:  # a user's set-up mistake: say what to do, no traceback
    raise SystemExit(f"rllte_overhead.py: cannot import rllte.xplore.reward ({error}); run it with the interpreter of "
                     "`make rllte-venv`: .venv-rllte/bin/python benchmarks/rllte_overhead.py") from None  # fmt: skip

RLLTE_MODULES = {"rnd": RND, "icm": ICM}
#: This package's bonus of each variant, and its keywords (everything else at the bonus's defaults).
OURS: dict[str, tuple[str, dict[str, Any]]] = {
    "rnd": ("rnd", {}),
    "rnd_1epoch": ("rnd", {"n_epochs": 1}),
    "icm": ("icm", {}),
}
VARIANTS = {"rnd": ("rnd", "rnd_1epoch", "rllte_rnd"), "icm": ("icm", "rllte_icm")}
#: Ours at the training volume of each RLLTE module (the same optimiser steps per rollout).
SAME_VOLUME = {"rllte_rnd": "rnd_1epoch", "rllte_icm": "icm"}


class RLLTECallback(BaseCallback):
    """RLLTE's SB3 recipe (``examples`` of rllte 1.0.1): watch each step, compute (and train) once per rollout.

    Two changes from the example: ``next_observations`` are the rollout's observations shifted by one step with the
    last ``new_obs`` appended (the example passes the observations themselves), so RND scores what it should; and
    observations are cast to float32, which RLLTE's normaliser needs and SB3 2.x no longer stores.
    """

    def __init__(self, irs: Any):
        super().__init__()
        self.irs = irs

    def _on_step(self) -> bool:
        observations = self.locals["obs_tensor"]
        actions = th.as_tensor(self.locals["actions"])
        rewards = th.as_tensor(self.locals["rewards"])
        dones = th.as_tensor(self.locals["dones"])
        self.irs.watch(observations, actions, rewards, dones, dones, th.as_tensor(self.locals["new_obs"]))
        return True

    def _on_rollout_end(self) -> None:
        buffer = self.model.rollout_buffer
        # float32: SB3 2.x keeps observations in the space's dtype (uint8 here), RLLTE's normaliser needs floats
        obs = th.as_tensor(buffer.observations, dtype=th.float32)
        next_obs = th.cat([obs[1:], th.as_tensor(self.locals["new_obs"], dtype=th.float32)[None]])
        dones = th.as_tensor(buffer.episode_starts)
        samples = dict(observations=obs, actions=th.as_tensor(buffer.actions), rewards=th.as_tensor(buffer.rewards),
                       terminateds=dones, truncateds=dones, next_observations=next_obs)  # fmt: skip
        intrinsic = self.irs.compute(samples=samples).cpu().numpy()
        buffer.advantages += intrinsic
        buffer.returns += intrinsic


def one_run(variant: str | None, args: argparse.Namespace, seed: int) -> dict[str, float]:
    """Steps per second (wall and CPU) of one timed ``learn`` after an untimed one-rollout warm-up."""
    env = overhead.make_env(args.env, "flat", args.n_envs, seed)
    model = overhead.build("ppo", "mlp", env, seed)
    callback: BaseCallback | None = None
    if variant is not None and variant.startswith("rllte_"):
        # beta 0.01 = the coef of ours; RLLTE's own defaults otherwise (device CPU, its normalisers).
        callback = RLLTECallback(RLLTE_MODULES[variant.removeprefix("rllte_")](env, device="cpu", beta=0.01))
    elif variant is not None:
        name, kwargs = OURS[variant]
        callback = si.IntrinsicRewardCallback(
            name, coef=0.01, normalize_rewards=False, clip_rewards=False, bonus_kwargs=kwargs
        )
    model.learn(args.n_envs * overhead.N_STEPS, callback=callback)
    start, start_cpu = time.perf_counter(), time.process_time()
    model.learn(args.steps, callback=callback, reset_num_timesteps=False)
    wall, cpu = time.perf_counter() - start, time.process_time() - start_cpu
    env.close()
    return {"steps_per_s": args.steps / wall, "steps_per_cpu_s": args.steps / cpu}


def cpu_ratio(group: dict[str, dict[str, float]], variant: str, over: str = "plain") -> float:
    """``variant``'s steps per CPU-second over ``over``'s in one group."""
    return group[variant]["steps_per_cpu_s"] / group[over]["steps_per_cpu_s"]


def summarise(groups: dict[str, list[dict[str, dict[str, float]]]]) -> list[dict[str, Any]]:
    """Per variant: its ratio to plain SB3 in each group and their median, the median of ours (the bonus at its
    defaults) over this variant in the same groups, and for RLLTE's rows ours at RLLTE's volume over RLLTE's."""
    rows = []
    for bonus, runs in groups.items():
        for variant in VARIANTS[bonus]:
            ratios = [cpu_ratio(g, variant) for g in runs]
            twin = SAME_VOLUME.get(variant)
            rows.append({"bonus": bonus, "variant": variant, "ratios": ratios, "ratio": statistics.median(ratios),
                         "ours_over_variant": statistics.median(cpu_ratio(g, bonus, over=variant) for g in runs),
                         "same_volume_over_rllte": None if twin is None else statistics.median(cpu_ratio(g, twin, over=variant) for g in runs),
                         "steps_per_s": statistics.median(g[variant]["steps_per_s"] for g in runs),
                         "plain_steps_per_s": statistics.median(g["plain"]["steps_per_s"] for g in runs)})  # fmt: skip
    return rows


def table(rows: list[dict[str, Any]], header: str) -> str:
    lines = [header, "", "| bonus | variant | ratio to plain SB3 per group (CPU) | median | ours at defaults / variant | "
             "ours at RLLTE's volume / RLLTE | plain steps/s | variant steps/s |", "|---|---|---|---:|---:|---:|---:|---:|"]  # fmt: skip
    for row in rows:
        per_group = ", ".join(f"{v:.2f}" for v in row["ratios"])
        same = "" if row["same_volume_over_rllte"] is None else f"{row['same_volume_over_rllte']:.2f}"
        lines.append(f"| {row['bonus']} | {row['variant']} | {per_group} | {row['ratio']:.2f} | "
                     f"{row['ours_over_variant']:.2f} | {same} | {row['plain_steps_per_s']:.0f} | {row['steps_per_s']:.0f} |")  # fmt: skip
    return "\n".join(lines)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--env", default="MiniGrid-DoorKey-8x8-v0")
    p.add_argument("--n-envs", type=int, default=8)
    p.add_argument("--steps", type=int, default=4096, help="timed env steps per run (after a one-rollout warm-up)")
    p.add_argument("--repeats", type=int, default=3, help="groups (plain, ours, RLLTE's) per bonus")
    p.add_argument("--bonuses", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    p.add_argument("--out", type=Path, default=overhead.RESULTS)
    p.add_argument("--report-only", action="store_true", help="rebuild <out>/rllte.{md,json} from rllte.json's groups, no runs")
    args = p.parse_args()
    if args.report_only:
        record = json.loads((args.out / "rllte.json").read_text())
        write(args.out, record | {"rows": summarise(record["groups"])})
        return
    if args.repeats < 1 or args.steps < 1:
        raise SystemExit(f"--repeats and --steps must be >= 1, got {args.repeats} and {args.steps}")
    th.set_num_threads(1)
    print(
        f"sb3_intrinsic from {Path(si.__file__).parent}, commit {overhead.commit()}, rllte-core {version('rllte-core')}",
        flush=True,
    )
    started = time.perf_counter()
    groups: dict[str, list[dict[str, dict[str, float]]]] = {}
    for bonus in args.bonuses:
        groups[bonus] = []
        for repeat in range(args.repeats):
            group = {"plain": one_run(None, args, seed=repeat)}
            for variant in VARIANTS[bonus]:
                group[variant] = one_run(variant, args, seed=repeat)
            groups[bonus].append(group)
            ratios = ", ".join(f"{v} {cpu_ratio(group, v):.2f}" for v in VARIANTS[bonus])
            print(
                f"{bonus} group {repeat}: plain {group['plain']['steps_per_s']:.0f} steps/s wall; CPU ratios {ratios}",
                flush=True,
            )
    elapsed = time.perf_counter() - started
    machine = (f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
               f"torch {th.__version__}, 1 torch thread, rllte-core {version('rllte-core')}, "
               f"stable-baselines3 {version('stable_baselines3')}")  # fmt: skip
    command = "python " + " ".join(shlex.quote(a) for a in [os.path.relpath(__file__), *sys.argv[1:]])
    record = {"command": command, "commit": overhead.commit(), "machine": machine, "elapsed_s": elapsed,
              "args": vars(args) | {"out": str(args.out)}, "rows": summarise(groups), "groups": groups}  # fmt: skip
    write(args.out, record)


def write(out: Path, record: dict[str, Any]) -> None:
    """Print the table of ``record`` and write it to ``out/rllte.md``, the record to ``out/rllte.json``."""
    a = record["args"]
    header = (f"`{record['command']}` at commit {record['commit']}: {a['env']}, FlatObsWrapper + MlpPolicy, {a['n_envs']} "
              f"envs (DummyVecEnv), {a['steps']} timed steps per run, {a['repeats']} group(s) per bonus, "
              f"{record['elapsed_s'] / 60:.1f} min; {record['machine']}. Ratio: the variant's steps per CPU-second over "
              "the plain run's of the same group.")  # fmt: skip
    text = table(record["rows"], header)
    print("\n" + text)
    out.mkdir(parents=True, exist_ok=True)
    (out / "rllte.json").write_text(json.dumps(record, indent=1) + "\n")
    (out / "rllte.md").write_text(text + "\n")

if __name__ == "__main__":
    gym.logger.min_level = 40
    main()
