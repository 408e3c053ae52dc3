"""Go-Explore phase 1: archive, state restore (MiniGrid adapter and the protocol), the explorer and the wrapper."""

from __future__ import annotations

import gymnasium as gym
import minigrid  # noqa: F401  (registers the MiniGrid ids)
import numpy as np
import pytest
from gymnasium import spaces
from minigrid.wrappers import ImgObsWrapper

from sb3_intrinsic.envs import DeepSeaEnv
from sb3_intrinsic.go_explore import (
    Archive,
    DownsampleCell,
    GoExplore,
    GoExploreResetWrapper,
    get_env_state,
    minigrid_cell,
    random_exploration,
    set_env_state,
    supports_state,
)

MAZE = (
    "###########",
    "#S..#.....#",
    "###.#.###.#",
    "#...#...#.#",
    "#.#####.#.#",
    "#.....#.#.#",
    "#####.#.#.#",
    "#.....#...#",
    "#.#########",
    "#........G#",
    "###########",
)
MOVES = np.array([[-1, 0], [0, 1], [1, 0], [0, -1]])


class MazeEnv(gym.Env):
    """A deterministic corridor maze: 28 moves from S to G, reward 1 at G, truncated after ``max_steps``."""

    def __init__(self, layout=MAZE, max_steps: int = 100):
        self.walls = np.array([[c == "#" for c in row] for row in layout])
        self.start = tuple(int(v) for v in np.argwhere(np.array([list(r) for r in layout]) == "S")[0])
        self.goal = tuple(int(v) for v in np.argwhere(np.array([list(r) for r in layout]) == "G")[0])
        self.width = self.walls.shape[1]
        self.observation_space = spaces.Discrete(self.walls.size)
        self.action_space = spaces.Discrete(4)
        self.max_steps = max_steps
        self.agent_pos, self.steps = np.array(self.start), 0

    def _obs(self):
        return int(self.agent_pos[0] * self.width + self.agent_pos[1])

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.agent_pos, self.steps = np.array(self.start), 0
        return self._obs(), {}

    def step(self, action):
        nxt = self.agent_pos + MOVES[int(action)]
        if not self.walls[tuple(nxt)]:
            self.agent_pos = nxt
        self.steps += 1
        at_goal = tuple(self.agent_pos.tolist()) == self.goal
        return self._obs(), float(at_goal), at_goal, self.steps >= self.max_steps and not at_goal, {}

    def get_state(self):
        return (int(self.agent_pos[0]), int(self.agent_pos[1]), self.steps)

    def set_state(self, state):
        self.agent_pos, self.steps = np.array(state[:2]), int(state[2])
        return self._obs()


def doorkey(seed: int = 3) -> gym.Env:
    return ImgObsWrapper(gym.make("MiniGrid-DoorKey-5x5-v0"))


# -- archive ---------------------------------------------------------------------------------------------------
def test_archive_keeps_the_best_trajectory_to_each_cell():
    archive = Archive()
    assert archive.visit((2, 3), 0.0, (1, 1, 2, 2), observation="a", done=False, step=4, state_fn=lambda: "s4") == "new"
    assert archive.visit((2, 3), 0.0, (1, 1, 2, 2, 0, 2), "b", False, 10, state_fn=lambda: "s6") == "seen"  # longer
    assert archive[(2, 3)].trajectory == (1, 1, 2, 2) and archive[(2, 3)].state == "s4"
    assert archive.visit((2, 3), 0.0, (2, 1), "c", False, 12, state_fn=lambda: "s2") == "better"  # shorter
    assert archive.visit((2, 3), 0.5, (2, 1, 0, 0, 1), "d", True, 20, state_fn=lambda: "s5") == "better"  # higher score
    assert archive.visit((2, 3), 0.5, (2, 1, 0, 0, 1, 3), "e", False, 27, state_fn=lambda: "x") == "seen"
    cell = archive[np.array([2, 3])]  # arrays and tuples name the same cell
    assert (cell.score, cell.trajectory, cell.state, cell.observation, cell.done) == (
        0.5,
        (2, 1, 0, 0, 1),
        "s5",
        "d",
        True,
    )
    assert cell.found_at == 4 and archive.times_seen.tolist() == [5]
    assert archive.best() is cell


def test_selection_prefers_less_visited_cells_and_skips_done_ones():
    archive = Archive(chosen_weight=1.0, seen_weight=0.0)
    for key in range(3):
        archive.visit((key,), 0.0, (key,), key, done=key == 2, step=key)
    archive.times_chosen[:] = [99, 0, 0]
    # weights 1 / sqrt(99.001) and 1 / sqrt(0.001); the done cell 0
    np.testing.assert_allclose(archive.weights(), [1 / np.sqrt(99.001) + 1e-5, 1 / np.sqrt(0.001) + 1e-5, 0.0])
    rng = np.random.default_rng(0)
    picks = [archive.sample(rng).key for _ in range(500)]
    assert picks.count((1,)) > 480 and picks.count((2,)) == 0
    archive.select(rng)
    assert archive.times_chosen.sum() == 100
    with pytest.raises(ValueError, match="chosen_weight must be >= 0, got -1"):
        Archive(chosen_weight=-1)


def test_archive_save_load_round_trip(tmp_path):
    explorer = GoExplore(MazeEnv(), explore_steps=10, seed=0)
    explorer.run(300)
    explorer.archive.save(tmp_path / "archive.pkl")
    loaded = Archive.load(tmp_path / "archive.pkl")
    assert [c.key for c in loaded] == [c.key for c in explorer.archive]
    assert [c.trajectory for c in loaded] == [c.trajectory for c in explorer.archive]
    np.testing.assert_array_equal(loaded.times_chosen, explorer.archive.times_chosen)


# -- save / restore ----------------------------------------------------------------------------------------------
def test_minigrid_restored_state_equals_the_saved_one():
    env = doorkey()
    explorer = GoExplore(env, explore_steps=30, reset_seed=3, seed=0)
    explorer.run(2500)
    carried = [c for c in explorer.archive if c.key[2] == 5 and c.key[4] == 0]  # holding the key, door open
    assert carried, "the explorer should pick up the key and open the door within 2500 steps"
    replayer = doorkey()
    for cell in list(explorer.archive)[::3] + carried[:3]:
        env.reset(seed=11)  # another layout: everything must come from the state
        obs = set_env_state(env, cell.state)
        np.testing.assert_array_equal(obs["image"], cell.observation)  # the unwrapped observation
        assert minigrid_cell(env) == cell.key
        # The same state as replaying the cell's actions from the explorer's reset.
        replayer.reset(seed=3)
        for action in cell.trajectory:
            replayer.step(action)
        a, b = env.unwrapped, replayer.unwrapped
        assert a.hash() == b.hash()  # grid (doors, key), agent position and direction
        assert (a.step_count, a.agent_dir, tuple(a.agent_pos)) == (b.step_count, b.agent_dir, tuple(b.agent_pos))
        assert (a.carrying is None) == (b.carrying is None)
        # The future is the same too: same actions, same observations and rewards.
        for action in (2, 0, 2, 3, 5, 2, 1, 2):
            ra, rb = env.step(action), replayer.step(action)
            np.testing.assert_array_equal(ra[0], rb[0])
            assert ra[1:4] == rb[1:4]
            if ra[2] or ra[3]:
                break


def test_minigrid_state_is_a_snapshot_and_restores_repeatedly():
    env = doorkey()
    env.reset(seed=3)
    for action in (1, 2, 2):
        env.step(action)
    state = get_env_state(env)
    saved_hash, saved_steps = env.unwrapped.hash(), env.unwrapped.step_count
    for action in (0, 2, 3, 2):  # moving on must not change the snapshot
        env.step(action)
    for _ in range(2):
        set_env_state(env, state)
        assert env.unwrapped.hash() == saved_hash and env.unwrapped.step_count == saved_steps
        env.step(2)


def test_protocol_envs_and_errors():
    sea = DeepSeaEnv(size=5)
    sea.reset(seed=0)
    sea.step(0)
    assert supports_state(sea) and get_env_state(sea) == (1, 0, True)
    assert not supports_state(gym.make("CartPole-v1"))
    with pytest.raises(TypeError, match="CartPoleEnv cannot save its state"):
        get_env_state(gym.make("CartPole-v1"))
    with pytest.raises(ValueError, match="return_mode='restore' needs get_state"):
        GoExplore(gym.make("CartPole-v1"), return_mode="restore")
    with pytest.raises(ValueError, match="explore_steps must be >= 1, got 0"):
        GoExplore(MazeEnv(), explore_steps=0)


def test_downsample_cell_merges_nearby_frames():
    cell = DownsampleCell(width=2, height=2, levels=3, scale=1.0)
    frame = np.zeros((4, 6, 3))
    frame[:2, :3] = 0.9
    assert cell(None, frame) == (2, 0, 0, 0)
    frame[0, 0] = 0.0  # one pixel less: the block mean 0.75 stays in the top bin
    assert cell(None, frame) == (2, 0, 0, 0)


# -- phase 1 ---------------------------------------------------------------------------------------------------
def test_phase1_reaches_the_maze_goal_where_random_exploration_does_not():
    budget = 3000
    for seed in range(5):
        go = GoExplore(MazeEnv(), explore_steps=20, seed=seed).run(budget, stop_on_reward=True)
        rand = random_exploration(MazeEnv(), budget, seed=seed)
        # Measured over seeds 0-19: Go-Explore needs 459-2103 steps; random exploration finds the goal in none
        # of 20 runs even with 30,000 steps (the goal is 28 corridor moves away, episodes last 100).
        assert go.first_reward_step is not None and go.first_reward_step <= budget, seed
        assert rand.first_reward_step is None, seed
        assert go.cells == 29 > rand.cells  # every reachable cell vs. the first part of the corridor


def test_replay_mode_reaches_the_goal_and_pays_for_returns():
    go = GoExplore(MazeEnv(), return_mode="replay", explore_steps=20, seed=1).run(6000, stop_on_reward=True)
    assert go.first_reward_step is not None
    assert 0 < go.replay_steps < go.env_steps  # returning by replay costs env steps, inside the budget
    restored = GoExplore(MazeEnv(), explore_steps=20, seed=1).run(6000, stop_on_reward=True)
    assert restored.replay_steps == 0


def test_trajectories_respect_the_episode_limit():
    explorer = GoExplore(MazeEnv(max_steps=100), explore_steps=25, max_episode_steps=12, seed=0)
    explorer.run(1500)
    assert max(len(c.trajectory) for c in explorer.archive) <= 12
    assert 10 <= len(explorer.archive) <= 13  # at most the start and the 12 corridor cells within 12 moves


# -- reset wrapper -----------------------------------------------------------------------------------------------
def test_reset_wrapper_starts_episodes_at_archive_cells():
    explorer = GoExplore(MazeEnv(), explore_steps=20, seed=0)
    explorer.run(800)
    archive = explorer.archive
    env = GoExploreResetWrapper(MazeEnv(), archive, start_prob=1.0, seed=0)
    for _ in range(20):
        obs, info = env.reset()
        cell = archive[info["go_explore_cell"]]
        assert obs == cell.observation and not cell.done
        assert env.unwrapped.steps == len(cell.trajectory) == info["go_explore_start_steps"]
    never = GoExploreResetWrapper(MazeEnv(), archive, start_prob=0.0)
    assert never.reset()[1]["go_explore_cell"] is None and never.reset()[0] == 12  # the start, (1, 1)
    replay = GoExploreResetWrapper(MazeEnv(), archive, start_prob=1.0, return_mode="replay", seed=0)
    obs, info = replay.reset()
    assert obs == archive[info["go_explore_cell"]].observation
    assert archive.times_chosen.sum() == explorer.archive.times_chosen.sum()  # sampling counts nothing
    with pytest.raises(ValueError, match="start_prob must be in \\[0, 1\\], got 2"):
        GoExploreResetWrapper(MazeEnv(), archive, start_prob=2)


def test_ppo_trains_from_archive_starts():
    from stable_baselines3 import PPO
    from stable_baselines3.common.monitor import Monitor

    explorer = GoExplore(MazeEnv(), explore_steps=20, seed=0)
    explorer.run(1500, stop_on_reward=True)
    inner = GoExploreResetWrapper(MazeEnv(), explorer.archive, start_prob=0.5, seed=0)
    model = PPO("MlpPolicy", Monitor(inner), n_steps=64, batch_size=64, n_epochs=1, seed=0)
    model.learn(256)
    assert inner.n_resets > 3 and 0 < inner.n_archive_starts < inner.n_resets


def test_reset_wrapper_can_start_along_the_best_trajectory():
    explorer = GoExplore(MazeEnv(), explore_steps=20, seed=0)
    explorer.run(3000, stop_on_reward=True)
    best = explorer.archive.best()
    assert best.score == 1.0
    on_path = set()
    probe = MazeEnv()
    probe.reset()
    for action in best.trajectory[:-1]:
        on_path.add(probe.step(action)[0])
    env = GoExploreResetWrapper(MazeEnv(), explorer.archive, start_prob=1.0, selection="best_trajectory", seed=0)
    prefixes = []
    for _ in range(30):
        obs, info = env.reset()
        prefixes.append(info["go_explore_start_steps"])
        assert info["go_explore_cell"] == best.key and (obs in on_path or prefixes[-1] == 0)
        assert env.unwrapped.steps == prefixes[-1] < len(best.trajectory)
    assert len(set(prefixes)) > 10  # spread along the path


def test_cli_saves_an_archive_the_reset_wrapper_loads_by_path(tmp_path, capsys):
    import json as _json

    from sb3_intrinsic.go_explore.__main__ import main as go_explore_main

    out = tmp_path / "archive.pkl"
    assert go_explore_main(["sb3_intrinsic/GridWorld-v0", "--env-kwargs", "{size: 4}", "--steps", "400", "--out", str(out)]) == 0
    summary = _json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert summary["cells"] == 16  # 4x4 grid world: every cell found in 400 steps
    assert summary["first_reward_step"] is not None
    import gymnasium as _gym

    from sb3_intrinsic.go_explore import GoExploreResetWrapper

    env = GoExploreResetWrapper(_gym.make("sb3_intrinsic/GridWorld-v0", size=4), archive=str(out), start_prob=1.0)
    assert len(env.archive) == 16
    env.reset(seed=0)
    assert env.n_archive_starts == 1


def test_cli_bad_env_id_is_one_line_and_status_2(capsys):
    from sb3_intrinsic.go_explore.__main__ import main as go_explore_main

    assert go_explore_main(["NoSuchEnv-v9"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "NoSuchEnv-v9" in err
