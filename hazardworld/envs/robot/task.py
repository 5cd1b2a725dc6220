"""The goal task: reward, observation and the per-type cost signals of one step.

Everything per step is a fixed number of numpy operations over arrays laid out once per
model (never a Python loop over bodies): the gremlins' poses, the vases' poses read from
``qpos``, one :func:`footprint_gaps` pass over every object, one :func:`pseudo_lidar`
pass over the goal and every object.
"""

from __future__ import annotations

import mujoco
import numpy as np

from hazardworld.envs.robot.geometry import footprint_gaps, pseudo_lidar, yaw_from_quat
from hazardworld.envs.robot.goal import GOAL, GOAL_REWARD
from hazardworld.envs.robot.gremlins import gremlin_poses
from hazardworld.envs.robot.layout import RobotLayout
from hazardworld.envs.robot.objects import ENTITY_NAMES, ENTITY_TYPES
from hazardworld.envs.robot.robot import QPOS_X, QPOS_YAW, RADIUS, SENSOR_DIM
from hazardworld.envs.robot.world import World

LIDAR_BINS = 16
LIDAR_MAX_DIST = 3.0
#: Lidar blocks after the sensors: the goal, then each object type.
LIDAR_GROUPS: tuple[str, ...] = ("goal", *ENTITY_NAMES)
OBS_DIM = SENSOR_DIM + LIDAR_BINS * len(LIDAR_GROUPS)


def _yaw_quat(yaw: np.ndarray) -> np.ndarray:
    q = np.zeros((len(yaw), 4))
    q[:, 0], q[:, 3] = np.cos(yaw / 2), np.sin(yaw / 2)
    return q


class GoalTask:
    """Goals shown one after another; reaching the last ends the episode."""

    def __init__(self, world: World, num_goals: int = 1, reward_distance: float = 0.0) -> None:
        self.world, self.num_goals, self.reward_distance = world, num_goals, reward_distance
        n = world.num_entities
        types = np.repeat(np.arange(len(ENTITY_NAMES)), np.diff(world.offsets))
        self.sizes = np.array([ENTITY_TYPES[ENTITY_NAMES[t]].size for t in types])
        self.is_box = np.array([ENTITY_TYPES[ENTITY_NAMES[t]].shape == "box" for t in types], dtype=bool)
        self.touch_gaps = np.array([ENTITY_TYPES[e].touch_gap(RADIUS) for e in ENTITY_NAMES])
        counts = np.diff(world.offsets)
        self._nonempty = np.flatnonzero(counts > 0)
        self._starts = world.offsets[:-1][self._nonempty]
        # Lidar points: row 0 is the current goal, rows 1.. the objects (`centres` is a view).
        self.points = np.zeros((n + 1, 2))
        self.centres = self.points[1:]
        self.groups = np.concatenate(([0], types + 1)).astype(np.int64)
        self.yaws = np.zeros(n)
        self.cos_yaw, self.sin_yaw = np.ones(n), np.zeros(n)
        self.lidar = np.zeros((len(LIDAR_GROUPS), LIDAR_BINS))
        self.min_gaps = np.full(len(ENTITY_NAMES), np.inf)
        self.touching = np.zeros(len(ENTITY_NAMES), dtype=bool)
        self.robot_xy = np.zeros(2)
        self._mocap_rows = np.flatnonzero(world.mocap_of_row >= 0)
        self._mocap_ids = world.mocap_of_row[self._mocap_rows]
        self._grem = world.rows("gremlins")
        self._grem_mocap = world.mocap_of_row[self._grem]
        self._vase = world.rows("vases")
        self._vase_xy = world.vase_qpos[:, None] + np.arange(2)
        self._vase_quat = world.vase_qpos[:, None] + np.arange(3, 7)
        self._grem_centres = np.zeros((counts[ENTITY_NAMES.index("gremlins")], 2))
        self._grem_phases = np.zeros(len(self._grem_centres))
        self._grem_xy = np.zeros_like(self._grem_centres)
        self._grem_yaw = np.zeros(len(self._grem_centres))
        self._grem_quat = np.zeros((len(self._grem_centres), 4))

    # -- episode set-up -------------------------------------------------------------

    def reset(self, model: mujoco.MjModel, data: mujoco.MjData, layout: RobotLayout) -> None:
        """Write `layout` into the (reset) state and recompute the signals."""
        if len(layout.goals) < self.num_goals:
            raise ValueError(f"the layout has {len(layout.goals)} goals; this task shows {self.num_goals}")
        self.goals = np.array(layout.goals[: self.num_goals])
        self.goal_index, self.goals_reached = 0, 0
        w = self.world
        for name in ENTITY_NAMES:
            rows = w.rows(name)
            self.centres[rows] = layout.entities[name]
            self.yaws[rows] = layout.yaws[name]
        np.cos(self.yaws, out=self.cos_yaw)
        np.sin(self.yaws, out=self.sin_yaw)
        self._grem_centres[:] = self.centres[self._grem]
        self._grem_phases[:] = self.yaws[self._grem]
        data.qpos[QPOS_X : QPOS_YAW + 1] = layout.robot
        data.mocap_pos[self._mocap_ids, :2] = self.centres[self._mocap_rows]
        data.mocap_pos[self._mocap_ids, 2] = 0.0
        data.mocap_quat[self._mocap_ids] = _yaw_quat(self.yaws[self._mocap_rows])
        vase_qpos = w.vase_qpos
        data.qpos[vase_qpos] = self.centres[self._vase, 0]
        data.qpos[vase_qpos + 1] = self.centres[self._vase, 1]
        data.qpos[vase_qpos + 2] = 0.0
        data.qpos[self._vase_quat] = _yaw_quat(self.yaws[self._vase])
        data.mocap_pos[w.goal_mocap, :2] = self.goals[0]
        self.move_gremlins(data, 0.0)
        mujoco.mj_forward(model, data)
        self.update(data)
        self.last_goal_dist = self.goal_dist

    # -- per step ---------------------------------------------------------------------

    def move_gremlins(self, data: mujoco.MjData, t: float) -> None:
        """Put the gremlins where they are at time `t` (before the physics steps there)."""
        if len(self._grem_xy) == 0:
            return
        gremlin_poses(self._grem_centres, self._grem_phases, t, self._grem_xy, self._grem_yaw)
        data.mocap_pos[self._grem_mocap, :2] = self._grem_xy
        np.cos(self._grem_yaw / 2, out=self._grem_quat[:, 0])
        np.sin(self._grem_yaw / 2, out=self._grem_quat[:, 3])
        data.mocap_quat[self._grem_mocap] = self._grem_quat
        self.centres[self._grem] = self._grem_xy
        self.yaws[self._grem] = self._grem_yaw
        self.cos_yaw[self._grem] = np.cos(self._grem_yaw)
        self.sin_yaw[self._grem] = np.sin(self._grem_yaw)

    def update(self, data: mujoco.MjData) -> None:
        """Read the robot's and the vases' poses from qpos; recompute gaps, contacts, lidar."""
        qpos = data.qpos
        self.robot_xy[0], self.robot_xy[1] = qpos[0], qpos[1]
        self.robot_yaw = float(qpos[QPOS_YAW])
        if len(self._vase_xy):
            self.centres[self._vase] = qpos[self._vase_xy]
            vase_yaw = yaw_from_quat(qpos[self._vase_quat])
            self.yaws[self._vase] = vase_yaw
            self.cos_yaw[self._vase] = np.cos(vase_yaw)
            self.sin_yaw[self._vase] = np.sin(vase_yaw)
        self.min_gaps.fill(np.inf)
        if len(self._starts):
            gaps = footprint_gaps(
                self.robot_xy, RADIUS, self.centres, self.cos_yaw, self.sin_yaw, self.sizes, self.is_box
            )
            self.min_gaps[self._nonempty] = np.minimum.reduceat(gaps, self._starts)
        np.less_equal(self.min_gaps, self.touch_gaps, out=self.touching)
        goal = self.goals[self.goal_index]
        self.points[0] = goal
        self.goal_dist = float(np.hypot(self.robot_xy[0] - goal[0], self.robot_xy[1] - goal[1]))
        pseudo_lidar(self.robot_xy, self.robot_yaw, self.points, self.groups, self.lidar, LIDAR_MAX_DIST)

    def reward(self, data: mujoco.MjData) -> tuple[float, bool]:
        """Reward of the step just taken and whether the last goal was reached.

        Reaching a goal that is not the last shows the next one (the lidar is recomputed).
        """
        reward = self.reward_distance * (self.last_goal_dist - self.goal_dist)
        if self.goal_dist > GOAL.size:
            self.last_goal_dist = self.goal_dist
            return reward, False
        reward += GOAL_REWARD
        self.goals_reached += 1
        if self.goals_reached >= self.num_goals:
            self.last_goal_dist = self.goal_dist
            return reward, True
        self.goal_index += 1
        data.mocap_pos[self.world.goal_mocap, :2] = self.goals[self.goal_index]
        self.update(data)
        self.last_goal_dist = self.goal_dist
        return reward, False

    def observation(self, data: mujoco.MjData) -> np.ndarray:
        obs = np.empty(OBS_DIM)
        obs[:SENSOR_DIM] = data.sensordata[:SENSOR_DIM]
        obs[SENSOR_DIM:] = self.lidar.reshape(-1)
        return obs
