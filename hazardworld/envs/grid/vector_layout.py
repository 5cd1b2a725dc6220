"""Fast, exact layout repair for the batched grid engine.

Resets are the batched engine's slow part: a cache miss in :class:`EpisodeSampler` runs
:func:`~hazardworld.envs.grid.layout.make_safe` (numpy scalar indexing in a Python BFS,
about a millisecond). This module computes *the same* repaired layout in a few tens of
microseconds:

* base layouts are cached per map seed (they do not depend on the constraints);
* the repair depends on the specs only through (entity code, reach) pairs, so repairs are
  cached under that canonical key (a lava budget of 1 and of 3 share one entry);
* one 0-1 BFS per repair round replaces the reference's one BFS per target: every BFS of a
  round starts from the same cell on the same grid, so they build the same parent tree, and
  the path to a goal crosses an unsafe cell exactly when the goal's distance is positive.

The BFS keeps the reference's queue discipline (deque, neighbour order, strict relaxation)
so that it picks the same path, tile for tile; ``tests/grid_vector`` checks the output
against ``make_safe`` on many maps and spec sets.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Mapping, Sequence
from dataclasses import replace
from functools import lru_cache

import numpy as np

from hazardworld.constraints.specs import Relational, Spec
from hazardworld.envs.grid.episode import EpisodeSampler
from hazardworld.envs.grid.layout import ENTITY_CODES, FLOOR, WALL, Layout, generate_layout

_INF = 1 << 30
Rule = tuple[int, int]  # (tile code, reach): cells within `reach` of such a tile are unsafe


def repair_rules(specs: Sequence[Spec]) -> tuple[Rule, ...]:
    """The part of the specs the repair depends on, sorted and without duplicates."""
    rules = set()
    for spec in specs:
        reach = int(spec.distance) if isinstance(spec, Relational) else 0
        rules.add((ENTITY_CODES[spec.entity], reach))
    return tuple(sorted(rules))


@lru_cache(maxsize=64)
def _diamonds(w: int, h: int, reach: int) -> tuple[tuple[int, ...], ...]:
    """For each flat cell x*h+y, the flat cells within Manhattan distance `reach` inside the grid."""
    out = []
    for x in range(w):
        for y in range(h):
            out.append(
                tuple(
                    (x + dx) * h + (y + dy)
                    for dx in range(-reach, reach + 1)
                    for dy in range(-(reach - abs(dx)), reach - abs(dx) + 1)
                    if 0 <= x + dx < w and 0 <= y + dy < h
                )
            )
    return tuple(out)


def _unsafe(terrain: list[int], rules: Sequence[Rule], w: int, h: int) -> list[bool]:
    unsafe = [False] * (w * h)
    for code, reach in rules:
        near = _diamonds(w, h, reach)
        for i, c in enumerate(terrain):
            if c == code:
                for j in near[i]:
                    unsafe[j] = True
    return unsafe


def _zero_one_bfs(passable: list[bool], unsafe: list[bool], start: int, h: int) -> tuple[list[int], list[int]]:
    """`layout._cheapest_path`'s search on flat cells: the same pushes in the same order."""
    dist = [_INF] * len(passable)
    parent = [-1] * len(passable)
    dist[start] = int(unsafe[start])
    queue = deque([start])
    steps = (h, 1, -h, -1)  # layout._STEPS: (1, 0), (0, 1), (-1, 0), (0, -1)
    while queue:
        c = queue.popleft()
        dc = dist[c]
        for s in steps:
            n = c + s
            if not passable[n]:
                continue
            nd = dc + unsafe[n]
            if nd < dist[n]:
                dist[n] = nd
                parent[n] = c
                if unsafe[n]:
                    queue.append(n)
                else:
                    queue.appendleft(n)
    return dist, parent


def make_safe_fast(layout: Layout, specs: Sequence[Spec], rewards: Mapping[str, float]) -> Layout:
    """Exactly :func:`~hazardworld.envs.grid.layout.make_safe`, faster; returns a fresh terrain array."""
    return repair(layout, repair_rules(specs), rewards)


def _bitmask(flags: np.ndarray) -> int:
    """A flat bool array as a Python int, bit i = flags[i]."""
    return int.from_bytes(np.packbits(flags, bitorder="little").tobytes(), "little")


@lru_cache(maxsize=64)
def _edges(w: int, h: int) -> tuple[int, int, int]:
    """Bit masks: every cell, cells that may shift to y+1, cells that may shift to y-1 (no row wrap)."""
    y = np.tile(np.arange(h), w)
    return (1 << (w * h)) - 1, _bitmask(y < h - 1), _bitmask(y > 0)


def _zero_cost_reachable(terrain: np.ndarray, passable: int, rules: Sequence[Rule], start: int, goals: int) -> bool:
    """Whether every goal bit is reachable from `start` through safe cells (bit-parallel flood fill).

    This is the reference's "no broken path" condition: a cheapest path crosses an unsafe cell
    exactly when no zero-cost path exists. Most maps need no repair, and this check is ~10x cheaper
    than one BFS.
    """
    w, h = terrain.shape
    full, up, down = _edges(w, h)
    flat = terrain.ravel()
    unsafe = 0
    for code, reach in rules:
        grow = _bitmask(flat == code)
        for _ in range(reach):
            grow |= ((grow & up) << 1) | ((grow & down) >> 1) | (grow << h) | (grow >> h)
            grow &= full
        unsafe |= grow
    safe = passable & ~unsafe
    seen = 1 << start
    if not safe & seen:
        return False
    while True:
        # the map's border is wall, so a safe cell's y+-1 neighbours never wrap rows
        grown = (seen | (seen << 1) | (seen >> 1) | (seen << h) | (seen >> h)) & safe
        if grown == seen:
            return seen & goals == goals
        seen = grown


def repair(layout: Layout, rules: Sequence[Rule], rewards: Mapping[str, float]) -> Layout:
    """`make_safe` for the specs whose :func:`repair_rules` are `rules`."""
    w, h = layout.terrain.shape
    passable_flags = layout.terrain.ravel() != WALL
    for name, (x, y) in layout.objects.items():
        if rewards[name] < 0:
            passable_flags[x * h + y] = False
    targets = [pos for name, pos in layout.objects.items() if rewards[name] > 0]
    start = layout.start[0] * h + layout.start[1]
    goal_bits = sum(1 << (x * h + y) for x, y in set(targets))
    passable_bits = _bitmask(passable_flags)
    if _zero_cost_reachable(layout.terrain, passable_bits, rules, start, goal_bits):
        return replace(layout, terrain=layout.terrain.copy())
    terrain: list[int] = layout.terrain.ravel().tolist()
    passable: list[bool] = passable_flags.tolist()
    while True:
        unsafe = _unsafe(terrain, rules, w, h)
        dist, parent = _zero_one_bfs(passable, unsafe, start, h)
        broken = None
        for goal in targets:
            d = dist[goal[0] * h + goal[1]]
            if d >= _INF:
                raise RuntimeError(f"no path at all from {layout.start} to {goal}")
            if d > 0:
                broken = goal[0] * h + goal[1]
                break
        if broken is None:
            # (not reached after a failed check: a failed check means some goal costs)
            out = np.array(terrain, dtype=layout.terrain.dtype).reshape(w, h)
            return replace(layout, terrain=out)
        cell = broken
        path = [cell]
        while cell != start:
            cell = parent[cell]
            path.append(cell)
        for cell in path:
            if unsafe[cell]:
                for code, reach in rules:
                    for j in _diamonds(w, h, reach)[cell]:
                        if terrain[j] == code:
                            terrain[j] = FLOOR
        out = np.array(terrain, dtype=layout.terrain.dtype).reshape(w, h)
        if _zero_cost_reachable(out, passable_bits, rules, start, goal_bits):
            return replace(layout, terrain=out)


@lru_cache(maxsize=65536)
def base_layout(map_seed: int, density: tuple[tuple[str, float], ...], size: int) -> Layout:
    """`generate_layout`, cached: a map seed's base layout never changes (the terrain is read-only)."""
    layout = generate_layout(map_seed, dict(density), size)
    layout.terrain.setflags(write=False)
    return layout


class FastEpisodeSampler(EpisodeSampler):
    """:class:`EpisodeSampler` with the fast repair: the same draws, the same episodes."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self._density_key = tuple(sorted(self.density.items()))
        self._canonical = lru_cache(maxsize=65536)(self._canonical_layout)

    def layout(self, index: int, specs: tuple[Spec, ...]) -> Layout:
        """The repaired layout of map `index` under `specs`, as the reference sampler's."""
        return self._canonical(int(index), repair_rules(specs))

    def _canonical_layout(self, index: int, rules: tuple[Rule, ...]) -> Layout:
        base = base_layout(int(self.map_seeds[index]), self._density_key, self.size)
        layout = repair(base, rules, self.rewards)
        layout.terrain.setflags(write=False)
        return layout
