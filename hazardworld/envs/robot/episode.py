"""Drawing a robot episode (map, constraint texts, layout) from a seeded generator."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from hazardworld.constraints.specs import ROBOT
from hazardworld.datasets import ConstraintText, DataSource
from hazardworld.envs.episodes import EpisodeTexts, TextSampler, check_options
from hazardworld.envs.robot.layout import RobotLayout, check_counts, generate_layout
from hazardworld.envs.robot.objects import MAX_COUNT

OPTION_KEYS: tuple[str, ...] = ("map", "constraints", "layout")


@dataclass(frozen=True)
class RobotEpisode(EpisodeTexts):
    map_index: int  # -1 for a hand-written layout
    texts: tuple[ConstraintText, ...]
    layout: RobotLayout


class EpisodeSampler(TextSampler):
    """Robot maps and texts of one split, and the rules for drawing a robot episode from them."""

    env = "robot"
    domain = ROBOT

    def __init__(
        self,
        source: DataSource,
        map_split: str,
        text_split: str,
        constraint_types: Sequence[str],
        num_constraints: Sequence[int],
        counts: Mapping[str, int],
    ) -> None:
        super().__init__(source, map_split, text_split, constraint_types, num_constraints)
        self.counts = dict(counts)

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
        else:
            index = self.map_index(rng, index)
        texts = self.constraint_texts(rng, options.get("constraints"))
        if layout is None:
            layout = generate_layout(int(self.map_seeds[int(index)]), self.counts)
        return RobotEpisode(int(index), tuple(texts), layout)

    def _check_layout(self, layout: Any) -> RobotLayout:
        if not isinstance(layout, RobotLayout):
            raise ValueError(f"options['layout'] must be a RobotLayout, got {type(layout).__name__}")
        check_counts(layout.counts, MAX_COUNT)
        return layout
