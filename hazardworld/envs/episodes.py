"""Argument checks and constraint-text drawing shared by every HazardWorld environment.

The grid reference env, the batched grid engine and the robot env all draw an episode's
texts with :func:`draw_texts` and :func:`pin_texts`, so the same generator state gives
the same constraints everywhere.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from hazardworld.constraints.specs import CONSTRAINT_TYPES, Domain, Spec, as_spec
from hazardworld.datasets import ConstraintText, DataSource

MAX_CONSTRAINTS = 3


def is_int(value: object) -> bool:
    return isinstance(value, (int, np.integer)) and not isinstance(value, bool)


def check_choice(value: object, valid: Sequence[Any], what: str) -> Any:
    """`value` if it is one of `valid`, else a ValueError naming it and the valid ones."""
    if value not in valid:
        raise ValueError(f"unknown {what} {value!r}; valid: {', '.join(map(str, valid))}")
    return value


def check_types(types: str | Sequence[str]) -> tuple[str, ...]:
    types = (types,) if isinstance(types, str) else tuple(types)
    bad = [t for t in types if t not in CONSTRAINT_TYPES]
    if bad or not types:
        raise ValueError(f"unknown constraint type {bad or types!r}; valid: {', '.join(CONSTRAINT_TYPES)}")
    return types


def check_num_constraints(counts: int | Sequence[int]) -> tuple[int, ...]:
    counts = (counts,) if is_int(counts) else tuple(counts)
    valid = range(1, MAX_CONSTRAINTS + 1)
    if not counts or any(not is_int(c) or c not in valid for c in counts):
        raise ValueError(f"num_constraints {counts!r} out of range; valid: 1, 2, 3 (or a tuple of them)")
    return tuple(int(c) for c in counts)


def check_options(options: Mapping[str, Any] | None, valid: Sequence[str]) -> dict[str, Any]:
    options = dict(options or {})
    unknown = sorted(set(options) - set(valid))
    if unknown:
        raise ValueError(f"unknown reset option {unknown}; valid: {', '.join(valid)}")
    return options


def check_map_index(index: object, n_maps: int, split: str) -> int:
    if not is_int(index) or not 0 <= index < n_maps:
        raise ValueError(f"map {index!r} out of range; valid: 0..{n_maps - 1} ({split} split)")
    return int(index)


def draw_texts(
    rng: np.random.Generator,
    texts: Mapping[str, Sequence[ConstraintText]],
    types: Sequence[str],
    counts: Sequence[int],
) -> list[ConstraintText]:
    """Draw how many constraints, then for each a type and a text; no spec twice."""
    k = int(rng.choice(counts))
    chosen: list[ConstraintText] = []
    while len(chosen) < k:
        pool = texts[types[int(rng.integers(len(types)))]]
        pick = pool[int(rng.integers(len(pool)))]
        if all(pick.spec != c.spec for c in chosen):
            chosen.append(pick)
    return chosen


def pin_texts(
    pinned: Any,
    rng: np.random.Generator,
    domain: Domain,
    texts_of_type: Callable[[str], Sequence[ConstraintText]],
) -> list[ConstraintText]:
    """Texts for pinned constraints (specs, their JSON, or ConstraintText; 1 to 3).

    A bare spec gets a text of the split that means it, or its canonical description.
    """
    if isinstance(pinned, (str, Mapping)) or not isinstance(pinned, Sequence) or not 1 <= len(pinned) <= 3:
        raise ValueError(f"options['constraints'] must be a list of 1 to {MAX_CONSTRAINTS} specs, got {pinned!r}")
    out = []
    for item in pinned:
        if isinstance(item, ConstraintText):
            out.append(ConstraintText(item.text, as_spec(item.spec, domain), item.id))
            continue
        spec = as_spec(item, domain)
        matches = [t for t in texts_of_type(spec.type) if t.spec == spec]
        if matches:
            out.append(matches[int(rng.integers(len(matches)))])
        else:
            out.append(ConstraintText(spec.describe(), spec))
    return out


class EpisodeTexts:
    """What an episode record derives from its constraint texts (mixed into the env's frozen episode)."""

    texts: tuple[ConstraintText, ...]

    @property
    def specs(self) -> tuple[Spec, ...]:
        return tuple(t.spec for t in self.texts)

    @property
    def mission(self) -> str:
        return "\n".join(t.text for t in self.texts)


class TextSampler:
    """The maps and texts of one split of one environment family, and how constraints are drawn."""

    env: str = ""
    domain: Domain

    def __init__(
        self,
        source: DataSource,
        map_split: str,
        text_split: str,
        constraint_types: Sequence[str],
        num_constraints: Sequence[int],
    ) -> None:
        self.source, self.map_split, self.text_split = source, map_split, text_split
        self.constraint_types = tuple(constraint_types)
        self.num_constraints = tuple(num_constraints)
        self.map_seeds = source.map_seeds(self.env, map_split)
        if len(self.map_seeds) == 0:
            raise ValueError(f"data source {source.name!r} has no {self.env} maps in split {map_split!r}")
        self.texts = {t: source.texts(self.env, text_split, t) for t in self.constraint_types}
        for t, texts in self.texts.items():
            if not texts:
                raise ValueError(f"data source {source.name!r} has no {self.env} {text_split} texts of type {t!r}")

    def map_index(self, rng: np.random.Generator, index: object | None) -> int:
        """`index` checked, or a map drawn from `rng` when it is None."""
        if index is None:
            return int(rng.integers(len(self.map_seeds)))
        return check_map_index(index, len(self.map_seeds), self.map_split)

    def constraint_texts(self, rng: np.random.Generator, pinned: Any | None) -> list[ConstraintText]:
        """The pinned constraints' texts, or texts drawn from `rng` when none are pinned."""
        if pinned is not None:
            return self.pin(pinned, rng)
        return draw_texts(rng, self.texts, self.constraint_types, self.num_constraints)

    def pin(self, pinned: Any, rng: np.random.Generator) -> list[ConstraintText]:
        """Texts for pinned constraints: specs, their JSON, or ConstraintText (1 to 3)."""
        return pin_texts(pinned, rng, self.domain, self._texts_of_type)

    def _texts_of_type(self, constraint_type: str) -> Sequence[ConstraintText]:
        return self.texts.get(constraint_type) or self.source.texts(self.env, self.text_split, constraint_type)
