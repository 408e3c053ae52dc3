"""Names in a config turned into Python objects: dotted paths, algorithms, Gymnasium ids.

Nothing from a YAML file is ``eval``'d: a class is named by a registry key or an importable dotted path, and
every failure is a ``ValueError`` whose message says what was received and, where one is close, what was meant.
"""

from __future__ import annotations

import difflib
import importlib
import inspect
import re
from typing import Any, Callable, get_args, get_origin, is_typeddict

import gymnasium as gym

from sb3_intrinsic.experiments.schema import ConfigError, EnvConfig, _require

# Algorithms by the names rl-zoo3 users write. sb3-contrib ones resolve only when it is installed.
SB3_ALGORITHMS = ("A2C", "DDPG", "DQN", "PPO", "SAC", "TD3")
CONTRIB_ALGORITHMS = ("ARS", "CrossQ", "MaskablePPO", "QRDQN", "RecurrentPPO", "TQC", "TRPO")

# Short names for activations, as rl-zoo3 hyperparameter files write them (``activation_fn: relu``).
ACTIVATIONS = {"relu": "torch.nn.ReLU", "tanh": "torch.nn.Tanh", "elu": "torch.nn.ELU", "leaky_relu": "torch.nn.LeakyReLU",
               "gelu": "torch.nn.GELU", "silu": "torch.nn.SiLU"}  # fmt: skip


def import_dotted(path: str) -> Any:
    """The object named by ``package.module.Name`` (or ``package.module:Name``).

    >>> import_dotted("minigrid.wrappers.ImgObsWrapper").__name__
    'ImgObsWrapper'
    >>> import_dotted("minigrid.wrappers.ImgObsWraper")
    Traceback (most recent call last):
    ...
    ValueError: cannot import 'minigrid.wrappers.ImgObsWraper': module 'minigrid.wrappers' has no attribute 'ImgObsWraper'; did you mean 'ImgObsWrapper'?
    """
    if not isinstance(path, str) or not path.strip():
        raise ValueError(f"expected a dotted path 'package.module.Name', got {path!r}")
    module_name, sep, attr = path.partition(":") if ":" in path else path.rpartition(".")
    if not sep or not module_name or not attr:
        raise ValueError(f"expected a dotted path 'package.module.Name', got {path!r}")
    try:
        module = importlib.import_module(module_name)
    except ImportError as exc:
        raise ValueError(f"cannot import {path!r}: {exc}") from None
    obj = module
    for part in attr.split("."):
        if not hasattr(obj, part):
            close = difflib.get_close_matches(part, [n for n in dir(obj) if not n.startswith("_")], n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise ValueError(f"cannot import {path!r}: module {module_name!r} has no attribute {part!r}{hint}")
        obj = getattr(obj, part)
    return obj


def algorithm_class(name: str) -> type:
    """The SB3 (or sb3-contrib) algorithm class for ``name`` (case-insensitive), or a dotted path to one.

    >>> algorithm_class("ppo").__name__
    'PPO'
    >>> algorithm_class("PPOO")
    Traceback (most recent call last):
    ...
    ValueError: unknown algorithm 'PPOO'; did you mean 'PPO'? (known: A2C, DDPG, DQN, PPO, SAC, TD3, ARS, CrossQ, MaskablePPO, QRDQN, RecurrentPPO, TQC, TRPO, IntrinsicPPO)
    """
    from stable_baselines3.common.base_class import BaseAlgorithm

    if str(name).lower() == "intrinsicppo":  # this package's PPO with two value heads
        from sb3_intrinsic.integrations.ppo import IntrinsicPPO

        return IntrinsicPPO
    by_lower = {n.lower(): n for n in SB3_ALGORITHMS + CONTRIB_ALGORITHMS}
    canonical = by_lower.get(str(name).lower())
    if canonical in SB3_ALGORITHMS:
        return getattr(importlib.import_module("stable_baselines3"), canonical)
    if canonical in CONTRIB_ALGORITHMS:
        try:
            return getattr(importlib.import_module("sb3_contrib"), canonical)
        except ImportError:
            raise ValueError(f"algorithm {name!r} needs sb3-contrib: pip install sb3-contrib") from None
    if "." in str(name):
        cls = import_dotted(name)
        if not (isinstance(cls, type) and issubclass(cls, BaseAlgorithm)):
            raise ValueError(f"{name!r} is not an SB3 algorithm (a BaseAlgorithm subclass)")
        return cls
    known = (*SB3_ALGORITHMS, *CONTRIB_ALGORITHMS, "IntrinsicPPO")
    close = difflib.get_close_matches(str(name), known, n=1, cutoff=0.5)
    hint = f"; did you mean {close[0]!r}?" if close else ""
    raise ValueError(f"unknown algorithm {name!r}{hint} (known: {', '.join(known)})")


def check_env_id(env_id: str) -> None:
    """Raise ``ValueError`` unless ``env_id`` is registered with Gymnasium (MiniGrid ids included).

    ``module:Env-v0`` imports ``module`` first, as ``gymnasium.make`` does.

    >>> check_env_id("MiniGrid-DoorKey-8x8-v0")
    >>> check_env_id("MiniGrid-DoorKey-8x9-v0")
    Traceback (most recent call last):
    ...
    ValueError: unknown environment id 'MiniGrid-DoorKey-8x9-v0'; did you mean 'MiniGrid-DoorKey-8x8-v0'?
    """
    import minigrid  # noqa: F401  (registers the MiniGrid-* ids)

    if not isinstance(env_id, str) or not env_id:
        raise ValueError(f"expected an environment id, got {env_id!r}")
    name = env_id
    if ":" in env_id:
        module_name, _, name = env_id.partition(":")
        try:
            importlib.import_module(module_name)
        except ImportError as exc:
            raise ValueError(f"cannot import the module of environment {env_id!r}: {exc}") from None
    if name in gym.envs.registry:
        return
    close = difflib.get_close_matches(name, list(gym.envs.registry), n=1)
    hint = f"; did you mean {close[0]!r}?" if close else ""
    raise ValueError(f"unknown environment id {env_id!r}{hint}")


def is_minigrid(env_id: str) -> bool:
    """Whether ``env_id`` is a MiniGrid env (its observations are dicts with a grid of codes)."""
    check_env_id(env_id)
    spec = gym.spec(env_id.partition(":")[2] if ":" in env_id else env_id)
    entry = spec.entry_point if isinstance(spec.entry_point, str) else getattr(spec.entry_point, "__module__", "")
    return entry.startswith("minigrid")


def resolve_class_values(kwargs: dict[str, Any]) -> dict[str, Any]:
    """A copy of ``kwargs`` where ``*_class`` and ``activation_fn`` strings are the classes they name.

    >>> resolve_class_values({"activation_fn": "relu", "net_arch": [64, 64]})
    {'activation_fn': <class 'torch.nn.modules.activation.ReLU'>, 'net_arch': [64, 64]}
    """
    out = dict(kwargs)
    for key, value in kwargs.items():
        if isinstance(value, str) and (key.endswith("_class") or key == "activation_fn"):
            out[key] = import_dotted(ACTIVATIONS.get(value.lower(), value) if key == "activation_fn" else value)
    return out


def minigrid_observation(env: EnvConfig) -> tuple[str, Any]:
    """What a MiniGrid env observes after ``env.wrappers``, and the observation wrapper the CLI adds above them.

    ``("image", ImgObsWrapper)`` by default (the 7x7x3 grid of codes, for MiniGridExtractor); ``"pixels"`` when
    an RGB wrapper (``RGBImgObsWrapper``, ``RGBImgPartialObsWrapper``) is listed (NatureCNN); ``"flat"``;
    ``"dict"`` for ``minigrid_obs: none``; ``("", None)`` for other envs. A listed ``ImgObsWrapper`` or
    ``FlatObsWrapper`` (what MiniGrid and rl-zoo3 users write) takes the place of ``env.minigrid_obs``: the CLI
    adds no second one, which would fail on the array the first one returns.

    >>> minigrid_observation(EnvConfig(id="MiniGrid-Empty-5x5-v0", wrappers=["minigrid.wrappers.ImgObsWrapper"]))
    ('image', None)
    >>> mode, added = minigrid_observation(EnvConfig(id="MiniGrid-Empty-5x5-v0", wrappers=["minigrid.wrappers.RGBImgObsWrapper"]))
    >>> mode, added.__name__
    ('pixels', 'ImgObsWrapper')
    """
    if not is_minigrid(env.id):
        return "", None
    from minigrid.wrappers import FlatObsWrapper, ImgObsWrapper, RGBImgObsWrapper, RGBImgPartialObsWrapper

    classes = [(i, wrapper_spec(spec, f"env.wrappers[{i}]")[0]) for i, spec in enumerate(env.wrappers)]
    classes = [(i, cls) for i, cls in classes if isinstance(cls, type)]
    pixels = any(issubclass(cls, (RGBImgObsWrapper, RGBImgPartialObsWrapper)) for _, cls in classes)
    listed = [(i, cls) for i, cls in classes if issubclass(cls, (ImgObsWrapper, FlatObsWrapper))]
    if listed:
        i, cls = listed[-1]
        if issubclass(cls, FlatObsWrapper):
            return "flat", None
        _require(env.minigrid_obs != "flat", "env.minigrid_obs",
                 f"is 'flat', but env.wrappers[{i}] ({cls.__name__}) already makes the observation an image: "
                 f"set env.minigrid_obs: image, or drop {cls.__name__} from env.wrappers")  # fmt: skip
        return ("pixels" if pixels else "image"), None
    if env.minigrid_obs == "none":
        return "dict", None
    if env.minigrid_obs == "flat":
        return "flat", FlatObsWrapper
    return ("pixels" if pixels else "image"), ImgObsWrapper


def wrapper_spec(spec: Any, key: str) -> tuple[Callable[..., Any], dict[str, Any]]:
    """``"pkg.Wrapper"`` or ``{"pkg.Wrapper": {kwargs}}`` (rl-zoo3's form) -> (class, kwargs)."""
    if isinstance(spec, dict) and len(spec) == 1:
        path, kwargs = next(iter(spec.items()))
        kwargs = {} if kwargs is None else kwargs
        if not isinstance(kwargs, dict):
            raise ConfigError(f"{key}.{path}", f"wrapper kwargs must be a mapping, got {kwargs!r}")
    elif isinstance(spec, str):
        path, kwargs = spec, {}
    else:
        raise ConfigError(key, f"expected a dotted path or {{dotted.path: {{kwargs}}}}, got {spec!r}")
    try:
        wrapper = import_dotted(path)
    except ValueError as exc:
        raise ConfigError(key, str(exc)) from None
    _require(callable(wrapper), key, f"{path!r} is not callable")
    return wrapper, kwargs


def _annotation_tokens(annotation: Any) -> set[str]:
    """Basic type names in an annotation (a typing object or, under ``from __future__ import annotations``, a string)."""
    if annotation is inspect.Parameter.empty or annotation is type(None):
        return set()
    if isinstance(annotation, str):
        return set(re.findall(r"\b(int|float|bool|str|Callable)\b", annotation))
    if get_origin(annotation) is not None and "Callable" in str(get_origin(annotation)):
        return {"Callable"}
    args = get_args(annotation)
    if args:
        return set().union(*(_annotation_tokens(a) for a in args))
    return {getattr(annotation, "__name__", "")}


def _unpacked_typeddict(fn: Callable[..., Any], annotation: Any) -> Any:
    """The TypedDict of a ``**kwargs: Unpack[SomeTypedDict]`` annotation (a string under ``from __future__ import
    annotations``, looked up by name in ``fn``'s module, never evaluated), else ``None``."""
    if isinstance(annotation, str):
        match = re.fullmatch(r"\s*(?:\w+\.)*Unpack\[\s*(\w+)\s*\]\s*", annotation)
        found = inspect.unwrap(fn).__globals__.get(match.group(1)) if match else None
    else:
        args = get_args(annotation)
        found = args[0] if len(args) == 1 and "Unpack" in str(get_origin(annotation) or "") else None
    return found if found is not None and is_typeddict(found) else None


def keyword_parameters(fn: Callable[..., Any]) -> tuple[dict[str, Any], bool]:
    """``fn``'s named parameters (name -> annotation, ``self`` left out) and whether it takes other keywords too.

    A ``**kwargs: Unpack[SomeTypedDict]`` contributes the TypedDict's keys (the learned bonuses take their optimiser
    keywords so: :class:`~sb3_intrinsic.bonuses.learned.OptimizerKwargs`); any other ``**kwargs`` is open-ended.

    >>> from sb3_intrinsic.bonuses.rnd import RNDBonus
    >>> names, open_ended = keyword_parameters(RNDBonus.__init__)
    >>> [n for n in ("lr", "n_epochs", "seed", "update_proportion", "nonfinite") if n in names], open_ended
    (['lr', 'n_epochs', 'seed', 'update_proportion', 'nonfinite'], False)
    """
    names: dict[str, Any] = {}
    open_ended = False
    for name, p in inspect.signature(fn).parameters.items():
        if name == "self" or p.kind is p.VAR_POSITIONAL:
            continue
        if p.kind is p.VAR_KEYWORD:
            keys = _unpacked_typeddict(fn, p.annotation)
            if keys is None:
                open_ended = True
            else:
                # A TypedDict keeps string annotations as ForwardRef: read them as the strings they were.
                names.update({k: getattr(a, "__forward_arg__", a) for k, a in keys.__annotations__.items()})
            continue
        names[name] = p.annotation
    return names, open_ended


def callable_params(fn: Callable[..., Any]) -> set[str]:
    """Parameters annotated as callables: a config names them by dotted path."""
    return {n for n, annotation in keyword_parameters(fn)[0].items() if "Callable" in _annotation_tokens(annotation)}
