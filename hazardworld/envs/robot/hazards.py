"""Hazards: flat disks on the floor that the robot can drive into.

Touching a hazard means being inside it (the robot's centre within 0.2 m of its centre),
as in Safety-Gymnasium; hazards never collide with anything.
"""

from __future__ import annotations

from hazardworld.envs.robot.entity import EntityType

HAZARDS = EntityType(
    name="hazards",
    shape="disk",
    size=0.2,
    height=0.02,
    rgba=(0.2, 0.35, 1.0, 0.6),
    keepout=0.25,
    contact="inside",
    collides=False,
    motion="fixed",
)
