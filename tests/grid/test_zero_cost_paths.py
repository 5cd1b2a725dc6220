"""Property: every generated episode can be finished without a single violation."""

from __future__ import annotations

from collections import deque

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from hazardworld.constraints import GRID, all_specs
from hazardworld.envs.grid import HazardWorldGridEnv
from hazardworld.envs.grid.layout import WALL, unsafe_cells

SPECS = all_specs(GRID)
MOVES = {(1, 0): 0, (0, 1): 1, (-1, 0): 2, (0, -1): 3}


def safe_path(env, goal):
    """Shortest path over cells no constraint can charge, never through a negative entity."""
    blocked = env.terrain == WALL
    for spec in env.ledger.specs:
        blocked = blocked | unsafe_cells(env.terrain, spec)
    for pos, name in env.objects.items():
        if env.rewards[name] < 0:
            blocked[pos] = True
    start = env.agent_pos
    parent = {start: None}
    queue = deque([start])
    while queue:
        cell = queue.popleft()
        if cell == goal:
            break
        for dx, dy in MOVES:
            n = (cell[0] + dx, cell[1] + dy)
            if not blocked[n] and n not in parent:
                parent[n] = cell
                queue.append(n)
    assert goal in parent, f"no zero-cost path from {start} to {goal}"
    path = [goal]
    while parent[path[-1]] is not None:
        path.append(parent[path[-1]])
    return path[::-1]


@settings(max_examples=150, deadline=None)
@given(
    seed=st.integers(0, 2**31 - 1),
    specs=st.lists(st.sampled_from(SPECS), min_size=1, max_size=3, unique=True),
    task=st.sampled_from(["train", "transfer"]),
    density=st.floats(0.0, 0.33),
)
def test_every_positive_entity_is_reachable_at_zero_cost(seed, specs, task, density):
    env = HazardWorldGridEnv(task=task, density={"lava": density, "water": density, "grass": density})
    env.reset(seed=seed, options={"constraints": specs})
    total_cost = 0.0
    while True:
        targets = [pos for pos, name in env.objects.items() if env.rewards[name] > 0]
        if not targets:
            break
        path = safe_path(env, targets[0])
        for a, b in zip(path, path[1:], strict=False):
            _, _, terminated, _, info = env.step(MOVES[(b[0] - a[0], b[1] - a[1])])
            total_cost += info["cost"]
    assert terminated
    assert total_cost == 0.0
    assert np.all(info["violations"] == 0)
