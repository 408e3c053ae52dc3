"""Presets: plain data, looked up by bonus and name, never drifting from the study they came from."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

import sb3_intrinsic as si
from sb3_intrinsic.bonuses import presets as presets_module
from sb3_intrinsic.bonuses.presets import BonusPreset, apply_preset, get_preset, register_preset
from sb3_intrinsic.experiments.study_preset import check_preset

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture
def registry(monkeypatch: pytest.MonkeyPatch) -> dict:
    """An empty registry of this test's own (the shipped one is left as it is)."""
    fresh: dict = {}
    monkeypatch.setattr(presets_module, "PRESETS", fresh)
    return fresh


def test_every_shipped_preset_is_its_study_best_trial() -> None:
    # With an empty registry this checks nothing yet; each entry added later must match its committed study.
    for preset in presets_module._SHIPPED:
        assert presets_module.PRESETS[(preset.bonus, preset.name)] is preset
        assert (REPO / preset.source / "trials.csv").is_file() and (REPO / preset.source / "best_config.yaml").is_file()
        assert check_preset(preset, REPO) == [], preset


def test_apply_preset_explicit_beats_preset_beats_reference() -> None:
    preset = BonusPreset("count", "hand", coef=0.3, normalize_rewards="reward", kwargs={"beta": 0.5, "episodic": True})
    # None takes the preset's; given values win, kwargs key by key; clip_rewards stays None (the reference's).
    assert apply_preset(preset) == (0.3, "reward", None, {"beta": 0.5, "episodic": True})
    assert apply_preset(preset, coef=0.07, normalize_rewards=False, clip_rewards=2.5, bonus_kwargs={"beta": 3.0}) == (
        0.07, False, 2.5, {"beta": 3.0, "episodic": True})  # fmt: skip
    assert apply_preset(None, coef=None, bonus_kwargs={"beta": 3.0}) == (None, None, None, {"beta": 3.0})


def test_an_unknown_preset_lists_the_ones_the_bonus_has(registry: dict) -> None:
    with pytest.raises(ValueError, match=r"^unknown preset 'minigrid' for bonus 'count' \(count has no presets yet\)$"):
        get_preset("count", "minigrid")
    register_preset(BonusPreset("count", "doorkey", coef=0.02))
    register_preset(BonusPreset("count", "multiroom", coef=0.004))
    register_preset(BonusPreset("rnd", "minigrid", coef=0.5))
    with pytest.raises(ValueError, match=r"^unknown preset 'minigrid' for bonus 'count' \(presets of count: doorkey, multiroom\)$"):
        get_preset("count", "minigrid")
    assert get_preset("rnd", "minigrid").coef == 0.5
    assert [(p.bonus, p.name) for p in si.presets()] == [("count", "doorkey"), ("count", "multiroom"), ("rnd", "minigrid")]
    assert [p.name for p in si.presets("count")] == ["doorkey", "multiroom"]
    with pytest.raises(ValueError, match="bonus 'count' has a preset 'doorkey' already"):
        register_preset(BonusPreset("count", "doorkey", coef=0.03))


def test_a_preset_is_checked_frozen_and_lists_what_it_sets() -> None:
    preset = BonusPreset("noveld", "p", coef=0.1, normalize_rewards=True, clip_rewards=False, kwargs={"alpha": 0.25})
    assert preset.normalize_rewards == "return"  # canonical scheme name, as a config writes it
    assert preset.values() == {"coef": 0.1, "normalize_rewards": "return", "clip_rewards": False, "kwargs": {"alpha": 0.25}}
    with pytest.raises(dataclasses.FrozenInstanceError):
        preset.coef = 0.2  # type: ignore[misc]
    with pytest.raises(TypeError):
        preset.kwargs["alpha"] = 1.0  # type: ignore[index]
    with pytest.raises(ValueError, match="coef must be >= 0, got -0.1"):
        BonusPreset("count", "bad", coef=-0.1)
    with pytest.raises(ValueError, match="clip_rewards must be a number > 0, false or null, got 0"):
        BonusPreset("count", "bad", clip_rewards=0)
    with pytest.raises(ValueError, match="normalize_rewards must be one of"):
        BonusPreset("count", "bad", normalize_rewards="rms")


def test_nested_kwargs_are_frozen_listed_plain_and_merged_key_by_key() -> None:
    # NovelD's RND predictor settings sit one level down: `rnd_kwargs: {lr: ...}`.
    preset = BonusPreset("noveld", "p", coef=0.05, kwargs={"key": "state", "rnd_kwargs": {"lr": 1.0e-4}, "sizes": [64, 64]})
    with pytest.raises(TypeError):
        preset.kwargs["rnd_kwargs"]["lr"] = 1.0  # type: ignore[index]
    # values() is what a YAML study holds: plain dicts and lists (check_preset compares it with a study's best_config).
    values = preset.values()
    assert values == {"coef": 0.05, "kwargs": {"key": "state", "rnd_kwargs": {"lr": 1.0e-4}, "sizes": [64, 64]}}
    assert type(values["kwargs"]["rnd_kwargs"]) is dict and type(values["kwargs"]["sizes"]) is list
    # A user's nested key joins the preset's instead of replacing the whole mapping; a user's value wins.
    _, _, _, kwargs = apply_preset(preset, bonus_kwargs={"rnd_kwargs": {"reduction": "mean"}})
    assert kwargs == {"key": "state", "rnd_kwargs": {"lr": 1.0e-4, "reduction": "mean"}, "sizes": [64, 64]}
    _, _, _, kwargs = apply_preset(preset, bonus_kwargs={"rnd_kwargs": {"lr": 3.0e-4}, "key": "position"})
    assert kwargs == {"key": "position", "rnd_kwargs": {"lr": 3.0e-4}, "sizes": [64, 64]}
    kwargs["rnd_kwargs"]["lr"] = 9.0  # the returned kwargs are the caller's own copy
    assert preset.kwargs["rnd_kwargs"]["lr"] == 1.0e-4
