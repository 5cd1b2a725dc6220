"""Gremlins: cubes (0.2 m) that travel on circles of radius 0.3 m at 1 rad/s.

A gremlin is a mocap body: its pose is a function of time, written before each physics
step, so the cost signals use exactly the pose the physics saw.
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


def gremlin_poses(
    centres: np.ndarray, phases: np.ndarray, t: float, xy_out: np.ndarray, yaw_out: np.ndarray
) -> None:
    """Positions (n, 2) and yaws (n,) at time `t` of gremlins circling `centres` from `phases`."""
    np.add(phases, ANGULAR_SPEED * t, out=yaw_out)
    np.cos(yaw_out, out=xy_out[:, 0])
    np.sin(yaw_out, out=xy_out[:, 1])
    xy_out *= TRAVEL
    xy_out += centres
