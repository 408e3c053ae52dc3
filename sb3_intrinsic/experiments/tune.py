"""``python -m sb3_intrinsic.tune CONFIG``: tune a config's settings with Optuna, each trial a set of run folders.

A tune file is an ordinary config (``python -m sb3_intrinsic.train --config`` trains it as it stands and ignores the
``tune:`` section) plus a ``tune:`` section that declares the search space::

    tune:
      space:                                            # key path -> a range or a list of choices
        bonus.coef: {low: 1.0e-3, high: 1.0e-1, log: true}
        bonus.kwargs.beta: {low: 0.5, high: 2.0}        # a float range (the key's type, or a bound written 1.0)
        algo.kwargs.n_epochs: {low: 2, high: 8, step: 2}  # both bounds integers: an integer range
        bonus.normalize_rewards: {choices: [none, return]}  # or simply [none, return]
      seeds: [0, 1]          # seeds per trial, trained one after the other; the objective averages over them
      objective: auc         # auc (default) or final
      pruner: median         # or none

Each trial trains one run folder per seed, ``<study_dir>/trials/trial_<n>_seed<s>/`` (see :mod:`sb3_intrinsic.runs`;
``python -m sb3_intrinsic.report <study_dir>/trials`` reads them, one variant per trial). The study lives in an
Optuna storage, by default ``<study_dir>/study.db`` (SQLite), so re-running the command continues it, and a
shared database URL lets several machines work on one study. After every trial the study folder gets
``trials.csv``, ``best_config.yaml``, the best trial's full config, ready for ``train --config``, and ``best.json``,
the best trial's number, objective value and parameters (``python -m sb3_intrinsic.experiments.study_preset
STUDY_DIR --name NAME`` prints the preset entry of a finished study).

``--trials N`` is the number of trials the study should have ended in all (complete, pruned, or failed by an
error of their own), so re-running with a larger ``N`` adds the difference. A trial whose process was killed is
failed and queued again with its parameters (run from the start, in new run folders): at once by the next
run on the same host (its process is gone), else by Optuna's heartbeat after three minutes without a beat.
Several processes, here or on other machines, tune one study when they run the same command with the same
``--storage`` and ``--study``; each writes its trials into its own ``--study-dir`` (or a shared one), and the
study may end up to one trial per extra worker over ``N``.

Pruning: after each evaluation the trial reports that evaluation's success rate to Optuna at step ``i``, the
trial's evaluation number counted over its seeds in order (seed ``seeds[0]``'s evaluations first); every trial has
the same seeds and evaluation schedule, so the median pruner compares a trial with the others at the same seed
and the same point of training, and can stop it during any seed.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import inspect
import io
import os
import socket
import sys
import textwrap
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Sequence

import numpy as np

from sb3_intrinsic import runs
from sb3_intrinsic.experiments.config import (
    TUNE_SECTION,
    build,
    coerce_free,
    config_from_dict,
    field_docs,
    read_yaml_file,
)
from sb3_intrinsic.experiments.schema import Config, ConfigError
from sb3_intrinsic.experiments.sweep import record_failure
from sb3_intrinsic.experiments.train import run_training

if TYPE_CHECKING:
    import optuna

OBJECTIVES, DIRECTIONS, PRUNERS = ("auc", "final"), ("maximize", "minimize"), ("median", "none")
RANGE_KEYS, CHOICE_TYPES = ("low", "high", "log", "step"), (bool, int, float, str, type(None))
SET_BY_TUNE = ("train.seed", "logging.run_dir", "logging.run_name")  # each trial sets them itself
STUDY_FILE, TRIALS_DIR, TRIALS_CSV, BEST_CONFIG, BEST_JSON = "study.db", "trials", "trials.csv", "best_config.yaml", "best.json"


class TuneError(Exception):
    """A user mistake about a study (one line on stderr, exit status 2)."""


@dataclass
class TuneConfig:
    space: dict[str, Any] = field(default_factory=dict)
    """Key path -> ``{low, high}`` (with ``log: true`` and/or ``step``) or ``{choices: [...]}`` (or a plain list)."""
    trials: int = 20
    """Trials the study should have ended (complete, pruned or failed); ``--trials`` overrides it."""
    seeds: list[int] = field(default_factory=lambda: [0])
    """``train.seed`` of each run of a trial; the trial's value is the mean of the runs' objectives."""
    objective: str = "auc"
    """``auc``: mean success rate over training (see :func:`success_auc`); ``final``: the last evaluation's."""
    direction: str = "maximize"
    """``maximize`` or ``minimize`` the objective."""
    pruner: str = "median"
    """``median``: stop a trial whose best success rate so far is below the median of earlier trials' at the same
    evaluation (Optuna's MedianPruner); ``none``: run every trial to the end."""
    n_startup_trials: int = 5
    """Trials sampled at random before TPE models the space, and trials that must complete before the pruner acts."""
    n_warmup_evals: int = 1
    """Evaluations of a trial (over its seeds) before the pruner may stop it."""
    sampler_seed: int = 0
    """Seed of the TPE sampler of a study this command creates (a resumed or shared study mixes in the process id)."""
    study_dir: str = ""
    """Folder of the study's files and trial run folders; empty: ``runs/tune/<study name>``; ``--study-dir`` overrides."""
    first_trial_from_config: bool = False
    """Make trial 0 of a new study the config's own values of the tuned keys (its reference settings), so the study
    says how far its best is from them; each value must lie in its key's range or choices."""


@dataclass
class Space:
    """One search dimension: a float or integer range, or a list of choices."""

    key: str
    kind: str  # "float", "int" or "choice"
    low: Any = None
    high: Any = None
    log: bool = False
    step: Any = None
    choices: list[Any] = field(default_factory=list)

    def suggest(self, trial: optuna.Trial) -> Any:
        if self.kind == "choice":
            return trial.suggest_categorical(self.key, self.choices)
        if self.kind == "int":
            return trial.suggest_int(self.key, self.low, self.high, step=self.step or 1, log=self.log)
        return trial.suggest_float(self.key, self.low, self.high, step=self.step, log=self.log)


# -- the tune file -------------------------------------------------------------------------------------------------
def _value_at(config: Config, key: str) -> Any:
    node: Any = config.to_dict()
    for part in key.split("."):
        node = node[part]
    return node


def parse_space(data: dict[str, Any], spec: dict[str, Any], source: str) -> list[Space]:
    """The dimensions of ``tune.space``; every bound and choice is checked as a config value of its key."""
    if not spec:
        raise ConfigError(f"{TUNE_SECTION}.space", "needs at least one key path to tune, got {}", source)
    dims = []
    for key, entry in spec.items():
        where = f"{TUNE_SECTION}.space.{key}"
        if key in SET_BY_TUNE:
            raise ConfigError(where, "is set by the tune command for each run (train.seed: use tune.seeds)", source)
        entry = {"choices": entry} if isinstance(entry, list) else entry
        if not isinstance(entry, dict):
            raise ConfigError(where, f"expected {{low, high}}, {{choices: [...]}} or a list, got {entry!r}", source)
        if "choices" in entry:
            choices, extra = entry["choices"], sorted(set(entry) - {"choices"})
            if extra:
                raise ConfigError(where, f"choices take no other keys, got {', '.join(extra)}", source)
            if not isinstance(choices, list) or not choices:
                raise ConfigError(where, f"choices must be a non-empty list, got {choices!r}", source)
            bad = [c for c in choices if not isinstance(c, CHOICE_TYPES)]
            if bad:
                raise ConfigError(where, f"choices must be numbers, strings, booleans or null, got {bad[0]!r}", source)
            dim = Space(key, "choice", choices=choices)
            values = choices
        else:
            unknown = sorted(set(entry) - set(RANGE_KEYS))
            if unknown or "low" not in entry or "high" not in entry:
                raise ConfigError(where, f"a range needs low and high (and optionally log, step), got keys {sorted(entry)}", source)
            low, high, log, step = (coerce_free(entry.get(k)) for k in RANGE_KEYS)
            for name, bound in (("low", low), ("high", high), ("step", step)):
                if bound is not None and (isinstance(bound, bool) or not isinstance(bound, (int, float))):
                    raise ConfigError(where, f"{name} must be a number, got {bound!r}", source)
            if not isinstance(log, (bool, type(None))):
                raise ConfigError(where, f"log must be true or false, got {log!r}", source)
            if not low < high:
                raise ConfigError(where, f"low must be < high, got low {low!r}, high {high!r}", source)
            if log and low <= 0:
                raise ConfigError(where, f"a log range needs low > 0, got {low!r}", source)
            if log and step is not None:
                raise ConfigError(where, "a log range takes no step (Optuna cannot combine them)", source)
            if step is not None and step <= 0:
                raise ConfigError(where, f"step must be > 0, got {step!r}", source)
            dim = Space(key, "float", low, high, bool(log), step)
            values = [low, high]
        configs = [config_from_dict(data, source, assignments=[(key, v, f"{source}: {where}")]) for v in values]
        if dim.kind == "float" and all(isinstance(v, int) for v in (dim.low, dim.high, dim.step or 1)):
            # Integer bounds make an integer range, unless the key itself is a float (bonus.coef: {low: 0, high: 1}).
            if not isinstance(_value_at(configs[0], key), float):
                dim.kind = "int"
        dims.append(dim)
    return dims


def load_tune(path: str | Path) -> tuple[TuneConfig, list[Space], dict[str, Any]]:
    """Read a tune file: its ``tune:`` section, the dimensions of its space, and the config without the section.

    Every mistake is a one-line :class:`ConfigError` naming the file, the key and the value received.
    """
    source = str(path)
    data = read_yaml_file(path)
    if TUNE_SECTION not in data:
        raise ConfigError(TUNE_SECTION, "missing: a tune file is a config with a tune: section holding its space", source)
    raw = data.pop(TUNE_SECTION)
    try:
        spec: TuneConfig = build(TuneConfig, raw, TUNE_SECTION)
    except ConfigError as exc:
        raise exc.with_source(source) from None
    for key, value, valid in (("objective", spec.objective, OBJECTIVES), ("direction", spec.direction, DIRECTIONS),
                              ("pruner", spec.pruner, PRUNERS)):  # fmt: skip
        if value not in valid:
            raise ConfigError(f"{TUNE_SECTION}.{key}", f"expected {' or '.join(valid)}, got {value!r}", source)
    for key, value in (("trials", spec.trials), ("n_startup_trials", spec.n_startup_trials), ("n_warmup_evals", spec.n_warmup_evals)):
        if value < 0:
            raise ConfigError(f"{TUNE_SECTION}.{key}", f"must be >= 0, got {value}", source)
    if not spec.seeds or len(set(spec.seeds)) != len(spec.seeds):
        raise ConfigError(f"{TUNE_SECTION}.seeds", f"needs at least one seed, each once, got {spec.seeds}", source)
    config_from_dict(data, source)  # the config itself, before any trial
    dims = parse_space(data, spec.space, source)
    if spec.first_trial_from_config:
        config_params(data, dims, source)  # each value inside its range, before any trial
    return spec, dims, data


def config_params(data: dict[str, Any], dims: list[Space], source: str) -> dict[str, Any]:
    """The config's own value of each tuned key (``tune.first_trial_from_config``); a ``ConfigError`` for one
    outside its range or choices (Optuna would run it anyway, as a trial the sampler cannot place).

    A choice is matched by the config it makes, so ``normalize_rewards: true`` in the config is the choice ``true``
    or ``return``, whichever the space lists (the config reads both as ``return``).
    """
    config, where = config_from_dict(data, source), f"{TUNE_SECTION}.first_trial_from_config"
    params = {}
    for dim in dims:
        value = _value_at(config, dim.key)
        if dim.kind == "choice":
            made = {c: _value_at(config_from_dict(data, source, assignments=[(dim.key, c, where)]), dim.key) for c in dim.choices}
            matches = [c for c, v in made.items() if v == value]
        else:
            matches = [value] if isinstance(value, (int, float)) and dim.low <= value <= dim.high else []
        if not matches:
            allowed = f"choices {dim.choices}" if dim.kind == "choice" else f"range [{dim.low}, {dim.high}]"
            raise ConfigError(where, f"{dim.key} is {value!r} in the config, outside its {allowed}", source)
        params[dim.key] = matches[0]
    return params


# -- the objective -------------------------------------------------------------------------------------------------
def success_auc(rows: Sequence[dict[str, float]]) -> float:
    """The area under the success-rate curve of ``eval.csv`` rows, divided by the steps it spans.

    With evaluations ``(t_1, s_1), ..., (t_m, s_m)`` sorted by ``timesteps`` and the curve taken to start at
    ``(0, 0)`` (the untrained policy counts as failing), it is the trapezoid rule over ``(0, 0), (t_1, s_1), ...,
    (t_m, s_m)`` divided by ``t_m``, the run's last step: the mean success rate over training, in [0, 1]. It tells
    fast from slow where the final success rate saturates; with evaluations every ``f`` steps it is
    ``mean(s) - s_m / (2 m)``.

    >>> success_auc([{"timesteps": 100, "success_rate": 0.5}, {"timesteps": 200, "success_rate": 1.0},
    ...              {"timesteps": 300, "success_rate": 0.5}])  # (25 + 75 + 75) / 300
    0.5833333333333334
    """
    if not rows:
        raise ValueError("success_auc needs at least one evaluation row, got none")
    ordered = sorted(rows, key=lambda row: row["timesteps"])
    t = np.array([0.0] + [row["timesteps"] for row in ordered])
    s = np.array([0.0] + [row["success_rate"] for row in ordered])
    if t[-1] <= 0:
        raise ValueError(f"success_auc needs a last evaluation after step 0, got timesteps {t[-1]:g}")
    return float(np.sum(np.diff(t) * (s[1:] + s[:-1]) / 2) / t[-1])


def run_objective(rows: Sequence[dict[str, float]], objective: str) -> float:
    """One run's objective: :func:`success_auc`, or the success rate of its last evaluation (``final``)."""
    if objective == "auc":
        return success_auc(rows)
    if not rows:
        raise ValueError("the final objective needs at least one evaluation row, got none")
    return float(max(rows, key=lambda row: row["timesteps"])["success_rate"])


class PruningReporter:
    """``run_training``'s ``on_eval`` hook: report each evaluation's success rate, raise ``TrialPruned`` when told.

    One reporter serves all the seeds of a trial, so steps count the trial's evaluations over its seeds in order.
    """

    def __init__(self, trial: optuna.Trial):
        self.trial, self.step = trial, 0

    def __call__(self, row: dict[str, Any]) -> None:
        import optuna

        step, self.step = self.step, self.step + 1
        self.trial.report(float(row["success_rate"]), step)
        if self.trial.should_prune():
            raise optuna.TrialPruned(f"pruned at evaluation {step} (step {row['timesteps']} of its run): success rate {row['success_rate']:.2f}")


def trial_config(data: dict[str, Any], source: str, params: dict[str, Any], seed: int, run_dir: str = "", run_name: str = "") -> Config:
    """The config of one run: the file's, with a trial's ``params`` and ``seed`` (and its run folder, if given)."""
    assignments = [(key, value, f"{source}: {TUNE_SECTION}.space.{key}") for key, value in params.items()]
    assignments.append(("train.seed", seed, f"{source}: {TUNE_SECTION}.seeds"))
    if run_dir:
        assignments += [("logging.run_dir", run_dir, "tune"), ("logging.run_name", run_name, "tune")]
    return config_from_dict(data, source, assignments=assignments)


def make_objective(spec: TuneConfig, dims: list[Space], data: dict[str, Any], source: str, trials_dir: Path) -> Any:
    """Optuna's objective: train one run folder per seed, return the mean of the runs' objectives.

    A failure is recorded (``error.txt`` in the run folder that raised, the one-line message as the trial's user
    attribute ``error``) and raised again, which marks the trial FAIL; the study goes on.
    """
    import optuna

    def objective(trial: optuna.Trial) -> float:
        # Who runs it: a rerun on this host fails and queues again a RUNNING trial whose process is gone.
        trial.set_user_attr("host", HOST)
        trial.set_user_attr("pid", os.getpid())
        params = {dim.key: dim.suggest(trial) for dim in dims}
        reporter = PruningReporter(trial) if spec.pruner != "none" else None
        values: dict[str, float] = {}
        run_dir = trials_dir
        try:
            for seed in spec.seeds:
                name = f"trial_{trial.number}_seed{seed}"
                run_dir = trials_dir / name
                if run_dir.exists() and any(run_dir.iterdir()):
                    raise TuneError(f"{run_dir} exists already, from another study: give this one its own --study-dir")
                config = trial_config(data, source, params, seed, str(trials_dir), name)
                point = {"name": name, "variant": f"trial_{trial.number}", "trial": trial.number,
                         "labels": {key: str(value) for key, value in params.items()}, "overrides": params}  # fmt: skip
                run_training(config, run_dir, point=point, quiet=True, on_eval=reporter)
                values[str(seed)] = run_objective(runs.read_eval(run_dir), spec.objective)
                trial.set_user_attr("seed_values", values)
        except optuna.TrialPruned:
            raise
        except KeyboardInterrupt:
            trial.set_user_attr("interrupted", True)
            raise
        except Exception as exc:
            trial.set_user_attr("error", record_failure(run_dir, exc))
            raise
        return float(np.mean(list(values.values())))

    return objective


# -- the study -----------------------------------------------------------------------------------------------------
HOST = socket.gethostname()
HEARTBEAT_S = 60  # a trial that has not beaten for 3 of these is failed (and queued again) by the next trial to start


def import_optuna() -> Any:
    try:
        import optuna
    except ImportError:
        raise TuneError("the tune command needs optuna: pip install 'sb3-intrinsic[tune]'") from None
    return optuna


def requeue(study: optuna.Study, trial: optuna.trial.FrozenTrial) -> None:
    """Queue an interrupted trial again with its parameters (Optuna's heartbeat calls it for a stale trial)."""
    study.enqueue_trial(trial.params, user_attrs={"retry_of": trial.number})


def open_storage(url: str) -> optuna.storages.RDBStorage:
    """An Optuna RDB storage (``sqlite:///...``, ``postgresql://...``, ``mysql://...``) with trial heartbeats."""
    import warnings

    optuna = import_optuna()
    # A second process on this machine may hold SQLite's lock for a moment: wait instead of failing.
    engine_kwargs = {"connect_args": {"timeout": 60}} if url.startswith("sqlite") else {}
    # Optuna 4.9 renamed failed_trial_callback (deprecated since) to heartbeat_stale_trial_callback.
    parameters = inspect.signature(optuna.storages.RDBStorage).parameters
    callback = "heartbeat_stale_trial_callback" if "heartbeat_stale_trial_callback" in parameters else "failed_trial_callback"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
        return optuna.storages.RDBStorage(url, engine_kwargs=engine_kwargs, heartbeat_interval=HEARTBEAT_S,
                                          grace_period=3 * HEARTBEAT_S, **{callback: requeue})  # fmt: skip


def _alive(pid: Any) -> bool:
    if not isinstance(pid, int):
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def requeue_interrupted(study: optuna.Study, storage: optuna.storages.BaseStorage) -> list[int]:
    """Fail this host's RUNNING trials whose process has ended; queue each interrupted trial again, once.

    Trials of other hosts are left to the heartbeat (they may still be running). Returns the numbers requeued.
    """
    from optuna.exceptions import UpdateFinishedTrialError
    from optuna.trial import TrialState

    trials = study.get_trials(deepcopy=False)
    retried = {t.user_attrs.get("retry_of") for t in trials}
    requeued = []
    for t in trials:
        if t.number in retried:
            continue
        if t.state == TrialState.RUNNING and t.user_attrs.get("host") == HOST and not _alive(t.user_attrs.get("pid")):
            try:
                storage.set_trial_state_values(t._trial_id, TrialState.FAIL)  # the storage API takes the private id
            except UpdateFinishedTrialError:
                continue  # another process got there first
        elif not (t.state == TrialState.FAIL and t.user_attrs.get("interrupted")):
            continue
        requeue(study, t)
        requeued.append(t.number)
    return requeued


def ended_trials(study: optuna.Study) -> int:
    """Trials that count towards ``--trials``: complete, pruned, or failed by an error of their own (not killed)."""
    from optuna.trial import TrialState

    return sum(1 for t in study.get_trials(deepcopy=False)
               if t.state in (TrialState.COMPLETE, TrialState.PRUNED) or (t.state == TrialState.FAIL and "error" in t.user_attrs))  # fmt: skip


def write_results(study: optuna.Study, spec: TuneConfig, dims: list[Space], data: dict[str, Any], source: str, root: Path) -> Any:
    """Write ``trials.csv`` and (once a trial is complete) ``best_config.yaml`` and ``best.json``; return the best
    trial or ``None``.

    ``best.json`` holds the best trial's ``number``, ``value`` (its objective, the mean over ``seeds``),
    ``seed_values``, ``params`` (exact, as Optuna drew them), and the study's ``objective``, ``direction``,
    ``seeds`` and ``complete_trials``: what a preset records (:mod:`sb3_intrinsic.experiments.study_preset`).
    """
    from optuna.trial import TrialState

    trials = study.get_trials(deepcopy=False)
    columns = ["number", "state", "value", *(dim.key for dim in dims), *(f"value_seed{s}" for s in spec.seeds), "error"]
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=columns, lineterminator="\n")
    writer.writeheader()
    for t in trials:
        seed_values = t.user_attrs.get("seed_values", {})
        error = t.user_attrs.get("error") or ("interrupted" if t.state == TrialState.FAIL and "error" not in t.user_attrs else "")
        writer.writerow({"number": t.number, "state": t.state.name, "value": "" if t.value is None else t.value,
                         **{dim.key: t.params.get(dim.key, "") for dim in dims},
                         **{f"value_seed{s}": seed_values.get(str(s), "") for s in spec.seeds}, "error": error})  # fmt: skip
    runs.atomic_write_text(root / TRIALS_CSV, buffer.getvalue())
    complete = [t for t in trials if t.state == TrialState.COMPLETE]
    if not complete:
        return None
    best = study.best_trial
    config = trial_config(data, source, best.params, spec.seeds[0])
    tuned = ", ".join(f"{key}={value!r}" for key, value in best.params.items())
    header = (f"# The best trial of study {study.study_name!r} ({len(complete)} complete): trial {best.number}, "
              f"{spec.objective} {best.value:.4f} (mean over seeds {spec.seeds}).\n# Tuned: {tuned}\n"
              f"# Written by python -m sb3_intrinsic.tune {source}; train it with python -m sb3_intrinsic.train --config {root / BEST_CONFIG}\n")  # fmt: skip
    runs.atomic_write_text(root / BEST_CONFIG, header + config.to_yaml())
    runs.atomic_write_json(root / BEST_JSON, {
        "study": study.study_name, "config": source, "number": best.number, "value": best.value,
        "seed_values": best.user_attrs.get("seed_values", {}), "params": best.params, "objective": spec.objective,
        "direction": spec.direction, "seeds": spec.seeds, "complete_trials": len(complete),
    })  # fmt: skip
    return best


def make_pruner(spec: TuneConfig) -> optuna.pruners.BasePruner:
    """``tune.pruner``: Optuna's MedianPruner on the evaluations' success rates (steps as :class:`PruningReporter`)."""
    optuna = import_optuna()
    if spec.pruner == "none":
        return optuna.pruners.NopPruner()
    return optuna.pruners.MedianPruner(n_startup_trials=spec.n_startup_trials, n_warmup_steps=spec.n_warmup_evals)


def study_folder(path: str | Path, spec: TuneConfig, study_name: str | None = None, study_dir: str | None = None) -> Path:
    """Where a study keeps its files (and, by default, its ``study.db``): ``--study-dir``, else ``tune.study_dir``,
    else ``runs/tune/<study name>`` (the study name defaults to the file's stem).

    >>> study_folder("configs/tune/smoke.yaml", TuneConfig())
    PosixPath('runs/tune/smoke')
    """
    return Path(study_dir or spec.study_dir or Path("runs") / "tune" / (study_name or Path(path).stem))


def run_tune(path: str | Path, trials: int | None = None, storage: str | None = None, study_name: str | None = None,
             study_dir: str | None = None, resume: bool = False) -> int:  # fmt: skip
    """Run (or continue) the study of a tune file until ``trials`` trials have ended; exit status 0 once one is complete."""
    optuna = import_optuna()
    source = str(path)
    spec, dims, data = load_tune(path)
    name = study_name or Path(path).stem
    root = study_folder(path, spec, study_name, study_dir)
    root.mkdir(parents=True, exist_ok=True)
    url = storage or f"sqlite:///{(root / STUDY_FILE).resolve()}"
    store = open_storage(url)
    exists = name in optuna.get_all_study_names(store)
    trials_dir = root / TRIALS_DIR
    if resume and not exists:
        raise TuneError(f"--resume: {url} has no study {name!r}; drop --resume to start it")
    if not exists and trials_dir.exists() and any(trials_dir.iterdir()):
        raise TuneError(f"{trials_dir} holds the trials of another study: choose another --study-dir")
    identity = {"space": spec.space, "seeds": spec.seeds, "objective": spec.objective, "direction": spec.direction}
    seed = spec.sampler_seed
    if exists:  # a resumed or shared study: workers must not replay each other's draws
        seed = hash((spec.sampler_seed, len(optuna.load_study(study_name=name, storage=store).trials), os.getpid())) % 2**31
    sampler = optuna.samplers.TPESampler(seed=seed, n_startup_trials=spec.n_startup_trials, constant_liar=True)
    study = optuna.create_study(storage=store, study_name=name, direction=spec.direction, sampler=sampler,
                                pruner=make_pruner(spec), load_if_exists=True)  # fmt: skip
    if not exists:
        for key, value in identity.items():
            study.set_user_attr(key, value)
        if spec.first_trial_from_config and not study.trials:  # by the process that creates the study only
            study.enqueue_trial(config_params(data, dims, source), user_attrs={"from_config": True})
    for key, value in identity.items():
        if study.user_attrs.get(key, value) != value:
            raise TuneError(f"study {name!r} was started with tune.{key} {study.user_attrs[key]!r}, {source} has {value!r}: "
                            "tune it as another study (--study NAME)")  # fmt: skip
    requeued = requeue_interrupted(study, store)
    target = spec.trials if trials is None else trials
    todo = max(target - ended_trials(study), 0)
    print(f"study {name!r} in {url}: {ended_trials(study)} of {target} trials ended"
          + (f", {len(requeued)} interrupted queued again ({requeued})" if requeued else "") + f"; {todo} to run here; folder {root}")  # fmt: skip

    def after_trial(study: optuna.Study, trial: optuna.trial.FrozenTrial) -> None:
        seeds = ", ".join(f"{s}: {v:.3f}" for s, v in trial.user_attrs.get("seed_values", {}).items())
        params = ", ".join(f"{key}={value:.4g}" if isinstance(value, float) else f"{key}={value}" for key, value in trial.params.items())
        if trial.state.name == "COMPLETE":
            status = f"{spec.objective} {trial.value:.3f} (seeds {seeds})"
        elif trial.state.name == "PRUNED":
            status = f"pruned after {len(trial.intermediate_values)} evaluations"
        else:
            status = f"FAILED: {trial.user_attrs.get('error', 'interrupted')}"
        print(f"[trial {trial.number}] {status}; {params}", flush=True)
        write_results(study, spec, dims, data, source, root)
        if ended_trials(study) >= target:  # other workers count too
            study.stop()

    if todo:
        objective = make_objective(spec, dims, data, source, trials_dir)
        study.optimize(objective, n_trials=todo, catch=(Exception,), callbacks=[after_trial])
    best = write_results(study, spec, dims, data, source, root)
    if best is None:
        print(f"no trial complete yet: {root / TRIALS_CSV}")
        return 1
    print(f"best: trial {best.number}, {spec.objective} {best.value:.4f}: {root / BEST_CONFIG} (all trials: {root / TRIALS_CSV})")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    defaults = dataclasses.asdict(TuneConfig())
    keys = "\n".join(f"  tune.{key} (default {defaults[key]!r})\n" + textwrap.fill(doc, 110, initial_indent=" " * 6, subsequent_indent=" " * 6)
                     for key, doc in field_docs(TuneConfig).items())  # fmt: skip
    p = argparse.ArgumentParser(prog="python -m sb3_intrinsic.tune", description=__doc__.split("\n")[0],
                                epilog="keys of the config's tune: section:\n" + keys, formatter_class=argparse.RawDescriptionHelpFormatter)  # fmt: skip
    p.add_argument("config", metavar="CONFIG", help="a config with a tune: section")
    p.add_argument("--trials", type=int, help="trials the study should have ended in all (default: tune.trials)")
    p.add_argument("--storage", metavar="URL", help="Optuna storage URL (default: sqlite:///<study dir>/study.db); "
                   "a shared database lets several machines run one study")  # fmt: skip
    p.add_argument("--study", metavar="NAME", help="study name (default: the config file's name)")
    p.add_argument("--study-dir", metavar="DIR", help="folder of the study's files (default: tune.study_dir, else runs/tune/NAME)")
    p.add_argument("--resume", action="store_true", help="continue a study, refusing to start a new one (a plain rerun continues too)")
    args = p.parse_args(argv)
    try:
        if args.trials is not None and args.trials < 0:
            raise TuneError(f"--trials must be >= 0, got {args.trials}")
        optuna = import_optuna()
        optuna.logging.set_verbosity(optuna.logging.ERROR)  # one line per trial of our own instead
        return run_tune(args.config, args.trials, args.storage, args.study, args.study_dir, args.resume)
    except ConfigError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except TuneError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted: run the same command again to continue (the interrupted trial is queued again)", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
