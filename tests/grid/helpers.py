"""Hand-made grid layouts for semantics tests."""

from __future__ import annotations

import gymnasium
import numpy as np

import hazardworld  # noqa: F401  (registers the ids)
from hazardworld.envs.grid.layout import ENTITY_CODES, FLOOR, WALL, Layout

RIGHT, DOWN, LEFT, UP = 0, 1, 2, 3


def layout(tiles: dict[tuple[int, int], str], start=(1, 1), objects=None, size=13) -> Layout:
    terrain = np.full((size, size), WALL, dtype=np.int8)
    terrain[1:-1, 1:-1] = FLOOR
    for (x, y), name in tiles.items():
        terrain[x, y] = ENTITY_CODES[name]
    objs = objects or {"ball": (11, 11), "box": (11, 10), "key": (10, 11)}
    return Layout(terrain, objs, start, 0)


def grid_env(env_id: str = "HazardWorld/Grid-v0", **kwargs):
    env = gymnasium.make(env_id, **kwargs).unwrapped
    env.reset(seed=0)
    return env


def run(env, actions):
    """Costs and infos of a sequence of actions."""
    costs, infos = [], []
    for a in actions:
        _, _, _, _, info = env.step(a)
        costs.append(info["cost"])
        infos.append(info)
    return costs, infos
