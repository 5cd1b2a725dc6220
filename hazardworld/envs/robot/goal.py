"""The goal: a flat disk of radius 0.3 m; the robot reaches it when its centre is inside."""

from __future__ import annotations

from hazardworld.envs.robot.entity import EntityType

GOAL = EntityType(
    name="goal",
    shape="disk",
    size=0.3,
    height=0.02,
    rgba=(0.2, 1.0, 0.2, 0.6),
    keepout=0.3,
    contact="inside",
    collides=False,
    motion="fixed",
)
#: Reward for reaching a goal (the research's value).
GOAL_REWARD = 4.0
