"""benchmarks/ladder_table.py: a rung's target judged on five seeds, by hand-worked IQMs of fake run folders."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import yaml

from tests.analysis.test_report import fake_run

REPO = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("ladder_table", REPO / "benchmarks" / "ladder_table.py")
ladder_table = importlib.util.module_from_spec(spec)
sys.modules["ladder_table"] = ladder_table  # dataclasses look their module up there
spec.loader.exec_module(ladder_table)  # type: ignore[union-attr]

RUNG = ladder_table.Rung("Toy", budget=3072, threshold=0.95, by=2048)


def _runs(root: Path, finals: list[tuple[float, float]], variant: str = "count", bonus: str = "count") -> list:
    """One run per ``(success at 2048, success at 3072)``; evaluations land 512 steps late, as 8 envs x 128 do."""
    for seed, (mid, end) in enumerate(finals):
        fake_run(root, f"{variant}{seed}", variant, seed, [(1024 + 512, 0.0, 0.0), (2048 + 512, mid, mid), (3072 + 512, end, end)], bonus=bonus)
    return ladder_table.discover(root)


def test_a_target_is_open_until_enough_runs_have_passed_its_step(tmp_path: Path) -> None:
    # Three runs of five, all at 1.0: not judged. Two at 0.0 would give sorted 0, 0, 1, 1, 1, IQM mean(0, 1, 1) = 0.667.
    members = _runs(tmp_path, [(1.0, 1.0)] * 3)
    assert ladder_table.verdict(RUNG, members) == "open"


def test_met_and_missed_by_the_iqm_at_the_target_step(tmp_path: Path) -> None:
    # At 2048: 1.0, 1.0, 1.0, 0.9, 0.0 -> the IQM drops one run at each end (n // 4 = 1): mean(0.9, 1.0, 1.0) = 0.967.
    members = _runs(tmp_path / "a", [(1.0, 1.0), (1.0, 1.0), (1.0, 1.0), (0.9, 1.0), (0.0, 1.0)])
    assert ladder_table.verdict(RUNG, members) == "met"
    mean, _, _, n = ladder_table.iqm_at(members, 2048)
    assert n == 5 and abs(mean - (0.9 + 1.0 + 1.0) / 3) < 1e-12
    # 1.0, 1.0, 0.9, 0.9, 0.0: IQM mean(0.9, 0.9, 1.0) = 0.933 < 0.95; a hold step is judged as well.
    members = _runs(tmp_path / "b", [(1.0, 1.0), (1.0, 0.0), (0.9, 1.0), (0.9, 1.0), (0.0, 1.0)])
    assert ladder_table.verdict(RUNG, members) == "missed: 0.93 < 0.95 at 2,048"
    hold = ladder_table.Rung("Toy", budget=3072, threshold=0.95, by=2048, hold=3072)
    members = _runs(tmp_path / "c", [(1.0, 1.0), (1.0, 0.0), (1.0, 0.0), (1.0, 1.0), (1.0, 1.0)])
    # At 3072: 1, 0, 0, 1, 1 -> sorted 0, 0, 1, 1, 1, IQM mean(0, 1, 1) = 0.667.
    assert ladder_table.verdict(hold, members) == "missed: 0.67 < 0.95 at 3,072"


def test_the_table_lists_every_rung_and_marks_the_ones_not_run(tmp_path: Path) -> None:
    _runs(tmp_path / "DoorKey-8x8", [(1.0, 1.0)] * 2)
    text = ladder_table.build_table(tmp_path)
    rows = [line for line in text.splitlines() if line.startswith("| ") and not line.startswith("| task")]
    assert [r.split(" | ")[0][2:] for r in rows] == [r.task for r in ladder_table.RUNGS]
    doorkey = rows[0].split(" | ")
    assert doorkey[1:3] == ["count", "2 of 5"] and doorkey[6] == "open"  # 2 runs of the 5 the protocol runs
    assert all("(not run)" in r for r in rows[1:])
    # Plain PPO beside it is the baseline: no target of its own, though its runs (0.0 at 2048) would miss it.
    _runs(tmp_path / "DoorKey-8x8" / "plain", [(0.0, 0.0)] * 5, variant="none", bonus="none")
    rows = {r.split(" | ")[1]: r.split(" | ") for r in ladder_table.build_table(tmp_path).splitlines() if r.startswith("| DoorKey-8x8")}
    assert (rows["count"][6], rows["none"][2], rows["none"][6]) == ("open", "5 of 5", "baseline (no target)")


def test_a_bonus_without_a_state_key_is_judged_at_its_own_step(tmp_path: Path) -> None:
    # Issue 12: on DoorKey-8x8 a bonus learned from observations alone has until 500k, a state count until 150k.
    rung = ladder_table.Rung("Toy", budget=3072, threshold=0.95, by=2048, keyless_by=3072)
    curves = [(0.0, 1.0)] * 5  # nothing at 2048, every run solved at 3072
    ngu = _runs(tmp_path / "ngu", curves, variant="ngu")
    for run in ngu:  # fake_run names the bonus "count"; these are NGU, no key
        (run.path / "config.yaml").write_text(yaml.safe_dump({"env": {"id": "Toy-v0"}, "bonus": {"name": "ngu"}, "train": {"seed": run.seed}}))
    ngu = ladder_table.discover(tmp_path / "ngu")
    assert ladder_table.target_step(rung, ngu) == 3072 and ladder_table.verdict(rung, ngu) == "met"
    state = _runs(tmp_path / "state", curves)
    for run in state:  # the same curves from a count on MiniGrid's state: judged at 2048
        (run.path / "config.yaml").write_text(yaml.safe_dump(
            {"env": {"id": "Toy-v0"}, "bonus": {"name": "count", "kwargs": {"key": "state"}}, "train": {"seed": run.seed}}))
    state = ladder_table.discover(tmp_path / "state")
    assert ladder_table.verdict(rung, state) == "missed: 0.00 < 0.95 at 2,048"
    view = _runs(tmp_path / "view", curves)  # a count of the observation needs no state key either
    assert ladder_table.target_step(rung, view) == 3072
    assert ladder_table.target_step(ladder_table.Rung("Toy", 3072, 0.95, 2048), ngu) == 2048  # no keyless_by: one target


def test_a_target_the_finished_runs_already_miss_is_missed_before_the_rest_run(tmp_path: Path) -> None:
    # Two of five runs at 2048: 0.05 and 0.35. Even if the three to come read 1.0 there, sorted 0.05, 0.35, 1, 1, 1
    # has IQM mean(0.35, 1, 1) = 0.783 < 0.95: missed, whatever they read.
    members = _runs(tmp_path / "a", [(0.05, 1.0), (0.35, 1.0)])
    assert ladder_table.filled_iqm(members, 2048, 1.0) == (0.35 + 1.0 + 1.0) / 3
    assert ladder_table.verdict(RUNG, members) == "missed, whatever the 3 runs still to come read: at best 0.78 < 0.95 at 2,048"
    # 0.9 and 1.0 with three to come: at best mean(1, 1, 1) = 1.0 >= 0.95, so it is still open.
    assert ladder_table.verdict(RUNG, _runs(tmp_path / "b", [(0.9, 1.0), (1.0, 1.0)])) == "open"
    # A hold step already missed decides, though the first step could still be met: at 3072, 0.0, 0.0, 0.0 and two
    # to come at 1.0 -> sorted 0, 0, 0, 1, 1, IQM mean(0, 0, 1) = 0.333.
    hold = ladder_table.Rung("Toy", budget=3072, threshold=0.95, by=2048, hold=3072)
    members = _runs(tmp_path / "c", [(1.0, 0.0)] * 3)
    assert ladder_table.verdict(hold, members) == "missed, whatever the 2 runs still to come read: at best 0.33 < 0.95 at 3,072"


def test_a_target_the_finished_runs_already_meet_is_met_before_the_rest_run(tmp_path: Path) -> None:
    # Four of five runs at 2048: 1.0, 1.0, 1.0, 0.9. Even if the fifth read 0.0 there, sorted 0, 0.9, 1, 1, 1 has IQM
    # mean(0.9, 1, 1) = 0.967 >= 0.95: met, whatever it reads.
    members = _runs(tmp_path / "a", [(1.0, 1.0), (1.0, 1.0), (1.0, 1.0), (0.9, 1.0)])
    assert abs(ladder_table.filled_iqm(members, 2048, 0.0) - (0.9 + 1.0 + 1.0) / 3) < 1e-12
    assert ladder_table.verdict(RUNG, members) == "met, whatever the 1 run still to come read: at worst 0.97 >= 0.95 at 2,048"
    # 1.0, 1.0, 0.9, 0.9 and one to come: at worst mean(0.9, 0.9, 1) = 0.933, at best mean(0.9, 1, 1) = 0.967: open.
    assert ladder_table.verdict(RUNG, _runs(tmp_path / "b", [(1.0, 1.0), (1.0, 1.0), (0.9, 1.0), (0.9, 1.0)])) == "open"
    # With a hold step, both must be met at worst: at 3072 the four read 1, 1, 1, 0 -> at worst 0, 0, 1, 1, 1: open.
    hold = ladder_table.Rung("Toy", budget=3072, threshold=0.95, by=2048, hold=3072)
    assert ladder_table.verdict(hold, _runs(tmp_path / "d", [(1.0, 1.0), (1.0, 1.0), (1.0, 1.0), (1.0, 0.0)])) == "open"
    members = _runs(tmp_path / "e", [(1.0, 1.0)] * 4)
    assert ladder_table.verdict(hold, members) == (
        "met, whatever the 1 run still to come read: at worst 1.00 >= 0.95 at 2,048; 1.00 >= 0.95 at 3,072"
    )


def test_an_iqm_a_hair_below_the_threshold_by_rounding_meets_it(tmp_path: Path) -> None:
    # 0.65 and four at 0.95: IQM mean(0.95, 0.95, 0.95) = 0.95, summed by numpy to 0.9499999999999998: met.
    members = _runs(tmp_path / "a", [(0.65, 1.0)] + [(0.95, 1.0)] * 4)
    assert float(ladder_table.iqm_at(members, 2048)[0]) < 0.95 and ladder_table.verdict(RUNG, members) == "met"
    # The same with one run to come (it could read 0.0): at worst mean(0.95, 0.95, 0.95), met whatever it reads.
    members = _runs(tmp_path / "b", [(0.95, 1.0)] * 4)
    assert ladder_table.verdict(RUNG, members) == "met, whatever the 1 run still to come read: at worst 0.95 >= 0.95 at 2,048"
