"""A finished study's files as a preset: the entry printed, a preset that drifts from its study refused."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from sb3_intrinsic.bonuses.presets import BonusPreset
from sb3_intrinsic.experiments.config import load_config
from sb3_intrinsic.experiments.study_preset import check_preset, main, preset_entry, preset_from_study

TRIALS = """number,state,value,bonus.coef,bonus.kwargs.episodic,value_seed0,value_seed1,error
0,COMPLETE,0.41,0.05,False,0.4,0.42,
1,COMPLETE,0.615,0.0123,True,0.6,0.63,
2,PRUNED,,0.09,False,,,
3,FAIL,,0.002,True,,,RuntimeError: out of cheese
"""


def study(tmp_path: Path, trials: str = TRIALS, best_number: int = 1, best_value: float = 0.615, coef: float = 0.0123) -> Path:
    """A study folder as ``python -m sb3_intrinsic.tune`` leaves it (trial 1 the best), written by hand."""
    root = tmp_path / "benchmarks" / "results" / "tune" / "doorkey"
    root.mkdir(parents=True)
    (root / "trials.csv").write_text(trials)
    config = load_config(overrides=["env.id=MiniGrid-DoorKey-8x8-v0", "env.env_kwargs={}",
                                    f"bonus={{name: count, coef: {coef}, normalize_rewards: none, kwargs: {{episodic: true, key: state}}}}"])  # fmt: skip
    (root / "best_config.yaml").write_text("# The best trial ...\n" + config.to_yaml())
    (root / "best.json").write_text(json.dumps({"number": best_number, "value": best_value, "direction": "maximize",
                                                "params": {"bonus.coef": coef, "bonus.kwargs.episodic": True}}))  # fmt: skip
    return root


def test_the_preset_of_a_study_is_its_best_trial_bonus_section(tmp_path: Path) -> None:
    root = study(tmp_path)
    preset = preset_from_study(root, "minigrid", source="benchmarks/results/tune/doorkey")
    assert preset.values() == {"coef": 0.0123, "normalize_rewards": "none", "kwargs": {"episodic": True, "key": "state"}}
    assert (preset.bonus, preset.tasks, preset.algo, preset.value) == ("count", ("MiniGrid-DoorKey-8x8-v0",), "PPO", 0.615)
    assert check_preset(preset, tmp_path) == []
    # The printed entry is a Python literal of the same preset.
    entry = preset_entry(preset)
    assert eval(entry.rstrip(","), {"BonusPreset": BonusPreset}) == preset  # noqa: S307  (our own literal, in a test)


def test_a_preset_that_drifts_from_its_study_is_refused(tmp_path: Path) -> None:
    root = study(tmp_path)
    good = preset_from_study(root, "minigrid", source="benchmarks/results/tune/doorkey")
    drifted = BonusPreset(**{**good.__dict__, "coef": 0.02, "kwargs": dict(good.kwargs)})
    assert check_preset(drifted, tmp_path) == [
        "preset count/minigrid has {'coef': 0.02, 'normalize_rewards': 'none', 'kwargs': {'episodic': True, 'key': 'state'}}, "
        "its study's best trial ran {'coef': 0.0123, 'normalize_rewards': 'none', 'kwargs': {'episodic': True, 'key': 'state'}}"]  # fmt: skip
    wrong_task = BonusPreset(**{**good.__dict__, "tasks": ("MiniGrid-KeyCorridorS3R3-v0",), "kwargs": dict(good.kwargs)})
    assert check_preset(wrong_task, tmp_path) == [
        "preset count/minigrid: tasks ('MiniGrid-KeyCorridorS3R3-v0',) leave out the study's task 'MiniGrid-DoorKey-8x8-v0'"]
    (root / "best_config.yaml").unlink()
    assert check_preset(good, tmp_path) == [f"preset count/minigrid: {tmp_path / good.source} is not a finished study folder: it has no best_config.yaml"]


def test_study_files_that_disagree_make_no_preset(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # best.json names trial 0, but trials.csv's best complete trial is 1 (0.615 > 0.41).
    root = study(tmp_path, best_number=0, best_value=0.41)
    assert main([str(root), "--name", "minigrid"]) == 2
    err = capsys.readouterr().err
    assert "trials.csv's best complete trial is 1 (0.615), best.json has 0 (0.41)" in err and err.count("\n") == 1
    other = study(tmp_path / "b", coef=0.0124)  # best_config.yaml and best.json ran 0.0124, trials.csv says 0.0123
    with pytest.raises(ValueError, match=r"trials.csv's best trial has bonus.coef='0.0123', best.json 0.0124"):
        preset_from_study(other, "minigrid")


def test_main_prints_the_entry(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    root = study(tmp_path)
    assert main([str(root), "--name", "minigrid", "--source", "benchmarks/results/tune/doorkey"]) == 0
    assert capsys.readouterr().out == (
        "BonusPreset(\n"
        "    bonus='count', name='minigrid', coef=0.0123, normalize_rewards='none', kwargs={'episodic': True, 'key': 'state'},\n"
        "    tasks=('MiniGrid-DoorKey-8x8-v0',), algo='PPO', source='benchmarks/results/tune/doorkey', value=0.615,\n"
        "),\n"
    )


def test_the_table_lists_every_preset(capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    from sb3_intrinsic.bonuses import presets

    monkeypatch.setattr(presets, "PRESETS", {("count", "minigrid"): BonusPreset(
        "count", "minigrid", coef=0.0123, kwargs={"key": "state"}, tasks=("MiniGrid-DoorKey-8x8-v0",),
        source="benchmarks/results/tune/doorkey", value=0.6154)})  # fmt: skip
    assert main(["--table"]) == 0
    assert capsys.readouterr().out.splitlines()[2] == (
        "| count | minigrid | `coef: 0.0123`, `kwargs: {'key': 'state'}` | MiniGrid-DoorKey-8x8-v0 | PPO | 0.615 | `benchmarks/results/tune/doorkey` |")
    with pytest.raises(SystemExit):
        main(["benchmarks/results/tune/doorkey"])  # no --name
