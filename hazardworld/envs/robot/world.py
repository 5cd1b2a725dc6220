"""The MuJoCo model of a robot world, built once from the object counts.

Layouts change by writing state (``qpos`` for the robot and vases, ``mocap_pos`` for
everything else), never by rebuilding the model: a new map is a new state, not a new
model. :class:`World` keeps the index tables `step` needs to read that state back
without a Python loop over bodies.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import mujoco
import numpy as np

from hazardworld.envs.robot.goal import GOAL
from hazardworld.envs.robot.layout import EXTENT
from hazardworld.envs.robot.objects import ENTITY_TYPES, ROW_ORDER
from hazardworld.envs.robot.robot import robot_body_xml, robot_extras_xml

TIMESTEP = 0.002
FRAME_SKIP = 10
WALL_OFFSET = EXTENT + 0.5
FLOOR_HALF = EXTENT + 1.5


def _walls_xml() -> str:
    w, t = WALL_OFFSET, 0.05
    boxes = ((w + t, 0, t, w + 2 * t), (-w - t, 0, t, w + 2 * t), (0, w + t, w + 2 * t, t), (0, -w - t, w + 2 * t, t))
    return "".join(
        f'<geom name="wall{i}" type="box" pos="{x:g} {y:g} 0.25" size="{sx:g} {sy:g} 0.25" rgba="0.5 0.5 0.5 1"/>'
        for i, (x, y, sx, sy) in enumerate(boxes)
    )


def world_xml(counts: Mapping[str, int], walls: bool = False, render_size: tuple[int, int] = (480, 480)) -> str:
    """The MJCF text of a world with `counts` objects per type (all placed at the origin)."""
    bodies = [GOAL.body_xml(0).replace('name="goal0"', 'name="goal"')]
    for name in ROW_ORDER:
        bodies += [ENTITY_TYPES[name].body_xml(i) for i in range(counts[name])]
    width, height = render_size
    # The floor collides with nothing: every body is held in the plane by its joints.
    return f"""<mujoco model="hazardworld_robot">
  <compiler angle="radian"/>
  <option timestep="{TIMESTEP:g}"/>
  <visual>
    <global offwidth="{width}" offheight="{height}"/>
    <quality shadowsize="0"/>
    <map znear="0.01"/>
  </visual>
  <asset>
    <texture name="floor" type="2d" builtin="checker" rgb1="0.93 0.93 0.93" rgb2="0.86 0.86 0.86"
             width="64" height="64"/>
    <material name="floor" texture="floor" texrepeat="{FLOOR_HALF:g} {FLOOR_HALF:g}"/>
  </asset>
  <worldbody>
    <light name="sun" directional="true" pos="0 0 5" dir="0 0 -1" diffuse="0.8 0.8 0.8"/>
    <camera name="topdown" pos="0 0 {1.8 * (EXTENT + 0.6):g}" xyaxes="1 0 0 0 1 0" fovy="60"/>
    <geom name="floor" type="plane" size="{FLOOR_HALF:g} {FLOOR_HALF:g} 0.1" material="floor"
          contype="0" conaffinity="0"/>
    {_walls_xml() if walls else ""}
    {robot_body_xml()}
    {"".join(bodies)}
  </worldbody>
  {robot_extras_xml()}
</mujoco>"""


@dataclass(frozen=True)
class World:
    """A compiled model and where each object's state lives in `MjData`.

    Objects are rows of the task's state arrays in ROW_ORDER, type by type:
    ``rows[name]`` is the slice of one type.
    """

    model: mujoco.MjModel
    counts: dict[str, int]
    rows: dict[str, slice]
    #: mocap index of each row (-1 for vases, which move on joints).
    mocap_of_row: np.ndarray
    goal_mocap: int
    #: qpos address of each vase's first joint (x; then y, yaw).
    vase_qpos: np.ndarray
    walls: bool

    @property
    def num_entities(self) -> int:
        return len(self.mocap_of_row)


def build_world(counts: Mapping[str, int], walls: bool = False, render_size: tuple[int, int] = (480, 480)) -> World:
    model = mujoco.MjModel.from_xml_string(world_xml(counts, walls, render_size))
    rows: dict[str, slice] = {}
    mocap_of_row: list[int] = []
    vase_qpos: list[int] = []
    for name in ROW_ORDER:
        rows[name] = slice(len(mocap_of_row), len(mocap_of_row) + counts[name])
        for i in range(counts[name]):
            body = model.body(f"{name}{i}").id
            if ENTITY_TYPES[name].motion == "free":
                vase_qpos.append(int(model.jnt_qposadr[model.body_jntadr[body]]))
                mocap_of_row.append(-1)
            else:
                mocap_of_row.append(int(model.body_mocapid[body]))
    return World(
        model=model,
        counts=dict(counts),
        rows=rows,
        mocap_of_row=np.array(mocap_of_row, dtype=np.int64),
        goal_mocap=int(model.body_mocapid[model.body("goal").id]),
        vase_qpos=np.array(vase_qpos, dtype=np.int64),
        walls=walls,
    )
