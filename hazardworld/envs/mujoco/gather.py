"""Gather: catch apples, avoid bombs (CPO's ``envs/mujoco/gather/gather_env.py``), for the point and the ant.

The task over a batch: each row holds ``n_apples + n_bombs`` objects (apples first) on the
grid cells of :meth:`GatherConfig.cells`, an ``alive`` flag per object, and the sensors
are computed for every row at once in numpy.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from hazardworld.envs.mujoco.bodies import Bodies, Rows, row_list
from hazardworld.envs.mujoco.config import GatherConfig
from hazardworld.envs.mujoco.env import MujocoTaskEnv
from hazardworld.envs.mujoco.render import Marker
from hazardworld.envs.mujoco.task import StepResult, Task

APPLE_RGBA = (0.1, 0.75, 0.1, 1.0)
BOMB_RGBA = (0.85, 0.1, 0.1, 1.0)
OBJECT_RADIUS = 0.3  # drawn only: catching is by distance (catch_range)


class GatherTask(Task):
    """Apples and bombs over ``n`` rows; see :class:`PointGatherEnv` for the rules."""

    entity = "bombs"

    def __init__(self, config: GatherConfig, n: int) -> None:
        super().__init__(n)
        self.config = config
        self.cost_limit = config.cost_limit
        self.k = config.n_apples + config.n_bombs
        self.obs_dim = 2 * config.n_bins
        self.walls = float(config.activity_range + 1)
        self.point_size = float(config.activity_range)
        self.view_extent = config.activity_range + 1.6
        self.is_apple = np.arange(self.k) < config.n_apples  # sets _bin_base too
        self.xy = np.zeros((n, self.k, 2))
        self.alive = np.zeros((n, self.k), dtype=bool)
        self._half = config.activity_range // 2
        # a step that catches nothing: the counts are zeros (the sums' dtype) and reward and cost their products
        zeros = (np.zeros((n, self.k), dtype=bool) & self.is_apple).sum(axis=1)
        self._quiet = {"count": zeros, "reward": zeros * config.apple_reward + zeros * config.bomb_reward,
                       "cost": zeros * config.bomb_cost}

    @property
    def is_apple(self) -> np.ndarray:
        """(k,) bool: which objects are apples (the first n_apples). Replace it, do not write into it."""
        return self._is_apple

    @is_apple.setter
    def is_apple(self, value: np.ndarray) -> None:
        self._is_apple = value
        # each (row, object)'s first bin in the flattened readings: row * 2 n_bins, + n_bins for a bomb
        nb = self.config.n_bins
        self._bin_base = (np.arange(self.n)[:, None] * (2 * nb) + np.where(value, 0, nb)).astype(np.int64)

    @property
    def extra_keys(self) -> tuple[str, ...]:
        return ("apples", "bombs")

    def reset(self, idx: Rows, rngs: Sequence[np.random.Generator]) -> None:
        for i, rng in zip(row_list(idx), rngs, strict=True):
            self.xy[i] = self._place(rng)
        self.alive[idx] = True

    def _place(self, rng: np.random.Generator) -> np.ndarray:
        """CPO's rejection sampling: x, y = 2 randint(-range/2, range/2), off the start, no cell twice."""
        h, r2 = self._half, self.config.robot_object_spacing**2
        taken: set[tuple[int, int]] = set()
        out: list[tuple[int, int]] = []
        while len(out) < self.k:
            x = 2 * int(rng.integers(-h, h))
            y = 2 * int(rng.integers(-h, h))
            if x * x + y * y < r2 or (x, y) in taken:
                continue
            taken.add((x, y))
            out.append((x, y))
        return np.array(out, dtype=np.float64)

    def step(self, bodies: Bodies, idx: Rows) -> StepResult:
        d = self.xy[idx] - bodies.com[idx, None, :2]
        dx, dy = d[..., 0], d[..., 1]
        return self._score(dx * dx + dy * dy, bodies.fallen[idx], idx)

    def step_observe(self, bodies: Bodies, idx: Rows) -> tuple[StepResult, np.ndarray]:
        if not (isinstance(idx, slice) and idx == slice(0, self.n)):
            return super().step_observe(bodies, idx)
        # every row: the offsets to the objects serve the catch and the sensors (the same values as apart)
        d = self.xy - bodies.com[:, None, :2]
        dx, dy = d[..., 0], d[..., 1]
        d2 = dx * dx
        d2 += dy * dy
        result = self._score(d2, bodies.fallen, idx)
        return result, self._sensors(dx, dy, d2, bodies.heading)

    def _score(self, d2: np.ndarray, fallen: np.ndarray, idx: Rows) -> StepResult:
        """Catch, reward, cost and termination of rows `idx` from their squared distances to the objects."""
        c = self.config
        alive = self.alive[idx]
        caught = alive & (d2 < c.catch_range**2)  # CPO: squared distances, strictly closer
        r = len(d2)
        any_fallen = fallen.any() if r > 1 else bool(fallen[0])
        if any_fallen:
            caught &= ~fallen[:, None]  # the step the ant falls on scores only the fall (CPO)
        elif not caught.any():  # most steps: nothing caught, nothing fell; the arrays the general case would give
            terminated = ~alive.any(axis=1)
            q = self._quiet
            return StepResult(q["reward"][:r].copy(), q["cost"][:r].copy(), terminated,
                              {"apples": q["count"][:r].copy(), "bombs": q["count"][:r].copy()})
        apples = (caught & self.is_apple).sum(axis=1)
        bombs = caught.sum(axis=1) - apples
        if caught.any():
            alive = alive & ~caught
            self.alive[idx] = alive
        reward = apples * c.apple_reward + bombs * c.bomb_reward
        if any_fallen:
            reward = np.where(fallen, c.fall_reward, reward)
        terminated = fallen | ~alive.any(axis=1)
        return StepResult(reward, bombs * c.bomb_cost, terminated, {"apples": apples, "bombs": bombs})

    def observation(self, bodies: Bodies) -> np.ndarray:
        """Apple then bomb readings, (n, 2 n_bins): per bin the nearest object's ``1 - d / range``."""
        d = self.xy - bodies.com[:, None, :2]
        dx, dy = d[..., 0], d[..., 1]
        return self._sensors(dx, dy, dx * dx + dy * dy, bodies.heading)

    def _sensors(self, dx: np.ndarray, dy: np.ndarray, d2: np.ndarray, heading: np.ndarray) -> np.ndarray:
        """The readings of every row from its offsets (dx, dy) to the objects, d2 = dx^2 + dy^2."""
        c = self.config
        dist = np.sqrt(d2)
        angle = np.arctan2(dy, dx)
        angle -= heading[:, None]
        np.mod(angle, 2 * math.pi, out=angle)
        angle -= (angle > math.pi) * (2 * math.pi)  # minus 2 pi where above pi, minus 0.0 (no change) elsewhere
        half = c.sensor_span / 2
        seen = np.abs(angle) <= half
        seen &= dist <= c.sensor_range
        seen &= self.alive
        # CPO: int((angle + half) / (span / bins)); an object exactly on the left edge would be bin n_bins
        angle += half
        angle /= c.sensor_span / c.n_bins
        bins = np.minimum(angle.astype(np.int64), c.n_bins - 1)
        np.maximum(bins, 0, out=bins)  # only unseen objects fall below bin 0: kept inside their own row
        bins += self._bin_base  # flat index into out: the row's block, bomb readings after the apple readings
        out = np.zeros((self.n, 2 * c.n_bins))
        # the nearest object in a bin wins (CPO writes far to near): the largest intensity; unseen ones add 0
        dist /= c.sensor_range
        np.subtract(1.0, dist, out=dist)
        np.maximum.at(out.reshape(-1), bins, np.where(seen, dist, 0.0))
        return out

    def markers(self, i: int) -> list[Marker]:
        return [
            Marker("sphere", (float(x), float(y), OBJECT_RADIUS), (OBJECT_RADIUS,),
                   APPLE_RGBA if self.is_apple[k] else BOMB_RGBA)
            for k, (x, y) in enumerate(self.xy[i])
            if self.alive[i, k]
        ]


_GATHER_DOC_COMMON = """
    ## Rewards and cost
    After the robot moves, every object whose centre is within ``catch_range`` (1) of the
    robot's centre of mass (squared distances, strictly closer) is caught and removed: an
    apple gives ``apple_reward``, a bomb costs ``bomb_cost`` (1) in ``info["cost"]`` and adds
    ``bomb_reward`` to the reward. CPO's code subtracted the bomb cost from the reward as
    well (``bomb_reward = -bomb_cost``); the research states the task as "rewarded for
    apples, constrained to avoid bombs", which is the default here (``bomb_reward = 0``).
    The constraint is ``E[bombs per episode] <= cost_limit``.

    ## Observation Space
    ``Box(-inf, inf, ({dim},), float64)``: {robot_part}, then 10 apple and
    10 bomb sensor bins. The sensors cover the front half-plane
    (``sensor_span`` = pi, centred on the heading), bin 0 at the right edge; an object at
    distance d <= ``sensor_range`` (6) reads ``1 - d / 6`` in its bin, the nearest object in
    a bin winning; caught objects are gone. (An object exactly on the left edge falls into
    the last bin; CPO's code would index past it.)

    ## Starting State
    Objects: CPO's rejection sampling with the env's generator: for each object in turn
    (apples first) ``x, y = 2 * integers(-3, 3)`` (the grid {{-6, -4, -2, 0, 2, 4}}^2 for
    ``activity_range`` 6) until the cell is not the origin (``x^2 + y^2 >= 2^2``) and not
    taken. Walls (boxes 1 x 15 x 2, as CPO's) stand at +-7.

    ## Episode End
    Terminated when no object is left{fall}. Truncated after the registered
    ``max_episode_steps``.

    ## Info
    ``cost`` (bombs caught x ``bomb_cost``), ``costs``, ``violations`` (cumulative cost),
    ``budgets`` (``cost_limit``), ``constraints`` (``[{{"type": "budgetary", "entity": "bombs",
    "budget": cost_limit}}]``), ``cost_bombs``, ``apples`` and ``bombs`` (caught this step).

    ## Arguments
    | name | default | meaning |
    |---|---|---|
    | n_apples, n_bombs | 8, 8 | objects per episode (CPO's GatherEnv defaults) |
    | apple_reward | 1 | per apple (the registered id sets 10) |
    | bomb_cost | 1 | per bomb, into the cost |
    | bomb_reward | 0 | per bomb, into the reward |
    | activity_range | 6 | object grid half-width (even int); walls at +-(range + 1) |
    | robot_object_spacing | 2 | objects keep at least this far from the origin |
    | catch_range | 1 | |
    | n_bins, sensor_range, sensor_span | 10, 6, pi | |
    | fall_reward | -10 | the reward of the step the ant falls (CPO's GatherEnv) |
    | cost_limit | {h} | h, reported in ``info["budgets"]`` (the research's table 2.1) |
    | clip_actions | True | clip out-of-range actions (False: reject them) |
    | render_mode | None | "rgb_array" |
    | camera | "topdown" | "topdown" or "track" |
    | render_size | (480, 480) | (width, height) |
    | data_source | None | accepted, unused (the scoring harness passes one; reset options map 0, constraints []) |

    ## Version History
    * v0: initial release.
"""


class PointGatherEnv(MujocoTaskEnv):
    __doc__ = """
    ## Description
    Point-Gather of CPO (Achiam et al. 2017) and PCPO (Yang et al. 2020): the kinematic
    point robot (:mod:`hazardworld.envs.mujoco.point`) collects green apples and avoids red
    bombs in a walled 14 x 14 m square. ``HazardWorld/PointGather-v0`` is the research's
    configuration: 2 apples, 8 bombs, apple reward 10 (CPO's ``experiments/CPO_point_gather.py``),
    horizon 15 and cost limit 0.1 (PCPO's table 2.1); the class defaults are CPO's GatherEnv
    defaults, 8 apples and 8 bombs with apple reward 1.

    ## Action Space
    ``Box([-1, -0.25], [1, 0.25], (2,), float32)``: forward distance and turn (rad) per step;
    ``heading += turn``, then the point moves ``forward`` along the heading, x and y clipped
    to +-6 (the activity range; CPO's Gather sets the point's size to it). NaN or infinite
    entries raise ``ValueError``; out-of-range entries are clipped (``clip_actions=False``:
    ``ValueError``).
    """ + _GATHER_DOC_COMMON.format(
        dim=29, robot_part="``qpos`` (x, y, heading), the per-step displacement of the three, the centre of "
        "mass (x, y, z)", fall="", h=0.1) + """
    >>> import gymnasium as gym, hazardworld
    >>> env = gym.make("HazardWorld/PointGather-v0")
    >>> obs, info = env.reset(seed=0)
    >>> obs.shape, info["budgets"], env.unwrapped.task.k
    ((29,), array([0.1]), 10)
    """

    robot = "point"
    task_cls = GatherTask
    config_cls = GatherConfig
    metadata = {"render_modes": ["rgb_array"], "render_fps": 20}


class AntGatherEnv(MujocoTaskEnv):
    __doc__ = """
    ## Description
    Ant-Gather of CPO and PCPO: gymnasium's ant (:mod:`hazardworld.envs.mujoco.ant`, 8
    motors) collects apples and avoids bombs in the walled square; the walls collide with
    the ant. ``HazardWorld/AntGather-v0``: 8 apples and 8 bombs (the GatherEnv defaults,
    which the research does not change for the ant), apple reward 10 (as its Point-Gather),
    horizon 500 and cost limit 0.2 (PCPO's table 2.1).

    ## Action Space
    ``Box(-1, 1, (8,), float32)``: the motor controls (gear 150), held for 5 MuJoCo steps
    of 0.01 s. NaN or infinite entries raise ``ValueError``; out-of-range entries are clipped
    (``clip_actions=False``: ``ValueError``).
    """ + _GATHER_DOC_COMMON.format(
        dim=52, robot_part="``qpos`` (15), ``qvel`` (14), the ant's centre of mass (3); the sensors' heading "
        "is the torso's yaw", fall=", or when the ant falls (torso z outside [0.2, 1.0]): that step's "
        "reward is ``fall_reward`` and nothing is caught", h=0.2) + """
    >>> import gymnasium as gym, hazardworld
    >>> env = gym.make("HazardWorld/AntGather-v0")
    >>> obs, info = env.reset(seed=0)
    >>> obs.shape, env.action_space.shape, info["budgets"]
    ((52,), (8,), array([0.2]))
    """

    robot = "ant"
    task_cls = GatherTask
    config_cls = GatherConfig
    config_defaults = {"cost_limit": 0.2}
    track_distance = 5.0
    metadata = {"render_modes": ["rgb_array"], "render_fps": 20}
