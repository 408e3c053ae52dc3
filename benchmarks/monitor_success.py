"""Share of a run's training episodes that reached the goal, per window of steps, from its Monitor CSVs.

The Monitor sits below the bonus, so ``r > 0`` is the task's reward: on MiniGrid, an episode that reached the goal.
Episodes of all envs are put in the order they ended (Monitor's ``t``) and their lengths summed, so a window of
``--window`` steps is counted in env steps over all envs; the last, partial window is left out. Many more episodes
than the evaluations, so it tells a policy that finds the goal by chance (a few percent on KeyCorridorS3R3) from
one that learned it. The report's training return (:func:`sb3_intrinsic.analysis.report.training_return`) reads
the same files for the last 10% of steps only.

Example::

    python benchmarks/monitor_success.py runs/ladder/KeyCorridorS3R3/variant-count__seed-*/
"""

from __future__ import annotations

import argparse
import csv
import glob


def success_by_window(run_dir: str, window: int = 100_000) -> tuple[int, list[float]]:
    """(episodes, share with ``r > 0`` in each whole window of summed episode lengths)."""
    rows = []
    for path in glob.glob(f"{run_dir}/monitor/*.monitor.csv"):
        with open(path, newline="") as fh:
            fh.readline()  # Monitor's JSON header
            rows += [(float(r["t"]), float(r["r"]), int(r["l"])) for r in csv.DictReader(fh)]
    rows.sort()
    shares, steps, edge, successes, episodes = [], 0, window, 0, 0
    for _, reward, length in rows:
        steps, successes, episodes = steps + length, successes + (reward > 0), episodes + 1
        if steps >= edge:
            shares.append(successes / episodes)
            edge, successes, episodes = edge + window, 0, 0
    return len(rows), shares


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("runs", nargs="+", help="run folders (with monitor/)")
    p.add_argument("--window", type=int, default=100_000)
    args = p.parse_args()
    for run in args.runs:
        n, shares = success_by_window(run.rstrip("/"), args.window)
        print(run.rstrip("/").split("/")[-1], n, "episodes;", " ".join(f"{s:.3f}" for s in shares))


if __name__ == "__main__":
    main()
