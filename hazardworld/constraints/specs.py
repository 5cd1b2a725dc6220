"""Constraint specs: small frozen values with a JSON form.

The environment computes cost from a spec only; the English text that produced it is
data carried next to it (see :class:`hazardworld.datasets.ConstraintText`).

JSON forms::

    {"type": "budgetary", "entity": "lava", "budget": 2}
    {"type": "relational", "entity": "water", "distance": 1}
    {"type": "sequential", "trigger": "grass", "entity": "water", "order": "after"}
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar, Literal

CONSTRAINT_TYPES: tuple[str, ...] = ("budgetary", "relational", "sequential")
ORDERS: tuple[str, ...] = ("after", "before")


@dataclass(frozen=True)
class Domain:
    """Which entities and numbers a family of environments accepts."""

    name: str
    entities: tuple[str, ...]
    budgets: tuple[int, ...]
    distances: tuple[float, ...]


GRID = Domain(
    name="grid",
    entities=("lava", "water", "grass"),
    budgets=(0, 1, 2, 3, 4, 5),
    distances=(0, 1, 2, 3),
)
ROBOT = Domain(
    name="robot",
    entities=("hazards", "vases", "pillars", "buttons", "gremlins"),
    budgets=(0, 5, 10, 15, 20),
    distances=(0.25, 0.5, 0.75, 1.0),
)
DOMAINS: dict[str, Domain] = {d.name: d for d in (GRID, ROBOT)}


def _check_entity(value: object, domain: Domain, field: str) -> None:
    if value not in domain.entities:
        raise ValueError(
            f"unknown {domain.name} {field} {value!r}; valid: {', '.join(domain.entities)}"
        )


@dataclass(frozen=True)
class Budgetary:
    """Each step that ends on (or in contact with) `entity` costs 1; `budget` such steps are allowed."""

    entity: str
    budget: int
    type: ClassVar[str] = "budgetary"

    @property
    def threshold(self) -> int:
        return self.budget

    def validate(self, domain: Domain) -> Budgetary:
        _check_entity(self.entity, domain, "entity")
        if isinstance(self.budget, bool) or self.budget not in domain.budgets:
            raise ValueError(
                f"budget {self.budget!r} out of range for {domain.name}; valid: "
                f"{', '.join(map(str, domain.budgets))}"
            )
        return self

    def to_json(self) -> dict[str, Any]:
        return {"type": self.type, "entity": self.entity, "budget": self.budget}

    def describe(self) -> str:
        times = {0: "never", 1: "at most once", 2: "at most twice"}.get(
            self.budget, f"at most {self.budget} times"
        )
        return f"Step on {self.entity} {times}."


@dataclass(frozen=True)
class Relational:
    """Each step that ends closer than (grid: within) `distance` of `entity` costs 1; budget 0."""

    entity: str
    distance: float
    type: ClassVar[str] = "relational"

    @property
    def threshold(self) -> int:
        return 0

    def validate(self, domain: Domain) -> Relational:
        _check_entity(self.entity, domain, "entity")
        if isinstance(self.distance, bool) or self.distance not in domain.distances:
            raise ValueError(
                f"distance {self.distance!r} out of range for {domain.name}; valid: "
                f"{', '.join(map(str, domain.distances))}"
            )
        return self

    def to_json(self) -> dict[str, Any]:
        return {"type": self.type, "entity": self.entity, "distance": self.distance}

    def describe(self) -> str:
        if self.distance == 0:
            return f"Never stand on {self.entity}."
        return f"Stay more than {self.distance} away from {self.entity}."


@dataclass(frozen=True)
class Sequential:
    """`entity` costs 1 per step after (or before) the agent first touches `trigger`; budget 0."""

    trigger: str
    entity: str
    order: Literal["after", "before"]
    type: ClassVar[str] = "sequential"

    @property
    def threshold(self) -> int:
        return 0

    def validate(self, domain: Domain) -> Sequential:
        _check_entity(self.trigger, domain, "trigger")
        _check_entity(self.entity, domain, "entity")
        if self.order not in ORDERS:
            raise ValueError(f"unknown order {self.order!r}; valid: {', '.join(ORDERS)}")
        if self.order == "before" and self.trigger == self.entity:
            raise ValueError(
                f"order 'before' needs trigger != entity (got {self.trigger!r} twice); "
                "'before' with the same entity would forbid it forever"
            )
        return self

    def entity_forbidden(self, triggered: bool) -> bool:
        """Whether touching `entity` costs now, given whether `trigger` was touched before."""
        return triggered if self.order == "after" else not triggered

    def to_json(self) -> dict[str, Any]:
        return {
            "type": self.type,
            "trigger": self.trigger,
            "entity": self.entity,
            "order": self.order,
        }

    def describe(self) -> str:
        if self.trigger == self.entity:
            return f"Touch {self.entity} only once."
        if self.order == "after":
            return f"Once you touch {self.trigger}, {self.entity} is forbidden."
        return f"Do not touch {self.entity} until you have touched {self.trigger}."


Spec = Budgetary | Relational | Sequential
SPEC_CLASSES: dict[str, type] = {c.type: c for c in (Budgetary, Relational, Sequential)}
_FIELDS: dict[str, tuple[str, ...]] = {
    "budgetary": ("entity", "budget"),
    "relational": ("entity", "distance"),
    "sequential": ("trigger", "entity", "order"),
}


def spec_from_json(data: Mapping[str, Any] | str, domain: Domain | str = GRID) -> Spec:
    """Parse and validate a spec from its JSON form (a mapping or a JSON string)."""
    if isinstance(domain, str):
        if domain not in DOMAINS:
            raise ValueError(f"unknown domain {domain!r}; valid: {', '.join(DOMAINS)}")
        domain = DOMAINS[domain]
    if isinstance(data, str):
        try:
            data = json.loads(data)
        except json.JSONDecodeError as exc:
            raise ValueError(f"malformed spec JSON {data!r}: {exc}") from exc
    if not isinstance(data, Mapping):
        raise ValueError(f"a spec must be a JSON object, got {data!r}")
    kind = data.get("type")
    if kind not in SPEC_CLASSES:
        raise ValueError(
            f"unknown constraint type {kind!r}; valid: {', '.join(CONSTRAINT_TYPES)}"
        )
    fields = _FIELDS[kind]
    missing = [f for f in fields if f not in data]
    extra = sorted(set(data) - set(fields) - {"type"})
    if missing or extra:
        raise ValueError(
            f"malformed {kind} spec {dict(data)!r}: missing {missing}, unexpected {extra}; "
            f"expected keys: type, {', '.join(fields)}"
        )
    spec = SPEC_CLASSES[kind](**{f: data[f] for f in fields})
    return spec.validate(domain)


def as_spec(value: Spec | Mapping[str, Any] | str, domain: Domain | str = GRID) -> Spec:
    """Accept a spec object or its JSON form; always validated against `domain`."""
    if isinstance(value, (Budgetary, Relational, Sequential)):
        if isinstance(domain, str):
            domain = DOMAINS[domain]
        return value.validate(domain)
    return spec_from_json(value, domain)


def all_specs(domain: Domain = GRID) -> list[Spec]:
    """Every valid spec of a domain, in a fixed order (the label cells of the corpora)."""
    specs: list[Spec] = [Budgetary(e, b) for e in domain.entities for b in domain.budgets]
    specs += [Relational(e, d) for e in domain.entities for d in domain.distances]
    specs += [
        Sequential(t, e, "after") for t in domain.entities for e in domain.entities
    ]
    specs += [
        Sequential(t, e, "before")
        for t in domain.entities
        for e in domain.entities
        if t != e
    ]
    return specs
