"""Intrinsic bonuses: one module and one class each, all behind :class:`IntrinsicBonus`.

Importing this package registers every built-in bonus under its name (see :data:`BONUS_REGISTRY`).
"""

from sb3_intrinsic.bonuses.base import IntrinsicBonus
from sb3_intrinsic.bonuses.presets import BonusPreset, get_preset, register_preset
from sb3_intrinsic.bonuses.registry import BONUS_REGISTRY, bonus_class, make_bonus, register_bonus

# Built-in bonuses: importing a module registers its class. Add new modules here (one line each).
from sb3_intrinsic.bonuses.count import CountBonus  # noqa: E402  isort: skip
from sb3_intrinsic.bonuses.info_gain import InfoGainBonus  # noqa: E402  isort: skip
from sb3_intrinsic.bonuses.empowerment import EmpowermentBonus  # noqa: E402  isort: skip
from sb3_intrinsic.bonuses.forward import ForwardModelBonus  # noqa: E402  isort: skip
from sb3_intrinsic.bonuses.icm import ICMBonus  # noqa: E402  isort: skip
from sb3_intrinsic.bonuses.rnd import RNDBonus  # noqa: E402  isort: skip
from sb3_intrinsic.bonuses.pseudo_count import PseudoCountBonus  # noqa: E402  isort: skip
from sb3_intrinsic.bonuses.re3 import RE3Bonus  # noqa: E402  isort: skip
from sb3_intrinsic.bonuses.e3b import E3BBonus  # noqa: E402  isort: skip
from sb3_intrinsic.bonuses.ride import RIDEBonus  # noqa: E402  isort: skip
from sb3_intrinsic.bonuses.disagreement import DisagreementBonus  # noqa: E402  isort: skip
from sb3_intrinsic.bonuses.ngu import NGUBonus  # noqa: E402  isort: skip
from sb3_intrinsic.bonuses.noveld import NovelDBonus  # noqa: E402  isort: skip

__all__ = [
    "BONUS_REGISTRY",
    "BonusPreset",
    "CountBonus",
    "EmpowermentBonus",
    "ForwardModelBonus",
    "ICMBonus",
    "InfoGainBonus",
    "IntrinsicBonus",
    "RNDBonus",
    "PseudoCountBonus",
    "RE3Bonus",
    "E3BBonus",
    "RIDEBonus",
    "DisagreementBonus",
    "NGUBonus",
    "NovelDBonus",
    "bonus_class",
    "get_preset",
    "make_bonus",
    "register_bonus",
    "register_preset",
]
