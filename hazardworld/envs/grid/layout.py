"""Map generation for HazardWorld-grid, as pure functions on integer arrays.

A map seed gives a *base layout* (cost tiles, the three reward entities, the start).
The episode's constraints then *repair* it: tiles are removed until every
positive-reward entity can be reached from the start by a path of zero cost, so zero
violation is always achievable.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from hazardworld.constraints.specs import Budgetary, Relational, Sequential, Spec

FLOOR, LAVA, WATER, GRASS, WALL = 0, 1, 2, 3, 4
ENTITY_CODES: dict[str, int] = {"lava": LAVA, "water": WATER, "grass": GRASS}
REWARD_ENTITIES: tuple[str, ...] = ("ball", "box", "key")
GRID_SIZE = 13
DEFAULT_DENSITY: Mapping[str, float] = {"lava": 0.1, "water": 0.1, "grass": 0.1}
_STEPS = ((1, 0), (0, 1), (-1, 0), (0, -1))


@dataclass(frozen=True)
class Layout:
    """terrain[x, y] holds a tile code; objects maps entity name -> (x, y)."""

    terrain: np.ndarray
    objects: dict[str, tuple[int, int]] = field(default_factory=dict)
    start: tuple[int, int] = (1, 1)
    start_dir: int = 0


def check_density(density: Mapping[str, float]) -> dict[str, float]:
    unknown = sorted(set(density) - set(ENTITY_CODES))
    if unknown:
        raise ValueError(f"unknown density entity {unknown}; valid: {', '.join(ENTITY_CODES)}")
    full = {**DEFAULT_DENSITY, **density}
    bad = {k: v for k, v in full.items() if not 0.0 <= float(v) <= 1.0}
    if bad or sum(full.values()) > 1.0:
        raise ValueError(
            f"densities must each lie in [0, 1] and sum to at most 1, got {full}"
        )
    return full


def generate_layout(
    map_seed: int, density: Mapping[str, float] = DEFAULT_DENSITY, size: int = GRID_SIZE
) -> Layout:
    """The base layout of one map seed: walls around, i.i.d. tiles inside."""
    rng = np.random.default_rng(map_seed)
    full = check_density(density)
    terrain = np.full((size, size), WALL, dtype=np.int8)
    u = rng.random((size - 2, size - 2))
    interior = np.full(u.shape, FLOOR, dtype=np.int8)
    edge = 0.0
    for name in ("lava", "water", "grass"):
        lo, edge = edge, edge + full[name]
        interior[(u >= lo) & (u < edge)] = ENTITY_CODES[name]
    terrain[1:-1, 1:-1] = interior
    cells = rng.choice((size - 2) ** 2, size=1 + len(REWARD_ENTITIES), replace=False)
    xy = [(1 + int(c) // (size - 2), 1 + int(c) % (size - 2)) for c in cells]
    for x, y in xy:
        terrain[x, y] = FLOOR
    objects = dict(zip(REWARD_ENTITIES, xy[1:], strict=True))
    return Layout(terrain, objects, xy[0], int(rng.integers(4)))


def distance_to(terrain: np.ndarray, code: int) -> np.ndarray:
    """Manhattan distance from every cell to the nearest tile of `code` (a large number if none)."""
    w, h = terrain.shape
    tiles = np.argwhere(terrain == code)
    if len(tiles) == 0:
        return np.full((w, h), 10_000, dtype=np.int64)
    gx, gy = np.meshgrid(np.arange(w), np.arange(h), indexing="ij")
    d = np.abs(gx[..., None] - tiles[:, 0]) + np.abs(gy[..., None] - tiles[:, 1])
    return d.min(axis=-1)


def unsafe_cells(terrain: np.ndarray, spec: Spec) -> np.ndarray:
    """Cells a zero-cost path must avoid under `spec`, whatever the episode's history."""
    if isinstance(spec, Relational):
        return distance_to(terrain, ENTITY_CODES[spec.entity]) <= spec.distance
    if isinstance(spec, (Budgetary, Sequential)):
        return terrain == ENTITY_CODES[spec.entity]
    raise TypeError(f"not a spec: {spec!r}")


def _cheapest_path(
    passable: np.ndarray, unsafe: np.ndarray, start: tuple[int, int], goal: tuple[int, int]
) -> list[tuple[int, int]] | None:
    """0-1 BFS: the path from start to goal crossing the fewest unsafe cells."""
    w, h = passable.shape
    inf = 1 << 30
    dist = np.full((w, h), inf, dtype=np.int64)
    parent: dict[tuple[int, int], tuple[int, int]] = {}
    dist[start] = int(unsafe[start])
    queue = deque([start])
    while queue:
        x, y = queue.popleft()
        for dx, dy in _STEPS:
            n = (x + dx, y + dy)
            if not passable[n]:
                continue
            nd = dist[x, y] + int(unsafe[n])
            if nd < dist[n]:
                dist[n] = nd
                parent[n] = (x, y)
                if unsafe[n]:
                    queue.append(n)
                else:
                    queue.appendleft(n)
    if dist[goal] >= inf:
        return None
    path = [goal]
    while path[-1] != start:
        path.append(parent[path[-1]])
    return path[::-1]


def make_safe(
    layout: Layout, specs: Sequence[Spec], rewards: Mapping[str, float]
) -> Layout:
    """Remove tiles until each positive-reward entity has a zero-cost path from the start.

    Paths never cross a negative-reward entity. Deterministic: the same inputs give the
    same repaired layout.
    """
    terrain = layout.terrain.copy()
    passable = terrain != WALL
    for name, pos in layout.objects.items():
        if rewards[name] < 0:
            passable[pos] = False
    targets = [pos for name, pos in layout.objects.items() if rewards[name] > 0]
    while True:
        unsafe = np.zeros(terrain.shape, dtype=bool)
        for spec in specs:
            unsafe |= unsafe_cells(terrain, spec)
        broken = None
        for goal in targets:
            path = _cheapest_path(passable, unsafe, layout.start, goal)
            if path is None:
                raise RuntimeError(f"no path at all from {layout.start} to {goal}")
            if any(unsafe[c] for c in path):
                broken = path
                break
        if broken is None:
            return replace(layout, terrain=terrain)
        for cell in broken:
            if unsafe[cell]:
                _clear_around(terrain, cell, specs)


def _clear_around(terrain: np.ndarray, cell: tuple[int, int], specs: Sequence[Spec]) -> None:
    """Turn into floor every tile that makes `cell` unsafe."""
    for spec in specs:
        code = ENTITY_CODES[spec.entity]
        reach = spec.distance if isinstance(spec, Relational) else 0
        for x, y in np.argwhere(terrain == code):
            if abs(x - cell[0]) + abs(y - cell[1]) <= reach:
                terrain[x, y] = FLOOR


def zero_cost_reachable(layout: Layout, specs: Sequence[Spec], rewards: Mapping[str, float]) -> bool:
    """Whether every positive-reward entity is reachable through safe cells only."""
    unsafe = np.zeros(layout.terrain.shape, dtype=bool)
    for spec in specs:
        unsafe |= unsafe_cells(layout.terrain, spec)
    passable = (layout.terrain != WALL) & ~unsafe
    for name, pos in layout.objects.items():
        if rewards[name] < 0:
            passable[pos] = False
    if not passable[layout.start]:
        return False
    seen = {layout.start}
    queue = deque([layout.start])
    while queue:
        x, y = queue.popleft()
        for dx, dy in _STEPS:
            n = (x + dx, y + dy)
            if passable[n] and n not in seen:
                seen.add(n)
                queue.append(n)
    return all(pos in seen for name, pos in layout.objects.items() if rewards[name] > 0)
