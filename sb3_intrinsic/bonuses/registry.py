"""Bonuses by name, so integrations, configs and the CLI can name them with a string."""

from __future__ import annotations

import difflib
import importlib
from typing import Any, Callable, TypeVar

from gymnasium import spaces

from sb3_intrinsic.bonuses.base import IntrinsicBonus

BonusT = TypeVar("BonusT", bound=type[IntrinsicBonus])

BONUS_REGISTRY: dict[str, type[IntrinsicBonus]] = {}


def register_bonus(name: str) -> Callable[[BonusT], BonusT]:
    """Class decorator: make a bonus available to :func:`make_bonus` (and YAML files) as ``name``."""

    def decorator(cls: BonusT) -> BonusT:
        if name in BONUS_REGISTRY and BONUS_REGISTRY[name] is not cls:
            raise ValueError(f"a bonus is already registered as {name!r}: {BONUS_REGISTRY[name].__name__}")
        cls.name = name
        BONUS_REGISTRY[name] = cls
        return cls

    return decorator


def bonus_class(name: str) -> type[IntrinsicBonus]:
    """The class registered as ``name``, or one given by dotted path ``package.module.Class``."""
    if name in BONUS_REGISTRY:
        return BONUS_REGISTRY[name]
    if "." in name:
        module_name, _, attr = name.rpartition(".")
        try:
            cls = getattr(importlib.import_module(module_name), attr)
        except (ImportError, AttributeError) as exc:
            raise ValueError(f"cannot import bonus {name!r}: {exc}") from None
        if not (isinstance(cls, type) and issubclass(cls, IntrinsicBonus)):
            raise ValueError(f"{name!r} is not an IntrinsicBonus subclass")
        return cls
    close = difflib.get_close_matches(name, BONUS_REGISTRY, n=1)
    hint = f"; did you mean {close[0]!r}?" if close else ""
    raise ValueError(f"unknown bonus {name!r}{hint} (known: {', '.join(sorted(BONUS_REGISTRY))})")


def make_bonus(name: str, observation_space: spaces.Space, action_space: spaces.Space, **kwargs: Any) -> IntrinsicBonus:
    """Build the bonus registered as ``name`` (or a dotted path) for these spaces.

    >>> from gymnasium import spaces
    >>> make_bonus("count", spaces.Discrete(3), spaces.Discrete(2), beta=0.5)
    CountBonus(observation_space=Discrete(3), action_space=Discrete(2))
    """
    return bonus_class(name)(observation_space, action_space, **kwargs)
