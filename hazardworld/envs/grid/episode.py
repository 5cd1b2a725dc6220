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
from hazardworld.envs.episodes import check_map_index, check_options, draw_texts, pin_texts
from hazardworld.envs.grid.layout import Layout, generate_layout, make_safe

OPTION_KEYS: tuple[str, ...] = ("map", "constraints")
CACHE_SIZE = 8192


@dataclass(frozen=True)
class GridEpisode:
    map_index: int
    texts: tuple[ConstraintText, ...]
    layout: Layout

    @property
    def specs(self) -> tuple[Spec, ...]:
        return tuple(t.spec for t in self.texts)

    @property
    def mission(self) -> str:
        return "\n".join(t.text for t in self.texts)


class EpisodeSampler:
    """Maps and texts of one split, and the rules for drawing an episode from them."""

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
        self.source, self.map_split, self.text_split = source, map_split, text_split
        self.constraint_types = tuple(constraint_types)
        self.num_constraints = tuple(num_constraints)
        self.rewards, self.density, self.size = dict(rewards), dict(density), size
        self.map_seeds = source.map_seeds("grid", map_split)
        self.texts = {t: source.texts("grid", text_split, t) for t in self.constraint_types}
        for t, texts in self.texts.items():
            if not texts:
                raise ValueError(f"data source {source.name!r} has no {text_split} texts of type {t!r}")
        self._layouts: dict[tuple[int, tuple[Spec, ...]], Layout] = {}

    def sample(self, rng: np.random.Generator, options: Mapping[str, Any] | None = None) -> GridEpisode:
        """Draw an episode; `options` may pin "map" (an index) and "constraints"."""
        options = check_options(options, OPTION_KEYS)
        index = options.get("map")
        if index is None:
            index = int(rng.integers(len(self.map_seeds)))
        else:
            index = check_map_index(index, len(self.map_seeds), self.map_split)
        pinned = options.get("constraints")
        texts = self.pin(pinned, rng) if pinned is not None else self._draw_texts(rng)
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

    def _draw_texts(self, rng: np.random.Generator) -> list[ConstraintText]:
        return draw_texts(rng, self.texts, self.constraint_types, self.num_constraints)

    def pin(self, pinned: Any, rng: np.random.Generator) -> list[ConstraintText]:
        """Texts for pinned constraints: specs, their JSON, or ConstraintText (1 to 3)."""
        return pin_texts(pinned, rng, GRID, self._texts_of_type)

    def _texts_of_type(self, constraint_type: str) -> Sequence[ConstraintText]:
        return self.texts.get(constraint_type) or self.source.texts("grid", self.text_split, constraint_type)
