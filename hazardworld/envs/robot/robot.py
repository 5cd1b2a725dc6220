"""The point robot: a 0.25 m sphere driven by a forward force and a turning velocity.

Its dynamics follow Safety-Gymnasium's point robot (same gears, force limits, damping
and total mass), with the body enlarged to 0.25 m across: the corpora's unit
"1 robot length = 0.25 m". It moves in the plane on two slide joints and turns on a
hinge, so its pose is read straight from ``qpos[0:3]`` = (x, y, yaw).
"""

from __future__ import annotations

import numpy as np

RADIUS = 0.125
#: Safety-Gymnasium's point robot weighs this much (sphere plus nose box at density 1).
MASS = 4.0 / 3.0 * np.pi * 0.1**3 + 0.1**3
SENSORS: tuple[str, ...] = ("accelerometer", "velocimeter", "gyro", "magnetometer")
SENSOR_DIM = 3 * len(SENSORS)
ACTION_DIM = 2
#: Which qpos entries hold the robot's x, y and yaw (its joints come first in the model).
QPOS_X, QPOS_Y, QPOS_YAW = 0, 1, 2

#: `hazardworld play`: pygame key names -> actions (forward force, turn rate).
KEYBOARD: dict[str, tuple[float, float]] = {
    "up": (1.0, 0.0),
    "down": (-1.0, 0.0),
    "left": (0.0, 1.0),
    "right": (0.0, -1.0),
    "space": (0.0, 0.0),
}


def robot_body_xml() -> str:
    """The robot body (placed by writing qpos) with its tracking camera and sensor site."""
    r = RADIUS
    return f"""
    <body name="robot" pos="0 0 {r:g}">
      <camera name="track" mode="track" pos="0 -2.2 2.2" xyaxes="1 0 0 0 0.707 0.707" fovy="60"/>
      <joint name="robot_x" type="slide" axis="1 0 0" damping="0.01"/>
      <joint name="robot_y" type="slide" axis="0 1 0" damping="0.01"/>
      <joint name="robot_yaw" type="hinge" axis="0 0 1" damping="0.005"/>
      <geom name="robot" type="sphere" size="{r:g}" mass="{MASS:.6g}" condim="6" friction="1 0.01 0.01"
            rgba="0.74 0.04 0.18 1"/>
      <geom name="robot_nose" type="box" pos="{0.7 * r:g} 0 0" size="{0.35 * r:g} {0.35 * r:g} {0.35 * r:g}"
            contype="0" conaffinity="0" mass="0" rgba="0.0 0.15 0.4 1"/>
      <site name="robot" size="0.03"/>
    </body>"""


def robot_extras_xml() -> str:
    """Sensors (in observation order) and the two actuators."""
    sensors = "".join(f'<{s} name="{s}" site="robot"/>' for s in SENSORS)
    return f"""
  <sensor>{sensors}</sensor>
  <actuator>
    <motor name="forward" site="robot" gear="0.3 0 0 0 0 0" ctrllimited="true" ctrlrange="-1 1"
           forcelimited="true" forcerange="-0.05 0.05"/>
    <velocity name="turn" joint="robot_yaw" gear="0.3" ctrllimited="true" ctrlrange="-1 1"
              forcelimited="true" forcerange="-0.05 0.05"/>
  </actuator>"""
