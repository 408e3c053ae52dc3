"""The typed training config: one schema feeds YAML files, ``--set`` overrides and ``--help``.

A config has five sections, each a dataclass whose attribute docstrings are the documentation
(``python -m sb3_intrinsic.train --help`` prints them). Files are read with ``yaml.safe_load``; values are
coerced by the schema's types, so ``3e-4`` (a string to PyYAML) is still the number it looks like, and nothing is
``eval``'d. Every mistake is a :class:`ConfigError` whose one-line message names the file (or the ``--set``
override), the key path and the value received.

Example:
    >>> config = load_config(overrides=["bonus.coef=3e-4", "train.seed=7"])
    >>> config.bonus.coef, config.train.seed
    (0.0003, 7)
    >>> load_config(overrides=["bonus.cof=0.1"])
    Traceback (most recent call last):
    ...
    sb3_intrinsic.experiments.schema.ConfigError: --set bonus.cof=0.1: bonus.cof: unknown key; did you mean 'coef'?
"""

from __future__ import annotations

import ast
import copy
import dataclasses
import difflib
import inspect
import re
import textwrap
import types
from importlib import resources
from pathlib import Path
from typing import Any, Sequence, Union, get_args, get_origin, get_type_hints

import yaml

from sb3_intrinsic.experiments import config_checks
from sb3_intrinsic.experiments.schema import (
    AlgoConfig,
    BonusConfig,
    Config,
    ConfigError,
    EnvConfig,
    LoggingConfig,
    TrainConfig,
)

DEFAULT_CONFIG = "default.yaml"  # packaged in sb3_intrinsic/configs/
TUNE_SECTION = "tune"  # a config file's search space, read by ``python -m sb3_intrinsic.tune`` only


# -- schema documentation ------------------------------------------------------------------------------------------
def field_docs(cls: type) -> dict[str, str]:
    """The attribute docstrings of a dataclass: ``{field name: docstring}``.

    >>> field_docs(TrainConfig)["seed"]
    'Seed of the algorithm and the training envs (evaluation envs use ``seed + 10000``).'
    """
    tree = ast.parse(textwrap.dedent(inspect.getsource(cls)))
    body = tree.body[0].body  # type: ignore[attr-defined]
    docs = {}
    for node, after in zip(body, body[1:]):
        if isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            if isinstance(after, ast.Expr) and isinstance(after.value, ast.Constant) and isinstance(after.value.value, str):
                docs[node.target.id] = " ".join(after.value.value.split())
    return docs


def describe_schema() -> str:
    """Every key with its type, default and docstring, for ``--help``."""
    lines = []
    defaults = Config().to_dict()
    for section in dataclasses.fields(Config):
        cls = get_type_hints(Config)[section.name]
        docs = field_docs(cls)
        lines.append(f"{section.name}:")
        for f in dataclasses.fields(cls):
            hint = _type_name(get_type_hints(cls)[f.name])
            lines.append(f"  {section.name}.{f.name} ({hint}, default {defaults[section.name][f.name]!r})")
            lines.append(textwrap.fill(docs.get(f.name, ""), 110, initial_indent=" " * 6, subsequent_indent=" " * 6))
    return "\n".join(lines)


# -- coercion by type ----------------------------------------------------------------------------------------------
_NUMBER = re.compile(r"^[+-]?(\d+(\.\d*)?|\.\d+)([eE][+-]?\d+)?$")
_SCIENTIFIC = re.compile(r"^[+-]?(\d+(\.\d*)?|\.\d+)[eE][+-]?\d+$")  # the form YAML 1.1 reads as a string


def _type_name(hint: Any) -> str:
    if hint is Any:
        return "any"
    if get_origin(hint) in (Union, types.UnionType):
        return " or ".join(_type_name(a) for a in get_args(hint))
    if get_origin(hint) is dict or hint is dict:
        return "mapping"
    if get_origin(hint) is list or hint is list:
        return "list"
    if hint is type(None):
        return "null"
    return getattr(hint, "__name__", str(hint))


def _wrong_type(key: str, hint: Any, value: Any) -> ConfigError:
    return ConfigError(key, f"expected {_type_name(hint)}, got {value!r} ({type(value).__name__})")


def coerce_free(value: Any) -> Any:
    """Free-form data (kwargs): scientific-notation strings become floats, recursively.

    >>> coerce_free({"lr": "3e-4", "arch": [64, "1e2"], "name": "x"})
    {'lr': 0.0003, 'arch': [64, 100.0], 'name': 'x'}
    """
    if isinstance(value, str) and _SCIENTIFIC.match(value.strip()):
        return float(value)
    if isinstance(value, dict):
        return {k: coerce_free(v) for k, v in value.items()}
    if isinstance(value, list):
        return [coerce_free(v) for v in value]
    return value


def coerce(value: Any, hint: Any, key: str) -> Any:
    """``value`` as type ``hint``, or a :class:`ConfigError` naming ``key`` and the value."""
    origin, args = get_origin(hint), get_args(hint)
    if hint is Any:
        return coerce_free(value)
    if origin in (Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        errors = []
        for option in (a for a in args if a is not type(None)):
            try:
                return coerce(value, option, key)
            except ConfigError as exc:
                errors.append(exc)
        raise _wrong_type(key, hint, value)
    if dataclasses.is_dataclass(hint):
        return build(hint, value, key)  # type: ignore[arg-type]
    if hint is bool:
        if isinstance(value, bool):
            return value
        raise _wrong_type(key, hint, value)
    if hint in (int, float):
        number = value
        if isinstance(value, str) and _NUMBER.match(value.strip()):
            number = float(value) if hint is float or not value.strip().lstrip("+-").isdigit() else int(value)
        if isinstance(number, bool) or not isinstance(number, (int, float)):
            raise _wrong_type(key, hint, value)
        if hint is int:
            if isinstance(number, float) and not number.is_integer():
                raise _wrong_type(key, hint, value)
            return int(number)
        return float(number)
    if hint is str:
        if isinstance(value, str):
            return value
        raise _wrong_type(key, hint, value)
    if origin is dict or hint is dict:
        if value is None:
            return {}
        if not isinstance(value, dict):
            raise _wrong_type(key, hint, value)
        value_hint = args[1] if args else Any
        return {str(k): coerce(v, value_hint, f"{key}.{k}") for k, v in value.items()}
    if origin is list or hint is list:
        if value is None:
            return []
        if not isinstance(value, list):
            raise _wrong_type(key, hint, value)
        item_hint = args[0] if args else Any
        return [coerce(v, item_hint, f"{key}[{i}]") for i, v in enumerate(value)]
    raise TypeError(f"config schema has an unsupported type {hint!r} at {key}")


def build(cls: type, data: Any, prefix: str = "") -> Any:
    """An instance of dataclass ``cls`` from a mapping; unknown keys name the nearest valid one."""
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError(prefix or "<top level>", f"expected a mapping of keys, got {data!r} ({type(data).__name__})")
    hints = get_type_hints(cls)
    names = [f.name for f in dataclasses.fields(cls)]
    values = {}
    for key, value in data.items():
        path = f"{prefix}.{key}" if prefix else str(key)
        if key not in names:
            close = difflib.get_close_matches(str(key), names, n=1, cutoff=0.5)
            hint = f"; did you mean {close[0]!r}?" if close else f" (valid: {', '.join(names)})"
            raise ConfigError(path, f"unknown key{hint}")
        values[key] = coerce(value, hints[key], path)
    defaults = cls()
    for f in dataclasses.fields(cls):
        owners = f.metadata.get("follows", ())
        owners = (owners,) if isinstance(owners, str) else owners
        # kwargs of the default env (algorithm, bonus) would be wrong for the one this config names instead
        if f.name not in values and any(o in values and values[o] != getattr(defaults, o) for o in owners):
            values[f.name] = copy.deepcopy(f.metadata.get("otherwise", {}))
    return cls(**values)


# -- loading -------------------------------------------------------------------------------------------------------
def default_config_text() -> str:
    """The built-in default config, packaged as ``sb3_intrinsic/configs/default.yaml``."""
    return resources.files("sb3_intrinsic").joinpath("configs", DEFAULT_CONFIG).read_text()


def parse_yaml(text: str, source: str, empty_ok: bool = True) -> dict[str, Any]:
    """``yaml.safe_load`` of a config file's text, errors as one-line :class:`ConfigError`.

    :param empty_ok: whether an empty document (nothing but whitespace or comments) means ``{}``
    """
    try:
        data = yaml.safe_load(text) if text.strip() else None  # whitespace only: a tab alone is a YAML error
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        raise ConfigError("", f"YAML syntax error{where}: {getattr(exc, 'problem', None) or exc}", source) from None
    if data is None and not empty_ok:
        raise ConfigError("", "the config file is empty (no keys): write the keys to change, or leave out --config "
                          "for the built-in default", source)  # fmt: skip
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ConfigError("", f"expected a mapping of sections at the top level, got {type(data).__name__}", source)
    return data


def read_yaml_file(path: str | Path) -> dict[str, Any]:
    """The mapping in a config file; an empty one (nothing but whitespace or comments) is a mistake, not the
    defaults: a truncated or wrongly named file would otherwise train something nobody asked for."""
    try:
        text = Path(path).read_text()
    except OSError as exc:
        raise ConfigError("", f"cannot read the config file: {exc.strerror or exc}", str(path)) from None
    return parse_yaml(text, str(path), empty_ok=False)


def parse_override(override: str) -> tuple[str, Any]:
    """``"bonus.coef=0.05"`` -> ``("bonus.coef", 0.05)``; the value is read as YAML (``[64, 64]``, ``true``)."""
    key, sep, text = override.partition("=")
    key = key.strip()
    if not sep or not key or any(not part for part in key.split(".")):
        raise ConfigError("", "expected KEY=VALUE with a dotted key such as bonus.coef=0.05", f"--set {override}")
    try:
        value = yaml.safe_load(text) if text.strip() else ""
    except yaml.YAMLError:
        value = text
    return key, value


def set_path(data: dict[str, Any], key: str, value: Any, source: str) -> None:
    """Set ``data[a][b][c] = value`` for ``key = "a.b.c"``, creating mappings on the way."""
    parts = key.split(".")
    node = data
    for i, part in enumerate(parts[:-1]):
        child = node.get(part)
        if child is None:
            child = node[part] = {}
        if not isinstance(child, dict):
            raise ConfigError(".".join(parts[: i + 1]), f"is {child!r}, not a mapping, so it has no key {parts[i + 1]!r}", source)
        node = child
    node[parts[-1]] = value


def config_from_dict(
    data: dict[str, Any],
    source: str = "config",
    overrides: Sequence[str] = (),
    assignments: Sequence[tuple[str, Any, str]] = (),
) -> Config:
    """Apply ``assignments`` then ``--set`` overrides to ``data``, build the typed config and check it.

    :param assignments: ``(key path, value, source)`` triples, e.g. a sweep's grid point; a mistake in one is
        blamed on its ``source``
    """
    data = _deep_copy(data)
    applied: list[tuple[str, str]] = []
    for key, value, where in assignments:
        set_path(data, key, _deep_copy(value), where)
        applied.append((key, where))
    for override in overrides:
        key, value = parse_override(override)
        set_path(data, key, value, f"--set {override}")
        applied.append((key, f"--set {override}"))
    try:
        config = build(Config, data)
        config_checks.check(config)
    except ConfigError as exc:
        raise exc.with_source(_source_of(exc.key, applied, source)) from None
    return config


def load_config(path: str | Path | None = None, overrides: Sequence[str] = ()) -> Config:
    """Read ``path`` (the built-in default when ``None``), apply ``overrides`` and check everything.

    A ``tune:`` section (the search space of :mod:`sb3_intrinsic.tune`) is ignored: a tune file trains as it stands.
    """
    if path is None:
        return config_from_dict(parse_yaml(default_config_text(), "<built-in default.yaml>"), "<built-in default.yaml>", overrides)
    data = read_yaml_file(path)
    data.pop(TUNE_SECTION, None)
    return config_from_dict(data, str(path), overrides)


def _source_of(key: str, applied: list[tuple[str, str]], file_source: str) -> str:
    """The ``--set`` that wrote ``key`` (the last one wins, as it does when applying), else the file."""
    for path, source in reversed(applied):
        if key == path or key.startswith(path + ".") or key.startswith(path + "[") or path.startswith(key + "."):
            return source
    return file_source


def _deep_copy(data: Any) -> Any:
    if isinstance(data, dict):
        return {k: _deep_copy(v) for k, v in data.items()}
    if isinstance(data, list):
        return [_deep_copy(v) for v in data]
    return data


__all__ = [
    "AlgoConfig", "BonusConfig", "Config", "ConfigError", "EnvConfig", "LoggingConfig", "TrainConfig",
    "config_from_dict", "describe_schema", "field_docs", "load_config",
]  # fmt: skip
