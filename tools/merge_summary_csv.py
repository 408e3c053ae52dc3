"""Merge a sweep's ``summary.csv`` into the kept copy of it, row by row, so that keeping a piece keeps the rest.

A sweep writes one row per point of its grid, read from the run folders it can see. Run in a fresh worktree that
holds only this session's runs, it marks every run kept by an earlier session "not run"; copied over the kept file,
that would erase those rows. Merged here, a point's row is the newest *finished* one (the sweep's if it finished
there, else the kept one if that finished), and otherwise the sweep's own (unfinished, failed, not run):

    python tools/merge_summary_csv.py runs/ladder/DoorKey-16x16/summary.csv benchmarks/results/ladder/DoorKey-16x16/summary.csv

Run with the project's Python (``tools/keep_run_summaries.sh`` uses ``.venv/bin/python``, or ``$PYTHON``): the file is
written with ``sb3_intrinsic.runs.atomic_write_text``, the writer every run file goes through.
"""

from __future__ import annotations

import csv
import io
import os
import sys
from pathlib import Path

sys.path.insert(
    0, str(Path(__file__).resolve().parents[1])
)  # the checkout's package, as tools/check_layers.py reads it
from sb3_intrinsic.runs import atomic_write_text  # noqa: E402


def read_rows(path: str) -> tuple[list[str], list[dict[str, str]]]:
    if not os.path.exists(path):
        return [], []
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        return list(reader.fieldnames or []), list(reader)


def merge_rows(kept: list[dict[str, str]], new: list[dict[str, str]]) -> list[dict[str, str]]:
    """The new rows' order, then the points only the kept file has; a finished row wins over any other."""
    kept_by_name = {row["name"]: row for row in kept}
    merged = []
    for row in new:
        old = kept_by_name.pop(row["name"], None)
        finished_before = old is not None and old.get("status") == "finished"
        merged.append(old if finished_before and row.get("status") != "finished" else row)
    return merged + list(kept_by_name.values())


def merge_file(new_path: str, kept_path: str) -> list[dict[str, str]]:
    new_fields, new = read_rows(new_path)
    kept_fields, kept = read_rows(kept_path)
    if "name" not in new_fields or (kept_fields and "name" not in kept_fields):
        path, header = (new_path, new_fields) if "name" not in new_fields else (kept_path, kept_fields)
        raise ValueError(f"{path}: no 'name' column (header {header}); is it a sweep's summary.csv?")
    fields = new_fields + [f for f in kept_fields if f not in new_fields]
    rows = merge_rows(kept, new)
    buffer = io.StringIO()  # the whole file first, then one atomic write: an interruption leaves the old file whole
    writer = csv.DictWriter(buffer, fieldnames=fields, lineterminator="\n")
    writer.writeheader()
    writer.writerows({k: row.get(k, "") for k in fields} for row in rows)
    atomic_write_text(kept_path, buffer.getvalue())
    return rows


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print("usage: python tools/merge_summary_csv.py NEW_SUMMARY.csv KEPT_SUMMARY.csv", file=sys.stderr)
        return 2
    if not os.path.isfile(argv[0]):
        print(f"{argv[0]}: no such file (the sweep writes summary.csv when it ends)", file=sys.stderr)
        return 2
    try:
        rows = merge_file(argv[0], argv[1])
    except ValueError as exc:
        print(exc, file=sys.stderr)
        return 2
    finished = sum(row.get("status") == "finished" for row in rows)
    print(f"{argv[1]}: {len(rows)} rows, {finished} finished")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
