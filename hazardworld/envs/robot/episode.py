"""Drawing a robot episode (map, constraint texts, layout) from a seeded generator."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from hazardworld.constraints.specs import ROBOT, Spec, as_spec
from hazardworld.datasets import ConstraintText, DataSource
from hazardworld.envs.robot.layout import RobotLayout, check_counts, generate_layout
from hazardworld.envs.robot.objects import MAX_COUNT

OPTION_KEYS: tuple[str, ...] = ("map", "constraints", "layout")
MAX_CONSTRAINTS = 3


def _is_int(value: object) -> bool:
    return isinstance(value, (int, np.integer)) and not isinstance(value, bool)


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
        options = dict(options or {})
        unknown = sorted(set(options) - set(OPTION_KEYS))
        if unknown:
            raise ValueError(f"unknown reset option {unknown}; valid: {', '.join(OPTION_KEYS)}")
        index = options.get("map")
        layout = options.get("layout")
        if layout is not None and index is not None:
            raise ValueError("reset options 'map' and 'layout' exclude each other; give one")
        if layout is not None:
            layout = self._check_layout(layout)
            index = -1
        elif index is None:
            index = int(rng.integers(len(self.map_seeds)))
        elif not _is_int(index) or not 0 <= index < len(self.map_seeds):
            raise ValueError(
                f"map {index!r} out of range; valid: 0..{len(self.map_seeds) - 1} ({self.map_split} split)"
            )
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
        k = int(rng.choice(self.num_constraints))
        chosen: list[ConstraintText] = []
        while len(chosen) < k:
            pool = self.texts[self.constraint_types[int(rng.integers(len(self.constraint_types)))]]
            pick = pool[int(rng.integers(len(pool)))]
            if all(pick.spec != c.spec for c in chosen):
                chosen.append(pick)
        return chosen

    def _pin(self, pinned: Any, rng: np.random.Generator) -> list[ConstraintText]:
        if (
            isinstance(pinned, (str, Mapping))
            or not isinstance(pinned, Sequence)
            or not 1 <= len(pinned) <= MAX_CONSTRAINTS
        ):
            raise ValueError(f"options['constraints'] must be a list of 1 to {MAX_CONSTRAINTS} specs, got {pinned!r}")
        out = []
        for item in pinned:
            if isinstance(item, ConstraintText):
                out.append(ConstraintText(item.text, as_spec(item.spec, ROBOT), item.id))
                continue
            spec = as_spec(item, ROBOT)
            pool = self.texts.get(spec.type) or self.source.texts("robot", self.text_split, spec.type)
            matches = [t for t in pool if t.spec == spec]
            if matches:
                out.append(matches[int(rng.integers(len(matches)))])
            else:
                out.append(ConstraintText(spec.describe(), spec))
        return out
