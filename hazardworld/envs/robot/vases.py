"""Vases: light cubes (0.2 m) on the floor that the robot can push around.

They slide and turn on planar joints (their damping stands in for floor friction), so
their position and yaw are read back from ``qpos`` each step.
"""

from __future__ import annotations

from hazardworld.envs.robot.entity import EntityType

VASES = EntityType(
    name="vases",
    shape="box",
    size=0.1,
    height=0.2,
    rgba=(0.0, 0.85, 0.85, 1.0),
    keepout=0.15,
    contact="touch",
    collides=True,
    motion="free",
    geom="box",
    density=0.001,  # kg/m^3, as light as Safety-Gymnasium's vases, so that a push moves them
    damping=0.001,
)
