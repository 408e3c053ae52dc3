"""tools/keep_run_summaries.sh: keeping a sweep's new runs keeps the rows and folders of the runs kept before them."""

from __future__ import annotations

import csv
import os
import subprocess
import sys
from pathlib import Path

REPO = next(p for p in Path(__file__).resolve().parents if (p / "tools" / "keep_run_summaries.sh").is_file())
FIELDS = ["name", "status", "seed", "final_success_rate", "steps"]


def write_csv(path: Path, rows: list[dict[str, str]]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=FIELDS, lineterminator="\n")
        writer.writeheader()
        writer.writerows(rows)


def read_csv(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def row(seed: int, status: str, success: str = "", steps: str = "") -> dict[str, str]:
    return {"name": f"variant-count__seed-{seed}", "status": status, "seed": str(seed),
            "final_success_rate": success, "steps": steps}  # fmt: skip


def keep(src: Path, dst: Path) -> str:
    done = subprocess.run(["bash", str(REPO / "tools" / "keep_run_summaries.sh"), str(src), str(dst)],
                          capture_output=True, text=True, env={"PYTHON": sys.executable, "PATH": "/usr/bin:/bin"})  # fmt: skip
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_a_worktree_with_only_new_runs_does_not_erase_the_rows_kept_before(tmp_path: Path) -> None:
    src, dst = tmp_path / "runs" / "Task", tmp_path / "kept" / "Task"
    # Kept by an earlier session: seed 0 finished (its folder kept); seeds 1 and 2 not run there.
    write_csv(dst / "summary.csv", [row(0, "finished", "0.5", "1000"), row(1, "not run"), row(2, "not run")])
    (dst / "variant-count__seed-0").mkdir()
    (dst / "variant-count__seed-0" / "summary.json").write_text('{"status": "finished"}')
    # This worktree ran seed 1 to its end and seed 2 to a checkpoint at 500; seed 0 is not in its runs/.
    write_csv(
        src / "summary.csv", [row(0, "not run"), row(1, "finished", "0.75", "1000"), row(2, "unfinished", "", "500")]
    )
    for seed, files in ((1, ["eval.csv", "summary.json", "config.yaml"]), (2, ["eval.csv", "config.yaml"])):
        for name in files:
            (src / f"variant-count__seed-{seed}").mkdir(exist_ok=True)
            (src / f"variant-count__seed-{seed}" / name).write_text("x")

    out = keep(src, dst)

    rows = read_csv(dst / "summary.csv")
    assert [(r["seed"], r["status"], r["final_success_rate"], r["steps"]) for r in rows] == [
        ("0", "finished", "0.5", "1000"),  # the earlier session's finished row survives the new "not run"
        ("1", "finished", "0.75", "1000"),  # the new finished row replaces the old "not run"
        ("2", "unfinished", "", "500"),  # neither finished: the sweep's newer row
    ]
    umask = os.umask(0)
    os.umask(umask)
    assert (dst / "summary.csv").stat().st_mode & 0o777 == 0o666 & ~umask  # a plain file's mode, not a temp file's 0600
    assert (dst / "variant-count__seed-0" / "summary.json").is_file()
    assert sorted(p.name for p in (dst / "variant-count__seed-1").iterdir()) == [
        "config.yaml",
        "eval.csv",
        "summary.json",
    ]
    assert not (dst / "variant-count__seed-2").exists()  # unfinished: no half curve kept
    assert "left out (unfinished): variant-count__seed-2" in out
    assert "kept 2 finished runs" in out


def test_a_new_finished_row_replaces_an_old_finished_one_and_a_first_keep_copies_the_sweep(tmp_path: Path) -> None:
    src, dst = tmp_path / "runs" / "Task", tmp_path / "kept" / "Task"
    write_csv(src / "summary.csv", [row(0, "finished", "1.0", "2000"), row(1, "failed")])
    keep(src, dst)  # no kept file yet: the sweep's rows as they are
    assert [(r["seed"], r["status"]) for r in read_csv(dst / "summary.csv")] == [("0", "finished"), ("1", "failed")]
    # A rerun of seed 0 (for example a longer budget) that finished again: the newer row wins; a point only the kept
    # file lists (a grid entry removed since) stays, after the sweep's rows.
    write_csv(
        dst / "summary.csv", [row(0, "finished", "1.0", "2000"), row(1, "failed"), row(9, "finished", "0.1", "5")]
    )
    write_csv(src / "summary.csv", [row(0, "finished", "0.9", "3000"), row(1, "finished", "0.2", "2000")])
    keep(src, dst)
    assert [(r["seed"], r["final_success_rate"], r["steps"]) for r in read_csv(dst / "summary.csv")] == [
        ("0", "0.9", "3000"), ("1", "0.2", "2000"), ("9", "0.1", "5")]  # fmt: skip


def test_a_file_that_is_not_a_summary_stops_the_keep_with_one_line_and_changes_nothing(tmp_path: Path) -> None:
    src, dst = tmp_path / "runs" / "Task", tmp_path / "kept" / "Task"
    write_csv(dst / "summary.csv", [row(0, "finished", "0.5", "1000")])
    before = (dst / "summary.csv").read_text()
    src.mkdir(parents=True)
    (src / "summary.csv").write_text("timesteps,success_rate\n50176,0.2\n")  # an eval.csv by mistake
    done = subprocess.run(
        ["bash", str(REPO / "tools" / "keep_run_summaries.sh"), str(src), str(dst)],
        capture_output=True, text=True, env={"PYTHON": sys.executable, "PATH": "/usr/bin:/bin"},
    )  # fmt: skip
    assert done.returncode != 0
    assert (
        done.stderr.strip()
        == f"{src / 'summary.csv'}: no 'name' column (header ['timesteps', 'success_rate']); is it a sweep's summary.csv?"
    )
    assert (dst / "summary.csv").read_text() == before
    assert sorted(p.name for p in dst.iterdir()) == ["summary.csv"]  # no temporary file left beside it
