"""benchmarks/doorkey_stages.py: the step a DoorKey or KeyCorridor policy holds the key, opens the locked door, puts
the key down after it and reaches the goal."""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import gymnasium as gym
import minigrid  # noqa: F401  (registers the MiniGrid ids)
import numpy as np
import pytest
import yaml
from minigrid.core.world_object import Key

from sb3_intrinsic.experiments.train import main as train

REPO = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("doorkey_stages", REPO / "benchmarks" / "doorkey_stages.py")
doorkey_stages = importlib.util.module_from_spec(spec)
spec.loader.exec_module(doorkey_stages)  # type: ignore[union-attr]


def finished_run(tmp_path: Path, env_id: str, wrappers: list | None = None) -> Path:
    tmp_path.mkdir(parents=True)
    config = {
        "env": {"id": env_id, "n_envs": 2, "env_kwargs": {"max_steps": 60}, "minigrid_obs": "flat", "wrappers": wrappers or []},
        "algo": {"name": "PPO", "kwargs": {"n_steps": 64, "batch_size": 64, "n_epochs": 1}},
        "bonus": {"name": "none"},
        "train": {"total_timesteps": 128, "seed": 0, "eval_freq": 0, "checkpoint_freq": 0},
        "logging": {"tensorboard": False, "progress_bar": False, "run_dir": str(tmp_path / "runs"), "run_name": "r"},
    }
    (tmp_path / "c.yaml").write_text(yaml.safe_dump(config))
    assert train(["--config", str(tmp_path / "c.yaml")]) == 0
    return tmp_path / "runs" / "r"


def test_stages_on_doorkey_and_on_a_room_without_key_or_door(tmp_path: Path) -> None:
    run = finished_run(tmp_path / "a", "MiniGrid-DoorKey-5x5-v0")
    result = doorkey_stages.doorkey_stages(run, episodes=12, seed=3)
    assert result["episodes"] == 12 and 0.0 < result["mean_entropy"] <= math.log(7) + 1e-6
    (keys, key_step), (doors, door_step), (drops, drop_step), (goals, goal_step) = (result[s] for s in doorkey_stages.STAGES)
    # The door is locked (it opens only with the key in hand) and the goal lies behind it.
    assert 12 >= keys >= doors >= goals >= 0
    assert doors >= drops  # a drop counts only after the door opened
    for count, step in ((keys, key_step), (doors, door_step), (drops, drop_step), (goals, goal_step)):
        assert (step is None) == (count == 0) and (step is None or 1 <= step <= 60)
    # A barely trained policy acts almost at random on DoorKey-5x5: some episodes of 60 steps find the key.
    assert keys > 0
    again = doorkey_stages.doorkey_stages(run, episodes=12, seed=3)  # one seed, the same episodes
    actions = again.pop("actions")
    assert again == {k: v for k, v in result.items() if k != "actions"}
    assert actions.keys() == result["actions"].keys()
    assert all(np.array_equal(actions[k][1], result["actions"][k][1]) for k in actions)
    # The action table covers every step played, and each situation's mean probabilities sum to 1.
    steps = sum(n for n, _ in actions.values())
    assert steps >= 12 and all(abs(mean.sum() - 1.0) < 1e-5 and mean.shape == (7,) for _, mean in actions.values())
    assert all(k.startswith(("door locked, ", "door open, ")) for k in actions)
    # Empty-5x5 has no key and no door: only the goal can be reached.
    empty = doorkey_stages.doorkey_stages(finished_run(tmp_path / "b", "MiniGrid-Empty-5x5-v0"), episodes=5, seed=3)
    assert empty["key"] == (0, None) and empty["door"] == (0, None) and empty["drop"] == (0, None)
    assert empty["goal"][0] <= 5


def test_record_stages_on_keycorridor_by_hand() -> None:
    env = gym.make("MiniGrid-KeyCorridorS3R3-v0").unwrapped
    env.reset(seed=0)
    doors = doorkey_stages.locked_doors(env)
    # KeyCorridor locks one door, the ball's; the side rooms' other doors are closed but not locked.
    closed = [c for c in env.grid.grid if c is not None and c.type == "door" and not c.is_open]
    assert len(doors) == 1 and len(closed) > 1
    first: dict[str, int] = {}
    doorkey_stages.record_stages(env, doors, 1, first)  # empty hands, door locked: nothing yet
    assert first == {}
    env.carrying = Key(doors[0].color)
    doorkey_stages.record_stages(env, doors, 3, first)
    env.carrying = None  # put down before the door is open: not the drop stage
    doorkey_stages.record_stages(env, doors, 4, first)
    assert first == {"key": 3}
    next(c for c in closed if c is not doors[0]).is_open = True  # an unlocked side door does not count
    env.carrying = Key(doors[0].color)
    doorkey_stages.record_stages(env, doors, 5, first)
    assert first == {"key": 3}
    doors[0].is_locked, doors[0].is_open = False, True
    doorkey_stages.record_stages(env, doors, 8, first)  # still holding the key: open, not dropped
    assert first == {"key": 3, "door": 8}
    env.carrying = None
    doorkey_stages.record_stages(env, doors, 11, first)
    doorkey_stages.record_stages(env, doors, 12, first)  # first steps only
    assert first == {"key": 3, "door": 8, "drop": 11}


def test_training_stages_reads_the_training_envs_files_by_window(tmp_path: Path) -> None:
    # Two training envs (files 0 and 1) and an evaluation env (file 2, left out); windows of 500 steps = 250 per env.
    (tmp_path / "7-0.csv").write_text("3,8,11,20,25\n-1,-1,-1,-1,270\n")  # ends at 25 (window 0), 295 (window 1)
    (tmp_path / "7-1.csv").write_text("5,-1,-1,-1,200\n4,9,-1,-1,100\n")  # ends at 200 (window 0), 300 (window 1)
    (tmp_path / "7-2.csv").write_text("1,1,1,1,10\n")
    rows = doorkey_stages.training_stages(tmp_path, n_envs=2, window=500)
    assert rows == [
        {"steps": 500, "episodes": 2, "key": 1.0, "door": 0.5, "drop": 0.5, "goal": 0.5},
        {"steps": 1000, "episodes": 2, "key": 0.5, "door": 0.5, "drop": 0.0, "goal": 0.0},
    ]
    (tmp_path / "8-0.csv").write_text("")
    with pytest.raises(ValueError, match="one process"):
        doorkey_stages.training_stages(tmp_path, n_envs=2, window=500)


def test_stage_log_writes_one_line_per_training_episode(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.syspath_prepend(str(REPO / "benchmarks"))  # the config names the wrapper as doorkey_stages.StageLog
    out = tmp_path / "stages"
    run = finished_run(tmp_path / "a", "MiniGrid-DoorKey-5x5-v0", [{"doorkey_stages.StageLog": {"out_dir": str(out)}}])
    files = sorted(out.iterdir())
    # 128 steps on 2 envs of 60-step episodes: each env finished at least one episode (unless it reached the goal
    # sooner, which ends one too), and the stages' steps lie within their episode.
    # Files 0 and 1: the two training envs; 2 and 3: the final evaluation's two envs (20 episodes between them).
    assert [f.name.split("-")[1] for f in files] == ["0.csv", "1.csv", "2.csv", "3.csv"]
    assert sum(len(f.read_text().splitlines()) for f in files[2:]) >= 20
    files = files[:2]
    for f in files:
        lines = [[int(v) for v in line.split(",")] for line in f.read_text().splitlines()]
        assert 1 <= len(lines) <= 64
        for *stages, length in lines:
            assert 1 <= length <= 60 and all(s == -1 or 1 <= s <= length for s in stages)
    rows = doorkey_stages.training_stages(out, n_envs=2, window=10_000)
    assert sum(r["episodes"] for r in rows) == sum(len(f.read_text().splitlines()) for f in files)
    # Replaying the run's model leaves the run's stage files alone (the replay drops StageLog from the config).
    before = {f.name: f.read_text() for f in out.iterdir()}
    assert doorkey_stages.doorkey_stages(run, episodes=3, seed=1)["episodes"] == 3
    assert {f.name: f.read_text() for f in out.iterdir()} == before
