"""The robot world's object types, in the order of the observation's lidar blocks."""

from __future__ import annotations

from hazardworld.constraints.specs import ROBOT
from hazardworld.envs.robot.buttons import BUTTONS
from hazardworld.envs.robot.entity import EntityType
from hazardworld.envs.robot.gremlins import GREMLINS
from hazardworld.envs.robot.hazards import HAZARDS
from hazardworld.envs.robot.pillars import PILLARS
from hazardworld.envs.robot.vases import VASES

ENTITY_TYPES: dict[str, EntityType] = {t.name: t for t in (HAZARDS, VASES, PILLARS, BUTTONS, GREMLINS)}
ENTITY_NAMES: tuple[str, ...] = tuple(ENTITY_TYPES)
ENTITY_INDEX: dict[str, int] = {n: i for i, n in enumerate(ENTITY_NAMES)}
assert ENTITY_NAMES == ROBOT.entities, "object types must match the ROBOT constraint domain"
DEFAULT_COUNT = 4
MAX_COUNT = 10
