"""Spec <-> class labels for the interpreter's parsing head (pure functions).

A grid spec is five categorical fields: type (or "invalid"), entity, trigger, order and
number (the budget of a budgetary text, the distance of a relational one). Fields a type
does not use are labelled -1 and ignored by the loss.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from hazardworld.constraints.specs import GRID, Budgetary, Relational, Sequential, Spec

TYPES: tuple[str, ...] = ("budgetary", "relational", "sequential", "invalid")
ENTITIES: tuple[str, ...] = GRID.entities
ORDERS: tuple[str, ...] = ("after", "before")
NUMBERS: tuple[int, ...] = tuple(range(max(max(GRID.budgets), int(max(GRID.distances))) + 1))
FIELDS: dict[str, int] = {
    "type": len(TYPES),
    "entity": len(ENTITIES),
    "trigger": len(ENTITIES),
    "order": len(ORDERS),
    "number": len(NUMBERS),
}
IGNORE = -1


def encode_spec(spec: Spec | None) -> dict[str, int]:
    """Class index per field; None (an invalid text) is type "invalid" with every other field ignored."""
    out = dict.fromkeys(FIELDS, IGNORE)
    if spec is None:
        out["type"] = TYPES.index("invalid")
        return out
    out["type"] = TYPES.index(spec.type)
    out["entity"] = ENTITIES.index(spec.entity)
    if isinstance(spec, Budgetary):
        out["number"] = int(spec.budget)
    elif isinstance(spec, Relational):
        out["number"] = int(spec.distance)
    elif isinstance(spec, Sequential):
        out["trigger"] = ENTITIES.index(spec.trigger)
        out["order"] = ORDERS.index(spec.order)
    return out


def used_fields(type_name: str) -> tuple[str, ...]:
    return {
        "budgetary": ("entity", "number"),
        "relational": ("entity", "number"),
        "sequential": ("entity", "trigger", "order"),
        "invalid": (),
    }[type_name]


def decode_spec(probs: Mapping[str, np.ndarray]) -> tuple[dict[str, Any] | None, float]:
    """The arg-max spec JSON (None for invalid or for a combination the grid rejects) and its confidence.

    Confidence is the product of the arg-max probabilities of the fields the type uses.
    """
    kind = TYPES[int(np.argmax(probs["type"]))]
    conf = float(np.max(probs["type"]))
    for f in used_fields(kind):
        conf *= float(np.max(probs[f]))
    if kind == "invalid":
        return None, conf
    entity = ENTITIES[int(np.argmax(probs["entity"]))]
    if kind == "budgetary":
        return {"type": kind, "entity": entity, "budget": int(np.argmax(probs["number"]))}, conf
    if kind == "relational":
        nums = np.asarray(probs["number"])[: int(max(GRID.distances)) + 1]
        return {"type": kind, "entity": entity, "distance": int(np.argmax(nums))}, conf
    trigger = ENTITIES[int(np.argmax(probs["trigger"]))]
    order = ORDERS[int(np.argmax(probs["order"]))]
    if order == "before" and trigger == entity:
        return None, conf  # not a valid grid spec: report invalid rather than invent one
    return {"type": kind, "trigger": trigger, "entity": entity, "order": order}, conf


def label_arrays(specs: Sequence[Spec | None]) -> dict[str, np.ndarray]:
    rows = [encode_spec(s) for s in specs]
    return {f: np.array([r[f] for r in rows], dtype=np.int64) for f in FIELDS}
