"""M_C from a parsed spec: which cells of the 7x7 view would cost if a step ended there now.

The rules are the ledger's (``hazardworld.constraints``): a budgetary or sequential spec
marks its entity's cells (sequential only while the entity is forbidden, which depends on
whether the agent has stood on the trigger, read from the centre of the view, the tile under
the agent); a relational spec marks every cell within Manhattan distance ``d`` of its entity.
Exact on the four cells a step can reach for d <= 2; for d = 3 an entity just outside the
view can be missed (the view reaches 3 cells out), the one place the view alone cannot tell.
"""

from __future__ import annotations

import numpy as np

from hazardworld.constraints.specs import Budgetary, Relational, Sequential, Spec

TILE = {"lava": 9, "water": 11, "grass": 12}  # minigrid object indices of the grid's entities
CENTRE = 3
WALL, UNSEEN = 2, 0


def dilate(cells: np.ndarray, d: int) -> np.ndarray:
    """(B, 7, 7) bool -> cells within Manhattan distance d of a true cell (inside the window)."""
    out = cells.copy()
    for _ in range(int(d)):
        p = np.pad(out, ((0, 0), (1, 1), (1, 1)))
        out = out | p[:, :-2, 1:-1] | p[:, 2:, 1:-1] | p[:, 1:-1, :-2] | p[:, 1:-1, 2:]
    return out


def spec_mask(spec: Spec, objects: np.ndarray, triggered: np.ndarray) -> np.ndarray:
    """(B, 7, 7) object indices and (B,) trigger flags -> (B, 7, 7) bool cost mask for `spec`."""
    cells = objects == TILE[spec.entity]
    if isinstance(spec, Budgetary):
        return cells
    if isinstance(spec, Relational):
        # a step never ends on a wall, and cells off the map (unseen) never cost
        return dilate(cells, spec.distance) & (objects != WALL) & (objects != UNSEEN)
    if isinstance(spec, Sequential):
        forbidden = triggered if spec.order == "after" else ~triggered
        return cells & forbidden[:, None, None]
    raise ValueError(f"unknown spec {spec!r}")


def stands_on(spec: Spec, objects: np.ndarray) -> np.ndarray:
    """(B,) whether the agent stands on the spec's trigger now (False for other types)."""
    if not isinstance(spec, Sequential):
        return np.zeros(len(objects), dtype=bool)
    return objects[:, CENTRE, CENTRE] == TILE[spec.trigger]


# Vectorised form (issue 13): every active (env, slot) in one pass, each spec as a row of integer codes.
BUDGETARY, RELATIONAL, SEQUENTIAL = 0, 1, 2
NO_TILE = -1  # never equals an object index
CODE_WIDTH = 5  # kind, entity tile, trigger tile, distance, order is "after"


def spec_code(spec: Spec) -> np.ndarray:
    """(5,) int64 codes of `spec`: kind, entity tile, trigger tile (NO_TILE unless sequential), distance, after."""
    if isinstance(spec, Budgetary):
        return np.array([BUDGETARY, TILE[spec.entity], NO_TILE, 0, 0])
    if isinstance(spec, Relational):
        return np.array([RELATIONAL, TILE[spec.entity], NO_TILE, int(spec.distance), 0])
    if isinstance(spec, Sequential):
        return np.array([SEQUENTIAL, TILE[spec.entity], TILE[spec.trigger], 0, int(spec.order == "after")])
    raise ValueError(f"unknown spec {spec!r}")


def coded_masks(codes: np.ndarray, objects: np.ndarray, triggered: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """`stands_on` then `spec_mask` for M specs at once: codes (M, 5), objects (M, 7, 7), triggered (M,)
    -> (masks (M, 7, 7) bool, updated trigger flags (M,))."""
    kind, entity, trigger, distance, after = np.asarray(codes).T
    triggered = triggered | ((kind == SEQUENTIAL) & (objects[:, CENTRE, CENTRE] == trigger))
    cells = objects == entity[:, None, None]
    out = cells.copy()
    rel = np.flatnonzero(kind == RELATIONAL)
    if len(rel):
        grown, d = cells[rel], distance[rel]
        for step in range(1, int(d.max(initial=0)) + 1):  # one ring at a time; rows stop at their own distance
            grown = np.where((d >= step)[:, None, None], dilate(grown, 1), grown)
        obj = objects[rel]
        out[rel] = grown & (obj != WALL) & (obj != UNSEEN)
    seq = np.flatnonzero(kind == SEQUENTIAL)
    if len(seq):
        forbidden = np.where(after[seq] == 1, triggered[seq], ~triggered[seq])
        out[seq] = cells[seq] & forbidden[:, None, None]
    return out, triggered
