"""A finished tuning study as a preset: read its files, print the entry, check a preset against them.

``python -m sb3_intrinsic.tune`` leaves in its study folder ``trials.csv`` (every trial), ``best_config.yaml`` (the
best trial's full config) and ``best.json`` (the best trial's number, objective value and parameters). Commit
those three under ``benchmarks/results/tune/<study>/`` (not ``trials/`` nor ``study.db``), then::

    python -m sb3_intrinsic.experiments.study_preset benchmarks/results/tune/<study> --name minigrid

prints the :class:`~sb3_intrinsic.bonuses.presets.BonusPreset` entry (a Python literal) to paste into
``_SHIPPED`` in ``sb3_intrinsic/bonuses/presets.py``. A preset holds the best trial's whole bonus section as it
ran (``coef``, ``normalize_rewards``, ``clip_rewards``, ``kwargs``); :func:`check_preset` (run by the tests on
every shipped preset) refuses one whose values, bonus, task, algorithm or objective value differ from its study's.
``python -m sb3_intrinsic.experiments.study_preset --table`` prints the README's table of the presets there are.
"""

from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path
from typing import Any, Sequence

from sb3_intrinsic import runs
from sb3_intrinsic.bonuses.presets import BonusPreset, presets
from sb3_intrinsic.bonuses.registry import bonus_class
from sb3_intrinsic.experiments.config import read_yaml_file
from sb3_intrinsic.experiments.schema import ConfigError
from sb3_intrinsic.normalization import normalize_scheme

TRIALS_CSV, BEST_CONFIG, BEST_JSON = "trials.csv", "best_config.yaml", "best.json"
#: Settings of the bonus section a preset cannot carry: a study that changed them cannot become a preset.
NOT_IN_PRESETS = {"schedule": "constant", "final_coef": 0.0}


def study_files(study_dir: str | Path) -> tuple[dict[str, Any], dict[str, Any], list[dict[str, str]]]:
    """``(best.json, best_config.yaml, trials.csv rows)`` of a study folder; a ``FileNotFoundError`` names what is missing."""
    root = Path(study_dir)
    missing = [name for name in (TRIALS_CSV, BEST_CONFIG, BEST_JSON) if not (root / name).is_file()]
    if missing:
        raise FileNotFoundError(f"{root} is not a finished study folder: it has no {', '.join(missing)}")
    best = runs.read_json(root / BEST_JSON)
    if not isinstance(best, dict) or "params" not in best or "value" not in best:
        raise ValueError(f"{root / BEST_JSON} holds no best trial (params and value)")
    with open(root / TRIALS_CSV, newline="") as f:
        rows = list(csv.DictReader(f))
    return best, read_yaml_file(root / BEST_CONFIG), rows


def _cell(value: Any) -> str:
    """A parameter as ``trials.csv`` writes it (``csv`` writes ``str(value)``, ``""`` for ``None``)."""
    return "" if value is None else str(value)


def study_problems(best: dict[str, Any], config: dict[str, Any], rows: list[dict[str, str]]) -> list[str]:
    """What disagrees between a study's three files (``best.json`` is the reference); ``[]`` when they agree."""
    problems = []
    complete = [row for row in rows if row.get("state") == "COMPLETE" and row.get("value", "") != ""]
    if not complete:
        return ["trials.csv has no complete trial"]
    pick = min if best.get("direction") == "minimize" else max
    top = pick(complete, key=lambda row: float(row["value"]))
    if int(top["number"]) != int(best["number"]) or float(top["value"]) != float(best["value"]):
        problems.append(f"trials.csv's best complete trial is {top['number']} ({top['value']}), best.json has {best['number']} ({best['value']})")
    for key, value in best["params"].items():
        if top.get(key) != _cell(value):
            problems.append(f"trials.csv's best trial has {key}={top.get(key)!r}, best.json {value!r}")
        node: Any = config
        for part in key.split("."):
            node = node.get(part) if isinstance(node, dict) else None
        if node != value and not (key == "bonus.normalize_rewards" and _scheme(node) == _scheme(value)):
            problems.append(f"best_config.yaml has {key}={node!r}, best.json {value!r}")
    return problems


def _scheme(value: Any) -> Any:
    try:
        return normalize_scheme(value)
    except ValueError:
        return value


def preset_from_study(study_dir: str | Path, name: str, source: str | None = None) -> BonusPreset:
    """The preset of a finished study: its best trial's bonus section, task, algorithm and objective value.

    :param source: the study folder as the preset records it (default: ``study_dir`` as given, which should be
        the path from the repository root, ``benchmarks/results/tune/<study>``)
    """
    best, config, rows = study_files(study_dir)
    problems = study_problems(best, config, rows)
    if problems:
        raise ValueError(f"{study_dir}: the study's files disagree: {'; '.join(problems)}")
    bonus = config.get("bonus") or {}
    for key, default in NOT_IN_PRESETS.items():
        if bonus.get(key, default) != default:
            raise ValueError(f"{study_dir}: bonus.{key} is {bonus[key]!r}; a preset carries no {key} (only {default!r})")
    if str(bonus.get("name", "none")).lower() == "none":
        raise ValueError(f"{study_dir}: the best trial has no bonus (bonus.name: none)")
    return BonusPreset(
        bonus=bonus_class(bonus["name"]).name, name=name, coef=bonus.get("coef"),
        normalize_rewards=bonus.get("normalize_rewards"), clip_rewards=bonus.get("clip_rewards"),
        kwargs=bonus.get("kwargs") or {}, tasks=(str(config["env"]["id"]),), algo=str(config["algo"]["name"]),
        source=str(source if source is not None else study_dir), value=float(best["value"]),
    )  # fmt: skip


def check_preset(preset: BonusPreset, repo_root: str | Path = ".") -> list[str]:
    """Why ``preset`` is not its study's (``preset.source`` under ``repo_root``); ``[]`` when it is."""
    where = f"preset {preset.bonus}/{preset.name}"
    if not preset.source:
        return [f"{where} names no source study folder"]
    try:
        expected = preset_from_study(Path(repo_root) / preset.source, preset.name, preset.source)
    except (OSError, ValueError, ConfigError) as exc:
        return [f"{where}: {exc}"]
    problems = []
    if preset.values() != expected.values():
        problems.append(f"{where} has {preset.values()}, its study's best trial ran {expected.values()}")
    for key in ("bonus", "algo", "value"):
        if getattr(preset, key) != getattr(expected, key):
            problems.append(f"{where}: {key} is {getattr(preset, key)!r}, its study's is {getattr(expected, key)!r}")
    if not set(expected.tasks) <= set(preset.tasks):
        problems.append(f"{where}: tasks {preset.tasks} leave out the study's task {expected.tasks[0]!r}")
    return problems


def preset_entry(preset: BonusPreset) -> str:
    """``preset`` as the Python literal of an entry of ``_SHIPPED`` (keyword arguments, defaults left out).

    >>> print(preset_entry(BonusPreset("count", "minigrid", coef=0.02, kwargs={"episodic": True}, tasks=("T-v0",),
    ...                                source="benchmarks/results/tune/t", value=0.5)))
    BonusPreset(
        bonus='count', name='minigrid', coef=0.02, kwargs={'episodic': True},
        tasks=('T-v0',), algo='PPO', source='benchmarks/results/tune/t', value=0.5,
    ),
    """
    values = ", ".join(f"{key}={value!r}" for key, value in preset.values().items())
    head = f"bonus={preset.bonus!r}, name={preset.name!r}" + (f", {values}" if values else "")
    tail = f"tasks={preset.tasks!r}, algo={preset.algo!r}, source={preset.source!r}, value={preset.value!r}"
    return f"BonusPreset(\n    {head},\n    {tail},\n),"


def presets_table() -> str:
    """The README's table: one row per preset (:func:`sb3_intrinsic.presets`), with the study it came from.

    >>> row = presets_table().splitlines()[3]  # after the header, sorted by bonus and name: count's second
    >>> row.split(" | ")[:2], row.split(" | ")[-3:]
    (['| count', 'minigrid'], ['PPO', '0.867', '`benchmarks/results/tune/doorkey8x8_count_state` |'])
    """
    lines = ["| bonus | preset | values | tuned on | algorithm | objective | source |", "|---|---|---|---|---|---|---|"]
    for preset in presets():
        values = ", ".join(f"`{key}: {value}`" for key, value in preset.values().items())
        value = "" if preset.value is None else f"{preset.value:.3f}"
        lines.append(f"| {preset.bonus} | {preset.name} | {values} | {', '.join(preset.tasks)} | {preset.algo} | {value} | `{preset.source}` |")
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m sb3_intrinsic.experiments.study_preset", description=__doc__.split("\n")[0])
    p.add_argument("study_dir", metavar="STUDY_DIR", nargs="?", help="a finished study folder (trials.csv, best_config.yaml, best.json)")
    p.add_argument("--name", help="the preset's name (e.g. minigrid)")
    p.add_argument("--source", help="the study folder as the preset records it (default: STUDY_DIR as given)")
    p.add_argument("--table", action="store_true", help="print the table of every preset there is (for the README) and exit")
    args = p.parse_args(argv)
    if args.table:
        print(presets_table())
        return 0
    if not args.study_dir or not args.name:
        p.error("STUDY_DIR and --name are needed (or --table)")
    try:
        print(preset_entry(preset_from_study(args.study_dir, args.name, args.source)))
    except (OSError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
