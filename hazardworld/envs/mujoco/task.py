"""A task over a batch of robots (what Gather and Circle implement), and the core that joins the two.

:class:`TaskCore` is the whole environment minus the Gymnasium API: robots and task over
``n`` rows. The single environment is a core of one row, the vector environment a core
of ``num_envs`` rows; both call exactly this code, which is why a sub-environment and a
single environment with the same seed agree bit for bit.
"""

from __future__ import annotations

import abc
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from hazardworld.envs.mujoco.ant import AntBodies
from hazardworld.envs.mujoco.bodies import Bodies, Rows
from hazardworld.envs.mujoco.point import PointBodies
from hazardworld.envs.mujoco.render import Marker

ROBOTS: tuple[str, ...] = ("point", "ant")
#: The Circle point moves freely within +-40 (CPO's PointEnv default size).
POINT_FREE_SIZE = 40.0


@dataclass
class StepResult:
    """One step of rows ``idx``: arrays of len(idx)."""

    reward: np.ndarray
    cost: np.ndarray
    terminated: np.ndarray
    extras: dict[str, np.ndarray]  # task-specific info (apples and bombs caught, ...)


class Task(abc.ABC):
    """Reward, cost, termination and observation of one task over ``n`` rows."""

    #: the cost's source, for info["cost_<entity>"] and the constraint's JSON
    entity: str
    obs_dim: int
    cost_limit: float
    #: walls at +-this (None: no walls) and the half-width the point is clipped to
    walls: float | None
    point_size: float
    #: half-width of the area the top-down camera shows
    view_extent: float

    def __init__(self, n: int) -> None:
        self.n = n

    @abc.abstractmethod
    def reset(self, idx: Rows, rngs: Sequence[np.random.Generator]) -> None: ...

    @abc.abstractmethod
    def step(self, bodies: Bodies, idx: Rows) -> StepResult:
        """Score rows `idx`, whose robots have just moved."""

    @abc.abstractmethod
    def observation(self, bodies: Bodies) -> np.ndarray:
        """The task's part of the observation, (n, obs_dim) (may have 0 columns)."""

    def step_observe(self, bodies: Bodies, idx: Rows) -> tuple[StepResult, np.ndarray]:
        """``step`` then ``observation``: the same results (a task may share work between the two)."""
        result = self.step(bodies, idx)
        return result, self.observation(bodies)

    def markers(self, i: int) -> list[Marker]:
        return []

    @property
    def extra_keys(self) -> tuple[str, ...]:
        return ()


def make_bodies(robot: str, task: Task, n: int, render_size: tuple[int, int], threads: int = 1) -> Bodies:
    if robot == "point":
        return PointBodies(n, task.point_size, task.walls, render_size)
    if robot == "ant":
        return AntBodies(n, task.walls, render_size, threads)
    raise ValueError(f"unknown robot {robot!r}; valid: {', '.join(ROBOTS)}")


class TaskCore:
    """Robots and a task over ``n`` rows, reset and stepped by row indices."""

    def __init__(self, robot: str, task: Task, n: int, render_size: tuple[int, int], threads: int = 1) -> None:
        self.robot, self.task, self.n = robot, task, n
        self.bodies = make_bodies(robot, task, n, render_size, threads)
        self.obs_dim = self.bodies.obs_dim + task.obs_dim

    def reset(self, idx: Rows, rngs: Sequence[np.random.Generator]) -> None:
        # The robot draws first, then the task: the order fixes what a seed means.
        self.bodies.reset(idx, rngs)
        self.task.reset(idx, rngs)

    def step(self, actions: np.ndarray, idx: Rows) -> StepResult:
        self.bodies.step(actions, idx)
        return self.task.step(self.bodies, idx)

    def step_observe(self, actions: np.ndarray, idx: Rows) -> tuple[StepResult, np.ndarray]:
        """``step`` then ``observation`` (the same results, with less work)."""
        self.bodies.step(actions, idx)
        if not self.task.obs_dim:
            return self.task.step(self.bodies, idx), self.bodies.observation()
        result, task_obs = self.task.step_observe(self.bodies, idx)
        return result, np.concatenate((self.bodies.observation_rows(), task_obs), axis=1)

    def observation(self) -> np.ndarray:
        if not self.task.obs_dim:
            return self.bodies.observation()
        return np.concatenate((self.bodies.observation_rows(), self.task.observation(self.bodies)), axis=1)

    def close(self) -> None:
        self.bodies.close()
