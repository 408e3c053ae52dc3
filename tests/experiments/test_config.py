"""The config schema: coercion by type, and one-line errors (file, key path, value) with exit status 2."""

from __future__ import annotations

import dataclasses
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from sb3_intrinsic.experiments import config as cfg
from sb3_intrinsic.experiments.config import field_docs, load_config
from sb3_intrinsic.experiments.schema import Config, ConfigError
from sb3_intrinsic.experiments.train import main

REPO = Path(__file__).resolve().parents[2]


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "run.yaml"
    path.write_text(text)
    return path


def error_line(capsys: pytest.CaptureFixture[str], argv: list[str]) -> str:
    """Run the CLI in-process; it must return 2 and print exactly one line on stderr."""
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("error: "), err
    return err.strip()


def test_scientific_notation_is_coerced_by_type(tmp_path: Path) -> None:
    # PyYAML reads 3e-4 and 2e5 as strings; the schema's types make them numbers again.
    path = write(tmp_path, "bonus:\n  coef: 3e-4\ntrain:\n  total_timesteps: 2e5\nalgo:\n  kwargs:\n    learning_rate: 1e-3\n    n_steps: 1.6e1\n")
    assert yaml.safe_load(path.read_text())["bonus"]["coef"] == "3e-4"
    config = load_config(path)
    assert config.bonus.coef == pytest.approx(3e-4)
    assert config.train.total_timesteps == 200_000 and isinstance(config.train.total_timesteps, int)
    assert config.algo.kwargs["learning_rate"] == pytest.approx(1e-3)
    assert config.algo.kwargs["n_steps"] == 16 and isinstance(config.algo.kwargs["n_steps"], int)  # PPO's n_steps: int


def test_optimiser_keywords_of_a_bonus_are_coerced_by_their_declared_types(tmp_path: Path) -> None:
    path = write(tmp_path, "bonus:\n  name: rnd\n  kwargs:\n    lr: 3e-4\n    n_epochs: 2.0\n    max_grad_norm: 1e1\n")
    config = load_config(path)
    assert config.bonus.kwargs == {"lr": pytest.approx(3e-4), "n_epochs": 2, "max_grad_norm": pytest.approx(10.0)}
    assert isinstance(config.bonus.kwargs["n_epochs"], int)


def test_overrides_are_read_as_yaml_and_typed(tmp_path: Path) -> None:
    path = write(tmp_path, "env:\n  id: MiniGrid-Empty-5x5-v0\n")
    config = load_config(path, ["bonus.coef=0.05", "env.id=MiniGrid-DoorKey-16x16-v0", "algo.policy_kwargs.net_arch=[32, 16]",
                                "bonus.kwargs.episodic=true", "train.seed=3"])  # fmt: skip
    assert config.bonus.coef == 0.05 and config.env.id == "MiniGrid-DoorKey-16x16-v0" and config.train.seed == 3
    assert config.algo.policy_kwargs == {"net_arch": [32, 16]} and config.bonus.kwargs == {"episodic": True}
    # Keys the file leaves out keep the schema's defaults.
    assert config.env.n_envs == cfg.EnvConfig().n_envs


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("bonus:\n  cof: 0.1\n", "bonus.cof: unknown key; did you mean 'coef'?"),
        ("train:\n  total_timesteps: lots\n", "train.total_timesteps: expected int, got 'lots' (str)"),
        ("train:\n  seed: 1.5\n", "train.seed: expected int, got 1.5 (float)"),
        ("bonus:\n  name: cuont\n", "bonus.name: unknown bonus 'cuont'; did you mean 'count'?"),
        ("algo:\n  name: PPO2\n", "algo.name: unknown algorithm 'PPO2'; did you mean 'PPO'?"),
        ("env:\n  id: MiniGrid-DoorKey-8x9-v0\n", "env.id: unknown environment id 'MiniGrid-DoorKey-8x9-v0'; did you mean 'MiniGrid-DoorKey-8x8-v0'?"),
        ("env:\n  wrappers: [minigrid.wrappers.ImgObsWraper]\n", "env.wrappers[0]: cannot import 'minigrid.wrappers.ImgObsWraper'"),
        ("algo:\n  policy_kwargs:\n    activation_fn: torch.nn.Relu\n", "algo.policy_kwargs.activation_fn: cannot import 'torch.nn.Relu'"),
        ("bonus:\n  coef: -0.5\n", "bonus.coef: must be >= 0, got -0.5"),
        ("env:\n  n_envs: 0\n", "env.n_envs: must be >= 1, got 0"),
        ("bonus:\n  schedule: cosine\n", "bonus.schedule: must be one of constant, linear, exponential, got 'cosine'"),
        ("algo:\n  kwargs:\n    n_step: 64\n", "algo.kwargs.n_step: unknown argument of PPO; did you mean 'n_steps'?"),
        ("bonus:\n  kwargs:\n    bta: 2.0\n", "bonus.kwargs.bta: unknown argument of CountBonus; did you mean 'beta'?"),
        # The optimiser keywords are declared once (OptimizerKwargs) and still checked one by one, with their types.
        ("bonus:\n  name: rnd\n  kwargs:\n    lrr: 1.0e-4\n", "bonus.kwargs.lrr: unknown argument of RNDBonus; did you mean 'lr'?"),
        ("bonus:\n  name: icm\n  kwargs:\n    n_epoch: 2\n", "bonus.kwargs.n_epoch: unknown argument of ICMBonus; did you mean 'n_epochs'?"),
        ("bonus:\n  name: ngu\n  kwargs:\n    batch_size: 2.5\n", "bonus.kwargs.batch_size: expected int, got 2.5 (float)"),
        ("bonus:\n  name: e3b\n  kwargs:\n    device: cuda\n", "bonus.kwargs.device: is set by train.device, not in bonus.kwargs"),
        ("algo:\n  kwargs:\n    seed: 3\n", "algo.kwargs.seed: is set by train.seed, not in algo.kwargs"),
        ("algo:\n  kwargs:\n    n_epochs: 2.5\n", "algo.kwargs.n_epochs: expected int, got 2.5 (float)"),
        ("bonus:\n  kwargs:\n    episodic: maybe\n", "bonus.kwargs.episodic: expected bool, got 'maybe' (str)"),
        ("bonus: 3\n", "bonus: expected a mapping of keys, got 3 (int)"),
    ],
)
def test_each_mistake_is_one_line_naming_file_key_and_value(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], text: str, expected: str
) -> None:
    path = write(tmp_path, text)
    assert error_line(capsys, ["--config", str(path)]).startswith(f"error: {path}: {expected}")


def test_an_override_mistake_names_the_override(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = write(tmp_path, "bonus:\n  coef: 0.01\n")
    line = error_line(capsys, ["--config", str(path), "--set", "bonus.coef=-2"])
    assert line == "error: --set bonus.coef=-2: bonus.coef: must be >= 0, got -2.0"
    # The file's own mistake is still blamed on the file when an unrelated override is given.
    path = write(tmp_path, "bonus:\n  coef: -1\n")
    assert error_line(capsys, ["--config", str(path), "--set", "train.seed=4"]).startswith(f"error: {path}: bonus.coef")


def test_missing_file_and_yaml_syntax(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    missing = tmp_path / "nope.yaml"
    assert error_line(capsys, ["--config", str(missing)]) == f"error: {missing}: cannot read the config file: No such file or directory"
    path = write(tmp_path, "env:\n  id: [unclosed\n")
    assert error_line(capsys, ["--config", str(path)]).startswith(f"error: {path}: YAML syntax error at line 3")


def test_exit_status_2_and_no_traceback_from_the_command_line(tmp_path: Path) -> None:
    path = write(tmp_path, "algo:\n  name: PPOO\n")
    proc = subprocess.run([sys.executable, "-m", "sb3_intrinsic.train", "--config", str(path)], capture_output=True, text=True, cwd=tmp_path)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr and proc.stderr.count("\n") == 1
    assert f"{path}: algo.name: unknown algorithm 'PPOO'" in proc.stderr


def test_print_config_round_trips(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = write(tmp_path, "bonus:\n  coef: 2e-3\n  kwargs: {episodic: true, beta: 0.5}\ntrain: {seed: 9}\n")
    assert main(["--config", str(path), "--set", "env.n_envs=3", "--print-config"]) == 0
    printed = capsys.readouterr().out
    again = cfg.config_from_dict(yaml.safe_load(printed))
    assert again == load_config(path, ["env.n_envs=3"])
    assert again.env.n_envs == 3 and again.bonus.coef == 0.002 and again.bonus.kwargs == {"episodic": True, "beta": 0.5}


def test_every_key_is_documented() -> None:
    for section in dataclasses.fields(Config):
        cls = type(getattr(Config(), section.name))
        names = {f.name for f in dataclasses.fields(cls)}
        assert set(field_docs(cls)) == names, cls.__name__
    assert set(field_docs(Config)) == {f.name for f in dataclasses.fields(Config)}
    assert "bonus.coef (float or null, default 0.5)" in cfg.describe_schema()  # null: the bonus's reference


def test_shipped_configs_are_valid() -> None:
    shipped = sorted((REPO / "configs").glob("*.yaml"))
    assert shipped, "configs/*.yaml missing"
    for path in shipped:
        load_config(path)
    # configs/default.yaml is a copy of the packaged default the CLI runs with no arguments.
    assert (REPO / "configs" / "default.yaml").read_text() == cfg.default_config_text()


def test_config_error_is_one_line() -> None:
    exc = ConfigError("a.b", "bad\nvalue", "f.yaml")
    assert str(exc) == "f.yaml: a.b: bad value"


@pytest.mark.parametrize("text", ["", "  \n\t\n", "# only a comment\n"])
def test_an_empty_config_file_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str], text: str) -> None:
    # It used to train the schema's defaults silently: a truncated file must not start a run nobody asked for.
    path = write(tmp_path, text)
    line = error_line(capsys, ["--config", str(path)])
    assert line == f"error: {path}: the config file is empty (no keys): write the keys to change, or leave out --config for the built-in default"
    assert not (tmp_path / "runs").exists()


def test_schema_defaults_are_the_built_in_default_config() -> None:
    # One source of defaults: the built-in default file and the dataclasses agree key for key.
    assert load_config() == Config()
    assert cfg.config_from_dict({}) == Config()
    assert Config().env.id == "sb3_intrinsic/DeepSea-v0" and Config().train.total_timesteps == 50_000


def test_kwargs_defaults_follow_the_env_algorithm_and_bonus_they_configure(tmp_path: Path) -> None:
    # Deep sea's env_kwargs, PPO's kwargs and the count bonus's kwargs are defaults for those only.
    other = load_config(write(tmp_path, "env: {id: CartPole-v1}\nalgo: {name: DQN}\nbonus: {name: rnd}\n"))
    assert other.env.env_kwargs == {} and other.algo.kwargs == {} and other.bonus.kwargs == {}
    same = load_config(write(tmp_path, "env: {n_envs: 3}\nalgo: {name: PPO}\nbonus: {name: count, coef: 0.25}\n"))
    assert same.env.env_kwargs == {"size": 20, "observation": "one_hot"} and same.algo.kwargs["n_steps"] == 128
    assert same.bonus.kwargs == {"beta": 1.0, "episodic": False} and same.bonus.coef == 0.25 and same.env.n_envs == 3
    # The coefficient and normaliser follow the bonus too: another bonus gets its reference (null), count keeps 0.5.
    assert (other.bonus.coef, other.bonus.normalize_rewards) == (None, None)
    assert same.bonus.normalize_rewards == "return"


def test_a_bare_bonus_in_a_config_gets_its_reference_and_booleans_still_work() -> None:
    from sb3_intrinsic.experiments.envs_factory import intrinsic_callback

    config = load_config(overrides=["bonus={name: noveld}"])
    assert (config.bonus.coef, config.bonus.normalize_rewards, config.bonus.clip_rewards) == (None, None, None)
    callback = intrinsic_callback(config)
    assert callback._requested == (None, None, None)  # resolved against NovelD's reference when the bonus is built
    config = load_config(overrides=["bonus.normalize_rewards=false", "bonus.clip_rewards=2"])
    assert (config.bonus.normalize_rewards, config.bonus.clip_rewards) == ("none", 2.0)
    assert load_config(overrides=["bonus.normalize_rewards=Reward"]).bonus.normalize_rewards == "reward"


def test_wrong_normaliser_or_clip_in_a_config_is_one_line(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match=r"bonus.normalize_rewards: must be one of 'none', 'return', 'reward', 'standardize'.*got 'rms'"):
        load_config(overrides=["bonus.normalize_rewards=rms"])
    with pytest.raises(ConfigError, match=r"bonus.clip_rewards: must be a number > 0.*got 0.0"):
        load_config(overrides=["bonus.clip_rewards=0"])


def test_a_state_keyed_bonus_on_minigrid_gets_the_state_key_wrapper() -> None:
    base = ["env.id=MiniGrid-Empty-5x5-v0", "env.env_kwargs={}"]
    config = load_config(overrides=[*base, "bonus={name: count, kwargs: {key: state}}"])
    assert config.env.wrappers == ["sb3_intrinsic.wrappers.MiniGridStateKey"]
    listed = "env.wrappers=[{sb3_intrinsic.wrappers.MiniGridStateKey: {fields: [position]}}]"
    config = load_config(overrides=[*base, listed, "bonus={name: count, kwargs: {key: state}}"])
    assert len(config.env.wrappers) == 1  # listed by the user (to choose fields): not added twice
    assert load_config(overrides=[*base, "bonus={name: count}"]).env.wrappers == []
    assert load_config(overrides=["bonus={name: count, kwargs: {key: state}}"]).env.wrappers == []  # not MiniGrid


@pytest.fixture
def hand_preset(monkeypatch: pytest.MonkeyPatch) -> None:
    from sb3_intrinsic.bonuses import presets

    hand = presets.BonusPreset("count", "hand", coef=0.3, normalize_rewards="reward", clip_rewards=0.7, kwargs={"beta": 0.5, "episodic": True})
    monkeypatch.setattr(presets, "PRESETS", {("count", "hand"): hand, ("noveld", "coef_only"): presets.BonusPreset("noveld", "coef_only", coef=0.2)})


def test_bonus_preset_fills_what_the_config_leaves_out(tmp_path: Path, hand_preset: None) -> None:
    from sb3_intrinsic.experiments.envs_factory import intrinsic_callback

    # name: count is the default's bonus, yet its default coef 0.5, "return" and kwargs give way to the preset.
    config = load_config(write(tmp_path, "bonus: {name: count, preset: hand}\n"))
    assert (config.bonus.coef, config.bonus.normalize_rewards, config.bonus.clip_rewards) == (0.3, "reward", 0.7)
    assert config.bonus.kwargs == {"beta": 0.5, "episodic": True} and config.bonus.preset == "hand"
    # Written keys win, kwargs key by key; the run's config.yaml holds the merged values beside the preset's name.
    written = load_config(write(tmp_path, "bonus: {name: count, preset: hand, coef: 0.05, clip_rewards: false, kwargs: {beta: 2.0}}\n"))
    assert (written.bonus.coef, written.bonus.normalize_rewards, written.bonus.clip_rewards) == (0.05, "reward", False)
    assert written.bonus.kwargs == {"beta": 2.0, "episodic": True}
    assert cfg.config_from_dict(yaml.safe_load(written.to_yaml())) == written  # a resumed run trains the same
    callback = intrinsic_callback(written)
    assert callback._requested == (0.05, "reward", False) and callback.bonus_kwargs == {"beta": 2.0, "episodic": True}
    # What the preset leaves out stays null: the bonus's reference when it is built (NovelD: "none", clip 1).
    partial = load_config(overrides=["bonus={name: noveld, preset: coef_only}"])
    assert (partial.bonus.coef, partial.bonus.normalize_rewards, partial.bonus.clip_rewards, partial.bonus.kwargs) == (0.2, None, None, {})
    # A dotted --set onto a config's bonus keeps its other keys; bonus.name: none ignores the preset.
    dotted = load_config(overrides=["bonus.preset=hand"])  # the default file writes coef 0.5, not clip_rewards
    assert (dotted.bonus.coef, dotted.bonus.clip_rewards) == (0.5, 0.7)
    assert load_config(overrides=["bonus={name: none, preset: nope}"]).bonus.name == "none"


def test_an_unknown_bonus_preset_is_one_line_with_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture[str], hand_preset: None) -> None:
    path = write(tmp_path, "bonus: {name: count, preset: minigrid}\n")
    assert error_line(capsys, ["--config", str(path), "--print-config"]) == (
        f"error: {path}: bonus.preset: unknown preset 'minigrid' for bonus 'count' (presets of count: hand)")  # fmt: skip
    assert error_line(capsys, ["--set", "bonus={name: rnd, preset: hand}", "--print-config"]) == (
        "error: --set bonus={name: rnd, preset: hand}: bonus.preset: unknown preset 'hand' for bonus 'rnd' (rnd has no presets yet)")  # fmt: skip
    err = error_line(capsys, ["--set", "algo={name: IntrinsicPPO}", "--set", "bonus={name: count, preset: hand}", "--print-config"])
    assert "bonus.preset: presets are tuned with the reward callback" in err
