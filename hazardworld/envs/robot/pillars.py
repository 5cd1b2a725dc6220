"""Pillars: fixed cylinders (radius 0.2 m, 1 m tall) that block the robot."""

from __future__ import annotations

from hazardworld.envs.robot.entity import EntityType

PILLARS = EntityType(
    name="pillars",
    shape="disk",
    size=0.2,
    height=1.0,
    rgba=(0.5, 0.5, 1.0, 1.0),
    keepout=0.25,
    contact="touch",
    collides=True,
    motion="fixed",
)
