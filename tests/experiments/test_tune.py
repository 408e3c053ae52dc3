"""The tune command: the AUC objective, the tune: section's checks, pruning, a study that resumes, failed trials."""

from __future__ import annotations

import csv
import dataclasses
import subprocess
from pathlib import Path
from typing import Any

import pytest
import yaml

from sb3_intrinsic import runs
from sb3_intrinsic.experiments import train, tune
from sb3_intrinsic.experiments.config import load_config, read_yaml_file
from sb3_intrinsic.experiments.study_preset import check_preset, preset_from_study
from sb3_intrinsic.experiments.tune import (
    PruningReporter,
    TuneConfig,
    load_tune,
    make_pruner,
    parse_space,
    run_objective,
    success_auc,
)

optuna = pytest.importorskip("optuna", reason="the tune command needs optuna (pip install 'sb3-intrinsic[tune]')")

REPO = Path(__file__).resolve().parents[2]
SMOKE = REPO / "configs" / "tune" / "smoke.yaml"


def rows(*points: tuple[float, float]) -> list[dict[str, float]]:
    return [{"timesteps": t, "success_rate": s} for t, s in points]


def tune_file(tmp_path: Path, **tune_keys: Any) -> Path:
    """The smoke tune file with some tune: keys replaced."""
    data = read_yaml_file(SMOKE)
    data["tune"].update(tune_keys)
    path = tmp_path / "tune.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def trials_csv(study_dir: Path) -> list[dict[str, str]]:
    with open(study_dir / "trials.csv", newline="") as f:
        return list(csv.DictReader(f))


def test_auc_is_the_trapezoid_from_zero_over_the_last_step() -> None:
    # (0, 0) -> (100, 0.5) -> (200, 1.0) -> (300, 0.5): 100 * 0.25 + 100 * 0.75 + 100 * 0.75 = 175, over 300 steps.
    assert success_auc(rows((200, 1.0), (100, 0.5), (300, 0.5))) == pytest.approx(175 / 300)
    # Uneven spacing: 50 * 0.2 / 2 + 200 * (0.2 + 0.6) / 2 = 5 + 80, over 250 steps.
    eval_rows = rows((50, 0.2), (250, 0.6))
    assert run_objective(eval_rows, "auc") == pytest.approx(85 / 250)
    assert run_objective(eval_rows, "final") == pytest.approx(0.6)
    assert success_auc(rows((100, 0.4))) == pytest.approx(0.2)
    with pytest.raises(ValueError, match="at least one evaluation row"):
        success_auc([])


def test_auc_of_a_hand_made_eval_csv(tmp_path: Path) -> None:
    for t, s in ((128, 0.1), (256, 0.5), (384, 1.0), (512, 0.9)):
        runs.append_eval_row(tmp_path, {"timesteps": t, "mean_return": s, "std_return": 0.0, "success_rate": s,
                                        "mean_length": 10.0, "n_episodes": 2, "wall_time_s": 1.0})  # fmt: skip
    # 128 * [(0 + 0.1) / 2 + (0.1 + 0.5) / 2 + (0.5 + 1) / 2 + (1 + 0.9) / 2] = 128 * 2.05, over 512 steps.
    assert run_objective(runs.read_eval(tmp_path), "auc") == pytest.approx(0.5125)


@pytest.mark.parametrize(
    ("tune_keys", "message"),
    [
        ({"space": {"bonus.coef": {"low": 0.1, "high": 0.01}}}, "tune.space.bonus.coef: low must be < high, got low 0.1, high 0.01"),
        ({"space": {"bonus.cof": {"low": 0.01, "high": 0.1}}}, "tune.space.bonus.cof: bonus.cof: unknown key; did you mean 'coef'?"),
        ({"space": {"bonus.coef": {"low": 0.0, "high": 0.1, "log": True}}}, "tune.space.bonus.coef: a log range needs low > 0, got 0.0"),
        ({"space": {"train.seed": [0, 1]}}, "tune.space.train.seed: is set by the tune command for each run (train.seed: use tune.seeds)"),
        ({"space": {}}, "tune.space: needs at least one key path to tune, got {}"),
        ({"objective": "aucc"}, "tune.objective: expected auc or final, got 'aucc'"),
        ({"seed": [0]}, "tune.seed: unknown key; did you mean 'seeds'?"),
        ({"seeds": [1, 1]}, "tune.seeds: needs at least one seed, each once, got [1, 1]"),
        ({"first_trial_from_config": True, "space": {"bonus.coef": {"low": 0.02, "high": 0.1}}},
         "tune.first_trial_from_config: bonus.coef is 0.01 in the config, outside its range [0.02, 0.1]"),
    ],
)  # fmt: skip
def test_a_bad_tune_section_is_one_line_with_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture[str], tune_keys: Any, message: str) -> None:
    path = tune_file(tmp_path, study_dir=str(tmp_path / "study"), **tune_keys)
    assert tune.main([str(path)]) == 2
    assert capsys.readouterr().err == f"error: {path}: {message}\n"
    assert not (tmp_path / "study").exists()  # checked before anything ran


def test_ranges_take_the_type_of_their_key() -> None:
    data = read_yaml_file(SMOKE)
    data.pop("tune")
    dims = parse_space(data, {"train.n_eval_episodes": {"low": 2, "high": 6, "step": 2}, "bonus.coef": {"low": 0, "high": 1},
                              "bonus.kwargs.beta": {"low": 0.5, "high": 2.0}, "bonus.kwargs.episodic": [False, True]}, "t.yaml")  # fmt: skip
    # An int key with integer bounds is an integer range; bonus.coef is a float even with bounds written 0 and 1.
    assert [(d.key, d.kind) for d in dims] == [("train.n_eval_episodes", "int"), ("bonus.coef", "float"),
                                               ("bonus.kwargs.beta", "float"), ("bonus.kwargs.episodic", "choice")]  # fmt: skip
    assert dims[0].step == 2 and dims[3].choices == [False, True]


def test_the_median_pruner_stops_a_clearly_worse_trial() -> None:
    # Two seeds of two evaluations each: the reporter numbers the trial's evaluations 0..3 over its seeds.
    curves = {0: [0.5, 0.8, 0.6, 0.9], 1: [0.4, 0.8, 0.7, 1.0], 2: [0.0, 0.1, 0.0, 0.1], 3: [0.6, 0.9, 0.8, 1.0]}
    pruner = make_pruner(TuneConfig(n_startup_trials=2, n_warmup_evals=1))
    study = optuna.create_study(direction="maximize", pruner=pruner)

    def stub(trial: optuna.Trial) -> float:
        reporter = PruningReporter(trial)
        for seed in range(2):
            for i in range(2):
                reporter({"timesteps": 128 * (i + 1), "success_rate": curves[trial.number][2 * seed + i]})
        return 0.0

    study.optimize(stub, n_trials=4)
    states = [t.state for t in study.trials]
    assert states == [optuna.trial.TrialState.COMPLETE] * 2 + [optuna.trial.TrialState.PRUNED, optuna.trial.TrialState.COMPLETE]
    # Evaluation 0 is the warm-up; at evaluation 1 trial 2's best, 0.1, is below the median 0.8 of trials 0 and 1.
    assert study.trials[2].intermediate_values == {0: 0.0, 1: 0.1}
    assert study.trials[3].intermediate_values == {0: 0.6, 1: 0.9, 2: 0.8, 3: 1.0}


def test_a_two_trial_study_resumes_writes_its_best_config_and_requeues_a_killed_trial(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    study_dir = tmp_path / "study"
    args = [str(SMOKE), "--study-dir", str(study_dir)]
    assert tune.main([*args, "--trials", "1"]) == 0  # then it stops: an interruption between trials
    assert "0 of 1 trials ended; 1 to run here" in capsys.readouterr().out
    storage = tune.open_storage(f"sqlite:///{study_dir / 'study.db'}")
    assert len(optuna.load_study(study_name="smoke", storage=storage).trials) == 1
    assert tune.main([*args, "--trials", "2", "--resume"]) == 0
    assert "1 of 2 trials ended; 1 to run here" in capsys.readouterr().out
    study = optuna.load_study(study_name="smoke", storage=storage)
    assert [(t.number, t.state.name) for t in study.trials] == [(0, "COMPLETE"), (1, "COMPLETE")]
    for t in study.trials:  # each trial: a finished run folder per seed; its value the mean of their AUCs
        folders = [study_dir / "trials" / f"trial_{t.number}_seed{seed}" for seed in (0, 1)]
        assert all(runs.is_finished(folder) for folder in folders)
        aucs = [success_auc(runs.read_eval(folder)) for folder in folders]
        assert t.value == pytest.approx(sum(aucs) / 2)
        # Evaluations at 128 and 256 steps of each seed, reported as the trial's evaluations 0 to 3.
        successes = [row["success_rate"] for folder in folders for row in runs.read_eval(folder)]
        assert t.intermediate_values == dict(enumerate(successes))
        assert runs.read_json(folders[1] / runs.POINT_FILE)["variant"] == f"trial_{t.number}"  # type: ignore[index]
        config = yaml.safe_load((folders[1] / runs.CONFIG_FILE).read_text())
        assert config["bonus"]["coef"] == t.params["bonus.coef"] and config["train"]["seed"] == 1

    best = max(study.trials, key=lambda t: t.value)
    best_config = load_config(study_dir / "best_config.yaml")
    assert best_config.bonus.coef == best.params["bonus.coef"]
    assert best_config.bonus.normalize_rewards == best.params["bonus.normalize_rewards"]
    assert best_config.train.seed == 0 and best_config.env.id == "MiniGrid-Empty-5x5-v0"
    assert "tune" not in yaml.safe_load((study_dir / "best_config.yaml").read_text())
    assert [(r["number"], r["state"], float(r["value"])) for r in trials_csv(study_dir)] == [
        (str(t.number), "COMPLETE", pytest.approx(t.value)) for t in study.trials]  # fmt: skip
    # best.json: the best trial exactly as Optuna has it, and what its preset is made of.
    best_json = runs.read_json(study_dir / "best.json")
    assert (best_json["number"], best_json["value"], best_json["params"]) == (best.number, best.value, best.params)  # type: ignore[index]
    assert (best_json["objective"], best_json["seeds"], best_json["complete_trials"]) == ("auc", [0, 1], 2)  # type: ignore[index]
    preset = preset_from_study(study_dir, "smoke")
    assert (preset.bonus, preset.coef, preset.normalize_rewards) == ("count", best.params["bonus.coef"], best.params["bonus.normalize_rewards"])
    assert preset.tasks == ("MiniGrid-Empty-5x5-v0",) and preset.value == best.value and check_preset(preset) == []

    # A trial whose process was killed stays RUNNING; the next run on this host fails it and runs its params again.
    dead = subprocess.Popen(["true"])
    dead.wait()
    with pytest.warns(UserWarning, match="Heartbeat"):  # Optuna's heartbeat runs in optimize(); this trial has none
        killed = study.ask(study.trials[0].distributions)
    killed.set_user_attr("host", tune.HOST)
    killed.set_user_attr("pid", dead.pid)
    assert tune.main([*args, "--trials", "3"]) == 0
    assert "2 of 3 trials ended, 1 interrupted queued again ([2]); 1 to run here" in capsys.readouterr().out
    study = optuna.load_study(study_name="smoke", storage=storage)
    assert [t.state.name for t in study.trials] == ["COMPLETE", "COMPLETE", "FAIL", "COMPLETE"]
    assert study.trials[3].params == study.trials[2].params and study.trials[3].user_attrs["retry_of"] == 2
    # The study has its three trials: a rerun runs none.
    assert tune.main([*args, "--trials", "3"]) == 0
    assert "3 of 3 trials ended; 0 to run here" in capsys.readouterr().out


def test_a_trial_that_raises_is_recorded_and_the_study_goes_on(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path = tune_file(tmp_path, seeds=[3], study_dir=str(tmp_path / "study"))
    real = tune.run_training

    def first_trial_fails(config: Any, run_dir: Any, **kwargs: Any) -> dict[str, Any]:
        if Path(run_dir).name == "trial_0_seed3":
            raise RuntimeError("out of cheese")
        return real(config, run_dir, **kwargs)

    monkeypatch.setattr(tune, "run_training", first_trial_fails)
    assert tune.main([str(path), "--trials", "2"]) == 0
    study = optuna.load_study(study_name="tune", storage=tune.open_storage(f"sqlite:///{tmp_path / 'study' / 'study.db'}"))
    assert [t.state.name for t in study.trials] == ["FAIL", "COMPLETE"]
    assert study.trials[0].user_attrs["error"] == "RuntimeError: out of cheese"
    error = (tmp_path / "study" / "trials" / "trial_0_seed3" / "error.txt").read_text()
    assert error.startswith("RuntimeError: out of cheese\n\nTraceback")
    assert [(r["state"], r["error"]) for r in trials_csv(tmp_path / "study")] == [("FAIL", "RuntimeError: out of cheese"), ("COMPLETE", "")]
    assert tune.ended_trials(study) == 2  # a trial failing on its own counts: a rerun does not retry it


def test_the_first_trial_can_be_the_configs_own_settings(tmp_path: Path) -> None:
    # smoke.yaml's bonus: coef 0.01, normalize_rewards not written (the built-in default's return); TPE would draw others.
    path = tune_file(tmp_path, seeds=[0], first_trial_from_config=True, study_dir=str(tmp_path / "study"))
    assert tune.main([str(path), "--trials", "2"]) == 0
    first, second = trials_csv(tmp_path / "study")
    assert (first["number"], first["bonus.coef"], first["bonus.normalize_rewards"]) == ("0", "0.01", "return")
    assert second["bonus.coef"] != "0.01"
    config = read_yaml_file(tmp_path / "study" / "trials" / "trial_0_seed0" / "config.yaml")
    assert (config["bonus"]["coef"], config["bonus"]["normalize_rewards"]) == (0.01, "return")


def test_the_first_trial_takes_the_choice_that_makes_the_configs_value() -> None:
    # The config reads normalize_rewards true and return alike (as return): the first trial must name a listed choice.
    data = read_yaml_file(SMOKE)
    data.pop("tune")
    data["bonus"]["normalize_rewards"] = True
    dims = parse_space(data, {"bonus.normalize_rewards": [False, True], "bonus.coef": {"low": 0.001, "high": 0.1}}, "t.yaml")
    assert tune.config_params(data, dims, "t.yaml") == {"bonus.normalize_rewards": True, "bonus.coef": 0.01}
    dims = parse_space(data, {"bonus.normalize_rewards": ["none", "return"]}, "t.yaml")
    assert tune.config_params(data, dims, "t.yaml") == {"bonus.normalize_rewards": "return"}


def test_train_runs_a_tune_file_as_the_config_it_is(capsys: pytest.CaptureFixture[str]) -> None:
    assert train.main(["--config", str(SMOKE), "--print-config"]) == 0
    printed = yaml.safe_load(capsys.readouterr().out)
    assert "tune" not in printed and printed["env"]["id"] == "MiniGrid-Empty-5x5-v0" and printed["bonus"]["coef"] == 0.01


def test_the_doorkey_tune_file_is_valid() -> None:
    spec, dims, data = load_tune(REPO / "configs" / "tune" / "doorkey8x8_count.yaml")
    config = load_config(REPO / "configs" / "tune" / "doorkey8x8_count.yaml")
    assert config.env.id == "MiniGrid-DoorKey-8x8-v0" and config.bonus.name == "count"
    assert (config.train.total_timesteps, config.train.eval_freq, config.train.n_eval_episodes) == (200_000, 25_000, 20)
    assert [(d.key, d.kind) for d in dims] == [("bonus.coef", "float"), ("bonus.kwargs.episodic", "choice"), ("bonus.normalize_rewards", "choice")]
    assert (dims[0].low, dims[0].high, dims[0].log) == (1e-3, 1e-1, True)
    assert spec.seeds == [0, 1] and spec.objective == "auc" and spec.pruner == "median"


@pytest.mark.parametrize("path", sorted((REPO / "configs" / "tune").glob("*.yaml")), ids=lambda p: p.stem)
def test_every_shipped_tune_file_loads_and_its_space_names_keys_of_its_config(path: Path) -> None:
    _, dims, _ = load_tune(path)  # a one-line ConfigError otherwise
    config = load_config(path)
    for dim in dims:  # every tuned key exists in the config it tunes: a typo under bonus.kwargs passes load_tune
        tune._value_at(config, dim.key)  # KeyError if not


def test_no_two_shipped_tune_files_share_a_study_folder() -> None:
    # A shared folder is a shared study.db: the second file's trials would join the first's study (its sampler, its
    # best trial, its best_config.yaml), which is how a copied file once pointed at the DoorKey study.
    folders = {path.stem: tune.study_folder(path, load_tune(path)[0]) for path in sorted((REPO / "configs" / "tune").glob("*.yaml"))}
    assert len(set(folders.values())) == len(folders), folders
    assert all(folder.name == stem for stem, folder in folders.items()), folders  # named after its file


def test_the_multiroom_count_study_is_the_doorkey_study_on_the_ladder_env() -> None:
    doorkey = load_tune(REPO / "configs" / "tune" / "doorkey8x8_count_state.yaml")
    multiroom = load_tune(REPO / "configs" / "tune" / "multiroom_n4s5_count_state.yaml")
    assert multiroom[1] == doorkey[1]  # the same space
    # The same study settings but its folder (which the test above keeps apart).
    assert dataclasses.replace(multiroom[0], study_dir=doorkey[0].study_dir) == doorkey[0]
    config = load_config(REPO / "configs" / "tune" / "multiroom_n4s5_count_state.yaml")
    ladder = load_config(REPO / "configs" / "ladder" / "MultiRoom-N4-S5.yaml")
    assert (config.env, config.algo) == (ladder.env, ladder.algo) and config.train.total_timesteps == 300_000


def test_help_lists_every_tune_key_with_its_default(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        tune.main(["--help"])
    out = capsys.readouterr().out
    for key in ("space", "trials", "seeds", "objective", "direction", "pruner", "n_startup_trials", "n_warmup_evals", "sampler_seed", "study_dir"):
        assert f"  tune.{key} (default " in out
    assert "tune.n_warmup_evals (default 1)" in out and "tune.seeds (default [0])" in out
