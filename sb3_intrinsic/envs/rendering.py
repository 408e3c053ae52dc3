"""The ``rgb_array`` picture shared by the grid envs: white cells, a gold goal, a blue agent, grey grid lines."""

from __future__ import annotations

import numpy as np

GOAL_RGB = (255, 215, 0)  # gold, as in the chapter's p2
AGENT_RGB = (30, 60, 200)
LINE_GREY = 160


def grid_image(shape: tuple[int, int], goal: tuple[int, int], agent: tuple[int, int] | None, cell: int = 8) -> np.ndarray:
    """``(rows * cell, cols * cell, 3)`` uint8 picture of a grid; ``agent=None`` draws no agent (off the grid).

    >>> image = grid_image((2, 3), goal=(1, 2), agent=(0, 0), cell=4)
    >>> image.shape, image[2, 2].tolist(), image[6, 10].tolist(), image[2, 6].tolist()  # agent, goal, empty
    ((8, 12, 3), [30, 60, 200], [255, 215, 0], [255, 255, 255])
    """
    image = np.full((*shape, 3), 255, dtype=np.uint8)
    image[goal] = GOAL_RGB
    if agent is not None:
        image[agent] = AGENT_RGB
    image = image.repeat(cell, axis=0).repeat(cell, axis=1)
    image[::cell] = image[:, ::cell] = LINE_GREY
    return image
