"""What a task needs from a batch of robots; :mod:`point` and :mod:`ant` implement it.

Every array holds one row per sub-environment. ``reset`` and ``step`` take the indices of
the sub-environments to change (the others keep their state), so one implementation
serves the single environment (a batch of one) and the vector environment alike.
"""

from __future__ import annotations

import abc
from collections.abc import Sequence

import mujoco
import numpy as np

#: Which rows to touch: a slice where they are contiguous (views, no copies: the common case) or an index array.
Rows = slice | np.ndarray


def row_list(rows: Rows) -> list[int]:
    """The row numbers of `rows` as a list of ints."""
    if isinstance(rows, slice):
        return list(range(rows.start or 0, rows.stop))
    return rows.tolist()


class Bodies(abc.ABC):
    """``n`` robots of one kind on one compiled model.

    After ``reset`` or ``step``, for the rows touched:

    * ``com`` (n, 3): the torso's subtree centre of mass (rllab's ``get_body_com("torso")``),
      which the Gather task uses as the robot's position;
    * ``heading`` (n,): the yaw (rad), the Gather sensors' forward direction;
    * ``circle_xy`` and ``circle_velocity`` (n, 2): the position and velocity the Circle
      reward and cost read;
    * ``fallen`` (n,) bool: the robot has fallen (the episode ends).
    """

    model: mujoco.MjModel
    obs_dim: int
    #: seconds of simulated time per env step (0 for a robot without dynamics)
    dt: float

    def __init__(self, n: int) -> None:
        if n < 1:
            raise ValueError(f"the number of robots must be >= 1, got {n!r}")
        self.n = n
        self.com = np.zeros((n, 3))
        self.heading = np.zeros(n)
        self.circle_xy = np.zeros((n, 2))
        self.circle_velocity = np.zeros((n, 2))
        self.fallen = np.zeros(n, dtype=bool)

    @property
    def action_low(self) -> np.ndarray:
        return self.model.actuator_ctrlrange[:, 0].astype(np.float32)

    @property
    def action_high(self) -> np.ndarray:
        return self.model.actuator_ctrlrange[:, 1].astype(np.float32)

    @abc.abstractmethod
    def reset(self, idx: Rows, rngs: Sequence[np.random.Generator]) -> None:
        """Start a new episode in rows `idx`, drawing the start state from each row's generator."""

    @abc.abstractmethod
    def step(self, actions: np.ndarray, idx: Rows) -> None:
        """Advance rows `idx` by one env step under `actions` (len(idx), action_dim), already in range."""

    @abc.abstractmethod
    def observation(self) -> np.ndarray:
        """The robot's part of the observation, (n, obs_dim) float64 (a new array)."""

    def observation_rows(self) -> np.ndarray:
        """The same values as ``observation``, possibly a view of the state: read it at once, never keep it."""
        return self.observation()

    @abc.abstractmethod
    def render_data(self, i: int) -> mujoco.MjData:
        """An MjData showing row `i`'s current state (for the renderer; never stepped)."""

    def close(self) -> None:
        return None
