"""Save and restore an environment's state: the protocol Go-Explore returns through, and a MiniGrid adapter.

The protocol (:class:`SaveRestoreEnv`) is two methods on the **unwrapped** env:

- ``get_state() -> state``: a snapshot of everything the dynamics depend on, not aliased with the live env
  (later steps must not change it); picklable if the archive is to be saved;
- ``set_state(state) -> observation``: put the env back into ``state`` (it may be restored many times) and
  return the unwrapped env's observation there.

:class:`~sb3_intrinsic.envs.GridWorldEnv` and :class:`~sb3_intrinsic.envs.DeepSeaEnv` implement it. MiniGrid's
``MiniGridEnv`` does not, so :func:`get_env_state` / :func:`set_env_state` fall back to
:func:`minigrid_get_state` / :func:`minigrid_set_state` for it. Wrapper-level counters are not part of an env's
state: a ``TimeLimit`` wrapper restarts at a restored state (MiniGrid and the envs here count their own steps,
so their time limits do survive a restore).
"""

from __future__ import annotations

import copy
from typing import Any, Protocol, runtime_checkable

import gymnasium as gym

# MiniGridEnv attributes that never change within an episode or cannot be copied (windows, spaces).
_MINIGRID_STATIC = frozenset(
    {
        "window",
        "clock",
        "observation_space",
        "action_space",
        "mission_space",
        "spec",
        "actions",
        "render_mode",
        "render_size",
        "screen_size",
        "tile_size",
        "highlight",
        "agent_pov",
        "metadata",
        "reward_range",
        "width",
        "height",
        "max_steps",
        "see_through_walls",
        "agent_view_size",
    }
)


@runtime_checkable
class SaveRestoreEnv(Protocol):
    """An env Go-Explore can return to by restoring a saved state (see the module docstring)."""

    def get_state(self) -> Any: ...

    def set_state(self, state: Any) -> Any: ...


def _is_minigrid(env: gym.Env) -> bool:
    try:
        from minigrid.minigrid_env import MiniGridEnv
    except ImportError:  # minigrid is a dependency, but the protocol must not need it
        return False
    return isinstance(env, MiniGridEnv)


def supports_state(env: gym.Env) -> bool:
    """Whether :func:`get_env_state` / :func:`set_env_state` work for ``env`` (or a wrapper of it)."""
    unwrapped = env.unwrapped
    return isinstance(unwrapped, SaveRestoreEnv) or _is_minigrid(unwrapped)


def minigrid_get_state(env: gym.Env) -> dict[str, Any]:
    """Snapshot of a ``MiniGridEnv``: one deep copy of every attribute that can change during an episode.

    That is ``grid`` (walls, doors with their open/locked state, keys, balls, boxes and their contents),
    ``agent_pos``, ``agent_dir``, ``carrying``, ``step_count``, ``mission``, the RNG (``_np_random``, used by
    envs with moving obstacles) and any attribute a subclass adds (``obj``, ``rooms``, ``goal_pos``, ...). One
    ``deepcopy`` of them together keeps shared references shared (an env's ``self.obj`` and the same object in
    the grid stay one object). Render and space attributes are left out: they do not change.
    """
    unwrapped = env.unwrapped
    return copy.deepcopy({k: v for k, v in vars(unwrapped).items() if k not in _MINIGRID_STATIC})


def minigrid_set_state(env: gym.Env, state: dict[str, Any]) -> Any:
    """Restore a :func:`minigrid_get_state` snapshot (copied again, so it can be restored many times)."""
    unwrapped = env.unwrapped
    for key, value in copy.deepcopy(state).items():
        setattr(unwrapped, key, value)
    return unwrapped.gen_obs()  # type: ignore[attr-defined]


def get_env_state(env: gym.Env) -> Any:
    """The unwrapped env's state, through its ``get_state()`` or the MiniGrid adapter."""
    unwrapped = env.unwrapped
    if isinstance(unwrapped, SaveRestoreEnv):
        return unwrapped.get_state()
    if _is_minigrid(unwrapped):
        return minigrid_get_state(unwrapped)
    raise TypeError(
        f"{type(unwrapped).__name__} cannot save its state: give it get_state()/set_state(state) methods "
        "(see sb3_intrinsic.go_explore.state) or return by replaying trajectories (return_mode='replay')"
    )


def set_env_state(env: gym.Env, state: Any) -> Any:
    """Restore ``state`` into the unwrapped env; returns the unwrapped env's observation there."""
    unwrapped = env.unwrapped
    if isinstance(unwrapped, SaveRestoreEnv):
        return unwrapped.set_state(state)
    if _is_minigrid(unwrapped):
        return minigrid_set_state(unwrapped, state)
    raise TypeError(f"{type(unwrapped).__name__} cannot restore a state (no set_state(state) method)")
