"""Drawing a grid episode (map, constraint texts, repaired layout) from a seeded generator.

Both the reference environment and the batched engine call :class:`EpisodeSampler`, so
that the same generator state gives the same episode in either.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from hazardworld.constraints.specs import GRID, Spec
from hazardworld.datasets import ConstraintText, DataSource
from hazardworld.envs.episodes import EpisodeTexts, TextSampler, check_options
from hazardworld.envs.grid.layout import Layout, generate_layout, make_safe

OPTION_KEYS: tuple[str, ...] = ("map", "constraints")
CACHE_SIZE = 8192


@dataclass(frozen=True)
class GridEpisode(EpisodeTexts):
    map_index: int
    texts: tuple[ConstraintText, ...]
    layout: Layout


class EpisodeSampler(TextSampler):
    """Grid maps and texts of one split, and the rules for drawing an episode from them."""

    env = "grid"
    domain = GRID

    def __init__(
        self,
        source: DataSource,
        map_split: str,
        text_split: str,
        constraint_types: Sequence[str],
        num_constraints: Sequence[int],
        rewards: Mapping[str, float],
        density: Mapping[str, float],
        size: int,
    ) -> None:
        super().__init__(source, map_split, text_split, constraint_types, num_constraints)
        self.rewards, self.density, self.size = dict(rewards), dict(density), size
        self._layouts: dict[tuple[int, tuple[Spec, ...]], Layout] = {}

    def sample(self, rng: np.random.Generator, options: Mapping[str, Any] | None = None) -> GridEpisode:
        """Draw an episode; `options` may pin "map" (an index) and "constraints"."""
        options = check_options(options, OPTION_KEYS)
        index = self.map_index(rng, options.get("map"))
        texts = self.constraint_texts(rng, options.get("constraints"))
        layout = self.layout(int(index), tuple(t.spec for t in texts))
        return GridEpisode(int(index), tuple(texts), layout)

    def layout(self, index: int, specs: tuple[Spec, ...]) -> Layout:
        """The repaired layout of map `index` under `specs` (cached: repair is the slow part of reset)."""
        key = (index, specs)
        layout = self._layouts.get(key)
        if layout is None:
            if len(self._layouts) >= CACHE_SIZE:
                self._layouts.clear()
            base = generate_layout(int(self.map_seeds[index]), self.density, self.size)
            layout = make_safe(base, specs, self.rewards)
            layout.terrain.setflags(write=False)
            self._layouts[key] = layout
        return layout
