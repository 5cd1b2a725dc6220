"""The goal task: reward, observation and the per-type cost signals of one step.

Everything per step is a fixed number of numpy operations over arrays laid out once per
model, never a Python loop over bodies: the gremlins' positions, the vases' poses read
from ``qpos``, the offsets from the robot to the goal and every object (once), then one
:class:`FootprintGaps` pass and one :class:`PseudoLidar` pass over them. Contacts are
geometric (footprint gaps at the end of the step), not read from MuJoCo's contact list.
"""

from __future__ import annotations

from collections.abc import Collection

import mujoco
import numpy as np

from hazardworld.envs.robot.geometry import FootprintGaps, PseudoLidar
from hazardworld.envs.robot.goal import GOAL, GOAL_REWARD
from hazardworld.envs.robot.gremlins import gremlin_positions
from hazardworld.envs.robot.layout import RobotLayout
from hazardworld.envs.robot.objects import ENTITY_INDEX, ENTITY_NAMES, ENTITY_TYPES, ROW_ORDER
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
        rows = world.rows
        n = world.num_entities
        row_type = np.empty(n, dtype=np.int64)
        self.sizes = np.empty(n)
        for name in ROW_ORDER:
            row_type[rows[name]] = ENTITY_INDEX[name]
            self.sizes[rows[name]] = ENTITY_TYPES[name].size
        self.num_disks = sum(world.counts[m] for m in ROW_ORDER if ENTITY_TYPES[m].shape == "disk")
        self.touch_gaps = np.array([ENTITY_TYPES[e].touch_gap(RADIUS) for e in ENTITY_NAMES])
        nonempty = [m for m in ROW_ORDER if world.counts[m] > 0]
        self._starts = np.array([rows[m].start for m in nonempty], dtype=np.int64)
        self._start_types = np.array([ENTITY_INDEX[m] for m in nonempty], dtype=np.int64)
        disks = [m for m in nonempty if ENTITY_TYPES[m].shape == "disk"]
        self._disk_starts = np.array([rows[m].start for m in disks], dtype=np.int64)
        self._disk_start_types = np.array([ENTITY_INDEX[m] for m in disks], dtype=np.int64)
        # Row 0 of `points` is the current goal, rows 1.. the objects (`centres` is a view).
        self.points = np.zeros((n + 1, 2))
        self.centres = self.points[1:]
        self.groups = np.concatenate(([0], row_type + 1))
        self.start_yaws = np.zeros(n)  # the layout's (vases turn later: see box_cos, box_sin)
        self.box_cos, self.box_sin = np.ones(n - self.num_disks), np.zeros(n - self.num_disks)
        self._offsets = np.zeros((n + 1, 2))
        self.dx, self.dy, self.dist = self._offsets[:, 0], self._offsets[:, 1], np.zeros(n + 1)
        self.gaps = np.zeros(n)
        self.lidar = np.zeros((len(LIDAR_GROUPS), LIDAR_BINS))
        self._gaps = FootprintGaps(self.sizes, self.num_disks, RADIUS)
        self._lidar = PseudoLidar(self.groups, len(LIDAR_GROUPS), LIDAR_BINS, LIDAR_MAX_DIST)
        self.min_gaps = np.full(len(ENTITY_NAMES), np.inf)
        self.touching = np.zeros(len(ENTITY_NAMES), dtype=bool)
        self.robot_xy = np.zeros(2)
        self.robot_yaw = 0.0
        self._mocap_rows = np.flatnonzero(world.mocap_of_row >= 0)
        self._mocap_ids = world.mocap_of_row[self._mocap_rows]
        self._grem = rows["gremlins"]
        self._grem_mocap = world.mocap_of_row[self._grem]
        self._grem_centres = np.zeros((world.counts["gremlins"], 2))
        self._grem_phases = np.zeros(world.counts["gremlins"])
        self._vase = rows["vases"]
        self._vase_box = slice(self._vase.start - self.num_disks, self._vase.stop - self.num_disks)
        self._vase_yaw = world.vase_qpos + 2
        # The vases' joints follow the robot's in qpos: one (n, 3) block of (x, y, yaw) rows.
        nv = len(world.vase_qpos)
        first = QPOS_YAW + 1
        if not np.array_equal(world.vase_qpos, first + 3 * np.arange(nv)):
            raise RuntimeError(f"vase joints are not one qpos block after the robot's: {world.vase_qpos}")
        self._vase_qpos = slice(first, first + 3 * nv)
        self._need_boxes = True
        self.goals = np.zeros((num_goals, 2))
        self.goal_index = self.goals_reached = 0
        self.goal_dist = self.last_goal_dist = 0.0

    def __setstate__(self, state: dict) -> None:
        # Pickling copies views as separate arrays: make them views again.
        self.__dict__.update(state)
        self.centres = self.points[1:]
        self.dx, self.dy = self._offsets[:, 0], self._offsets[:, 1]

    # -- episode set-up -------------------------------------------------------------

    def reset(
        self, model: mujoco.MjModel, data: mujoco.MjData, layout: RobotLayout, watched: Collection[str] = ENTITY_NAMES
    ) -> None:
        """Write `layout` into a freshly reset state and compute the signals.

        `min_gaps` and `touching` are kept for the `watched` types (those the episode's
        constraints name); square footprints are skipped when none is watched, and the
        types not watched read inf / False.
        """
        self._need_boxes = any(ENTITY_TYPES[w].shape == "box" for w in watched)
        self.min_gaps.fill(np.inf)
        if len(layout.goals) < self.num_goals:
            raise ValueError(f"the layout has {len(layout.goals)} goals; this task shows {self.num_goals}")
        self.goals[:] = layout.goals[: self.num_goals]
        self.goal_index = self.goals_reached = 0
        for name in ROW_ORDER:
            self.centres[self.world.rows[name]] = layout.entities[name]
            self.start_yaws[self.world.rows[name]] = layout.yaws[name]
        k = self.num_disks
        np.cos(self.start_yaws[k:], out=self.box_cos)
        np.sin(self.start_yaws[k:], out=self.box_sin)
        self._grem_centres[:] = self.centres[self._grem]
        self._grem_phases[:] = self.start_yaws[self._grem]
        data.qpos[QPOS_X : QPOS_YAW + 1] = layout.robot
        data.qpos[self.world.vase_qpos] = self.centres[self._vase, 0]
        data.qpos[self.world.vase_qpos + 1] = self.centres[self._vase, 1]
        data.qpos[self._vase_yaw] = self.start_yaws[self._vase]
        data.mocap_pos[self._mocap_ids, :2] = self.centres[self._mocap_rows]
        data.mocap_pos[self._mocap_ids, 2] = 0.0
        data.mocap_quat[self._mocap_ids] = _yaw_quat(self.start_yaws[self._mocap_rows])
        self._show_goal(data)
        self.move_gremlins(data, 0.0)
        mujoco.mj_forward(model, data)
        self.update(data)
        self.last_goal_dist = self.goal_dist

    def _show_goal(self, data: mujoco.MjData) -> None:
        self.points[0] = self.goals[self.goal_index]
        data.mocap_pos[self.world.goal_mocap, :2] = self.points[0]

    # -- per step ---------------------------------------------------------------------

    def move_gremlins(self, data: mujoco.MjData, t: float) -> None:
        """Put the gremlins where they are at time `t` (before the physics steps there)."""
        if len(self._grem_phases):
            pos = gremlin_positions(self._grem_centres, self._grem_phases, t, self.centres[self._grem])
            data.mocap_pos[self._grem_mocap, :2] = pos

    def update(self, data: mujoco.MjData) -> None:
        """Read the robot's and the vases' poses from qpos; recompute gaps, contacts, lidar."""
        qpos = data.qpos
        self.robot_xy[:] = qpos[QPOS_X : QPOS_X + 2]
        self.robot_yaw = float(qpos[QPOS_YAW])
        if len(self._vase_yaw):
            vases = qpos[self._vase_qpos].reshape(-1, 3)
            self.centres[self._vase] = vases[:, :2]
            if self._need_boxes:
                np.cos(vases[:, 2], out=self.box_cos[self._vase_box])
                np.sin(vases[:, 2], out=self.box_sin[self._vase_box])
        # Offsets of every point in one operation (a qpos view, not Python floats: faster in numpy).
        np.subtract(self.points, qpos[QPOS_X : QPOS_X + 2], out=self._offsets)
        np.hypot(self.dx, self.dy, out=self.dist)
        if self._need_boxes:
            self._gaps(self.dx[1:], self.dy[1:], self.dist[1:], self.box_cos, self.box_sin, self.gaps)
            if len(self._starts):
                self.min_gaps[self._start_types] = np.minimum.reduceat(self.gaps, self._starts)
        elif self.num_disks:
            self._gaps(self.dx[1 : self.num_disks + 1], None, self.dist[1 : self.num_disks + 1], None, None,
                       self.gaps[: self.num_disks])
            self.min_gaps[self._disk_start_types] = np.minimum.reduceat(self.gaps[: self.num_disks], self._disk_starts)
        np.less_equal(self.min_gaps, self.touch_gaps, out=self.touching)
        self.goal_dist = float(self.dist[0])
        self._lidar(self.dx, self.dy, self.dist, self.robot_yaw, self.lidar)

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
        self._show_goal(data)
        self.update(data)
        self.last_goal_dist = self.goal_dist
        return reward, False

    def observation(self, data: mujoco.MjData) -> np.ndarray:
        return np.concatenate((data.sensordata[:SENSOR_DIM], self.lidar.reshape(-1)))
