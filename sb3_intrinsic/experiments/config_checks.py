"""Checks of a typed :class:`~sb3_intrinsic.experiments.schema.Config` beyond its types: names, ranges, keyword arguments.

Names (bonus, algorithm, env id, dotted paths) are resolved here, once, so a typo fails before any training
starts. Keyword-argument mappings are checked against the signature of what receives them (the algorithm, the
policy, the bonus), and numbers written as strings are coerced by that signature's annotations.
"""

from __future__ import annotations

import difflib
import re
from typing import Any, Callable

import torch as th

from sb3_intrinsic.bonuses.presets import apply_preset, get_preset
from sb3_intrinsic.bonuses.registry import bonus_class
from sb3_intrinsic.experiments.resolve import (
    _annotation_tokens,
    algorithm_class,
    callable_params,
    check_env_id,
    import_dotted,
    is_minigrid,
    keyword_parameters,
    minigrid_observation,
    resolve_class_values,
    wrapper_spec,
)
from sb3_intrinsic.experiments.schema import (
    AlgoConfig,
    BonusConfig,
    Config,
    ConfigError,
    EnvConfig,
    LoggingConfig,
    TrainConfig,
    _require,
)
from sb3_intrinsic.integrations.common import check_clip
from sb3_intrinsic.integrations.schedules import SCHEDULES
from sb3_intrinsic.normalization import normalize_scheme

VEC_ENV_CLASSES = ("dummy", "subproc")
MINIGRID_OBS = ("image", "flat", "none")
# Constructor arguments that other config keys own.
ALGO_RESERVED = {"policy": "algo.policy", "env": "env.id", "policy_kwargs": "algo.policy_kwargs",
                 "tensorboard_log": "logging.tensorboard", "seed": "train.seed", "verbose": "logging.verbose",
                 "device": "train.device", "_init_setup_model": "the trainer"}  # fmt: skip
POLICY_RESERVED = {"observation_space": "env.id", "action_space": "env.id", "lr_schedule": "algo.kwargs.learning_rate"}
BONUS_RESERVED = {"observation_space": "env.id", "action_space": "env.id", "device": "train.device"}
_NUMBER = re.compile(r"^[+-]?(\d+(\.\d*)?|\.\d+)([eE][+-]?\d+)?$")


def check(config: Config) -> None:
    """Raise :class:`ConfigError` at the first problem; coerce keyword arguments in place."""
    check_env(config.env)
    check_algo(config.algo, config.env)
    apply_bonus_preset(config)
    check_bonus(config.bonus)
    add_state_key_wrapper(config)
    check_train(config.train)
    check_logging(config.logging)


def apply_bonus_preset(config: Config) -> None:
    """Fill ``bonus.coef``, ``normalize_rewards``, ``clip_rewards`` and the ``kwargs`` keys the config leaves out
    from ``bonus.preset`` (see :mod:`sb3_intrinsic.bonuses.presets`): what a config writes wins.

    The run's ``config.yaml`` then holds the values the preset gave, beside its name, so a resumed run (or a rerun
    of that file) trains with them even after the preset changes. Ignored with ``bonus.name: none``.
    """
    bonus = config.bonus
    if bonus.preset is None or bonus.name.lower() == "none":
        return
    try:
        cls = bonus_class(bonus.name)
    except ValueError as exc:
        raise ConfigError("bonus.name", str(exc)) from None
    _require(str(config.algo.name).lower() != "intrinsicppo", "bonus.preset",
             f"presets are tuned with the reward callback (PPO, DQN, ...); IntrinsicPPO weighs its own intrinsic "
             f"advantage instead, so a preset's coef does not carry over: drop bonus.preset, got {bonus.preset!r}")  # fmt: skip
    try:
        preset = get_preset(cls.name, bonus.preset)
    except ValueError as exc:
        raise ConfigError("bonus.preset", str(exc)) from None
    bonus.coef, bonus.normalize_rewards, bonus.clip_rewards, bonus.kwargs = apply_preset(
        preset, bonus.coef, bonus.normalize_rewards, bonus.clip_rewards, bonus.kwargs
    )


#: The wrapper a MiniGrid config gets when its bonus counts state keys (``bonus.kwargs.key: state``).
STATE_KEY_WRAPPER = "sb3_intrinsic.wrappers.MiniGridStateKey"


def add_state_key_wrapper(config: Config) -> None:
    """Append :data:`STATE_KEY_WRAPPER` to ``env.wrappers`` when a ``key: state`` bonus runs on MiniGrid.

    Only when the config does not list it already (list it yourself to choose its ``fields``). On other envs
    nothing is added: the env must write ``info["state_key"]`` itself, or the bonus says what is missing.
    """
    if config.bonus.name == "none" or config.bonus.kwargs.get("key") != "state" or not is_minigrid(config.env.id):
        return
    names = [next(iter(spec)) if isinstance(spec, dict) and len(spec) == 1 else spec for spec in config.env.wrappers]
    if not any(isinstance(name, str) and name.rsplit(".", 1)[-1] == "MiniGridStateKey" for name in names):
        config.env.wrappers.append(STATE_KEY_WRAPPER)


def _one_of(value: str, choices: tuple[str, ...], key: str) -> None:
    _require(value in choices, key, f"must be one of {', '.join(choices)}, got {value!r}")


def check_env(env: EnvConfig) -> None:
    try:
        check_env_id(env.id)
    except ValueError as exc:
        raise ConfigError("env.id", str(exc)) from None
    _require(env.n_envs >= 1, "env.n_envs", f"must be >= 1, got {env.n_envs}")
    _one_of(env.vec_env_class, VEC_ENV_CLASSES, "env.vec_env_class")
    _one_of(env.minigrid_obs, MINIGRID_OBS, "env.minigrid_obs")
    for i, spec in enumerate(env.wrappers):
        wrapper_spec(spec, f"env.wrappers[{i}]")
    minigrid_observation(env)


def check_algo(algo: AlgoConfig, env: EnvConfig) -> None:
    try:
        cls = algorithm_class(algo.name)
    except ValueError as exc:
        raise ConfigError("algo.name", str(exc)) from None
    aliases = getattr(cls, "policy_aliases", {})
    policy_cls: Any = None
    if algo.policy == "auto":
        image = minigrid_observation(env)[0] in ("image", "pixels")
        policy_cls = aliases.get("CnnPolicy" if image else "MlpPolicy")
    elif algo.policy in aliases:
        policy_cls = aliases[algo.policy]
    else:
        try:
            policy_cls = import_dotted(algo.policy)
        except ValueError as exc:
            if "." in algo.policy:
                raise ConfigError("algo.policy", str(exc)) from None
            close = difflib.get_close_matches(algo.policy, list(aliases), n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            known = ", ".join(["auto", *aliases])
            raise ConfigError("algo.policy", f"unknown policy {algo.policy!r}{hint} ({cls.__name__}: {known}, or a dotted path)") from None
    algo.kwargs = checked_kwargs(cls.__init__, algo.kwargs, "algo.kwargs", cls.__name__, ALGO_RESERVED)
    if policy_cls is not None:
        kwargs = checked_kwargs(policy_cls.__init__, algo.policy_kwargs, "algo.policy_kwargs", policy_cls.__name__, POLICY_RESERVED)
        for name, value in kwargs.items():
            try:
                resolve_class_values({name: value})
            except ValueError as exc:
                raise ConfigError(f"algo.policy_kwargs.{name}", str(exc)) from None
        algo.policy_kwargs = kwargs


def check_bonus(bonus: BonusConfig) -> None:
    _require(bonus.coef is None or bonus.coef >= 0, "bonus.coef", f"must be >= 0, got {bonus.coef}")
    _one_of(bonus.schedule, SCHEDULES, "bonus.schedule")
    _require(bonus.final_coef >= 0, "bonus.final_coef", f"must be >= 0, got {bonus.final_coef}")
    if bonus.normalize_rewards is not None:
        try:
            bonus.normalize_rewards = normalize_scheme(bonus.normalize_rewards)
        except ValueError as exc:
            raise ConfigError("bonus.normalize_rewards", str(exc).removeprefix("normalize_rewards ")) from None
    try:
        check_clip(bonus.clip_rewards)
    except ValueError as exc:
        raise ConfigError("bonus.clip_rewards", str(exc).removeprefix("clip_rewards ")) from None
    if bonus.schedule == "exponential" and bonus.coef is not None:
        _require(bonus.coef > 0 and bonus.final_coef > 0, "bonus.final_coef",
                 f"an exponential schedule needs coef > 0 and final_coef > 0, got {bonus.coef} and {bonus.final_coef}")  # fmt: skip
    _require(0 <= bonus.gamma_int <= 1, "bonus.gamma_int", f"must be in [0, 1], got {bonus.gamma_int}")
    _require(bonus.min_update_size >= 1, "bonus.min_update_size", f"must be >= 1, got {bonus.min_update_size}")
    if bonus.recompute_replay:
        _require(bonus.normalize_rewards in (None, "none") and bonus.clip_rewards in (None, False),
                 "bonus.recompute_replay", "needs normalize_rewards: none and no clip_rewards (the bonus is recomputed "
                 f"at sampling time, unscaled), got {bonus.normalize_rewards!r} and {bonus.clip_rewards!r}")  # fmt: skip
    if bonus.name.lower() == "none":
        bonus.name = "none"
        return
    try:
        cls = bonus_class(bonus.name)
    except ValueError as exc:
        raise ConfigError("bonus.name", str(exc)) from None
    bonus.kwargs = checked_kwargs(cls.__init__, bonus.kwargs, "bonus.kwargs", cls.__name__, BONUS_RESERVED)
    for name in callable_params(cls.__init__) & set(bonus.kwargs):
        if isinstance(bonus.kwargs[name], str):
            try:
                import_dotted(bonus.kwargs[name])
            except ValueError as exc:
                raise ConfigError(f"bonus.kwargs.{name}", str(exc)) from None


def check_train(train: TrainConfig) -> None:
    _require(train.total_timesteps >= 1, "train.total_timesteps", f"must be >= 1, got {train.total_timesteps}")
    _require(train.seed >= 0, "train.seed", f"must be >= 0, got {train.seed}")
    for key in ("eval_freq", "checkpoint_freq"):
        value = getattr(train, key)
        _require(value >= 0, f"train.{key}", f"must be >= 0 (0 turns it off), got {value}")
    _require(train.n_eval_episodes >= 1, "train.n_eval_episodes", f"must be >= 1, got {train.n_eval_episodes}")
    _require(train.torch_threads >= 1, "train.torch_threads", f"must be >= 1, got {train.torch_threads}")
    if train.device != "auto":
        try:
            th.device(train.device)
        except (RuntimeError, ValueError):
            raise ConfigError("train.device", f"expected auto, cpu, cuda or cuda:N, got {train.device!r}") from None


def check_logging(logging: LoggingConfig) -> None:
    _require(bool(logging.run_dir.strip()), "logging.run_dir", f"must be a folder, got {logging.run_dir!r}")
    _require("/" not in logging.run_name and logging.run_name not in (".", ".."), "logging.run_name",
             f"must be one folder name (no '/'), got {logging.run_name!r}")  # fmt: skip
    _require(logging.verbose in (0, 1, 2), "logging.verbose", f"must be 0, 1 or 2, got {logging.verbose}")
    _require(logging.visitation_freq >= 1, "logging.visitation_freq", f"must be >= 1, got {logging.visitation_freq}")
    _require(not logging.visitation_heatmap or logging.tensorboard, "logging.visitation_heatmap",
             "needs logging.tensorboard: true (the heatmap is a TensorBoard image)")  # fmt: skip


# -- keyword arguments against a signature -------------------------------------------------------------------------


_SCALARS = {"bool": (bool,), "int": (int,), "float": (int, float), "str": (str,)}


def _coerce_to(value: Any, tokens: set[str], key: str) -> Any:
    """``value`` as the annotation's basic types want it; a scalar that fits none of them is an error."""
    if isinstance(value, str) and _NUMBER.match(value.strip()) and tokens & {"int", "float"}:
        value = float(value)
    if isinstance(value, float) and value.is_integer() and "int" in tokens and "float" not in tokens:
        return int(value)
    basic = tokens and tokens <= set(_SCALARS)
    if basic and isinstance(value, (bool, int, float, str)):
        # bool is an int to Python, but `episodic: 1` or `lr: true` is a mistake worth a message.
        fits = any(isinstance(value, _SCALARS[t]) and (t == "bool" or not isinstance(value, bool)) for t in tokens)
        if not fits:
            raise ConfigError(key, f"expected {' or '.join(sorted(tokens))}, got {value!r} ({type(value).__name__})")
    return value


def checked_kwargs(fn: Callable[..., Any], kwargs: dict[str, Any], key: str, owner: str, reserved: dict[str, str]) -> dict[str, Any]:
    """``kwargs`` checked against ``fn``'s parameters: unknown names (with the nearest) and reserved ones fail."""
    params, open_ended = keyword_parameters(fn)  # a bonus's **optimizer: Unpack[OptimizerKwargs] counts by key
    names = list(params)
    out = {}
    for name, value in kwargs.items():
        path = f"{key}.{name}"
        if name in reserved:
            raise ConfigError(path, f"is set by {reserved[name]}, not in {key}")
        if name not in names:
            if open_ended:
                out[name] = value
                continue
            valid = [n for n in names if n not in reserved]
            close = difflib.get_close_matches(name, valid, n=1, cutoff=0.6)
            hint = f"; did you mean {close[0]!r}?" if close else f" (valid: {', '.join(valid)})"
            raise ConfigError(path, f"unknown argument of {owner}{hint}")
        out[name] = _coerce_to(value, _annotation_tokens(params[name]), path)
    return out
