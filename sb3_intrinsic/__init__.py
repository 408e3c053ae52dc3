"""sb3-intrinsic: intrinsic rewards (counts, curiosity, RND, ...) for Stable-Baselines3 and Gymnasium.

>>> import sb3_intrinsic as si
>>> sorted(si.BONUS_REGISTRY)[:1]
['count']
"""

from sb3_intrinsic import envs as envs
from sb3_intrinsic import wrappers
from sb3_intrinsic._moved import install_old_paths as _install_old_paths
from sb3_intrinsic.batch import TransitionBatch
from sb3_intrinsic.bonuses import *  # noqa: F403  (the bonus classes and the registry)
from sb3_intrinsic.bonuses import __all__ as _bonus_names
from sb3_intrinsic.bonuses.presets import presets  # the function (the module stays sb3_intrinsic.bonuses.presets)
from sb3_intrinsic.integrations import extractors
from sb3_intrinsic.integrations.callback import IntrinsicRewardCallback
from sb3_intrinsic.integrations.logging_callback import IntrinsicLoggingCallback
from sb3_intrinsic.integrations.ppo import IntrinsicPPO
from sb3_intrinsic.integrations.replay import IntrinsicReplayBuffer
from sb3_intrinsic.integrations.schedules import make_coef_schedule

_install_old_paths()  # old module paths (old imports, models pickled before the move) still import

__version__ = "0.1.0"

__all__ = ["IntrinsicLoggingCallback", "IntrinsicPPO", "IntrinsicReplayBuffer", "IntrinsicRewardCallback", "TransitionBatch", "extractors", "make_coef_schedule", "presets", "wrappers", *_bonus_names]
