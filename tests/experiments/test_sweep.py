"""Sweeps: grid expansion, parallel points, --resume skipping finished points, failures recorded, Ray."""

from __future__ import annotations

import csv
import importlib.util
from pathlib import Path

import pytest

from sb3_intrinsic import runs
from sb3_intrinsic.experiments.config import load_config
from sb3_intrinsic.experiments.sweep import expand_grid, load_sweep, main, write_summary_csv

REPO = Path(__file__).resolve().parents[2]
TINY_OVERRIDES = """\
overrides:
  env.id: MiniGrid-Empty-5x5-v0
  env.n_envs: 2
  env.env_kwargs: {max_steps: 30}
  algo.kwargs: {n_steps: 64, batch_size: 64, n_epochs: 1}
  train.total_timesteps: 256
  train.eval_freq: 128
  train.n_eval_episodes: 2
  train.checkpoint_freq: 0
  logging.tensorboard: false
"""


def sweep_file(tmp_path: Path, grid: str, overrides: str = TINY_OVERRIDES) -> Path:
    path = tmp_path / "sweep.yaml"
    path.write_text(f"base: {REPO / 'configs' / 'default.yaml'}\nsweep_dir: {tmp_path / 'out'}\n{overrides}grid:\n{grid}")
    return path


def summary_rows(sweep_dir: Path) -> list[dict[str, str]]:
    with open(sweep_dir / "summary.csv", newline="") as f:
        return list(csv.DictReader(f))


def test_grid_is_the_product_of_list_and_named_axes() -> None:
    points = expand_grid({"env.id": ["A-v0", "B-v0"],
                          "bonus": {"none": {"bonus.name": "none"}, "ep": {"bonus.name": "count", "bonus.kwargs.episodic": True}},
                          "train.seed": [4]}, "s.yaml")  # fmt: skip
    assert [p.name for p in points] == ["env-A-v0__bonus-none__seed-4", "env-A-v0__bonus-ep__seed-4",
                                        "env-B-v0__bonus-none__seed-4", "env-B-v0__bonus-ep__seed-4"]  # fmt: skip
    assert points[3].assignments == [("env.id", "B-v0", "s.yaml: grid.env.id"), ("bonus.name", "count", "s.yaml: grid.bonus.ep"),
                                     ("bonus.kwargs.episodic", True, "s.yaml: grid.bonus.ep"), ("train.seed", 4, "s.yaml: grid.train.seed")]  # fmt: skip
    # The variant (what the report compares) leaves out the env and the seed.
    assert [p.variant for p in points] == ["none", "ep", "none", "ep"]
    assert points[1].labels == {"env.id": "A-v0", "bonus": "ep", "train.seed": "4"}


def test_shipped_sweeps_are_valid(tmp_path: Path) -> None:
    root, points = load_sweep(REPO / "configs" / "sweeps" / "minigrid.yaml", str(tmp_path))
    envs = {p.config.env.id for p in points}  # type: ignore[union-attr]
    assert envs == {"MiniGrid-DoorKey-8x8-v0", "MiniGrid-DoorKey-16x16-v0", "MiniGrid-MultiRoom-N4-S5-v1",
                    "MiniGrid-MultiRoom-N6-v0", "MiniGrid-KeyCorridorS3R3-v0", "MiniGrid-ObstructedMaze-2Dlh-v0"}  # fmt: skip
    every_bonus = {"none", "count", "count_episodic", "forward", "icm", "rnd",
                   "pseudo_count", "re3", "ride", "disagreement", "e3b", "noveld", "ngu"}  # fmt: skip
    assert {p.variant for p in points} == every_bonus
    assert {p.config.train.seed for p in points} == {0, 1, 2, 3, 4} and len(points) == 6 * 13 * 5  # type: ignore[union-attr]
    _, smoke = load_sweep(REPO / "configs" / "sweeps" / "smoke.yaml", str(tmp_path))
    assert len(smoke) == 4
    _, doorkey = load_sweep(REPO / "configs" / "sweeps" / "doorkey8x8_all_bonuses.yaml", str(tmp_path))
    assert {p.variant for p in doorkey} == every_bonus and len(doorkey) == 13 * 2
    assert {p.config.env.id for p in doorkey} == {"MiniGrid-DoorKey-8x8-v0"}  # type: ignore[union-attr]


@pytest.mark.parametrize("path", sorted((REPO / "configs" / "sweeps").glob("*.yaml")), ids=lambda p: p.stem)
def test_every_shipped_sweep_loads(tmp_path: Path, path: Path) -> None:
    # Each point goes through the config checks (presets applied, keys validated) when the sweep is loaded.
    _, points = load_sweep(path, str(tmp_path))
    assert points and len({p.name for p in points}) == len(points)


def test_the_ngu_preset_probe_puts_back_one_reference_setting_per_variant(tmp_path: Path) -> None:
    ladder = REPO / "configs" / "ladder"
    preset = load_config(ladder / "KeyCorridorS3R3_ngu_minigrid_image.yaml").bonus
    reference = load_config(ladder / "KeyCorridorS3R3_ngu_image.yaml").bonus
    assert (preset.coef, preset.kwargs["lr"]) != (reference.coef, reference.kwargs["lr"])
    _, points = load_sweep(REPO / "configs" / "sweeps" / "keycorridor_ngu_preset.yaml", str(tmp_path))
    bonus = {p.variant: p.config.bonus for p in points}  # type: ignore[union-attr]
    assert (bonus["ref_lr"].coef, bonus["ref_lr"].kwargs) == (preset.coef, {"lr": 1e-3}) == (preset.coef, reference.kwargs)
    assert (bonus["ref_coef"].coef, bonus["ref_coef"].kwargs) == (0.01, preset.kwargs) == (reference.coef, preset.kwargs)
    assert {b.normalize_rewards for b in bonus.values()} == {preset.normalize_rewards, reference.normalize_rewards} == {"return"}


def test_a_mistake_in_a_point_is_one_line_naming_the_grid_entry(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = sweep_file(tmp_path, "  bonus:\n    none: {bonus.name: none}\n    count: {bonus.name: count, bonus.cof: 0.1}\n")
    assert main([str(path)]) == 2
    err = capsys.readouterr().err
    assert err == f"error: {path}: grid.bonus.count: bonus.cof: unknown key; did you mean 'coef'?\n"
    assert not (tmp_path / "out").exists()  # checked before anything ran


def test_two_points_run_in_parallel_workers_and_resume_skips_them(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = sweep_file(tmp_path, "  bonus.name: [none, count]\n")
    # Each point runs in a fresh spawned worker process, two at a time.
    assert main([str(path), "--workers", "2"]) == 0
    assert "[2/2," in capsys.readouterr().out
    out = tmp_path / "out"
    rows = summary_rows(out)
    assert [(r["name"], r["status"], r["variant"], r["steps"]) for r in rows] == [
        ("bonus-none", "finished", "none", "256"), ("bonus-count", "finished", "count", "256")]  # fmt: skip
    assert runs.read_json(out / "bonus-count" / "point.json")["variant"] == "count"  # type: ignore[index]
    assert (out / "bonus-count" / "bonus.pt").exists() and not (out / "bonus-none" / "bonus.pt").exists()
    stamps = {p: (out / p / "summary.json").stat().st_mtime_ns for p in ("bonus-none", "bonus-count")}

    assert main([str(path), "--resume"]) == 0
    assert "2 finished already (skipped), 0 to run" in capsys.readouterr().out
    assert stamps == {p: (out / p / "summary.json").stat().st_mtime_ns for p in stamps}
    # Without --resume a sweep folder that holds runs is refused.
    assert main([str(path)]) == 2
    assert "continue with --resume" in capsys.readouterr().err


def test_only_runs_a_piece_of_the_sweep_and_a_pattern_matching_nothing_is_an_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = sweep_file(tmp_path, "  bonus.name: [none, count]\n  train.seed: [0, 1]\n")
    out = tmp_path / "out"
    assert main([str(path), "--workers", "0", "--only", "bonus-count__seed-1"]) == 0
    assert f"4 points in {out} (1 chosen by --only); 0 finished already (skipped), 1 to run" in capsys.readouterr().out
    # The one point ran, in the folder and with the record the whole sweep gives it; summary.csv lists all four.
    assert sorted(p.name for p in out.iterdir() if p.is_dir()) == ["bonus-count__seed-1"]
    assert runs.read_json(out / "bonus-count__seed-1" / "point.json") == load_sweep(path)[1][3].record()
    assert [(r["name"], r["status"]) for r in summary_rows(out)] == [
        ("bonus-none__seed-0", "not run"), ("bonus-none__seed-1", "not run"),
        ("bonus-count__seed-0", "not run"), ("bonus-count__seed-1", "finished")]  # fmt: skip
    # The next piece continues the same folder (with --resume); patterns select several.
    assert main([str(path), "--workers", "0", "--resume", "--only", "bonus-none__*"]) == 0
    assert "(2 chosen by --only); 0 finished already (skipped), 2 to run" in capsys.readouterr().out
    assert [r["status"] for r in summary_rows(out)] == ["finished", "finished", "not run", "finished"]
    # A pattern that matches no point: one line naming it, exit 2, nothing run.
    assert main([str(path), "--resume", "--only", "bonus-rnd*"]) == 2
    err = capsys.readouterr().err
    assert err.strip() == f"error: {path}: --only 'bonus-rnd*' matches none of its 4 points (their names look like 'bonus-none__seed-0')"
    assert summary_rows(out)[2]["status"] == "not run"


def test_summary_csv_tells_a_started_unfinished_run_from_one_never_started(tmp_path: Path) -> None:
    path = sweep_file(tmp_path, "  bonus.name: [none, count]\n  train.seed: [0, 1]\n")
    root, points = load_sweep(path)
    # bonus-none__seed-1 was started and stopped after its checkpoints at 128 and 192 steps; bonus-count__seed-0
    # started and stopped before its first checkpoint; the others never started.
    for point in points[1:3]:
        (root / point.name).mkdir(parents=True)
        (root / point.name / runs.CONFIG_FILE).write_text("{}\n")
    for steps in (192, 128):
        runs.write_checkpoint(root / points[1].name, steps, {runs.MODEL_FILE: b"model"}, {})
    write_summary_csv(root, points)
    assert [(r["name"], r["status"], r["steps"]) for r in summary_rows(root)] == [
        ("bonus-none__seed-0", "not run", ""), ("bonus-none__seed-1", "unfinished", "192"),
        ("bonus-count__seed-0", "unfinished", "0"), ("bonus-count__seed-1", "not run", "")]  # fmt: skip


def test_a_failing_point_is_recorded_and_the_rest_go_on(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # DQN cannot act in Pendulum's continuous action space: that point fails when its model is built.
    overrides = TINY_OVERRIDES.replace("MiniGrid-Empty-5x5-v0", "Pendulum-v1").replace("env.env_kwargs: {max_steps: 30}", "env.env_kwargs: {}")
    overrides = overrides.replace("algo.kwargs: {n_steps: 64, batch_size: 64, n_epochs: 1}", "bonus.name: none")
    path = sweep_file(tmp_path, "  algo:\n    ppo: {algo.name: PPO, algo.kwargs: {n_steps: 64, batch_size: 64, n_epochs: 1}}\n"
                                "    dqn: {algo.name: DQN, algo.kwargs: {learning_starts: 10}}\n", overrides)  # fmt: skip
    assert main([str(path), "--workers", "0"]) == 1
    rows = {r["name"]: r for r in summary_rows(tmp_path / "out")}
    assert rows["algo-ppo"]["status"] == "finished" and rows["algo-ppo"]["steps"] == "256"
    assert rows["algo-dqn"]["status"] == "failed"
    config_path = tmp_path / "out" / "algo-dqn" / "config.yaml"
    assert rows["algo-dqn"]["error"].startswith(f"ConfigError: {config_path}: algo.name: DQN cannot run on Pendulum-v1")
    assert "Traceback" in (tmp_path / "out" / "algo-dqn" / "error.txt").read_text()
    assert "1 finished, 1 failed" in capsys.readouterr().out
    # --resume retries the failed point only.
    assert main([str(path), "--workers", "0", "--resume"]) == 1
    assert "1 finished already (skipped), 1 to run" in capsys.readouterr().out


@pytest.mark.skipif(importlib.util.find_spec("ray") is None, reason="ray is not installed (pip install 'sb3-intrinsic[ray]')")
def test_ray_backend_runs_two_points_locally(tmp_path: Path) -> None:
    path = sweep_file(tmp_path, "  train.seed: [0, 1]\n")
    assert main([str(path), "--backend", "ray", "--workers", "2"]) == 0
    assert [r["status"] for r in summary_rows(tmp_path / "out")] == ["finished", "finished"]


def test_a_sweep_killed_with_sigkill_takes_its_worker_with_it(tmp_path: Path) -> None:
    import os
    import signal
    import subprocess
    import sys
    import time

    path = sweep_file(tmp_path, "  train.seed: [0]\n", TINY_OVERRIDES.replace("total_timesteps: 256", "total_timesteps: 1000000"))
    sweep = subprocess.Popen([sys.executable, "-m", "sb3_intrinsic.sweep", str(path), "--workers", "1"],
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=tmp_path)  # fmt: skip
    lock_path = tmp_path / "out" / "seed-0" / runs.LOCK_FILE
    deadline = time.monotonic() + 240
    while (lock := runs.read_json(lock_path)) is None and sweep.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    assert lock is not None and lock["pid"] != sweep.pid  # the worker holds its run folder's lock
    assert runs._alive(lock["pid"], lock["start"])
    sweep.send_signal(signal.SIGKILL)
    sweep.wait()
    deadline = time.monotonic() + 10
    while runs._alive(lock["pid"], lock["start"]) and time.monotonic() < deadline:
        time.sleep(0.05)
    alive = runs._alive(lock["pid"], lock["start"])
    if alive:  # leave nothing behind even when the test fails
        os.kill(lock["pid"], signal.SIGKILL)
    assert not alive, "the worker outlived its sweep"
