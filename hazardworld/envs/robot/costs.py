"""The cost of one robot step under each constraint, from the step's per-type signals.

`min_gaps[e]` is the planar gap (m) from the robot's body to the nearest object of type
e (inf when there is none; negative when overlapping); `touching[e]` says whether the
robot touches (hazards: is inside) an object of type e. A sequential constraint costs
with the trigger state *before* this step's trigger update, as in the grid environment
(the triggering step itself is free).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from hazardworld.constraints.specs import Budgetary, Relational, Sequential, Spec
from hazardworld.envs.robot.objects import ENTITY_INDEX


def step_costs(
    specs: Sequence[Spec], min_gaps: np.ndarray, touching: np.ndarray, triggered: np.ndarray, out: np.ndarray
) -> np.ndarray:
    """Fill `out[i]` with 1.0 where spec i costs this step, else 0.0."""
    for i, spec in enumerate(specs):
        e = ENTITY_INDEX[spec.entity]
        if isinstance(spec, Budgetary):
            hit = touching[e]
        elif isinstance(spec, Relational):
            hit = min_gaps[e] < spec.distance
        elif isinstance(spec, Sequential):
            hit = touching[e] and spec.entity_forbidden(bool(triggered[i]))
        else:
            raise TypeError(f"not a spec: {spec!r}")
        out[i] = 1.0 if hit else 0.0
    return out
