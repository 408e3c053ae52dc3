"""Every bonus after a stretch of one repeated observation (issue 13, item 9): fresh vs after-constant rewards.

Each bonus (the small test settings of ``tests/bonus_cases.py``) first computes its rewards on an ordinary batch
(64 uniform transitions of a 4-dim box) as a fresh bonus; a second, identical bonus then computes and updates on
``--updates`` batches whose observations are all 0.3, and computes the same ordinary batch. A normaliser or
running mean that collapses on the constant stream shows as a large ratio. Writes ``table.md`` and
``table.json`` under ``--out``.

Example::

    python benchmarks/constant_stream.py --updates 150
"""

from __future__ import annotations

import argparse
import json
import os
import sys

import torch as th

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))  # tests/bonus_cases.py holds the settings
from tests.bonus_cases import NAMES, box_batch, small_bonus  # noqa: E402


def measure(name: str, updates: int) -> dict[str, float]:
    ordinary = box_batch(64, seed=7)
    fresh = small_bonus(name).compute(ordinary)
    bonus = small_bonus(name)
    constant = box_batch(64)
    constant.observations[:] = 0.3
    constant.next_observations[:] = 0.3
    for _ in range(updates):
        bonus.compute(constant)
        bonus.update(constant)
    after = bonus.compute(ordinary)
    return {"fresh_max": float(fresh.max()), "fresh_mean": float(fresh.mean()),
            "after_max": float(after.max()), "after_mean": float(after.mean())}  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--updates", type=int, default=150)
    parser.add_argument("--bonuses", nargs="*", default=NAMES)
    parser.add_argument("--out", default=os.path.join(os.path.dirname(__file__), "results", "constant_stream"))
    args = parser.parse_args()
    th.set_num_threads(1)
    os.makedirs(args.out, exist_ok=True)
    rows = {name: measure(name, args.updates) for name in args.bonuses}
    lines = [f"# Fresh vs after {args.updates} updates on one repeated observation (`benchmarks/constant_stream.py`)",
             "", "| bonus | fresh max | fresh mean | after max | after mean | after max / fresh max |",
             "|---|---|---|---|---|---|"]  # fmt: skip
    for name, r in rows.items():
        ratio = r["after_max"] / r["fresh_max"] if r["fresh_max"] > 0 else float("nan")
        lines.append(f"| {name} | {r['fresh_max']:.4g} | {r['fresh_mean']:.4g} | {r['after_max']:.4g} | "
                     f"{r['after_mean']:.4g} | {ratio:.3g} |")  # fmt: skip
    with open(os.path.join(args.out, "table.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    with open(os.path.join(args.out, "table.json"), "w") as f:
        json.dump({"updates": args.updates, "bonuses": rows}, f, indent=1)
    print("\n".join(lines))


if __name__ == "__main__":
    main()
