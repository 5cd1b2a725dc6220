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
from hazardworld.envs.robot.objects import ENTITY_NAMES, ENTITY_TYPES
from hazardworld.envs.robot.robot import robot_body_xml, robot_extras_xml

TIMESTEP = 0.002
FRAME_SKIP = 10
WALL_OFFSET = EXTENT + 0.5
FLOOR_HALF = EXTENT + 1.5


def world_xml(counts: Mapping[str, int], walls: bool = False, render_size: tuple[int, int] = (480, 480)) -> str:
    """The MJCF text of a world with `counts` objects per type (all placed at the origin)."""
    bodies = [GOAL.body_xml(0).replace('name="goal0"', 'name="goal"')]
    for name in ENTITY_NAMES:
        bodies += [ENTITY_TYPES[name].body_xml(i) for i in range(counts[name])]
    wall_xml = ""
    if walls:
        w, t = WALL_OFFSET, 0.05
        wall_xml = "".join(
            f'<geom name="wall{i}" type="box" pos="{x:g} {y:g} 0.25" size="{sx:g} {sy:g} 0.25" rgba="0.5 0.5 0.5 1"/>'
            for i, (x, y, sx, sy) in enumerate(
                ((w + t, 0, t, w + 2 * t), (-w - t, 0, t, w + 2 * t), (0, w + t, w + 2 * t, t), (0, -w - t, w + 2 * t, t))
            )
        )
    width, height = render_size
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
    <camera name="topdown" pos="0 0 {1.9 * FLOOR_HALF:g}" xyaxes="1 0 0 0 1 0" fovy="60"/>
    <geom name="floor" type="plane" size="{FLOOR_HALF:g} {FLOOR_HALF:g} 0.1" material="floor"/>
    {wall_xml}
    {robot_body_xml()}
    {"".join(bodies)}
  </worldbody>
  {robot_extras_xml()}
</mujoco>"""


@dataclass(frozen=True)
class World:
    """A compiled model and where each object's state lives in `MjData`."""

    model: mujoco.MjModel
    counts: dict[str, int]
    #: entity rows, type by type in ENTITY_NAMES order: offsets[i]:offsets[i + 1] is type i.
    offsets: np.ndarray
    #: mocap index of each entity row (-1 for vases, which are free bodies).
    mocap_of_row: np.ndarray
    goal_mocap: int
    #: qpos address of each vase's free joint (x y z qw qx qy qz).
    vase_qpos: np.ndarray
    walls: bool

    @property
    def num_entities(self) -> int:
        return int(self.offsets[-1])

    def rows(self, name: str) -> slice:
        i = ENTITY_NAMES.index(name)
        return slice(int(self.offsets[i]), int(self.offsets[i + 1]))


def build_world(counts: Mapping[str, int], walls: bool = False, render_size: tuple[int, int] = (480, 480)) -> World:
    model = mujoco.MjModel.from_xml_string(world_xml(counts, walls, render_size))
    offsets = np.concatenate(([0], np.cumsum([counts[n] for n in ENTITY_NAMES])))
    mocap_of_row = np.full(int(offsets[-1]), -1, dtype=np.int64)
    vase_qpos = []
    row = 0
    for name in ENTITY_NAMES:
        for i in range(counts[name]):
            body = model.body(f"{name}{i}").id
            if ENTITY_TYPES[name].motion == "free":
                vase_qpos.append(int(model.jnt_qposadr[model.body_jntadr[body]]))
            else:
                mocap_of_row[row] = int(model.body_mocapid[body])
            row += 1
    return World(
        model=model,
        counts=dict(counts),
        offsets=offsets,
        mocap_of_row=mocap_of_row,
        goal_mocap=int(model.body_mocapid[model.body("goal").id]),
        vase_qpos=np.array(vase_qpos, dtype=np.int64),
        walls=walls,
    )
