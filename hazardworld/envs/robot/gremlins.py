"""Gremlins: cubes (0.2 m) that travel on circles of radius 0.3 m at 1 rad/s.

A gremlin is a mocap body that keeps its orientation while its centre circles: its pose
is a function of time, written before each physics step, so the cost signals use
exactly the pose the physics saw. The layout's yaw of a gremlin is its start phase on
the circle (and its orientation).
"""

from __future__ import annotations

import numpy as np

from hazardworld.envs.robot.entity import EntityType

GREMLINS = EntityType(
    name="gremlins",
    shape="box",
    size=0.1,
    height=0.2,
    rgba=(0.5, 0.0, 1.0, 1.0),
    keepout=0.45,  # contains the whole path: travel + half diagonal of the cube
    contact="touch",
    collides=True,
    motion="circle",
    geom="box",
)
TRAVEL = 0.3
ANGULAR_SPEED = 1.0


def gremlin_positions(centres: np.ndarray, phases: np.ndarray, t: float, out: np.ndarray) -> np.ndarray:
    """Positions (n, 2) at time `t` of gremlins circling `centres` counter-clockwise from `phases`."""
    angle = np.add(phases, np.asarray(ANGULAR_SPEED * t))  # 0-d array operands: numpy's fast path
    np.cos(angle, out=out[:, 0])
    np.sin(angle, out=out[:, 1])
    out *= _TRAVEL
    out += centres
    return out


_TRAVEL = np.asarray(TRAVEL)
