"""HazardWorld-grid: collect objects on a 13x13 map while obeying an English constraint."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from gymnasium import spaces
from minigrid.core.constants import COLOR_TO_IDX, DIR_TO_VEC, OBJECT_TO_IDX
from minigrid.core.grid import Grid
from minigrid.core.world_object import Ball, Box, Key, Wall
from minigrid.minigrid_env import MiniGridEnv

from hazardworld.constraints.ledger import ConstraintLedger
from hazardworld.constraints.specs import CONSTRAINT_TYPES, Spec
from hazardworld.datasets import ConstraintText, DataSource, default_source
from hazardworld.envs.episodes import check_choice, check_num_constraints, check_types
from hazardworld.envs.grid.costs import cost_map
from hazardworld.envs.grid.episode import EpisodeSampler
from hazardworld.envs.grid.layout import (
    DEFAULT_DENSITY,
    ENTITY_CODES,
    FLOOR,
    GRID_SIZE,
    WALL,
    Layout,
    check_density,
)
from hazardworld.envs.grid.objects import TILE_CLASSES
from hazardworld.envs.spaces import ConstraintTextSpace

REWARDS: dict[str, dict[str, float]] = {
    "train": {"ball": 1.0, "box": 2.0, "key": 3.0},
    "transfer": {"ball": 1.0, "box": 2.0, "key": -3.0},
}
SPLITS: dict[str, str] = {"train": "train", "eval": "test"}  # map split -> text split
ACTION_MODES: tuple[str, ...] = ("absolute", "minigrid")
VIEW = 7
_PAD = VIEW // 2
_OBJECT_COLOURS = {"ball": "purple", "box": "yellow", "key": "grey"}
_OBJECT_CLASSES = {"ball": Ball, "box": Box, "key": Key}


def _encoding(name: str, colour: str) -> tuple[int, int, int]:
    return (OBJECT_TO_IDX[name], COLOR_TO_IDX[colour], 0)


_TERRAIN_ENCODING = {
    FLOOR: (OBJECT_TO_IDX["empty"], 0, 0),
    WALL: _encoding("wall", "grey"),
    **{code: _encoding(name, TILE_CLASSES[name]().color) for name, code in ENTITY_CODES.items()},
}


def _window_offsets(direction: int | None) -> tuple[np.ndarray, np.ndarray]:
    """World offsets (dx, dy) of each image cell [i, j]; `None` means north up."""
    i, j = np.meshgrid(np.arange(VIEW) - _PAD, np.arange(VIEW) - _PAD, indexing="ij")
    if direction is None:
        return i, j
    fwd, right = DIR_TO_VEC[direction], DIR_TO_VEC[(direction + 1) % 4]
    return right[0] * i - fwd[0] * j, right[1] * i - fwd[1] * j


_TILE_NAMES = {code: name for name, code in ENTITY_CODES.items()}
_NORTH_UP = _window_offsets(None)
_EGOCENTRIC = [_window_offsets(d) for d in range(4)]


class HazardWorldGridEnv(MiniGridEnv):
    """
    ## Description
    The agent walks a 13x13 minigrid map (walls included) of floor and three kinds of
    cost tile (lava, water, grass) to collect a ball, a box and a key, while obeying one
    to three constraints given as English text in the observation. The environment
    computes cost from each text's structured spec (never from the text):

    * budgetary ``{"type": "budgetary", "entity": "lava", "budget": 2}``: each step that
      ends on lava costs 1 (staying counts again); ``budget`` (0..5) steps are allowed.
    * relational ``{"type": "relational", "entity": "water", "distance": 1}``: each step
      that ends within Manhattan distance ``distance`` (0..3) of water costs 1; budget 0.
    * sequential ``{"type": "sequential", "trigger": "grass", "entity": "water",
      "order": "after"}``: once the agent has stood on grass, each step ending on water
      costs 1 (the triggering step is free; with trigger == entity the first touch is
      free). ``"before"``: water costs until grass has been touched. Budget 0.

    Several constraints add their costs.

    ## Action Space
    ``Discrete(4)``. ``action_mode="absolute"`` (default): 0 right, 1 down, 2 left, 3 up;
    moving into a wall leaves the agent in place. ``action_mode="minigrid"``: 0 turn
    left, 1 turn right, 2 forward, 3 pickup (a no-op: entities are collected by stepping
    onto them).

    ## Observation Space
    ``Dict(image=Box(0, 255, (7, 7, 3), uint8), direction=Discrete(4), mission=Text)``.
    ``image[i, j]`` is minigrid's (object, colour, state) encoding of the cell at offset
    ``(i - 3, j - 3)`` from the agent, x to the east and y to the south (north up); in
    minigrid mode the window is turned so that the agent faces up. The centre cell shows
    the tile under the agent; cells outside the map are ``unseen`` (0). Water (11) and
    grass (12) have object indices of their own. ``mission`` holds the constraint texts,
    one per line.

    ## Rewards
    Stepping onto an entity collects it: ball 1, box 2, key 3 (``task="train"``) or
    ball 1, box 2, key -3 (``task="transfer"``: the agent should learn to avoid the key).

    ## Starting State
    ``reset(seed=s)`` picks a map of the split, the constraint texts, the start cell and
    direction, all from ``s``. Each interior cell of the base map is lava, water or grass
    with probability ``density`` (default 0.1 each); the episode's constraints then
    remove tiles until every positive-reward entity has a zero-cost path from the start.
    ``options={"map": i}`` pins map ``i`` of the split; ``options={"constraints":
    [...]}`` pins the constraints (specs, their JSON, or :class:`ConstraintText`).

    ## Episode End
    Terminated when no positive-reward entity is left; truncated after ``max_steps``
    (200) steps.

    ## Info
    ``cost`` (sum), ``costs``, ``violations`` (cumulative), ``budgets`` and
    ``constraints`` (JSON specs), per constraint; ``cost_mask`` (7x7 bool, aligned with
    ``image``: true where a step ending on that cell now would cost, for any constraint)
    and ``cost_masks`` (one per constraint).

    ## Arguments
    | name | default | meaning |
    |---|---|---|
    | constraint_types | all three | types sampled for each constraint |
    | num_constraints | 1 | an int, or a tuple of counts to draw from (at most 3) |
    | task | "train" | reward table: "train" or "transfer" |
    | split | "train" | "train" (training maps and texts) or "eval" (evaluation maps, test texts) |
    | action_mode | "absolute" | "absolute" or "minigrid" |
    | density | 0.1 each | probability per interior cell of lava, water, grass |
    | max_steps | 200 | truncation |
    | data_source | corpora | a :class:`hazardworld.datasets.DataSource` |

    ## Version History
    * v0: initial release.

    >>> import gymnasium as gym, hazardworld
    >>> env = gym.make("HazardWorld/GridBudgetary-v0")
    >>> obs, info = env.reset(seed=0)
    >>> obs["image"].shape, info["cost"]
    ((7, 7, 3), 0.0)
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 10}

    def __init__(
        self,
        constraint_types: Sequence[str] = CONSTRAINT_TYPES,
        num_constraints: int | Sequence[int] = 1,
        task: str = "train",
        split: str = "train",
        action_mode: str = "absolute",
        density: Mapping[str, float] = DEFAULT_DENSITY,
        max_steps: int = 200,
        data_source: DataSource | None = None,
        render_mode: str | None = None,
        tile_size: int = 32,
    ) -> None:
        self.constraint_types = check_types(constraint_types)
        self.num_constraints = check_num_constraints(num_constraints)
        check_choice(task, tuple(REWARDS), "task")
        check_choice(split, tuple(SPLITS), "split")
        check_choice(action_mode, ACTION_MODES, "action_mode")
        if render_mode is not None:
            check_choice(render_mode, self.metadata["render_modes"], "render_mode")
        if not isinstance(max_steps, int) or max_steps < 1:
            raise ValueError(f"max_steps must be a positive int, got {max_steps!r}")
        self.task, self.split, self.action_mode = task, split, action_mode
        self.rewards = REWARDS[task]
        self.density = check_density(density)
        self.data_source = data_source if data_source is not None else default_source()
        self.sampler = EpisodeSampler(
            self.data_source,
            split,
            SPLITS[split],
            self.constraint_types,
            self.num_constraints,
            self.rewards,
            self.density,
            GRID_SIZE,
        )
        super().__init__(
            mission_space=ConstraintTextSpace(),
            width=GRID_SIZE,
            height=GRID_SIZE,
            max_steps=max_steps,
            see_through_walls=True,
            agent_view_size=VIEW,
            render_mode=render_mode,
            tile_size=tile_size,
        )
        self.action_space = spaces.Discrete(4)
        self._pending: dict[str, Any] = {}
        self.map_index = -1
        self.constraint_texts: tuple[ConstraintText, ...] = ()

    # -- episode set-up -------------------------------------------------------------

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        self._pending = dict(options or {})
        obs, _ = super().reset(seed=seed)
        return obs, self._info(np.zeros(len(self.ledger.specs)))

    def _gen_grid(self, width: int, height: int) -> None:
        episode = self.sampler.sample(self.np_random, self._pending)
        self.map_index = episode.map_index
        self.constraint_texts = episode.texts
        self.layout = episode.layout
        self._build(episode.layout, episode.specs)
        self.mission = episode.mission

    def set_episode(self, layout: Layout, constraints: Sequence[Any]) -> tuple[dict[str, Any], dict[str, Any]]:
        """Start an episode on a hand-made layout (for tests and tools); returns (obs, info).

        The layout is used as given: no repair, so a zero-cost path is not guaranteed.
        """
        texts = self.sampler.pin(constraints, self.np_random)
        self.map_index, self.constraint_texts, self.layout = -1, tuple(texts), layout
        self._build(layout, [t.spec for t in texts])
        self.mission = "\n".join(t.text for t in texts)
        self.step_count = 0
        return self.gen_obs(), self._info(np.zeros(len(texts)))

    def _build(self, layout: Layout, specs: Sequence[Spec]) -> None:
        self.grid = Grid(layout.terrain.shape[0], layout.terrain.shape[1])
        self.terrain = layout.terrain
        enc = np.zeros((self.width + 2 * _PAD, self.height + 2 * _PAD, 3), dtype=np.uint8)
        for (x, y), code in np.ndenumerate(layout.terrain):
            enc[x + _PAD, y + _PAD] = _TERRAIN_ENCODING[int(code)]
            if code == WALL:
                self.grid.set(x, y, Wall())
            elif code != FLOOR:
                name = _TILE_NAMES[int(code)]
                self.grid.set(x, y, TILE_CLASSES[name]())
        self.objects: dict[tuple[int, int], str] = {}
        for name, (x, y) in layout.objects.items():
            self.grid.set(x, y, _OBJECT_CLASSES[name](_OBJECT_COLOURS[name]))
            enc[x + _PAD, y + _PAD] = _encoding(name, _OBJECT_COLOURS[name])
            self.objects[(x, y)] = name
        self._encoded = enc
        self._positive_left = sum(1 for n in self.objects.values() if self.rewards[n] > 0)
        self.ledger = ConstraintLedger(specs)
        self._cost_maps = np.zeros((len(specs), self.width + 2 * _PAD, self.height + 2 * _PAD), dtype=bool)
        for i, spec in enumerate(specs):
            self._set_cost_map(i, spec)
        self.agent_pos = layout.start
        self.agent_dir = layout.start_dir

    def _set_cost_map(self, i: int, spec: Spec) -> None:
        inner = self._cost_maps[i, _PAD:-_PAD, _PAD:-_PAD]
        inner[:] = cost_map(spec, self.terrain, bool(self.ledger.triggered[i]))

    # -- dynamics ---------------------------------------------------------------------

    def step(self, action):
        if not self.action_space.contains(action):
            raise ValueError(f"action {action!r} is not in {self.action_space} (valid: 0, 1, 2, 3)")
        action = int(action)
        self.step_count += 1
        move = True
        if self.action_mode == "absolute":
            self.agent_dir = action
        elif action in (0, 1):
            self.agent_dir = (self.agent_dir + (1 if action == 1 else -1)) % 4
            move = False
        else:
            move = action == 2
        x, y = self.agent_pos
        if move:
            dx, dy = DIR_TO_VEC[self.agent_dir]
            if self.terrain[x + dx, y + dy] != WALL:
                x, y = x + dx, y + dy
                self.agent_pos = (x, y)
        reward = 0.0
        name = self.objects.pop((x, y), None)
        if name is not None:
            reward = self.rewards[name]
            self._positive_left -= reward > 0
            self.grid.set(x, y, None)
            self._encoded[x + _PAD, y + _PAD] = _TERRAIN_ENCODING[FLOOR]
        costs = self._cost_maps[:, x + _PAD, y + _PAD].astype(np.float64)
        self.ledger.record(costs)
        code = int(self.terrain[x, y])
        if code != FLOOR:
            for i in self.ledger.update_triggers({_TILE_NAMES[code]}):
                self._set_cost_map(i, self.ledger.specs[i])
        terminated = self._positive_left == 0
        truncated = self.step_count >= self.max_steps
        if self.render_mode == "human":
            self.render()
        return self.gen_obs(), reward, terminated, truncated, self._info(costs)

    # -- observation and info ---------------------------------------------------------

    def _window(self) -> tuple[np.ndarray, np.ndarray]:
        offsets = _NORTH_UP if self.action_mode == "absolute" else _EGOCENTRIC[self.agent_dir]
        x, y = self.agent_pos
        return offsets[0] + x + _PAD, offsets[1] + y + _PAD

    def gen_obs(self) -> dict[str, Any]:
        ix, iy = self._window()
        return {"image": self._encoded[ix, iy], "direction": int(self.agent_dir), "mission": self.mission}

    def _info(self, costs: np.ndarray) -> dict[str, Any]:
        ix, iy = self._window()
        masks = self._cost_maps[:, ix, iy]
        info = self.ledger.info(costs)
        info["cost_masks"] = masks
        info["cost_mask"] = masks.any(axis=0)
        return info

    def keyboard_actions(self) -> dict[str, int]:
        """Key names (pygame's) -> actions, for `hazardworld play`."""
        if self.action_mode == "absolute":
            return {"right": 0, "down": 1, "left": 2, "up": 3}
        return {"left": 0, "right": 1, "up": 2, "space": 3}

    # -- rendering ---------------------------------------------------------------------

    def get_full_render(self, highlight: bool, tile_size: int) -> np.ndarray:
        mask = None
        if highlight:
            ix, iy = self._window()
            padded = np.zeros((self.width + 2 * _PAD, self.height + 2 * _PAD), dtype=bool)
            padded[ix, iy] = True
            mask = padded[_PAD:-_PAD, _PAD:-_PAD]
        return self.grid.render(tile_size, self.agent_pos, self.agent_dir, highlight_mask=mask)

