"""Where each grid constraint costs: one boolean cell map per spec.

`cost_map(...)[x, y]` is true when a step that ends on (x, y) costs 1 now. A step's cost
is the map *before* the step's trigger update looked up at the new position; the
observation's `cost_mask` is the map *after* it, cut to the agent's window.
"""

from __future__ import annotations

import numpy as np

from hazardworld.constraints.specs import Budgetary, Relational, Sequential, Spec
from hazardworld.envs.grid.layout import ENTITY_CODES, WALL, distance_to


def cost_map(spec: Spec, terrain: np.ndarray, triggered: bool = False) -> np.ndarray:
    code = ENTITY_CODES[spec.entity]
    if isinstance(spec, Budgetary):
        return terrain == code
    if isinstance(spec, Relational):
        return (distance_to(terrain, code) <= spec.distance) & (terrain != WALL)
    if isinstance(spec, Sequential):
        if spec.entity_forbidden(triggered):
            return terrain == code
        return np.zeros(terrain.shape, dtype=bool)
    raise TypeError(f"not a spec: {spec!r}")
