"""benchmarks/doorkey_stages.py: the step a DoorKey policy holds the key, opens the door and reaches the goal."""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import yaml

from sb3_intrinsic.experiments.train import main as train

REPO = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("doorkey_stages", REPO / "benchmarks" / "doorkey_stages.py")
doorkey_stages = importlib.util.module_from_spec(spec)
spec.loader.exec_module(doorkey_stages)  # type: ignore[union-attr]


def finished_run(tmp_path: Path, env_id: str) -> Path:
    tmp_path.mkdir(parents=True)
    config = {
        "env": {"id": env_id, "n_envs": 2, "env_kwargs": {"max_steps": 60}, "minigrid_obs": "flat"},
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
    (keys, key_step), (doors, door_step), (goals, goal_step) = (result[s] for s in doorkey_stages.STAGES)
    # The door is locked (it opens only with the key in hand) and the goal lies behind it.
    assert 12 >= keys >= doors >= goals >= 0
    for count, step in ((keys, key_step), (doors, door_step), (goals, goal_step)):
        assert (step is None) == (count == 0) and (step is None or 1 <= step <= 60)
    # A barely trained policy acts almost at random on DoorKey-5x5: some episodes of 60 steps find the key.
    assert keys > 0
    assert doorkey_stages.doorkey_stages(run, episodes=12, seed=3) == result  # one seed, the same episodes
    # Empty-5x5 has no key and no door: only the goal can be reached.
    empty = doorkey_stages.doorkey_stages(finished_run(tmp_path / "b", "MiniGrid-Empty-5x5-v0"), episodes=5, seed=3)
    assert empty["key"] == (0, None) and empty["door"] == (0, None) and empty["goal"][0] <= 5
