"""benchmarks/evaluate_run.py: a finished run's model played again, sampling and greedy, from its own config."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest
import yaml

from sb3_intrinsic.experiments.train import main as train

REPO = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("evaluate_run", REPO / "benchmarks" / "evaluate_run.py")
evaluate_run = importlib.util.module_from_spec(spec)
spec.loader.exec_module(evaluate_run)  # type: ignore[union-attr]

CONFIG = {
    "env": {"id": "MiniGrid-Empty-5x5-v0", "n_envs": 2, "env_kwargs": {"max_steps": 40}, "minigrid_obs": "flat"},
    "algo": {"name": "PPO", "kwargs": {"n_steps": 64, "batch_size": 64, "n_epochs": 1}},
    "bonus": {"name": "count", "coef": 0.02},
    "train": {"total_timesteps": 128, "seed": 0, "eval_freq": 0, "checkpoint_freq": 0},
    "logging": {"tensorboard": False, "progress_bar": False},
}


def finished_run(tmp_path: Path, **env: object) -> Path:
    config = {**CONFIG, "env": {**CONFIG["env"], **env}, "logging": {**CONFIG["logging"], "run_dir": str(tmp_path / "runs"), "run_name": "r"}}
    (tmp_path / "c.yaml").write_text(yaml.safe_dump(config))
    assert train(["--config", str(tmp_path / "c.yaml")]) == 0
    return tmp_path / "runs" / "r"


def test_both_ways_of_acting_on_the_requested_episodes(tmp_path: Path) -> None:
    run = finished_run(tmp_path)
    result = evaluate_run.evaluate_run(run, episodes=7, seed=1)
    assert set(result) == {"sampled", "greedy"}
    for r in result.values():
        assert r["episodes"] == 7
        # Empty-5x5 pays 1 - 0.9 * steps / max_steps at the goal, 0 at the limit of 40 steps; 7 episodes.
        assert r["success_rate"] in {i / 7 for i in range(8)} and 1 <= r["mean_length"] <= 40
        assert (r["mean_return"] > 0) == (r["success_rate"] > 0)
    # The same seed plays the same episodes: greedy actions and the env's layouts repeat, and so do sampled ones.
    assert evaluate_run.evaluate_run(run, episodes=7, seed=1) == result
    # Empty-5x5 starts every episode in the same cell and heading, so greedy actions play one episode 7 times, on
    # any seed: success 0 or 1, a whole mean length. Sampled actions from a barely trained policy vary (a random walk
    # reaches the goal 3 cells away within 40 steps in some episodes, not all).
    greedy = result["greedy"]
    assert greedy["success_rate"] in (0.0, 1.0) and greedy["mean_length"] == int(greedy["mean_length"])
    assert evaluate_run.evaluate_run(run, episodes=7, seed=2)["greedy"] == greedy
    assert result["sampled"] != greedy


def test_a_run_that_normalises_observations_is_refused(tmp_path: Path) -> None:
    run = finished_run(tmp_path, normalize=True)
    with pytest.raises(ValueError, match="env.normalize is on"):
        evaluate_run.evaluate_run(run, episodes=1)
