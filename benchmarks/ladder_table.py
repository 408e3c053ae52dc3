"""The MiniGrid ladder's table (issue 12): each rung's variants against its target, with the published figures beside.

Reads the kept run folders of each rung, ``benchmarks/results/ladder/<Task>/`` (``bash tools/keep_run_summaries.sh
runs/ladder/<Task> benchmarks/results/ladder/<Task>`` copies them from a sweep), and writes one markdown table: per
task and variant, the runs (finished of those started), IQM success at the step the target names with its 95%
bootstrap interval, the first evaluation step at which the IQM over runs reached the target's threshold (only steps
every run has reached count: :func:`sb3_intrinsic.analysis.report.steps_to_iqm_threshold`), the IQM at the budget,
and whether the target holds (plain PPO, ``bonus: none``, reads ``baseline``: the target is the bonuses'). A rung with unfinished runs says so and is judged only where every run has passed the
target's step, or where the runs there miss it even if every other run read 1.0. A variant whose bonus needs no state
key (no ``key: state``) is judged at the rung's ``keyless_by`` where one is set (DoorKey-8x8: 500k instead of 150k, as issue 12 asks of bonuses learned from observations alone).
Published figures are quoted with their step counts, as the issue lists them.

    python benchmarks/ladder_table.py                      # writes benchmarks/results/ladder/table.md
    python benchmarks/ladder_table.py --results DIR --out FILE
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sb3_intrinsic.analysis.report import (
    Run,
    bootstrap_ci,
    curve_matrix,
    discover,
    iqm,
    reaches,
    steps_to_iqm_threshold,
)

ROOT = Path(__file__).resolve().parent.parent
RESULTS = ROOT / "benchmarks" / "results" / "ladder"
SEEDS = 5  # the protocol's runs per variant: a target is judged only on all of them


@dataclass(frozen=True)
class Rung:
    task: str
    budget: int
    threshold: float
    by: int
    """The target: IQM success >= ``threshold`` by ``by`` steps (and, where ``hold`` is set, still at ``hold``)."""
    hold: int | None = None
    published: str = ""
    keyless_by: int | None = None
    """Where it differs: the step by which a bonus that needs no state key (learned from observations alone, as on
    any env) must reach ``threshold`` (issue 12: DoorKey-8x8 by 500k)."""


RUNGS = (
    Rung("DoorKey-8x8", 500_000, 0.95, 150_000, published="RLeXplore @1M: RE3 0.95, ICM 0.83, PPO 0.22; MiniGrid "
         "PositionBonus 1.00 @200k; 20-line count 1.00 @100k (3 seeds)", keyless_by=500_000),
    Rung("MultiRoom-N4-S5", 500_000, 0.95, 200_000, published="rl-zoo3 PPO 0.0 @10M; 20-line episodic count 0.92 @200k, "
         "0.98 @300k"),
    Rung("KeyCorridorS3R3", 1_000_000, 0.95, 500_000, hold=1_000_000, published="RIDE about 0.9 @about 10M; 20-line "
         "count 0.81 @1M (rebuilt here, benchmarks/twenty_line_count.py: 0.00 @1M, seed 0)"),
    Rung("DoorKey-16x16", 2_000_000, 0.9, 1_000_000, hold=2_000_000, published="RLeXplore @10M: ICM, RND 0.6; PPO 0.37; "
         "20-line count 0.29 @1M"),
    Rung("MultiRoom-N6", 2_000_000, 0.95, 1_000_000),
    Rung("KeyCorridorS4R3", 3_000_000, 0.9, 3_000_000),
    Rung("ObstructedMaze-2Dlh", 5_000_000, 0.9, 5_000_000, published="rl-zoo3 PPO 0.0 @10M"),
)  # fmt: skip


def success_at(members: list[Run], step: int) -> np.ndarray:
    """The success rates at the first evaluation at or after ``step`` (with 8 envs x 128 steps a rollout, the
    evaluation due at 150k lands at 150,528) of the runs that have reached it (empty where none has)."""
    steps, matrix = curve_matrix(members, "success_rate")
    at = np.flatnonzero(steps >= step)
    if at.size == 0:
        return np.array([])
    column = matrix[:, at[0]]
    return column[~np.isnan(column)]


def iqm_at(members: list[Run], step: int) -> tuple[float, float, float, int]:
    """IQM success [95% CI] at ``step`` (:func:`success_at`), over the runs that have reached it, and how many have."""
    column = success_at(members, step)
    if column.size == 0:
        return float("nan"), float("nan"), float("nan"), 0
    return (*bootstrap_ci(column, "iqm"), int(column.size))


def _ci(value: tuple[float, float, float, int], total: int) -> str:
    mean, low, high, n = value
    if np.isnan(mean):
        return "not reached"
    text = f"{mean:.2f} [{low:.2f}, {high:.2f}]"
    return text if n == total else f"{text} ({n} of {total} runs)"


def target_step(rung: Rung, members: list[Run]) -> int:
    """The step the variant is judged at: ``keyless_by`` for a bonus without a state key, where the rung sets one."""
    keyless = rung.keyless_by is not None and all(r.bonus not in ("", "none") and r.bonus_key != "state" for r in members)
    return rung.keyless_by if keyless else rung.by  # type: ignore[return-value]


def filled_iqm(members: list[Run], step: int, fill: float) -> float:
    """The IQM over the protocol's runs at ``step`` if every run that has not reached it yet (or not started) read
    ``fill`` there (NaN where no run has reached it): with 1.0 the most the target's step can still show, with 0.0
    the least."""
    column = success_at(members, step)
    if column.size == 0:
        return float("nan")
    return float(iqm(np.concatenate([column, np.full(max(len(members), SEEDS) - column.size, fill)])))


def verdict(rung: Rung, members: list[Run]) -> str:
    """``met``, ``missed (...)`` or ``open`` (not every run has passed the step the target names). Before the rest
    have run, a target that the runs already there miss even if every other run read 1.0 is ``missed`` (``at best``),
    and one they meet even if every other run read 0.0 is ``met`` (``at worst``)."""
    expected = max(len(members), SEEDS)
    missed, met_anyway, still_open, to_come = [], [], False, 0
    for step in [target_step(rung, members)] + ([rung.hold] if rung.hold else []):
        mean, _, _, n = iqm_at(members, step)
        if n == expected and not np.isnan(mean):
            if not reaches(mean, rung.threshold):
                missed.append(f"{mean:.2f} < {rung.threshold:g} at {step:,}")
            continue
        best, worst = filled_iqm(members, step, 1.0), filled_iqm(members, step, 0.0)
        if not np.isnan(best) and not reaches(best, rung.threshold):  # NaN: no run has reached the step
            missed.append(f"{best:.2f} < {rung.threshold:g} at {step:,}")
        elif reaches(worst, rung.threshold):
            met_anyway.append(f"{worst:.2f} >= {rung.threshold:g} at {step:,}")
        else:
            still_open = True
            continue
        to_come = max(to_come, expected - n)
    runs_to_come = f"{to_come} run{'s' if to_come != 1 else ''}"
    if missed:
        whatever = f"missed, whatever the {runs_to_come} still to come read: at best " if to_come else "missed: "
        return whatever + "; ".join(missed)
    if still_open:
        return "open"
    if met_anyway:
        return f"met, whatever the {runs_to_come} still to come read: at worst " + "; ".join(met_anyway)
    return "met"


def rung_rows(rung: Rung, results: Path) -> list[str]:
    folder = results / rung.task
    if not folder.is_dir():
        return [f"| {rung.task} | (not run) | | | | | | {rung.published} |"]
    groups: dict[str, list[Run]] = {}
    for run in discover(folder):
        groups.setdefault(run.variant, []).append(run)
    rows = []
    for variant, members in groups.items():
        expected = max(len(members), SEEDS)  # the protocol's five, or more where more ran
        finished = sum(r.finished for r in members)
        reach = steps_to_iqm_threshold(members, rung.threshold)
        reach_text = "never" if np.isnan(reach) else f"{reach:,.0f}"
        if len(members) < SEEDS:
            reach_text += f" ({len(members)} run{'s' if len(members) != 1 else ''})"
        final_step = max((r.eval_rows[-1]["timesteps"] for r in members if r.eval_rows), default=0)
        final = iqm_at(members, rung.budget) if final_step >= rung.budget else (float("nan"),) * 3 + (0,)
        by = target_step(rung, members)
        at = "" if by == rung.by else f" (at {by:,}: no state key)"
        # Plain PPO is the bonuses' baseline, not a contender: the rung's target is not asked of it.
        judged = "baseline (no target)" if all(r.bonus == "none" for r in members) else verdict(rung, members)
        rows.append(
            f"| {rung.task} | {variant} | {finished} of {expected} | {_ci(iqm_at(members, by), expected)}{at} "
            f"| {reach_text} | {_ci(final, expected)} | {judged} "
            f"| {rung.published if not rows else ''} |"  # the rung's published figures once, on its first row
        )
    return rows


def build_table(results: Path) -> str:
    lines = [
        "| task | variant | runs finished | IQM success at the target's step [95% CI] | steps to IQM >= threshold "
        "| IQM success at the budget | target | published (steps) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    targets = []
    for rung in RUNGS:
        lines += rung_rows(rung, results)
        hold = f", still at {rung.hold:,}" if rung.hold else ""
        keyless = f"; a bonus without a state key by {rung.keyless_by:,}" if rung.keyless_by else ""
        targets.append(f"- {rung.task} ({rung.budget:,} steps): IQM success >= {rung.threshold:g} by {rung.by:,}{hold}{keyless}")
    return "\n".join([*lines, "", "Targets (issue 12; 5 seeds, evaluation without the bonus, 20 episodes every 50k):", *targets])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--results", type=Path, default=RESULTS)
    parser.add_argument("--out", type=Path, default=RESULTS / "table.md")
    args = parser.parse_args()
    text = build_table(args.results)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text + "\n")
    print(text)


if __name__ == "__main__":
    main()
