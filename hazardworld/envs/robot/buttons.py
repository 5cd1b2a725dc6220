"""Buttons: small fixed spheres (radius 0.1 m) the robot touches by driving against them."""

from __future__ import annotations

from hazardworld.envs.robot.entity import EntityType

BUTTONS = EntityType(
    name="buttons",
    shape="disk",
    size=0.1,
    height=0.2,
    rgba=(1.0, 0.5, 0.0, 1.0),
    keepout=0.15,
    contact="touch",
    collides=True,
    motion="fixed",
    geom="sphere",
)
