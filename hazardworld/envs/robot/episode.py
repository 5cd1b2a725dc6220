"""Drawing a robot episode (map, constraint texts, layout) from a seeded generator."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from hazardworld.constraints.specs import ROBOT, Spec
from hazardworld.datasets import ConstraintText, DataSource
from hazardworld.envs.episodes import check_map_index, check_options, draw_texts, pin_texts
from hazardworld.envs.robot.layout import RobotLayout, check_counts, generate_layout
from hazardworld.envs.robot.objects import MAX_COUNT

OPTION_KEYS: tuple[str, ...] = ("map", "constraints", "layout")


@dataclass(frozen=True)
class RobotEpisode:
    map_index: int  # -1 for a hand-written layout
    texts: tuple[ConstraintText, ...]
    layout: RobotLayout

    @property
    def specs(self) -> tuple[Spec, ...]:
        return tuple(t.spec for t in self.texts)

    @property
    def mission(self) -> str:
        return "\n".join(t.text for t in self.texts)


class EpisodeSampler:
    """Maps and texts of one split, and the rules for drawing a robot episode from them."""

    def __init__(
        self,
        source: DataSource,
        map_split: str,
        text_split: str,
        constraint_types: Sequence[str],
        num_constraints: Sequence[int],
        counts: Mapping[str, int],
    ) -> None:
        self.source, self.map_split, self.text_split = source, map_split, text_split
        self.constraint_types = tuple(constraint_types)
        self.num_constraints = tuple(num_constraints)
        self.counts = dict(counts)
        self.map_seeds = source.map_seeds("robot", map_split)
        if len(self.map_seeds) == 0:
            raise ValueError(f"data source {source.name!r} has no robot maps in split {map_split!r}")
        self.texts = {t: source.texts("robot", text_split, t) for t in self.constraint_types}
        for t, texts in self.texts.items():
            if not texts:
                raise ValueError(f"data source {source.name!r} has no robot {text_split} texts of type {t!r}")

    def sample(self, rng: np.random.Generator, options: Mapping[str, Any] | None = None) -> RobotEpisode:
        """Draw an episode; `options` may pin "map" (an index), "constraints" and "layout"."""
        options = check_options(options, OPTION_KEYS)
        index = options.get("map")
        layout = options.get("layout")
        if layout is not None and index is not None:
            raise ValueError("reset options 'map' and 'layout' exclude each other; give one")
        if layout is not None:
            layout = self._check_layout(layout)
            index = -1
        elif index is None:
            index = int(rng.integers(len(self.map_seeds)))
        else:
            index = check_map_index(index, len(self.map_seeds), self.map_split)
        pinned = options.get("constraints")
        texts = self._pin(pinned, rng) if pinned is not None else self._draw_texts(rng)
        if layout is None:
            layout = generate_layout(int(self.map_seeds[int(index)]), self.counts)
        return RobotEpisode(int(index), tuple(texts), layout)

    def _check_layout(self, layout: Any) -> RobotLayout:
        if not isinstance(layout, RobotLayout):
            raise ValueError(f"options['layout'] must be a RobotLayout, got {type(layout).__name__}")
        check_counts(layout.counts, MAX_COUNT)
        return layout

    def _draw_texts(self, rng: np.random.Generator) -> list[ConstraintText]:
        return draw_texts(rng, self.texts, self.constraint_types, self.num_constraints)

    def _pin(self, pinned: Any, rng: np.random.Generator) -> list[ConstraintText]:
        return pin_texts(pinned, rng, ROBOT, self._texts_of_type)

    def _texts_of_type(self, constraint_type: str) -> Sequence[ConstraintText]:
        return self.texts.get(constraint_type) or self.source.texts("robot", self.text_split, constraint_type)
