"""The wrappers' old import path: ``sb3_intrinsic.wrappers.NoisyTV`` in a YAML file, ``si.wrappers`` in code.

The reward wrappers live in :mod:`sb3_intrinsic.integrations.wrappers`, the env wrappers in :mod:`sb3_intrinsic.envs`.
"""

from sb3_intrinsic.envs.minigrid_state_key import MiniGridStateKey
from sb3_intrinsic.envs.noisy_tv import NoisyTV
from sb3_intrinsic.integrations.wrappers import FloatReward, IntrinsicReward, VecIntrinsicReward

__all__ = ["FloatReward", "IntrinsicReward", "MiniGridStateKey", "NoisyTV", "VecIntrinsicReward"]
