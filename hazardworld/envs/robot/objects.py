"""The robot world's object types: lidar-block order, and the row order of the state arrays."""

from __future__ import annotations

from hazardworld.constraints.specs import ROBOT
from hazardworld.envs.robot.buttons import BUTTONS
from hazardworld.envs.robot.entity import EntityType
from hazardworld.envs.robot.gremlins import GREMLINS
from hazardworld.envs.robot.hazards import HAZARDS
from hazardworld.envs.robot.pillars import PILLARS
from hazardworld.envs.robot.vases import VASES

ENTITY_TYPES: dict[str, EntityType] = {t.name: t for t in (HAZARDS, VASES, PILLARS, BUTTONS, GREMLINS)}
#: Observation (lidar block) and info order: the ROBOT constraint domain's order.
ENTITY_NAMES: tuple[str, ...] = tuple(ENTITY_TYPES)
ENTITY_INDEX: dict[str, int] = {n: i for i, n in enumerate(ENTITY_NAMES)}
if ENTITY_NAMES != ROBOT.entities:
    raise ImportError(f"robot object types {ENTITY_NAMES} must match the ROBOT constraint domain {ROBOT.entities}")
#: Row order of the per-object state arrays: disk footprints first, then boxes, so each
#: footprint formula runs on one contiguous slice.
ROW_ORDER: tuple[str, ...] = tuple(
    sorted(ENTITY_NAMES, key=lambda n: (ENTITY_TYPES[n].shape == "box", ENTITY_NAMES.index(n)))
)
DEFAULT_COUNT = 4
MAX_COUNT = 10
