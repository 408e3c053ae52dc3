"""How much of a MiniGrid task's step limit an optimal policy needs: the shortest action sequence to the goal.

A breadth-first search over (position, direction, doors opened) with MiniGrid's actions turn left, turn right,
forward and toggle, on many layouts (one per reset seed). Turning costs a step, as in the env; a closed door opens
with one toggle while the agent faces it; a locked door, a key or anything to carry is out of scope (MultiRoom's
doors are closed, never locked), so tasks that need them (DoorKey, KeyCorridor) are refused. The ratio of the
shortest path to ``max_steps`` is the slack a sampling policy has: an evaluation that samples actions
(``eval_deterministic: false``) fails an episode once its detours use up what the optimal path leaves.

Example::

    python benchmarks/minigrid_shortest_path.py MiniGrid-MultiRoom-N6-v0 MiniGrid-MultiRoom-N4-S5-v1 --layouts 300
"""

from __future__ import annotations

import argparse
import collections

import gymnasium as gym
import minigrid  # noqa: F401  (registers the MiniGrid ids)
import numpy as np
from minigrid.core.actions import Actions
from minigrid.core.world_object import Door, Goal, Key

# MiniGrid's DIR_TO_VEC: 0 right, 1 down, 2 left, 3 up.
DIRECTIONS = ((1, 0), (0, 1), (-1, 0), (0, -1))


def shortest_path(env: gym.Env) -> list[int] | None:
    """The fewest actions (MiniGrid's ``Actions`` values) from the env's current state to stepping onto the goal
    (``None``: unreachable)."""
    u = env.unwrapped
    doors: dict[tuple[int, int], int] = {}
    for x in range(u.grid.width):
        for y in range(u.grid.height):
            cell = u.grid.get(x, y)
            if isinstance(cell, Key) or (isinstance(cell, Door) and cell.is_locked):
                raise ValueError(f"{u.spec.id if u.spec else type(u).__name__}: keys and locked doors are out of scope")
            if isinstance(cell, Door):
                doors[(x, y)] = len(doors)
    opened = sum(1 << i for (x, y), i in doors.items() if u.grid.get(x, y).is_open)
    start = (int(u.agent_pos[0]), int(u.agent_pos[1]), int(u.agent_dir), opened)
    parent: dict[tuple[int, int, int, int], tuple[tuple[int, int, int, int], int] | None] = {start: None}
    queue = collections.deque([start])
    while queue:
        state = queue.popleft()
        x, y, d, opened = state
        front = (x + DIRECTIONS[d][0], y + DIRECTIONS[d][1])
        cell = u.grid.get(*front)
        if isinstance(cell, Goal):  # forward onto the goal ends the episode
            actions = [int(Actions.forward)]
            while parent[state] is not None:
                state, action = parent[state]  # type: ignore[misc]
                actions.append(action)
            return actions[::-1]
        moves = [((x, y, (d - 1) % 4, opened), Actions.left), ((x, y, (d + 1) % 4, opened), Actions.right)]
        door = doors.get(front)
        if cell is None or (door is not None and opened >> door & 1):
            moves.append(((*front, d, opened), Actions.forward))
        elif door is not None:
            moves.append(((x, y, d, opened | 1 << door), Actions.toggle))  # the door in front opens
        for after, action in moves:
            if after not in parent:
                parent[after] = (state, int(action))
                queue.append(after)
    return None


def survey(env_id: str, layouts: int) -> dict[str, float]:
    """The shortest path over ``layouts`` reset seeds (0, 1, ...) beside the env's step limit."""
    env = gym.make(env_id)
    lengths = []
    for seed in range(layouts):
        env.reset(seed=seed)
        path = shortest_path(env)
        lengths.append(None if path is None else len(path))
    steps = np.array([n for n in lengths if n is not None], dtype=float)
    max_steps = env.unwrapped.max_steps
    return {"max_steps": max_steps, "mean": steps.mean(), "median": float(np.median(steps)), "p90": float(np.percentile(steps, 90)),
            "max": steps.max(), "mean_share_of_limit": steps.mean() / max_steps, "unreachable": len(lengths) - steps.size}  # fmt: skip


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("env_ids", nargs="+", metavar="ENV_ID")
    p.add_argument("--layouts", type=int, default=300, help="reset seeds 0..N-1 (default 300)")
    args = p.parse_args()
    print("| task | max_steps | shortest path: mean | median | p90 | max | mean / max_steps |")
    print("|---|---|---|---|---|---|---|")
    for env_id in args.env_ids:
        s = survey(env_id, args.layouts)
        print(
            f"| {env_id} | {s['max_steps']} | {s['mean']:.1f} | {s['median']:.0f} | {s['p90']:.0f} | {s['max']:.0f} | "
            f"{s['mean_share_of_limit']:.2f} |" + (f" ({s['unreachable']:.0f} unreachable)" if s["unreachable"] else "")
        )


if __name__ == "__main__":
    main()
