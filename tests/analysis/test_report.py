"""The report: statistics across seeds worked out by hand, curves, and a report built from the smoke sweep."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from PIL import Image

from sb3_intrinsic import runs
from sb3_intrinsic.analysis import report
from sb3_intrinsic.experiments import sweep as sweep_cli

REPO = Path(__file__).resolve().parents[2]


def fake_run(root: Path, name: str, variant: str, seed: int, curve: list[tuple[int, float, float]], finished: bool = True,
             bonus: str = "count", env_id: str = "Toy-v0", obs: str | None = None, wrappers: list | None = None) -> Path:  # fmt: skip
    """A run folder as train.py leaves it, with evaluations ``(timesteps, success_rate, mean_return)``; ``obs`` sets
    ``env.minigrid_obs`` (the policy), ``wrappers`` ``env.wrappers``."""
    folder = root / name
    folder.mkdir(parents=True)
    env = {"id": env_id} if obs is None else {"id": env_id, "minigrid_obs": obs}
    if wrappers is not None:
        env["wrappers"] = wrappers
    (folder / "config.yaml").write_text(yaml.safe_dump({"env": env, "bonus": {"name": bonus}, "train": {"seed": seed}}))
    runs.atomic_write_json(folder / "point.json", {"name": name, "variant": variant})
    for steps, success, ret in curve:
        runs.append_eval_row(folder, {"timesteps": steps, "mean_return": ret, "std_return": 0.0, "success_rate": success,
                                      "mean_length": 10.0, "n_episodes": 10, "wall_time_s": 1.0})  # fmt: skip
    if finished:
        runs.atomic_write_json(folder / "summary.json", {"status": "finished", "final_success_rate": curve[-1][1],
                                                         "final_return": curve[-1][2], "steps_per_s": 100.0 * (seed + 1)})  # fmt: skip
    return folder


def test_iqm_and_bootstrap() -> None:
    assert float(report.iqm(np.array([5.0, 0.0, 0.4, 0.8, 1.0, 9.0, -3.0, 0.6]))) == pytest.approx(np.mean([0.4, 0.6, 0.8, 1.0]))
    mean, low, high = report.bootstrap_ci(np.array([0.0, 0.4, 0.8, 1.0]), n_boot=4000)
    assert mean == pytest.approx(0.55) and 0.0 < low < 0.55 < high < 1.0
    value, low, high = report.bootstrap_ci(np.array([0.0, 0.4, 0.8, 1.0]), "iqm")
    assert value == pytest.approx(0.6)  # drops 0.0 and 1.0
    assert all(np.isnan(report.bootstrap_ci(np.array([np.nan]))))  # no finite value: nothing to report


def test_table_and_curves_from_run_folders(tmp_path: Path) -> None:
    a = [[(1000, 0.0, 0.0), (2000, 0.9, 0.8), (3000, 0.0, 0.0)], [(1000, 0.2, 0.1), (2000, 0.5, 0.4), (3000, 0.95, 0.9)],
         [(1000, 0.0, 0.0), (2000, 0.2, 0.1), (3000, 0.4, 0.3)], [(1000, 0.0, 0.0), (2000, 0.6, 0.5), (3000, 0.8, 0.7)]]
    for seed, curve in enumerate(a):
        fake_run(tmp_path, f"a{seed}", "count", seed, curve)
    fake_run(tmp_path, "b0", "none", 0, [(1000, 0.1, 0.05), (2000, 0.3, 0.2)], finished=False, bonus="none")
    fake_run(tmp_path, "b1", "none", 1, [(1000, 0.0, 0.0), (2000, 0.1, 0.05), (3000, 0.1, 0.05)], bonus="none")

    path = report.build_report(tmp_path, threshold=0.9)
    text = path.read_text()
    rows = {line.split(" | ")[1]: line for line in text.splitlines() if line.startswith("| Toy-v0")}
    count = rows["count"].split(" | ")
    # Final success rates 0.0, 0.95, 0.4, 0.8: mean 0.5375, IQM mean(0.4, 0.8) = 0.60.
    assert count[2] == "4" and count[3].startswith("0.54 [") and count[4].startswith("0.60 [")
    # Threshold 0.9 first reached at 2000 (a0) and 3000 (a1): median 2,500, 2 of 4.
    assert count[7] == "2,500; 2/4" and count[11] == "250 |"  # steps/s: mean of 100, 200, 300, 400
    assert count[10] == "n/a"  # no Monitor CSVs in these folders
    # IQM over the 4 runs: 0.0 at 1000, mean(0.5, 0.6) = 0.55 at 2000, mean(0.4, 0.8) = 0.6 at 3000: never 0.9.
    assert count[8] == "never"
    # P(count > none) on final success [0.0, 0.95, 0.4, 0.8] vs [0.3, 0.1]: 0.0 loses both pairs, the rest win: 6/8.
    assert count[9].startswith("0.75 [") and count[9].endswith("] over none")
    none = rows["none"].split(" | ")
    assert none[2] == "2 (1 unfinished)" and none[3].startswith("0.20 [")  # the unfinished run counts with its last eval (0.3)
    assert none[7] == "never; 0/2" and none[11] == "200 |"  # only the finished run's speed
    assert none[9] == "baseline"  # the one variant whose runs have bonus.name: none
    assert "| count | none | 1 | 0.75 [" in text  # across tasks: the one task
    assert (tmp_path / "report" / "Toy-v0.png").stat().st_size > 10_000 and "![Toy-v0](Toy-v0.png)" in text
    with Image.open(tmp_path / "report" / "Toy-v0.png") as png:  # a palette PNG, small enough to keep in git
        assert png.mode == "P" and png.size[0] > 1000 and len(png.getcolors()) <= 256

    steps, mean, low, high = report.curve_band(report.discover(tmp_path)[4:], "success_rate")  # b0, b1
    assert steps.tolist() == [1000, 2000, 3000]
    assert mean.tolist() == pytest.approx([0.05, 0.2, 0.1])  # at 3000 only b1 has evaluated
    assert low[1] == pytest.approx(0.1) and high[1] == pytest.approx(0.3)


def test_report_builds_from_the_smoke_sweep(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "smoke"
    assert sweep_cli.main([str(REPO / "configs" / "sweeps" / "smoke.yaml"), "--sweep-dir", str(out), "--workers", "0"]) == 0
    capsys.readouterr()
    assert report.main([str(out)]) == 0
    printed = capsys.readouterr().out
    assert "| MiniGrid-Empty-5x5-v0 | count | 2 |" in printed and "| MiniGrid-Empty-5x5-v0 | none | 2 |" in printed
    assert (out / "report" / "MiniGrid-Empty-5x5-v0.png").exists()
    # A run still going (no summary yet) is reported with its last evaluation.
    (out / "bonus-count__seed-1" / "summary.json").unlink()
    assert report.main([str(out)]) == 0
    assert "| MiniGrid-Empty-5x5-v0 | count | 2 (1 unfinished) |" in capsys.readouterr().out


def test_no_run_folders_is_one_line_and_status_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert report.main([str(tmp_path)]) == 2
    assert capsys.readouterr().err == f"error: no run folders (with config.yaml) under {tmp_path}\n"


def write_monitor(folder: Path, env: int, episodes: list[tuple[float, int]]) -> None:
    """A Monitor CSV as SB3 writes it: a JSON header line, then ``r,l,t`` per episode."""
    (folder / "monitor").mkdir(exist_ok=True)
    lines = ['#{"t_start": 0.0, "env_id": "Toy-v0"}', "r,l,t"] + [f"{r},{n},{i}.0" for i, (r, n) in enumerate(episodes)]
    (folder / "monitor" / f"{env}.monitor.csv").write_text("\n".join(lines) + "\n")


def test_training_return_of_the_last_tenth_of_steps(tmp_path: Path) -> None:
    folder = fake_run(tmp_path, "a", "count", 0, [(100, 0.0, 0.0)])
    assert np.isnan(report.training_return(folder))  # no Monitor files
    # env 0: episodes end at steps 50, 90, 100 of 100; only the last ends after step 90.
    write_monitor(folder, 0, [(0.0, 50), (0.5, 40), (1.0, 10)])
    # env 1: episodes end at 95 and 100 of 100: both are late.
    write_monitor(folder, 1, [(0.2, 95), (0.4, 5)])
    assert report.training_return(folder) == pytest.approx((1.0 + 0.2 + 0.4) / 3)
    assert report.training_return(folder, fraction=0.5) == pytest.approx((0.5 + 1.0 + 0.2 + 0.4) / 4)  # after step 50
    row = next(line for line in report.build_report(tmp_path).read_text().splitlines() if line.startswith("| Toy-v0"))
    assert row.split(" | ")[10] == "0.533 [0.533, 0.533]"


def test_steps_to_iqm_threshold_counts_steps_every_run_reached(tmp_path: Path) -> None:
    curves = [[(1000, 0.0, 0.0), (2000, 0.9, 0.0), (3000, 0.0, 0.0)], [(1000, 0.2, 0.0), (2000, 0.5, 0.0), (3000, 0.95, 0.0)],
              [(1000, 0.0, 0.0), (2000, 0.2, 0.0), (3000, 0.4, 0.0)], [(1000, 0.0, 0.0), (2000, 0.6, 0.0), (3000, 0.8, 0.0)]]  # fmt: skip
    members = [report.discover(fake_run(tmp_path / "a", f"a{i}", "count", i, c))[0] for i, c in enumerate(curves)]
    # IQM (drop the lowest and highest of 4): 0.0 at 1000, mean(0.5, 0.6) = 0.55 at 2000, mean(0.4, 0.8) = 0.6 at 3000.
    assert report.steps_to_iqm_threshold(members, 0.55) == 2000
    assert report.steps_to_iqm_threshold(members, 0.56) == 3000
    assert np.isnan(report.steps_to_iqm_threshold(members, 0.61))
    # One run of each: the first reaches 1.0 at 2000 and falls back; the median of first steps says 2,000, the IQM never.
    ahead = fake_run(tmp_path / "b", "b0", "count", 0, [(1000, 0.0, 0.0), (2000, 1.0, 0.0)], finished=False)
    behind = fake_run(tmp_path / "b", "b1", "count", 1, [(1000, 0.0, 0.0), (2000, 0.0, 0.0), (3000, 1.0, 0.0)])
    pair = report.discover(ahead.parent)
    # At 3000 only b1 has evaluated (1.0): that step is not an IQM over the runs, so 0.9 is never reached.
    assert [r.path for r in pair] == [ahead, behind] and np.isnan(report.steps_to_iqm_threshold(pair, 0.9))
    assert report.steps_to_iqm_threshold(pair, 0.5) == 2000  # mean(1.0, 0.0)


def test_an_iqm_that_rounds_a_hair_below_the_threshold_reaches_it(tmp_path: Path) -> None:
    # KeyCorridorS3R3's ngu_image at 750k read 0.65, 0.95, 0.95, 0.95, 0.95: the IQM is mean(0.95, 0.95, 0.95) = 0.95,
    # which numpy sums to 0.9499999999999998. It reaches 0.95 there (the first step), and 0.96 never.
    curves = [[(1000, 0.5, 0.0), (2000, s, 0.0)] for s in (0.65, 0.95, 0.95, 0.95, 0.95)]
    members = [report.discover(fake_run(tmp_path, f"a{i}", "count", i, c))[0] for i, c in enumerate(curves)]
    assert float(report.iqm(np.array([0.65, 0.95, 0.95, 0.95, 0.95]))) < 0.95  # the rounding this guards against
    assert report.steps_to_iqm_threshold(members, 0.95) == 2000
    assert np.isnan(report.steps_to_iqm_threshold(members, 0.96))
    assert report.steps_to_threshold(members[1], 0.95) == 2000 and np.isnan(report.steps_to_threshold(members[0], 0.95))


def test_baseline_option_and_several_tasks(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    for env_id, finals in (("Toy-v0", ([0.2, 0.6, 1.0], [0.2, 0.4])), ("Other-v0", ([0.0, 0.0], [1.0]))):
        for i, success in enumerate(finals[0]):
            fake_run(tmp_path, f"{env_id}_count{i}", "count", i, [(1000, success, 0.0)], env_id=env_id)
        for i, success in enumerate(finals[1]):
            fake_run(tmp_path, f"{env_id}_none{i}", "none", i, [(1000, success, 0.0)], bonus="none", env_id=env_id)
    text = report.build_report(tmp_path).read_text()
    rows = {tuple(line.split(" | ")[:2]): line.split(" | ") for line in text.splitlines() if line.startswith("| ") and "-v0" in line}
    # Toy: pairs (0.2, 0.2) half, (0.2, 0.4) lost, the other four won: 4.5 / 6. Other: every pair lost.
    assert rows[("| Toy-v0", "count")][9].startswith("0.75 [") and rows[("| Other-v0", "count")][9] == "0.00 [0.00, 0.00] over none"
    assert "| count | none | 2 | 0.38 [" in text  # across tasks: (0.75 + 0) / 2
    assert report.main([str(tmp_path), "--baseline", "count"]) == 0
    capsys.readouterr()
    text = (tmp_path / "report" / "report.md").read_text()
    rows = {tuple(line.split(" | ")[:2]): line.split(" | ") for line in text.splitlines() if line.startswith("| ") and "-v0" in line}
    assert rows[("| Toy-v0", "none")][9].startswith("0.25 [") and rows[("| Toy-v0", "count")][9] == "baseline"
    assert rows[("| Other-v0", "none")][9] == "1.00 [1.00, 1.00] over count"
    assert report.main([str(tmp_path), "--baseline", "rnd"]) == 0  # no env has it: nothing to compare with
    text = (tmp_path / "report" / "report.md").read_text()
    assert "n/a (no baseline)" in text and "across tasks" not in text


def _p_improvement_cells(tmp_path: Path, cells: list[tuple[str, str, dict, list[float]]]) -> dict[str, str]:
    """Runs of ``(variant, bonus, fake_run settings, final successes)`` -> each variant's P(improvement) cell."""
    for variant, bonus, settings, finals in cells:
        for i, success in enumerate(finals):
            fake_run(tmp_path, f"{variant}{i}", variant, i, [(1000, success, 0.0)], bonus=bonus, **settings)
    text = report.build_report(tmp_path).read_text()
    return {line.split(" | ")[1]: line.split(" | ")[9] for line in text.splitlines() if line.startswith("| Toy-v0")}


def test_each_variant_is_compared_with_plain_ppo_on_its_own_policy(tmp_path: Path) -> None:
    # One env, two policies: the count and plain PPO on the flat observation, NGU and plain PPO on the image.
    rows = _p_improvement_cells(tmp_path, [("count", "count", {"obs": "flat"}, [1.0, 0.0]), ("none", "none", {"obs": "flat"}, [0.5]),
                                           ("ngu_image", "ngu", {"obs": "image"}, [1.0, 1.0]), ("none_image", "none", {"obs": "image"}, [1.0, 0.0])])  # fmt: skip
    # count (1.0, 0.0) against none (0.5): one pair won, one lost: 0.5. ngu_image (1.0, 1.0) against none_image
    # (1.0, 0.0): pairs (1, 1) half each, (1, 0) won each: (0.5 + 1 + 0.5 + 1) / 4 = 0.75; against the flat none it
    # would read 1.00.
    assert rows["count"].startswith("0.50 [") and rows["count"].endswith(" over none")
    assert rows["ngu_image"].startswith("0.75 [") and rows["ngu_image"].endswith(" over none_image")
    assert rows["none"] == rows["none_image"] == "baseline"
    # A variant whose policy no plain variant shares has no baseline.
    fake_run(tmp_path, "rnd_pixels0", "rnd_pixels", 0, [(1000, 1.0, 0.0)], bonus="rnd", obs="pixels")
    text = report.build_report(tmp_path).read_text()
    assert next(line for line in text.splitlines() if line.startswith("| Toy-v0 | rnd_pixels |")).split(" | ")[9] == "n/a (no baseline)"


def test_a_wrapper_that_changes_the_observation_has_its_own_baseline_and_the_state_key_does_not(tmp_path: Path) -> None:
    # The count's state key only writes into info, so the count is compared with plain PPO without it; the heading
    # in the view (MiniGridCompass) changes what the policy sees, so count_compass is compared with none_compass.
    key = {"sb3_intrinsic.wrappers.MiniGridStateKey": {"fields": ["position"]}}
    compass = "sb3_intrinsic.envs.minigrid_compass.MiniGridCompass"
    rows = _p_improvement_cells(tmp_path, [("count", "count", {"wrappers": [key]}, [1.0, 0.0]), ("none", "none", {"wrappers": []}, [0.5]),
                                           ("count_compass", "count", {"wrappers": [key, compass]}, [1.0, 1.0]),
                                           ("none_compass", "none", {"wrappers": [compass]}, [1.0, 0.0])])  # fmt: skip
    # count (1.0, 0.0) against none (0.5): 0.5. count_compass (1.0, 1.0) against none_compass (1.0, 0.0): ties half,
    # wins whole: (0.5 + 1 + 0.5 + 1) / 4 = 0.75 (against none it would read 1.00).
    assert rows["count"].startswith("0.50 [") and rows["count"].endswith(" over none")
    assert rows["count_compass"].startswith("0.75 [") and rows["count_compass"].endswith(" over none_compass")
    assert rows["none"] == rows["none_compass"] == "baseline"
