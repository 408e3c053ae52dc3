"""MiniGridStateKey: one stable integer per MiniGrid state, in every info."""

from __future__ import annotations

import pickle

import gymnasium as gym
import minigrid  # noqa: F401  (registers the MiniGrid ids)
import numpy as np
import pytest
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import SubprocVecEnv

from sb3_intrinsic.envs.minigrid_state_key import MiniGridStateKey

LEFT, RIGHT, FORWARD, PICKUP, DROP, TOGGLE = 0, 1, 2, 3, 4, 5
DOORKEY = "MiniGrid-DoorKey-5x5-v0"  # seed 0: agent at (1, 3) facing left, the key above it, the door at (2, 1)


def _keys(fields=None) -> tuple[list[int], gym.Env]:
    env = MiniGridStateKey(gym.make(DOORKEY), **({} if fields is None else {"fields": fields}))
    _, info = env.reset(seed=0)
    keys = [info["state_key"]]
    for action in (RIGHT, LEFT, RIGHT, PICKUP, FORWARD, FORWARD, RIGHT, TOGGLE):
        keys.append(env.step(action)[4]["state_key"])
    return keys, env


def test_turning_picking_up_the_key_and_opening_the_door_change_the_key():
    keys, env = _keys()
    start, turned, back, turned_again, carrying, _, _, facing_door, opened = keys
    assert turned != start and back == start and turned_again == turned  # equal states, equal keys
    assert carrying != turned and env.unwrapped.carrying is not None
    assert opened != facing_door and env.unwrapped.grid.get(2, 1).is_open
    assert len(set(keys)) == len(keys) - 2  # only the two repeated states share a key
    assert all(isinstance(k, int) and 0 <= k < 2**64 for k in keys)


def test_coarser_fields_merge_what_they_leave_out():
    keys, _ = _keys(fields=("position", "direction", "doors"))
    _, turned, _, _, carrying, _, _, facing_door, opened = keys
    assert carrying == turned  # the carried key is not part of this key
    assert opened != facing_door  # the door's state is
    keys, _ = _keys(fields=("position",))
    assert len(set(keys[:5])) == 1  # turning and picking up leave the position alone


def test_objects_say_where_a_dropped_key_lies():
    from sb3_intrinsic.envs.minigrid_state_key import _objects_x_major

    def pose_after(actions, fields):
        env = MiniGridStateKey(gym.make(DOORKEY), fields=fields)
        info = env.reset(seed=0)[1]
        for action in actions:
            info = env.step(action)[4]
        return info["state_key"], env.unwrapped

    # The key lies at (1, 2) (type 5, MiniGrid's OBJECT_TO_IDX["key"]); the door and the goal cannot be picked up.
    env = gym.make(DOORKEY).unwrapped
    env.reset(seed=0)
    assert _objects_x_major(env.grid) == [1, 2, 5]
    # A: pick the key up and put it back where it was. B: carry it one cell up, put it down at (1, 1), walk back to
    # (1, 3) and face up again. Same pose, empty hands, same doors; only where the key lies differs.
    a = [RIGHT, PICKUP, DROP]
    b = [RIGHT, PICKUP, FORWARD, DROP, RIGHT, RIGHT, FORWARD, RIGHT, RIGHT]
    coarse = ("position", "direction", "carrying", "doors")
    key_a, env_a = pose_after(a, coarse)
    key_b, env_b = pose_after(b, coarse)
    assert tuple(env_a.agent_pos) == tuple(env_b.agent_pos) == (1, 3) and env_a.agent_dir == env_b.agent_dir == 3
    assert env_b.grid.get(1, 1).type == "key" and env_b.carrying is None
    assert key_a == key_b  # without objects the two states merge
    fine = (*coarse, "objects")
    assert pose_after(a, fine)[0] != pose_after(b, fine)[0]
    assert pose_after(a, fine)[0] == pose_after([RIGHT], fine)[0]  # put back where it was: the state before
    assert _objects_x_major(pose_after([RIGHT, PICKUP], fine)[1].grid) == []  # a carried key lies nowhere


def test_keys_are_the_same_in_another_env_instance_and_survive_pickling():
    first, _ = _keys()
    second, _ = _keys()
    assert first == second  # not Python's salted hash: the same in every process
    env = MiniGridStateKey(gym.make(DOORKEY))
    _, info = env.reset(seed=0)
    assert pickle.loads(pickle.dumps(info))["state_key"] == first[0]


@pytest.mark.slow  # starting worker processes costs seconds; pickling is checked above, in the default run
def test_keys_reach_the_infos_of_a_subproc_vec_env():
    # "minigrid:" makes each worker import minigrid, which registers the ids there too.
    venv = make_vec_env(f"minigrid:{DOORKEY}", n_envs=2, seed=0, wrapper_class=MiniGridStateKey, vec_env_cls=SubprocVecEnv)
    try:
        venv.reset()
        _, _, _, infos = venv.step(np.array([RIGHT, RIGHT]))
    finally:
        venv.close()
    env = MiniGridStateKey(gym.make(DOORKEY))
    env.reset(seed=0)  # make_vec_env seeds env i with seed + i
    assert infos[0]["state_key"] == env.step(RIGHT)[4]["state_key"]
    assert infos[1]["state_key"] != infos[0]["state_key"]  # another layout


def test_arguments_are_checked():
    with pytest.raises(ValueError, match=r"fields must be distinct names from .*got \('position', 'heading'\)"):
        MiniGridStateKey(gym.make(DOORKEY), fields=("position", "heading"))
    with pytest.raises(ValueError, match="needs a MiniGrid env"):
        MiniGridStateKey(gym.make("CartPole-v1"))


def _numpy_key(env: gym.Env, fields: tuple[str, ...]) -> int:
    """The key as the wrapper computed it before its fast path: numpy parts, ``grid.encode()``, ``hash_rows``."""
    from minigrid.core.constants import COLOR_TO_IDX, OBJECT_TO_IDX

    from sb3_intrinsic.bonuses.hashing import hash_rows

    u = env.unwrapped
    parts = []
    for field in fields:
        if field == "position":
            parts.append(np.asarray(u.agent_pos, dtype=np.int64))
        elif field == "direction":
            parts.append(np.asarray([u.agent_dir], dtype=np.int64))
        elif field == "carrying":
            c = u.carrying
            parts.append(np.asarray([OBJECT_TO_IDX[c.type], COLOR_TO_IDX[c.color]] if c is not None else [-1, -1], dtype=np.int64))
        elif field == "objects":
            grid = u.grid.encode().astype(np.int64)
            pickable = np.isin(grid[..., 0], [OBJECT_TO_IDX[t] for t in ("key", "ball", "box")])
            parts.append(np.column_stack([*np.nonzero(pickable), grid[..., 0][pickable]]).reshape(-1))
        else:
            grid = u.grid.encode().astype(np.int64)
            parts.append(grid.reshape(-1) if field == "grid" else grid[..., 2][grid[..., 0] == OBJECT_TO_IDX["door"]])
        parts.append(np.asarray([-7], dtype=np.int64))
    return int(hash_rows(np.concatenate(parts)[None])[0])


@pytest.mark.parametrize("env_id", ["MiniGrid-DoorKey-8x8-v0", "MiniGrid-MultiRoom-N4-S5-v0", "MiniGrid-KeyCorridorS3R3-v0"])
@pytest.mark.parametrize("fields", [("position", "direction", "carrying", "doors"), ("position", "direction", "carrying", "grid"),
                                    ("doors", "position"), ("grid", "doors"),
                                    ("position", "direction", "carrying", "doors", "objects")])  # fmt: skip
def test_the_fast_key_equals_the_numpy_key_on_random_rollouts(env_id, fields):
    # The Python-int path (doors found without encoding the grid, the row hashed in Python) must give the very keys
    # the numpy path gave, so that counts, studies and saved count tables keep their meaning.
    env = MiniGridStateKey(gym.make(env_id), fields=fields)
    rng = np.random.default_rng(0)
    _, info = env.reset(seed=1)
    seen_open = False
    for _ in range(300):
        assert info["state_key"] == _numpy_key(env, fields)
        # Mostly toggle and forward so that doors open (MultiRoom) and keys are picked up (DoorKey) and put down.
        _, _, terminated, truncated, info = env.step(int(rng.choice([LEFT, RIGHT, FORWARD, FORWARD, PICKUP, DROP, TOGGLE])))
        seen_open |= any(getattr(c, "is_open", False) for c in env.unwrapped.grid.grid if c is not None)
        if terminated or truncated:
            _, info = env.reset(seed=int(rng.integers(1000)))
    assert seen_open  # a door state did change along the way


def test_remembered_keys_are_the_computed_ones_and_emptying_the_memo_changes_none():
    # Keys come from a process-wide memo of states' values; a key it returns must be the one computed afresh.
    from sb3_intrinsic.envs.minigrid_state_key import _key_of

    fields = ("position", "direction", "carrying", "grid")
    env = MiniGridStateKey(gym.make("MiniGrid-DoorKey-8x8-v0"), fields=fields)
    rng = np.random.default_rng(1)
    _key_of.cache_clear()
    _, info = env.reset(seed=2)
    for step in range(200):
        assert info["state_key"] == _numpy_key(env, fields)
        if step % 50 == 25:
            _key_of.cache_clear()
        _, _, terminated, truncated, info = env.step(int(rng.choice([LEFT, RIGHT, FORWARD])))
        if terminated or truncated:
            _, info = env.reset(seed=2)
    assert _key_of.cache_info().hits > 0  # some keys above came from the memo
