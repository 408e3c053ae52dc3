"""The ladder's files (configs/ladder/, issue 12): every sweep expands and every point's config is valid, each
plain config is its sweep's cell, and each env builds and steps, all without training.

A file of its own (not test_sweep.py): it checks the repository's config files, which no module owns.
"""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import numpy as np
import pytest

from sb3_intrinsic.analysis.report import setup_of
from sb3_intrinsic.bonuses.noveld import NovelDBonus
from sb3_intrinsic.bonuses.presets import get_preset
from sb3_intrinsic.bonuses.rnd import RNDBonus
from sb3_intrinsic.experiments.config import load_config
from sb3_intrinsic.experiments.envs_factory import build_model, intrinsic_callback, make_env
from sb3_intrinsic.experiments.sweep import load_sweep

REPO = Path(__file__).resolve().parents[2]
LADDER = REPO / "configs" / "ladder"
# The rungs and budgets of issue 12 (MultiRoom-N4-S5 on its four-room -v1 layout).
TASKS = {
    "DoorKey-8x8": ("MiniGrid-DoorKey-8x8-v0", 500_000),
    "DoorKey-16x16": ("MiniGrid-DoorKey-16x16-v0", 2_000_000),
    "KeyCorridorS3R3": ("MiniGrid-KeyCorridorS3R3-v0", 1_000_000),
    "MultiRoom-N4-S5": ("MiniGrid-MultiRoom-N4-S5-v1", 500_000),
    "MultiRoom-N6": ("MiniGrid-MultiRoom-N6-v0", 2_000_000),
    "KeyCorridorS4R3": ("MiniGrid-KeyCorridorS4R3-v0", 3_000_000),
    "ObstructedMaze-2Dlh": ("MiniGrid-ObstructedMaze-2Dlh-v0", 5_000_000),
}


def test_the_ladder_has_exactly_its_rungs() -> None:
    assert sorted(p.stem for p in (LADDER / "sweeps").glob("*.yaml")) == sorted(TASKS)
    plain = sorted(p.stem for p in LADDER.glob("*.yaml"))
    assert plain == sorted([*TASKS, *(f"{task}_none" for task in TASKS), "DoorKey-8x8_ngu", "DoorKey-8x8_icm", "DoorKey-8x8_ngu_minigrid", "DoorKey-8x8_icm_minigrid", "DoorKey-8x8_rnd", "MultiRoom-N4-S5_ngu", "MultiRoom-N4-S5_count_multiroom", "MultiRoom-N4-S5_icm", "MultiRoom-N4-S5_icm_minigrid", "MultiRoom-N4-S5_rnd", "KeyCorridorS3R3_ngu", "MultiRoom-N6_ngu", "MultiRoom-N6_count_multiroom", "MultiRoom-N6_ngu_image", "MultiRoom-N6_none_image", "MultiRoom-N6_ngu_minigrid_image", "MultiRoom-N6_icm_minigrid_image", "KeyCorridorS3R3_ngu_image", "KeyCorridorS3R3_none_image", "KeyCorridorS3R3_ngu_minigrid_image", "KeyCorridorS3R3_icm_minigrid_image", "KeyCorridorS3R3_ngu_keycorridor_image", "KeyCorridorS3R3_noveld_image", "KeyCorridorS3R3_noveld_keycorridor_image", "KeyCorridorS3R3_noveld_coef01_image", "KeyCorridorS3R3_noveld_fastrnd_image", "KeyCorridorS3R3_noveld_image_epochs10", "KeyCorridorS3R3_none_image_epochs10", "KeyCorridorS3R3_noveld_image_epochs10_lr25", "KeyCorridorS3R3_none_image_epochs10_lr25", "KeyCorridorS3R3_noveld_image_epochs10_ent0005", "KeyCorridorS3R3_none_image_epochs10_ent0005", "KeyCorridorS3R3_noveld_lindecay_image_epochs10_ent0005", "KeyCorridorS3R3_noveld_image_epochs10_ent0005_batch128", "KeyCorridorS3R3_none_image_epochs10_ent0005_batch128", "DoorKey-16x16_count_image", "DoorKey-16x16_none_image", "DoorKey-16x16_count_compass", "DoorKey-16x16_none_compass", "KeyCorridorS3R3_count_compass", "KeyCorridorS3R3_none_compass", "KeyCorridorS4R3_ngu_image", "KeyCorridorS4R3_none_image", "KeyCorridorS4R3_ngu_keycorridor_image", "KeyCorridorS4R3_noveld_keycorridor_image", "KeyCorridorS4R3_noveld_image", "ObstructedMaze-2Dlh_noveld_image", "ObstructedMaze-2Dlh_none_image"])


# Variant-name suffix -> PPO's settings on the image policy (n_epochs, lr; ent_coef and batch_size where they move from
# PPO's 0.01 and the image policy's 256).
IMAGE_POLICY_PPO = {
    "_image": {"n_epochs": 4, "learning_rate": 7.0e-4},
    "_image_epochs10": {"n_epochs": 10, "learning_rate": 7.0e-4},
    "_image_epochs10_lr25": {"n_epochs": 10, "learning_rate": 2.5e-4},
    "_image_epochs10_ent0005": {"n_epochs": 10, "learning_rate": 7.0e-4, "ent_coef": 0.0005},
    "_image_epochs10_ent0005_batch128": {"n_epochs": 10, "learning_rate": 7.0e-4, "ent_coef": 0.0005, "batch_size": 128},
}


def _cell(config, seed: int = 0) -> dict:
    """A config without what differs between a sweep point and a plain run (its folder, its seed)."""
    data = config.to_dict()
    data["logging"].pop("run_dir"), data["logging"].pop("run_name")
    assert data["train"].pop("seed") == seed
    return data


@pytest.mark.parametrize("task", sorted(TASKS))
def test_every_ladder_sweep_point_is_valid_and_is_its_plain_config(task: str) -> None:
    env_id, budget = TASKS[task]
    root, points = load_sweep(LADDER / "sweeps" / f"{task}.yaml")  # every point built and checked, nothing run
    assert root == Path("runs") / "ladder" / task
    variants = {"DoorKey-8x8": ("count", "none", "ngu", "icm", "ngu_minigrid", "icm_minigrid", "rnd"), "MultiRoom-N4-S5": ("count", "none", "ngu", "count_multiroom", "icm", "icm_minigrid", "rnd"), "KeyCorridorS3R3": ("count", "none", "ngu", "ngu_image", "none_image", "count_compass", "none_compass", "ngu_minigrid_image", "icm_minigrid_image", "ngu_keycorridor_image", "noveld_image", "noveld_keycorridor_image", "noveld_coef01_image", "noveld_fastrnd_image", "noveld_image_epochs10", "none_image_epochs10", "noveld_image_epochs10_lr25", "none_image_epochs10_lr25", "noveld_image_epochs10_ent0005", "none_image_epochs10_ent0005", "noveld_lindecay_image_epochs10_ent0005", "noveld_image_epochs10_ent0005_batch128", "none_image_epochs10_ent0005_batch128"), "MultiRoom-N6": ("ngu_image", "none_image", "ngu", "count_multiroom", "count", "none", "ngu_minigrid_image", "icm_minigrid_image"), "DoorKey-16x16": ("count_image", "none_image", "count", "none", "count_compass", "none_compass"), "KeyCorridorS4R3": ("ngu_image", "none_image", "ngu_keycorridor_image", "noveld_keycorridor_image", "noveld_image", "none", "count"), "ObstructedMaze-2Dlh": ("noveld_image", "none_image", "none", "count")}.get(task, ("none", "count"))
    assert sorted((p.variant, p.config.train.seed) for p in points) == sorted((v, s) for v in variants for s in range(5))
    baseline = load_config(REPO / "configs" / "doorkey8x8_count_state.yaml")
    for point in points:
        config = point.config
        assert (config.env.id, config.train.total_timesteps) == (env_id, budget)
        assert (config.logging.run_dir, config.logging.run_name) == (str(root), point.name)
        assert (config.train.eval_freq, config.train.n_eval_episodes, config.train.eval_deterministic) == (50_000, 20, False)
        assert not config.logging.tensorboard and not config.logging.progress_bar
        # The new baseline's env and PPO settings, env.id changed; an ``_image`` variant (the image-policy pair of
        # MultiRoom-N6, KeyCorridorS3R3, KeyCorridorS4R3 and DoorKey-16x16, a bonus and its own plain PPO) on the image observation + CNN with PPO
        # batch 256, 4 epochs, lr 7e-4; KeyCorridorS3R3's PPO pairs on the same policy with 10 epochs (``_image_epochs10``)
        # and lr 2.5e-4 (``_image_epochs10_lr25``) or ent_coef 0.0005 (``_image_epochs10_ent0005``, with minibatches of
        # 128 too in ``_image_epochs10_ent0005_batch128``) as well.
        algo, env = baseline.algo, dataclasses.replace(baseline.env, wrappers=[])
        ppo = next((v for suffix, v in IMAGE_POLICY_PPO.items() if point.variant.endswith(suffix)), None)
        if ppo is not None:
            algo = dataclasses.replace(algo, kwargs={**algo.kwargs, "batch_size": 256, **ppo})
            env = dataclasses.replace(env, minigrid_obs="image")
        assert config.algo == algo, point.name
        assert dataclasses.replace(config.env, id=baseline.env.id, wrappers=[]) == env, point.name
        twin = load_config(LADDER / (f"{task}.yaml" if point.variant == "count" else f"{task}_{point.variant}.yaml"))
        assert _cell(config, config.train.seed) == _cell(twin), point.name
        if config.bonus.preset is not None:
            # The preset's values reached the run: the twin check above would pass with the preset ignored too (both
            # would hold the bonus's defaults).
            # Every setting the preset fixes is checked (ICM's reference clips rewards; its preset turns that off).
            fixed = get_preset(config.bonus.name, config.bonus.preset).values()
            kwargs = fixed.pop("kwargs", {})
            assert {key: getattr(config.bonus, key) for key in fixed} == fixed, point.name
            assert kwargs.items() <= config.bonus.kwargs.items(), point.name
    none, count = (next(p.config for p in points if p.variant == v) for v in ("none", "count"))
    assert none.bonus.name == "none" and none.env.wrappers == []
    # Every bonus has its plain PPO on the same policy and PPO settings: the report's baseline for it.
    setups = {p.variant: setup_of(p.config.to_dict()) for p in points}
    plain = {p.variant for p in points if p.config.bonus.name == "none"}
    assert all(any(setups[v] == setups[b] for b in plain) for v in setups), task
    assert (count.bonus.name, count.bonus.kwargs["key"]) == ("count", "state") and count.env.wrappers == baseline.env.wrappers
    if "rnd" in variants:
        # The RND cell runs its authors' settings, written out in the sweep: the bonus class's reference ones.
        rnd = next(p.config.bonus for p in points if p.variant == "rnd")
        reference = (RNDBonus.reference_coef, RNDBonus.reference_normalize_rewards, RNDBonus.reference_clip_rewards)
        assert (rnd.coef, rnd.normalize_rewards, rnd.clip_rewards, rnd.kwargs) == (*reference, {}) == (0.5, "return", None, {})
    if "noveld_image" in variants:
        # NovelD's cell: its authors' settings (the class's reference ones), its first-visit gate on the full state.
        noveld = next(p.config for p in points if p.variant == "noveld_image")
        reference = (NovelDBonus.reference_coef, NovelDBonus.reference_normalize_rewards, NovelDBonus.reference_clip_rewards)
        assert (noveld.bonus.coef, noveld.bonus.normalize_rewards, noveld.bonus.clip_rewards) == reference == (0.05, "none", 1.0)
        assert noveld.bonus.kwargs == {"key": "state"} and noveld.env.wrappers == [{"sb3_intrinsic.wrappers.MiniGridStateKey": {}}]


def test_the_keycorridor_noveld_one_change_cells_differ_from_the_authors_in_that_setting_only() -> None:
    # Session 35's two cells move one of the preset's two settings each: twice the authors' weight, and a predictor
    # three times as fast. The twin check passes with a setting lost on the way (sweep and plain file alike), so the
    # bonus is built as training builds it (build_bonus on bonus_kwargs): the lr must reach the RND optimiser inside NovelD.
    from gymnasium import spaces

    from sb3_intrinsic.experiments.envs_factory import bonus_kwargs
    from sb3_intrinsic.integrations.common import build_bonus

    _, points = load_sweep(LADDER / "sweeps" / "KeyCorridorS3R3.yaml")
    cells = {p.variant: p.config for p in points if p.config.train.seed == 0}
    authors = cells["noveld_image"]
    obs_space, act_space = spaces.Box(0, 255, (7, 7, 3), np.uint8), spaces.Discrete(7)
    expected = {"noveld_image": (0.05, 1.0e-4), "noveld_coef01_image": (0.1, 1.0e-4), "noveld_fastrnd_image": (0.05, 3.0e-4)}
    for variant, (coef, lr) in expected.items():
        config = cells[variant]
        bonus = build_bonus(config.bonus.name, obs_space, act_space, bonus_kwargs(config))
        assert (config.bonus.coef, bonus.rnd.optimizer.param_groups[0]["lr"]) == (coef, lr), variant
        assert (config.bonus.normalize_rewards, config.bonus.clip_rewards, config.env, config.algo) == (
            authors.bonus.normalize_rewards, authors.bonus.clip_rewards, authors.env, authors.algo), variant
    # Sessions 36-38's PPO cells (10 epochs; and lr 2.5e-4, or ent_coef 0.0005, with batch 128 too): the authors' bonus
    # and env exactly. Their PPO settings are checked against IMAGE_POLICY_PPO in
    # test_every_ladder_sweep_point_is_valid_and_is_its_plain_config.
    for variant in ("noveld_image_epochs10", "noveld_image_epochs10_lr25", "noveld_image_epochs10_ent0005", "noveld_image_epochs10_ent0005_batch128"):
        assert (cells[variant].bonus, cells[variant].env) == (authors.bonus, authors.env), variant
    # Session 38's cell: the ent_coef 0.0005 cell with its weight decaying linearly, 0.05 -> 0 over the 1M budget.
    # The twin check passes with the schedule lost on the way (both files would read constant), so the weight is read
    # off the callback training builds, at the budget's start, middle and end: 0.05, 0.025 and 0 by hand.
    decay, constant = cells["noveld_lindecay_image_epochs10_ent0005"], cells["noveld_image_epochs10_ent0005"]
    assert dataclasses.replace(decay.bonus, schedule="constant") == constant.bonus
    assert (decay.algo, decay.env, decay.train.total_timesteps) == (constant.algo, constant.env, 1_000_000)
    env = make_env(decay.env, seed=0, n_envs=2)  # 2 x n_steps 128 = one batch of 256
    try:
        for config, weights in ((decay, [0.05, 0.025, 0.0]), (constant, [0.05, 0.05, 0.05])):
            callback = intrinsic_callback(config)
            callback.init_callback(build_model(config, env))
            assert [round(callback.scaler.coef_fn(p), 6) for p in (1.0, 0.5, 0.0)] == weights, config.bonus.schedule
    finally:
        env.close()


@pytest.mark.parametrize("task", sorted(TASKS))
def test_every_ladder_env_builds_and_its_count_reads_a_state_key(task: str) -> None:
    config = load_config(LADDER / f"{task}.yaml")
    env = make_env(config.env, seed=0, n_envs=1)
    try:
        # FlatObsWrapper: the 7x7x3 view (147 codes) and the mission, 96 characters one-hot over 28 codes: 2835 values
        assert env.reset().shape == (1, 147 + 96 * 28)
        _, rewards, _, infos = env.step(np.array([2]))  # forward
        # Rewards cast to float32 below the VecEnv; MiniGridStateKey writes each step's key into the info.
        assert rewards.dtype == np.float32 and isinstance(infos[0]["state_key"], int)
    finally:
        env.close()


def test_a_ladder_variant_with_a_preset(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from sb3_intrinsic.bonuses import presets
    from sb3_intrinsic.experiments.schema import ConfigError

    sweep = tmp_path / "ladder.yaml"
    sweep.write_text(f"base: {LADDER / 'DoorKey-8x8.yaml'}\ngrid:\n  variant:\n"
                     "    count: {bonus: {name: count, preset: minigrid, kwargs: {key: state}}}\n  train.seed: [0]\n")  # fmt: skip
    # Without the preset in the registry, a variant that names it fails before any run.
    monkeypatch.setattr(presets, "PRESETS", {})
    with pytest.raises(ConfigError, match=r"grid.variant.count: bonus.preset: unknown preset 'minigrid' for bonus 'count' \(count has no presets yet\)"):
        load_sweep(sweep)
    monkeypatch.setattr(presets, "PRESETS", {("count", "minigrid"): presets.BonusPreset(
        "count", "minigrid", coef=0.004, normalize_rewards="none", clip_rewards=False, kwargs={"episodic": True})})  # fmt: skip
    (point,) = load_sweep(sweep)[1]
    bonus = point.config.bonus
    # The whole-mapping variant replaced the base's bonus: the preset's values, the variant's key, count's own beta.
    assert (bonus.coef, bonus.normalize_rewards, bonus.clip_rewards, bonus.kwargs) == (0.004, "none", False, {"episodic": True, "key": "state"})
    assert point.config.env.wrappers == load_config(LADDER / "DoorKey-8x8.yaml").env.wrappers  # the base's coarse state key


def test_every_config_a_ladder_file_names_exists() -> None:
    # The comments point readers at other files (a rung's best config, its plain twin, its sweep): a rename must not
    # leave them pointing nowhere.
    named = {m for path in LADDER.rglob("*.yaml") for m in re.findall(r"configs/[\w./-]+?\.yaml", path.read_text())}
    assert "configs/ladder/DoorKey-16x16_count_compass.yaml" in named  # the best-config pointers are among them
    assert sorted(name for name in named if not (REPO / name).is_file()) == []
