"""Intrinsic bonuses: one module and one class each, all behind :class:`IntrinsicBonus`.

Importing this package registers every built-in bonus under its name (see :data:`BONUS_REGISTRY`).
"""

from sb3_intrinsic.bonuses.base import IntrinsicBonus
from sb3_intrinsic.bonuses.registry import BONUS_REGISTRY, bonus_class, make_bonus, register_bonus

# Built-in bonuses: importing a module registers its class. Add new modules here (one line each).
from sb3_intrinsic.bonuses.count import CountBonus  # noqa: E402  isort: skip
from sb3_intrinsic.bonuses.info_gain import InfoGainBonus  # noqa: E402  isort: skip
from sb3_intrinsic.bonuses.empowerment import EmpowermentBonus  # noqa: E402  isort: skip
from sb3_intrinsic.bonuses.forward import ForwardModelBonus  # noqa: E402  isort: skip
from sb3_intrinsic.bonuses.icm import ICMBonus  # noqa: E402  isort: skip
from sb3_intrinsic.bonuses.rnd import RNDBonus  # noqa: E402  isort: skip

__all__ = [
    "BONUS_REGISTRY",
    "CountBonus",
    "EmpowermentBonus",
    "ForwardModelBonus",
    "ICMBonus",
    "InfoGainBonus",
    "IntrinsicBonus",
    "RNDBonus",
    "bonus_class",
    "make_bonus",
    "register_bonus",
]
