"""Names in a config turned into Python objects: dotted paths, algorithms, Gymnasium ids.

Nothing from a YAML file is ``eval``'d: a class is named by a registry key or an importable dotted path, and
every failure is a ``ValueError`` whose message says what was received and, where one is close, what was meant.
"""

from __future__ import annotations

import difflib
import importlib
from typing import Any

import gymnasium as gym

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
        from sb3_intrinsic.ppo import IntrinsicPPO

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
