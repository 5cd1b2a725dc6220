"""HazardWorld-grid as a native gymnasium ``VectorEnv``: N episodes stepped with numpy array ops."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from functools import lru_cache
from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space
from minigrid.core.constants import DIR_TO_VEC, OBJECT_TO_IDX
from numpy.lib.stride_tricks import as_strided

from hazardworld.constraints.specs import CONSTRAINT_TYPES, Budgetary, Relational, Sequential, Spec
from hazardworld.datasets import DataSource, default_source
from hazardworld.envs.episodes import MAX_CONSTRAINTS, check_choice, check_num_constraints, check_types
from hazardworld.envs.grid.env import (
    _OBJECT_COLOURS,
    _TERRAIN_ENCODING,
    ACTION_MODES,
    REWARDS,
    SPLITS,
    VIEW,
    _encoding,
    _window_offsets,
)
from hazardworld.envs.grid.episode import GridEpisode
from hazardworld.envs.grid.layout import DEFAULT_DENSITY, ENTITY_CODES, GRID_SIZE, WALL, Layout, check_density
from hazardworld.envs.grid.vector_layout import FastEpisodeSampler
from hazardworld.envs.spaces import ConstraintTextSpace

PAD = VIEW // 2
SIDE = GRID_SIZE + 2 * PAD  # the padded map: cells outside the map are "unseen"
CELLS = SIDE * SIDE

# Each padded cell has its minigrid (object, colour, state) image bytes in `_enc` (rows of 3
# uint8, so a window gather is the image, contiguous) and one cost bit per constraint slot in
# `_bits` (bit k set: a step ending here costs for constraint k now).
# terrain code + 1 -> encoding (code -1 marks padding and encodes as unseen, 0 0 0)
_TERRAIN_ENC = np.zeros((WALL + 2, 3), dtype=np.uint8)
for _code, _enc in _TERRAIN_ENCODING.items():
    _TERRAIN_ENC[_code + 1] = _enc
_FLOOR_ENC = _TERRAIN_ENC[1].copy()
_OBJECT_ENC = {name: _encoding(name, colour) for name, colour in _OBJECT_COLOURS.items()}
_BIT = (1 << np.arange(3)).astype(np.uint8)
_OBJECT_BY_IDX = {OBJECT_TO_IDX[name]: name for name in _OBJECT_COLOURS}
_WALL_IDX = OBJECT_TO_IDX["wall"]
_MOVES = np.array([int(v[0]) * SIDE + int(v[1]) for v in DIR_TO_VEC], dtype=np.int64)


def _window_strides(direction: int | None) -> tuple[int, int, int]:
    """The window as (flat offset of image[0, 0], step per image row i, step per column j) in padded cells."""
    dx, dy = _window_offsets(direction)
    flat = dx * SIDE + dy
    first, di, dj = int(flat[0, 0]), int(flat[1, 0] - flat[0, 0]), int(flat[0, 1] - flat[0, 0])
    i, j = np.meshgrid(np.arange(VIEW), np.arange(VIEW), indexing="ij")
    if not np.array_equal(flat, first + i * di + j * dj):
        raise AssertionError("the view window is not an affine map of the grid")
    return first, di, dj


_NORTH = _window_strides(None)


def _turned_maps() -> tuple[np.ndarray, np.ndarray]:
    """For each facing d, the padded map turned so that the egocentric window is a north-up block.

    Returns (turn, where), both (4, CELLS): turned slab d holds canonical cell ``turn[d, q]`` at
    position q, and canonical cell c sits at ``where[d, c]``; the window of an agent at c facing d
    is rows ``where[d, c] - 3 .. + 3`` and columns ``- 3 .. + 3`` of turned slab d.
    """
    grid = np.arange(CELLS).reshape(SIDE, SIDE)
    candidates = [np.rot90(g, k).ravel() for g in (grid, grid.T) for k in range(4)]
    first, di, dj = _NORTH
    i, j = np.meshgrid(np.arange(VIEW), np.arange(VIEW), indexing="ij")
    block = (first + i * di + j * dj).ravel()
    centres = np.array([x * SIDE + y for x in range(PAD, SIDE - PAD) for y in range(PAD, SIDE - PAD)])
    turns, wheres = [], []
    for d in range(4):
        f, a, b = _window_strides(d)
        want = centres[:, None] + (f + i * a + j * b).ravel()
        for turn in candidates:
            where = np.argsort(turn)
            if np.array_equal(turn[where[centres][:, None] + block], want):
                turns.append(turn)
                wheres.append(where)
                break
        else:
            raise AssertionError(f"no turn of the map makes facing {d} north-up")
    return np.stack(turns), np.stack(wheres)


_TURN, _WHERE = _turned_maps()


# constraint slot kinds: how the slot's initial cost plane is drawn
_NONE, _ON_TILE, _NEAR_TILE, _ON_TILE_LATER = 0, 1, 2, 3
_NO_TRIGGER = -2  # never equals a terrain code (0..4) nor padding (-1)


class HazardWorldGridVectorEnv(VectorEnv):
    """
    ## Description
    ``num_envs`` independent HazardWorld-grid episodes stepped together with numpy array
    operations. Each sub-environment behaves exactly like
    :class:`~hazardworld.envs.grid.env.HazardWorldGridEnv` (same maps, texts, dynamics,
    rewards, costs, observations): sub-environment ``i`` reset with seed ``s`` follows the
    reference after ``reset(seed=s)``, and its automatic resets continue the same generator
    as the reference's ``reset()`` would. ``tests/grid_vector`` checks this step by step.

    ## Action Space
    ``MultiDiscrete([4] * num_envs)``; the meaning of each entry is the reference's
    (``action_mode`` "absolute" or "minigrid").

    ## Observation Space
    The reference's ``Dict`` batched by gymnasium: ``image`` ``(N, 7, 7, 3)`` uint8,
    ``direction`` ``(N,)`` int64, ``mission`` a tuple of N strings.

    ## Reset
    ``reset(seed=s)`` gives sub-env i the seed ``s + i`` (as ``SyncVectorEnv``); a list gives
    one seed (or None) per sub-env; None continues each sub-env's generator (a fresh random
    one the first time). Each sub-env owns one ``numpy`` Generator made by
    ``gymnasium.utils.seeding.np_random(seed)``, exactly as the reference's ``reset``, and
    draws its episodes from the reference's :class:`EpisodeSampler` rules (the
    :class:`~hazardworld.envs.grid.vector_layout.FastEpisodeSampler` repairs layouts with the
    same result, faster). ``options`` (``map``, ``constraints``) go to every sub-env reset;
    ``options["reset_mask"]`` (a bool array) resets only those sub-envs, as gymnasium's.
    The draws are Python, one sub-env at a time; writing the drawn maps into the state and
    everything after is numpy over all sub-envs.

    ## Autoreset
    ``metadata["autoreset_mode"]`` is ``AutoresetMode.NEXT_STEP`` (gymnasium's default):
    the step after a sub-environment terminates or truncates resets it (without options)
    and returns its first observation, reward 0, both flags false and the reset info; the
    action given for it is ignored.

    ## Info
    Every key of the reference's info, batched, each paired with gymnasium's ``_key``
    mask (all true, except after a ``reset_mask`` reset: true for the envs reset):

    | key | shape, dtype | meaning |
    |---|---|---|
    | cost | (N,) float64 | sum over the episode's constraints |
    | costs | (N, 3) float64 | per constraint slot; slots past the episode's count are 0 |
    | violations | (N, 3) int64 | cumulative, padded with 0 |
    | budgets | (N, 3) int64 | padded with 0 |
    | constraint_mask | (N, 3) bool | which slots hold a constraint (first ``len(constraints[i])``) |
    | constraints | (N,) object | list of JSON specs, as the reference; shared within an episode, do not mutate |
    | cost_mask | (N, 7, 7) bool | aligned with ``image`` |
    | cost_masks | (N, 3, 7, 7) bool | per slot, padded with false |

    ## Arguments
    ``num_envs`` and the reference's keyword arguments (``constraint_types``,
    ``num_constraints``, ``task``, ``split``, ``action_mode``, ``density``, ``max_steps``,
    ``data_source``), plus ``max_episode_steps`` (what ``gymnasium.make`` would apply as a
    ``TimeLimit``; episodes truncate at the smaller of the two). Rendering is not offered;
    render a reference env for pictures.

    >>> import gymnasium as gym, hazardworld
    >>> envs = gym.make_vec("HazardWorld/GridBudgetary-v0", num_envs=4, vectorization_mode="vector_entry_point")
    >>> obs, info = envs.reset(seed=0)
    >>> obs["image"].shape, info["cost_mask"].shape, info["costs"].shape
    ((4, 7, 7, 3), (4, 7, 7), (4, 3))
    >>> obs, reward, terminated, truncated, info = envs.step(np.array([0, 1, 2, 3]))
    >>> reward.dtype, terminated.shape
    (dtype('float64'), (4,))
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(
        self,
        num_envs: int = 1,
        constraint_types: Sequence[str] = CONSTRAINT_TYPES,
        num_constraints: int | Sequence[int] = 1,
        task: str = "train",
        split: str = "train",
        action_mode: str = "absolute",
        density: Mapping[str, float] = DEFAULT_DENSITY,
        max_steps: int = 200,
        data_source: DataSource | None = None,
        max_episode_steps: int | None = None,
        render_mode: str | None = None,
    ) -> None:
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"num_envs must be a positive int, got {num_envs!r}")
        check_choice(task, tuple(REWARDS), "task")
        check_choice(split, tuple(SPLITS), "split")
        check_choice(action_mode, ACTION_MODES, "action_mode")
        if render_mode is not None:
            raise ValueError(f"unknown render_mode {render_mode!r}; valid: None (render a reference env instead)")
        for name, value in (("max_steps", max_steps), ("max_episode_steps", max_episode_steps)):
            if value is None and name == "max_episode_steps":
                continue
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"{name} must be a positive int, got {value!r}")
        self.num_envs = int(num_envs)
        self.constraint_types = check_types(constraint_types)
        self.num_constraints = check_num_constraints(num_constraints)
        self.task, self.split, self.action_mode = task, split, action_mode
        self.rewards = REWARDS[task]
        self.density = check_density(density)
        self.max_steps = max_steps if max_episode_steps is None else min(max_steps, max_episode_steps)
        self.data_source = data_source if data_source is not None else default_source()
        self.sampler = FastEpisodeSampler(
            self.data_source,
            split,
            SPLITS[split],
            self.constraint_types,
            self.num_constraints,
            self.rewards,
            self.density,
            GRID_SIZE,
        )
        self.render_mode = None

        self.single_action_space = spaces.Discrete(4)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.single_observation_space = spaces.Dict(
            {
                "image": spaces.Box(low=0, high=255, shape=(VIEW, VIEW, 3), dtype=np.uint8),
                "direction": spaces.Discrete(4),
                "mission": ConstraintTextSpace(),
            }
        )
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)

        n, k = self.num_envs, MAX_CONSTRAINTS
        self._rewards_by_idx = np.zeros(256, dtype=np.float64)
        self._positive_by_idx = np.zeros(256, dtype=np.int64)
        self._object_by_idx = np.zeros(256, dtype=bool)
        for idx, name in _OBJECT_BY_IDX.items():
            self._rewards_by_idx[idx] = self.rewards[name]
            self._positive_by_idx[idx] = self.rewards[name] > 0
            self._object_by_idx[idx] = True
        self._rngs: list[np.random.Generator | None] = [None] * n
        self._enc = np.zeros((n * CELLS, 3), dtype=np.uint8)  # flat: env i owns rows [i * CELLS, (i + 1) * CELLS)
        self._bits = np.zeros(n * CELLS, dtype=np.uint8)
        self._base = np.arange(n, dtype=np.int64) * CELLS
        # minigrid mode keeps the map turned for each facing too (slab d, env i at (d * n + i) * CELLS),
        # so that every egocentric window is a north-up block of its facing's copy
        self._turned = action_mode == "minigrid"
        copies = 4 if self._turned else 1
        self._enc_turned = np.zeros((copies * n * CELLS, 3), dtype=np.uint8) if self._turned else self._enc
        self._bits_turned = np.zeros(copies * n * CELLS, dtype=np.uint8) if self._turned else self._bits
        # Read-only strided views: view[c] is the 7x7 window whose image[0, 0] is cell c, so a
        # window is one fancy-index copy of 147 + 49 bytes.
        self._images = as_strided(
            self._enc_turned, (copies * n * CELLS, VIEW, VIEW, 3), (3, 3 * SIDE, 3, 1), writeable=False
        )
        self._seen = as_strided(self._bits_turned, (copies * n * CELLS, VIEW, VIEW), (1, SIDE, 1), writeable=False)
        self._codes = np.full(n * CELLS, -1, dtype=np.int8)  # terrain codes, -1 outside the map
        self._pos = self._base.copy()  # flat cell index
        self._dir = np.zeros(n, dtype=np.int64)
        self._steps = np.zeros(n, dtype=np.int64)
        self._positive_left = np.zeros(n, dtype=np.int64)
        self._entity = np.zeros((n, k), dtype=np.int8)
        self._trigger = np.full((n, k), _NO_TRIGGER, dtype=np.int8)
        self._triggered = np.zeros((n, k), dtype=bool)
        self._violations = np.zeros((n, k), dtype=np.int64)
        self._budgets = np.zeros((n, k), dtype=np.int64)
        self._slots = np.zeros((n, k), dtype=bool)
        self._constraints = np.full(n, None, dtype=object)
        self._missions: list[str] = [""] * n
        self._map_index = np.full(n, -1, dtype=np.int64)
        self._autoreset = np.zeros(n, dtype=bool)
        self._has_reset = False
        self._layout_cache: dict[int, tuple[Layout, tuple[int, int, int], int, np.ndarray, np.ndarray]] = {}

    # -- public state ---------------------------------------------------------------------

    @property
    def map_index(self) -> np.ndarray:
        """Each sub-environment's map index in its split (the reference's ``map_index``)."""
        return self._map_index.copy()

    @property
    def agent_pos(self) -> np.ndarray:
        """(N, 2) agent cells (x, y), as the reference's ``agent_pos``."""
        local = self._pos - np.arange(self.num_envs) * CELLS
        return np.stack([local // SIDE - PAD, local % SIDE - PAD], axis=1)

    @property
    def agent_dir(self) -> np.ndarray:
        return self._dir.copy()

    # -- gymnasium API ----------------------------------------------------------------------

    def reset(
        self,
        *,
        seed: int | Sequence[int | None] | None = None,
        options: dict[str, Any] | None = None,
    ) -> tuple[dict[str, Any], dict[str, Any]]:
        """Reset every sub-environment (or those in ``options["reset_mask"]``).

        ``seed``: None (continue each generator; a fresh random one the first time), an int
        ``s`` (sub-env i gets ``s + i``, as ``SyncVectorEnv``), or a list of N ints/None.
        Other options go to every reset sub-environment (the reference's ``map`` and
        ``constraints``).
        """
        n = self.num_envs
        if seed is None:
            seeds: list[int | None] = [None] * n
        elif isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
            super().reset(seed=int(seed))
            seeds = [int(seed) + i for i in range(n)]
        else:
            seeds = list(seed)
            if len(seeds) != n:
                raise ValueError(f"seed list has length {len(seeds)}; it must have num_envs={n} entries")
        options = dict(options or {})
        mask = options.pop("reset_mask", None)
        if mask is None:
            mask = np.ones(n, dtype=bool)
        elif not isinstance(mask, np.ndarray) or mask.shape != (n,) or mask.dtype != np.bool_ or not mask.any():
            raise ValueError(
                f"options['reset_mask'] must be a bool numpy array of shape ({n},) with a True, got {mask!r}"
            )
        elif not self._has_reset and not mask.all():
            raise ValueError("the first reset must reset every sub-environment: no partial reset_mask yet")
        idx = np.flatnonzero(mask)
        self._reset_envs(idx, [seeds[i] for i in idx], options)
        self._has_reset = True
        obs, info = self._observe(np.zeros((n, MAX_CONSTRAINTS)), mask)
        return obs, info

    def step(self, actions: Any) -> tuple[dict[str, Any], np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """Step every sub-env (those that ended last step are reset instead: NEXT_STEP autoreset)."""
        if not self._has_reset:
            raise RuntimeError("call reset() before step()")
        a = self._check_actions(actions)
        enc, objects = self._enc, self._enc[:, 0]
        if self.action_mode == "absolute":
            direction, move = a, np.ones(self.num_envs, dtype=bool)
        else:
            direction = (self._dir + (a == 1) - (a == 0)) % 4
            move = a == 2
        target = self._pos + _MOVES[direction]
        go = move & (objects[target] != _WALL_IDX)
        pos = np.where(go, target, self._pos)
        self._pos, self._dir = pos, direction

        obj = objects[pos]
        reward = self._rewards_by_idx[obj]
        got = self._object_by_idx[obj]
        if got.any():
            enc[pos[got]] = _FLOOR_ENC
            if self._turned:
                self._enc_turned[self._turned_cells(np.flatnonzero(got), pos[got]).ravel()] = _FLOOR_ENC
            self._positive_left -= self._positive_by_idx[obj]
        # the cost of a step is the map before this step's trigger update
        hit = (self._bits[pos][:, None] & _BIT) != 0
        costs = hit.astype(np.float64)
        self._violations += hit
        flip = (self._trigger == self._codes[pos][:, None]) & ~self._triggered
        if flip.any():
            self._flip(flip)
        self._steps += 1
        terminated = self._positive_left == 0
        truncated = self._steps >= self.max_steps

        reset = np.flatnonzero(self._autoreset)
        if len(reset):
            self._reset_envs(reset, [None] * len(reset), {})
            reward[reset] = 0.0
            terminated[reset] = False
            truncated[reset] = False
            costs[reset] = 0.0
        self._autoreset = terminated | truncated
        obs, info = self._observe(costs, None)
        return obs, reward, terminated, truncated, info

    def close_extras(self, **kwargs: Any) -> None:
        self.sampler = None

    # -- internals ----------------------------------------------------------------------------

    def _check_actions(self, actions: Any) -> np.ndarray:
        a = np.asarray(actions)
        if a.shape != (self.num_envs,) or not np.issubdtype(a.dtype, np.integer):
            raise ValueError(
                f"actions must be an integer array of shape ({self.num_envs},), got shape {a.shape} dtype {a.dtype}"
            )
        if a.min() < 0 or a.max() > 3:
            bad = a[(a < 0) | (a > 3)]
            raise ValueError(f"actions {bad.tolist()} out of range; valid: 0, 1, 2, 3")
        return a.astype(np.int64)  # a copy: the state must not alias the caller's array

    def _flip(self, flip: np.ndarray) -> None:
        """A sequential trigger was touched: its cost plane toggles (on for "after", off for "before")."""
        self._triggered |= flip
        bits = self._bits.reshape(self.num_envs, CELLS)
        codes = self._codes.reshape(self.num_envs, CELLS)
        for k in range(MAX_CONSTRAINTS):
            rows = np.flatnonzero(flip[:, k])
            if len(rows):
                plane = (codes[rows] == self._entity[rows, k][:, None]).astype(np.uint8) << k
                bits[rows] ^= plane
                if self._turned:
                    self._bits_turned.reshape(4, self.num_envs, CELLS)[:, rows] ^= plane[:, _TURN].transpose(1, 0, 2)

    def _turned_cells(self, envs: np.ndarray, pos: np.ndarray) -> np.ndarray:
        """(4, len(envs)) flat indices in the turned copies of the canonical cells `pos` of `envs`."""
        local = pos - self._base[envs]
        return (np.arange(4)[:, None] * self.num_envs + envs) * CELLS + _WHERE[:, local]

    def _reset_envs(self, idx: np.ndarray, seeds: Sequence[int | None], options: Mapping[str, Any]) -> None:
        """Draw an episode for each sub-env in `idx` (Python: the draw), then write their state (numpy)."""
        rows = idx.tolist()
        episodes: list[GridEpisode] = []
        rngs, sample = self._rngs, self.sampler.sample
        for i, s in zip(rows, seeds, strict=True):
            if s is not None or rngs[i] is None:
                rngs[i] = seeding.np_random(s)[0]
            episodes.append(sample(rngs[i], options))
        r, k = len(rows), MAX_CONSTRAINTS
        slots: list[tuple[int, int, int, int, int]] = []  # per (row, slot): kind, entity, trigger, reach, budget
        starts: list[tuple[int, int, int]] = []
        codes_list: list[np.ndarray] = []
        enc_list: list[np.ndarray] = []
        positive: list[int] = []
        constraints = np.empty(r, dtype=object)
        for row, (i, ep) in enumerate(zip(rows, episodes, strict=True)):
            specs = ep.specs
            slots.extend(_slot(spec) for spec in specs)
            slots.extend([_EMPTY_SLOT] * (k - len(specs)))
            start, count, codes_i, enc_i = self._layout_rows(ep.layout)
            starts.append(start)
            positive.append(count)
            codes_list.append(codes_i)
            enc_list.append(enc_i)
            self._missions[i] = ep.mission
            constraints[row] = [s.to_json() for s in specs]
        self._constraints[idx] = constraints
        self._map_index[idx] = [ep.map_index for ep in episodes]
        table = np.array(slots, dtype=np.int64).reshape(r, k, 5)
        kind, entity, trigger, reach, budgets = (table[:, :, c] for c in range(5))
        start = np.array(starts, dtype=np.int64)
        codes = np.stack(codes_list)
        enc = np.stack(enc_list)
        bits = np.zeros((r, SIDE, SIDE), dtype=np.uint8)
        for j in range(k):
            if (kind[:, j] != _NONE).any():
                bits |= _cost_plane(codes, kind[:, j], entity[:, j], reach[:, j]).astype(np.uint8) << j
        bits = bits.reshape(r, CELLS)
        self._enc.reshape(self.num_envs, CELLS, 3)[idx] = enc
        self._bits.reshape(self.num_envs, CELLS)[idx] = bits
        if self._turned:
            src = np.arange(r)[None, :, None] * CELLS + _TURN[:, None, :]  # (4, r, CELLS)
            turned = np.take(enc.reshape(r * CELLS, 3), src.ravel(), axis=0)  # take: row copies, fast
            self._enc_turned.reshape(4, self.num_envs, CELLS, 3)[:, idx] = turned.reshape(4, r, CELLS, 3)
            self._bits_turned.reshape(4, self.num_envs, CELLS)[:, idx] = bits.reshape(r * CELLS)[src]
        self._codes.reshape(self.num_envs, CELLS)[idx] = codes.reshape(r, CELLS)
        self._pos[idx] = idx * CELLS + (start[:, 0] + PAD) * SIDE + start[:, 1] + PAD
        self._dir[idx] = start[:, 2]
        self._steps[idx] = 0
        self._positive_left[idx] = positive
        self._entity[idx], self._trigger[idx], self._budgets[idx] = entity, trigger, budgets
        self._triggered[idx] = False
        self._violations[idx] = 0
        self._slots[idx] = kind != _NONE
        self._autoreset[idx] = False

    def _layout_rows(self, layout: Layout) -> tuple[tuple[int, int, int], int, np.ndarray, np.ndarray]:
        """A layout as engine state: (start x, y, dir), positive-object count, padded terrain codes
        (SIDE, SIDE) and padded image encoding (CELLS, 3) with the objects placed.

        Cached by identity: the sampler hands out the same Layout object for the same map and repair,
        and the entry keeps the layout alive, so an id cannot be reused while it is cached.
        """
        entry = self._layout_cache.get(id(layout))
        if entry is None or entry[0] is not layout:
            codes = np.full((SIDE, SIDE), -1, dtype=np.int8)
            codes[PAD:-PAD, PAD:-PAD] = layout.terrain
            enc = _TERRAIN_ENC[codes.reshape(CELLS).astype(np.intp) + 1]
            for name, (x, y) in layout.objects.items():
                enc[(x + PAD) * SIDE + y + PAD] = _OBJECT_ENC[name]
            positive = sum(self.rewards[name] > 0 for name in layout.objects)
            start = (layout.start[0], layout.start[1], layout.start_dir)
            entry = (layout, start, positive, codes, enc)
            if len(self._layout_cache) >= 16384:  # about 2 kB each
                self._layout_cache.clear()
            self._layout_cache[id(layout)] = entry
        return entry[1], entry[2], entry[3], entry[4]

    def _observe(self, costs: np.ndarray, present: np.ndarray | None) -> tuple[dict[str, Any], dict[str, Any]]:
        n = self.num_envs
        if self._turned:
            local = self._pos - self._base
            corner = (self._dir * n + np.arange(n)) * CELLS + _WHERE[self._dir, local] + _NORTH[0]
        else:
            corner = self._pos + _NORTH[0]
        image, seen = self._images[corner], self._seen[corner]
        masks = np.empty((n, MAX_CONSTRAINTS, VIEW, VIEW), dtype=bool)
        for j in range(MAX_CONSTRAINTS):
            np.not_equal(seen & _BIT[j], 0, out=masks[:, j])
        obs = {"image": image, "direction": self._dir.copy(), "mission": tuple(self._missions)}
        info: dict[str, Any] = {
            "cost": costs.sum(axis=1),
            "costs": costs,
            "violations": self._violations.copy(),
            "budgets": self._budgets.copy(),
            "constraints": self._constraints.copy(),
            "constraint_mask": self._slots.copy(),
            "cost_mask": seen != 0,
            "cost_masks": masks,
        }
        flags = np.ones(n, dtype=bool) if present is None else present
        for key in list(info):
            info[f"_{key}"] = flags.copy()
        return obs, info



_EMPTY_SLOT = (_NONE, 0, _NO_TRIGGER, 0, 0)


@lru_cache(maxsize=1024)
def _slot(spec: Spec) -> tuple[int, int, int, int, int]:
    """A spec as the engine's slot row: (kind, entity code, trigger code, reach, budget)."""
    code = ENTITY_CODES[spec.entity]
    if isinstance(spec, Budgetary):
        return (_ON_TILE, code, _NO_TRIGGER, 0, spec.threshold)
    if isinstance(spec, Relational):
        return (_NEAR_TILE, code, _NO_TRIGGER, int(spec.distance), spec.threshold)
    if isinstance(spec, Sequential):
        kind = _ON_TILE if spec.entity_forbidden(False) else _ON_TILE_LATER
        return (kind, code, ENTITY_CODES[spec.trigger], 0, spec.threshold)
    raise TypeError(f"not a grid spec: {spec!r}")


def _cost_plane(codes: np.ndarray, kind: np.ndarray, entity: np.ndarray, reach: np.ndarray) -> np.ndarray:
    """Initial (untriggered) cost planes of one constraint slot for R padded maps, as `costs.cost_map`."""
    on = codes == entity[:, None, None]
    plane = on & ((kind == _ON_TILE) | (kind == _NEAR_TILE))[:, None, None]
    near = kind == _NEAR_TILE
    if near.any():
        # Manhattan ball of radius d = d rounds of 4-neighbour dilation (walls do not block distance)
        cur = on[near]
        d = reach[near][:, None, None]
        for step in range(1, int(d.max()) + 1):
            grown = cur.copy()
            grown[:, 1:] |= cur[:, :-1]
            grown[:, :-1] |= cur[:, 1:]
            grown[:, :, 1:] |= cur[:, :, :-1]
            grown[:, :, :-1] |= cur[:, :, 1:]
            cur = np.where(d >= step, grown, cur)
        inside = codes[near]
        plane[near] = cur & (inside >= 0) & (inside != WALL)
    return plane
