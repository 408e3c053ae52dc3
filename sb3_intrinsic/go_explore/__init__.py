"""Go-Explore (Ecoffet et al. 2021), phase 1, and a reset wrapper that starts SB3 training from its archive.

- :mod:`~sb3_intrinsic.go_explore.cells`: cell keys (MiniGrid domain knowledge, positions, down-sampled frames);
- :mod:`~sb3_intrinsic.go_explore.archive`: :class:`Archive`, best trajectory and visit counts per cell;
- :mod:`~sb3_intrinsic.go_explore.state`: the ``get_state()``/``set_state(state)`` protocol and MiniGrid's adapter;
- :mod:`~sb3_intrinsic.go_explore.explorer`: :class:`GoExplore` (return, then explore) and :func:`random_exploration`;
- :mod:`~sb3_intrinsic.go_explore.wrappers`: :class:`GoExploreResetWrapper`, episodes that start at archive cells.
"""

from sb3_intrinsic.go_explore.archive import Archive, Cell
from sb3_intrinsic.go_explore.cells import DownsampleCell, as_key, default_cell_fn, minigrid_cell, position_cell
from sb3_intrinsic.go_explore.explorer import ExplorationResult, GoExplore, RandomActions, random_exploration
from sb3_intrinsic.go_explore.state import SaveRestoreEnv, get_env_state, set_env_state, supports_state
from sb3_intrinsic.go_explore.wrappers import GoExploreResetWrapper

__all__ = [
    "Archive",
    "Cell",
    "DownsampleCell",
    "ExplorationResult",
    "GoExplore",
    "GoExploreResetWrapper",
    "RandomActions",
    "SaveRestoreEnv",
    "as_key",
    "default_cell_fn",
    "get_env_state",
    "minigrid_cell",
    "position_cell",
    "random_exploration",
    "set_env_state",
    "supports_state",
]
