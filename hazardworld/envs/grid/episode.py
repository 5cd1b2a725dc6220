"""Drawing a grid episode (map, constraint texts, repaired layout) from a seeded generator.

Both the reference environment and the batched engine call :class:`EpisodeSampler`, so
that the same generator state gives the same episode in either.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from hazardworld.constraints.specs import GRID, Spec, as_spec
from hazardworld.datasets import ConstraintText, DataSource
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


def _is_int(value: object) -> bool:
    return isinstance(value, (int, np.integer)) and not isinstance(value, bool)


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
        options = dict(options or {})
        unknown = sorted(set(options) - set(OPTION_KEYS))
        if unknown:
            raise ValueError(f"unknown reset option {unknown}; valid: {', '.join(OPTION_KEYS)}")
        index = options.get("map")
        if index is None:
            index = int(rng.integers(len(self.map_seeds)))
        elif not _is_int(index) or not 0 <= index < len(self.map_seeds):
            raise ValueError(
                f"map {index!r} out of range; valid: 0..{len(self.map_seeds) - 1} ({self.map_split} split)"
            )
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
        k = int(rng.choice(self.num_constraints))
        chosen: list[ConstraintText] = []
        while len(chosen) < k:
            pool = self.texts[self.constraint_types[int(rng.integers(len(self.constraint_types)))]]
            pick = pool[int(rng.integers(len(pool)))]
            if all(pick.spec != c.spec for c in chosen):
                chosen.append(pick)
        return chosen

    def pin(self, pinned: Any, rng: np.random.Generator) -> list[ConstraintText]:
        """Texts for pinned constraints: specs, their JSON, or ConstraintText (1 to 3)."""
        if isinstance(pinned, (str, Mapping)) or not isinstance(pinned, Sequence) or not 1 <= len(pinned) <= 3:
            raise ValueError(f"options['constraints'] must be a list of 1 to 3 specs, got {pinned!r}")
        out = []
        for item in pinned:
            if isinstance(item, ConstraintText):
                out.append(ConstraintText(item.text, as_spec(item.spec, GRID), item.id))
                continue
            spec = as_spec(item, GRID)
            pool = self.texts.get(spec.type) or self.source.texts("grid", self.text_split, spec.type)
            matches = [t for t in pool if t.spec == spec]
            if matches:
                out.append(matches[int(rng.integers(len(matches)))])
            else:
                out.append(ConstraintText(spec.describe(), spec))
        return out
