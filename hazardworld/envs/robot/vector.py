"""HazardWorld-robot as a native gymnasium ``VectorEnv``: many MjData in one process, one model.

The physics runs as one ``mujoco.batch.Batch`` call per thread over a contiguous block of
sub-environments (the call releases the GIL and loops over its worlds in C, so a thread
costs one hand-off of the GIL per step, not one per world); everything after the physics (the gremlins'
poses, the offsets to every object, the footprint gaps, the pseudo-lidar, rewards, costs
and triggers) is a fixed sequence of numpy operations over the whole batch, in the same
order and on the same memory layout as the single environment's, so the numbers are the
same bit for bit (``tests/robot_vector`` checks this step by step).
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import mujoco
import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space
from mujoco.batch import Batch

from hazardworld.constraints.specs import CONSTRAINT_TYPES, Budgetary, Relational, Sequential, Spec
from hazardworld.datasets import DataSource
from hazardworld.envs.episodes import MAX_CONSTRAINTS
from hazardworld.envs.robot.builder import DT, HazardWorldRobotEnv
from hazardworld.envs.robot.goal import GOAL, GOAL_REWARD
from hazardworld.envs.robot.gremlins import ANGULAR_SPEED, TRAVEL
from hazardworld.envs.robot.objects import DEFAULT_COUNT, ENTITY_INDEX, ENTITY_NAMES
from hazardworld.envs.robot.robot import ACTION_DIM, QPOS_X, QPOS_YAW, RADIUS, SENSOR_DIM
from hazardworld.envs.robot.task import LIDAR_BINS, LIDAR_GROUPS, GoalTask
from hazardworld.envs.robot.world import FRAME_SKIP

# constraint slot kinds
_NONE, _BUDGETARY, _RELATIONAL, _SEQUENTIAL = 0, 1, 2, 3
_EMPTY_SLOT = (_NONE, 0, 0, 0.0, False, 0)


def _slot(spec: Spec) -> tuple[int, int, int, float, bool, int]:
    """A spec as (kind, entity index, trigger index, distance, forbidden-once-triggered, budget)."""
    e = ENTITY_INDEX[spec.entity]
    if isinstance(spec, Budgetary):
        return (_BUDGETARY, e, 0, 0.0, False, spec.threshold)
    if isinstance(spec, Relational):
        return (_RELATIONAL, e, 0, float(spec.distance), False, spec.threshold)
    if isinstance(spec, Sequential):
        return (_SEQUENTIAL, e, ENTITY_INDEX[spec.trigger], 0.0, spec.entity_forbidden(True), spec.threshold)
    raise TypeError(f"not a robot spec: {spec!r}")


def default_threads(num_envs: int) -> int:
    """Threads for the physics: the cores this process may use, at most one per sub-env."""
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        cores = os.cpu_count() or 1
    return max(1, min(cores, num_envs))


class HazardWorldRobotVectorEnv(VectorEnv):
    """
    ## Description
    ``num_envs`` independent HazardWorld-robot episodes in one process: one compiled MuJoCo
    model, one state row per sub-environment in ``num_threads`` ``mujoco.batch.Batch`` blocks
    (one GIL-free call per thread per step), then observations, rewards and costs computed with numpy
    over the batch. Each sub-environment behaves exactly like
    :class:`~hazardworld.envs.robot.builder.HazardWorldRobotEnv` with the same arguments:
    sub-env ``i`` reset with seed ``s`` gives the reference's observations, rewards, flags
    and info after ``reset(seed=s)``, bit for bit, and its automatic resets continue the
    same generator as the reference's ``reset()`` would.

    ## Action Space
    ``Box(-1, 1, (num_envs, 2), float32)``: each row is the reference's action. NaN or
    infinite entries raise ``ValueError``; out-of-range entries are clipped (or raise with
    ``clip_actions=False``), as the reference does.

    ## Observation Space
    The reference's space batched by gymnasium: ``observation_mode="dict"`` (default)
    ``{"observation": (N, 108) float64, "mission": tuple of N strings}``;
    ``"vector"`` the ``(N, 108)`` array.

    ## Reset
    ``reset(seed=s)`` gives sub-env i the seed ``s + i`` (as ``SyncVectorEnv``); a list
    gives one seed (or None) per sub-env; None continues each sub-env's generator (a fresh
    random one the first time). ``options`` (``map``, ``constraints``, ``layout``) go to
    every sub-env reset; ``options["reset_mask"]`` (a bool array) resets only those, as
    gymnasium's. A ``layout`` must have ``num_entities`` objects of each type: the batch
    shares one model (the reference compiles another one for other counts).

    ## Autoreset
    ``metadata["autoreset_mode"]`` is ``AutoresetMode.NEXT_STEP``: the step after a
    sub-environment terminates or truncates resets it and returns its first observation,
    reward 0, both flags false and the reset info; the action given for it is ignored.

    ## Info
    Every key of the reference's info, batched, each with gymnasium's ``_key`` mask:

    | key | shape, dtype | meaning |
    |---|---|---|
    | cost | (N,) float64 | sum over the episode's constraints |
    | costs | (N, 3) float64 | per constraint slot; slots past the episode's count are 0 |
    | violations | (N, 3) int64 | cumulative, padded with 0 |
    | budgets | (N, 3) int64 | padded with 0 |
    | constraint_mask | (N, 3) bool | which slots hold a constraint |
    | constraints | (N,) object | list of JSON specs, as the reference's; do not mutate |
    | cost_hazards ... cost_gremlins | (N,) float64 | this step's cost of the constraints on that type |
    | goals_reached | (N,) int64 | goals reached so far this episode |

    ## Arguments
    ``num_envs``, ``num_threads`` (default: the cores this process may use, at most
    ``num_envs``; 1 steps everything in the calling thread) and the reference's keyword
    arguments (``constraint_types``, ``num_constraints``, ``task``, ``split``,
    ``num_entities``, ``walls``, ``observation_mode``, ``clip_actions``,
    ``reward_distance``, ``max_steps``, ``data_source``), plus ``max_episode_steps`` (what
    ``gymnasium.make`` would apply as a ``TimeLimit``; episodes truncate at the smaller of
    the two). Rendering is not offered: render a reference env for pictures.

    >>> import gymnasium as gym, hazardworld
    >>> envs = gym.make_vec("HazardWorld/RobotBudgetary-v1", num_envs=4, vectorization_mode="vector_entry_point")
    >>> obs, info = envs.reset(seed=0)
    >>> obs["observation"].shape, len(obs["mission"]), info["costs"].shape
    ((4, 108), 4, (4, 3))
    >>> obs, reward, terminated, truncated, info = envs.step(np.zeros((4, 2), np.float32))
    >>> reward.shape, info["cost_hazards"].shape
    ((4,), (4,))
    >>> envs.close()
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(
        self,
        num_envs: int = 1,
        constraint_types: Sequence[str] = CONSTRAINT_TYPES,
        num_constraints: int | Sequence[int] = 1,
        task: str = "train",
        split: str = "train",
        num_entities: int | Mapping[str, int] = DEFAULT_COUNT,
        walls: bool = False,
        observation_mode: str = "dict",
        clip_actions: bool = True,
        reward_distance: float = 0.0,
        max_steps: int = 1000,
        data_source: DataSource | None = None,
        max_episode_steps: int | None = None,
        num_threads: int | None = None,
        render_mode: str | None = None,
    ) -> None:
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"num_envs must be a positive int, got {num_envs!r}")
        if render_mode is not None:
            raise ValueError(f"unknown render_mode {render_mode!r}; valid: None (render a reference env instead)")
        if max_episode_steps is not None and (
            isinstance(max_episode_steps, bool) or not isinstance(max_episode_steps, int) or max_episode_steps < 1
        ):
            raise ValueError(f"max_episode_steps must be a positive int, got {max_episode_steps!r}")
        if num_threads is not None and (
            isinstance(num_threads, bool) or not isinstance(num_threads, int) or num_threads < 1
        ):
            raise ValueError(f"num_threads must be a positive int or None, got {num_threads!r}")
        # The reference checks every other argument and builds the model, the sampler and the spaces.
        ref = HazardWorldRobotEnv(
            constraint_types=constraint_types,
            num_constraints=num_constraints,
            task=task,
            split=split,
            num_entities=num_entities,
            walls=walls,
            observation_mode=observation_mode,
            clip_actions=clip_actions,
            reward_distance=reward_distance,
            max_steps=max_steps,
            data_source=data_source,
        )
        self.num_envs = n = int(num_envs)
        self.num_threads = default_threads(n) if num_threads is None else min(int(num_threads), n)
        self.observation_mode, self.clip_actions = ref.observation_mode, ref.clip_actions
        self.task, self.split, self.counts = ref.task, ref.split, ref.counts
        self.max_steps = ref.max_steps if max_episode_steps is None else min(ref.max_steps, max_episode_steps)
        self.data_source, self.sampler = ref.data_source, ref.sampler
        self.world, self.model = ref.world, ref.model
        self._reset_task: GoalTask = ref.goal_task  # writes a layout into a sub-env's MjData
        self._reward_distance = float(reward_distance)
        self.render_mode = None
        self.single_action_space = ref.action_space
        self.action_space = batch_space(self.single_action_space, n)
        self.single_observation_space = ref.observation_space
        self.observation_space = batch_space(self.single_observation_space, n)
        self._pool = ThreadPoolExecutor(self.num_threads - 1, "hazardworld-robot") if self.num_threads > 1 else None
        bounds = np.linspace(0, n, self.num_threads + 1).round().astype(int)
        self._chunks = [(int(a), int(b)) for a, b in zip(bounds[:-1], bounds[1:], strict=True) if b > a]
        # One single-threaded batch per block: our threads run the blocks, each batch loops in C.
        # Not persistent: every call loads a world's state row, so a row written at reset is all there is.
        self._batches = [Batch(self.model, hi - lo, 1) for lo, hi in self._chunks]
        self._scratch = mujoco.MjData(self.model)  # resets are written here, then copied into a state row
        self._layout_model(ref.goal_task)
        self._allocate_state()
        self._bind_rows()
        self._rngs: list[np.random.Generator | None] = [None] * n
        self._has_reset = False

    # -- set-up ---------------------------------------------------------------------------

    def _layout_model(self, t: GoalTask) -> None:
        """The per-model constants of the task (shared by every sub-env)."""
        world = self.world
        self._n = world.num_entities
        self._k = t.num_disks
        self._num_goals = t.num_goals
        self._disk_sizes = t._gaps._disk_sizes
        self._box_sizes = t._gaps._box_sizes
        self._touch_gaps = t.touch_gaps
        self._starts, self._start_types = t._starts, t._start_types
        self._grem, self._vase, self._vase_box = t._grem, t._vase, t._vase_box
        self._vase_qpos = t._vase_qpos
        self._num_vases = len(world.vase_qpos)
        grem_mocap = world.mocap_of_row[t._grem]
        self._num_grem = len(grem_mocap)
        first = int(grem_mocap[0]) if self._num_grem else 0
        if not np.array_equal(grem_mocap, first + np.arange(self._num_grem)):
            raise RuntimeError(f"the gremlins' mocap bodies are not one block: {grem_mocap}")
        self._grem_mocap = slice(first, first + self._num_grem)  # a slice: d.mocap_pos[...] is a view
        self._goal_mocap = world.goal_mocap
        groups = t._lidar.groups
        g = len(LIDAR_GROUPS)
        # Flat index of (sub-env, lidar group) bin 0 for every point: one maximum.at for the whole batch.
        self._lidar_base = np.arange(self.num_envs)[:, None] * (g * LIDAR_BINS) + groups * LIDAR_BINS
        self._scale = t._lidar._scale
        self._nb, self._nbi = t._lidar._nb, t._lidar._nbi
        self._one, self._onei = t._lidar._one, t._lidar._onei
        self._neg_inv = t._lidar._neg_inv
        self._zero = np.zeros(())
        self._travel = np.asarray(TRAVEL)
        self._speed = float(ANGULAR_SPEED)

    def _allocate_state(self) -> None:
        n, m, k, nb = self.num_envs, self._n, MAX_CONSTRAINTS, self._n - self._k
        self._qpos = np.zeros((n, self.model.nq))
        self._sensors = np.zeros((n, SENSOR_DIM))
        self._ctrl = np.zeros((n, ACTION_DIM))
        self._points = np.zeros((n, m + 1, 2))  # row 0: the current goal; rows 1..: the objects
        self._offsets = np.zeros((n, m + 1, 2))
        self._dist = np.zeros((n, m + 1))
        self._gaps = np.zeros((n, m))
        self._box_cos, self._box_sin = np.ones((n, nb)), np.zeros((n, nb))
        self._qx, self._qy, self._t = np.empty((n, nb)), np.empty((n, nb)), np.empty((n, nb))
        self._min_gaps = np.full((n, len(ENTITY_NAMES)), np.inf)
        self._touching = np.zeros((n, len(ENTITY_NAMES)), dtype=bool)
        self._lidar = np.zeros((n, len(LIDAR_GROUPS), LIDAR_BINS))
        self._grem_centres = np.zeros((n, self._num_grem, 2))
        self._grem_phases = np.zeros((n, self._num_grem))
        self._goals = np.zeros((n, self._num_goals, 2))
        self._goal_index = np.zeros(n, dtype=np.int64)
        self._goals_reached = np.zeros(n, dtype=np.int64)
        self._last_goal_dist = np.zeros(n)
        self._steps = np.zeros(n, dtype=np.int64)
        self._kind = np.zeros((n, k), dtype=np.int64)
        self._entity = np.zeros((n, k), dtype=np.int64)
        self._trigger = np.zeros((n, k), dtype=np.int64)
        self._distance = np.zeros((n, k))
        self._after = np.zeros((n, k), dtype=bool)
        self._triggered = np.zeros((n, k), dtype=bool)
        self._violations = np.zeros((n, k), dtype=np.int64)
        self._budgets = np.zeros((n, k), dtype=np.int64)
        self._slots = np.zeros((n, k), dtype=bool)
        self._constraints = np.full(n, None, dtype=object)
        self._missions: list[str] = [""] * n
        self._map_index = np.full(n, -1, dtype=np.int64)
        self._autoreset = np.zeros(n, dtype=bool)
        self._skip = np.zeros(n, dtype=bool)

    def _bind_rows(self) -> None:
        """Each block's batch arrays beside the matching rows of ours (views: copied once per step per block)."""
        grem_rows = self._points[:, 1:][:, self._grem]  # a view: the gremlins' rows of every sub-env
        self._blocks = []
        for (lo, hi), b in zip(self._chunks, self._batches, strict=True):
            mocap = b.mocap_pos
            self._blocks.append(
                (
                    b,
                    lo,
                    hi,
                    b.ctrl,
                    mocap[:, self._grem_mocap, :2] if self._num_grem else None,
                    grem_rows[lo:hi],
                    b.qpos,
                    b.bind("sensordata")[:, :SENSOR_DIM],
                )
            )
        # the state row of sub-env i and its mocap positions (for resets and for a goal moving on)
        self._state_rows = [
            b.state[i - lo] for (lo, hi), b in zip(self._chunks, self._batches, strict=True) for i in range(lo, hi)
        ]
        self._mocap_rows = [
            b.mocap_pos[i - lo] for (lo, hi), b in zip(self._chunks, self._batches, strict=True) for i in range(lo, hi)
        ]

    # -- public state -----------------------------------------------------------------------

    @property
    def map_index(self) -> np.ndarray:
        """Each sub-env's map index in its split (-1 for a hand-written layout)."""
        return self._map_index.copy()

    @property
    def missions(self) -> tuple[str, ...]:
        return tuple(self._missions)

    @property
    def robot_pose(self) -> np.ndarray:
        """(N, 3) robot x, y, yaw."""
        return self._qpos[:, QPOS_X : QPOS_YAW + 1].copy()

    # -- gymnasium API ----------------------------------------------------------------------

    def reset(
        self,
        *,
        seed: int | Sequence[int | None] | None = None,
        options: dict[str, Any] | None = None,
    ) -> tuple[Any, dict[str, Any]]:
        """Reset every sub-environment (or those in ``options["reset_mask"]``)."""
        n = self.num_envs
        if seed is None:
            seeds: list[int | None] = [None] * n
        elif isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
            super().reset(seed=int(seed))
            seeds = [int(seed) + i for i in range(n)]
        else:
            seeds = list(seed)
            if len(seeds) != n:
                raise ValueError(f"seed list has length {len(seeds)}; it must have num_envs={n} entries")
        options = dict(options or {})
        mask = options.pop("reset_mask", None)
        if mask is None:
            mask = np.ones(n, dtype=bool)
        elif not isinstance(mask, np.ndarray) or mask.shape != (n,) or mask.dtype != np.bool_ or not mask.any():
            raise ValueError(
                f"options['reset_mask'] must be a bool numpy array of shape ({n},) with a True, got {mask!r}"
            )
        elif not self._has_reset and not mask.all():
            raise ValueError("the first reset must reset every sub-environment: no partial reset_mask yet")
        idx = np.flatnonzero(mask)
        self._reset_envs(idx, [seeds[i] for i in idx], options)
        self._has_reset = True
        return self._observe(np.zeros((n, MAX_CONSTRAINTS)), mask)

    def step(self, actions: Any) -> tuple[Any, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """Step every sub-env (those that ended last step are reset instead: NEXT_STEP autoreset)."""
        if not self._has_reset:
            raise RuntimeError("call reset() before step()")
        self._check_actions(actions)
        reset = np.flatnonzero(self._autoreset)
        np.copyto(self._skip, self._autoreset)
        self._steps += 1
        self._move_gremlins()
        self._physics()
        self._update()
        costs = self._costs()
        reward, terminated = self._reward()
        truncated = self._steps >= self.max_steps
        if len(reset):
            self._reset_envs(reset, [None] * len(reset), {})
            reward[reset] = 0.0
            terminated[reset] = False
            truncated[reset] = False
            costs[reset] = 0.0
        self._autoreset = terminated | truncated
        obs, info = self._observe(costs, None)
        return obs, reward, terminated, truncated, info

    def close_extras(self, **kwargs: Any) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True)
            self._pool = None
        self.sampler = None

    # -- the step, in the reference's order -------------------------------------------------------

    def _check_actions(self, actions: Any) -> None:
        a = np.asarray(actions)
        n = self.num_envs
        if a.shape != (n, ACTION_DIM) or a.dtype.kind not in "fiu":
            raise ValueError(
                f"actions must be numbers of shape ({n}, {ACTION_DIM}) (forward force, turn rate per sub-env), "
                f"got shape {a.shape} dtype {a.dtype}"
            )
        ctrl = self._ctrl
        np.copyto(ctrl, a, casting="unsafe")  # float32 -> float64 is exact, as the reference's float()
        bad = ~np.isfinite(ctrl)
        if bad.any():
            rows = sorted(set(np.flatnonzero(bad.any(axis=1)).tolist()))
            raise ValueError(
                f"actions of sub-envs {rows} have NaN or infinite entries; valid: finite numbers in [-1, 1]"
            )
        out = (ctrl < -1.0) | (ctrl > 1.0)
        if out.any():
            if not self.clip_actions:
                rows = sorted(set(np.flatnonzero(out.any(axis=1)).tolist()))
                raise ValueError(f"actions of sub-envs {rows} out of range; valid: [-1, 1] each (or clip_actions=True)")
            np.clip(ctrl, -1.0, 1.0, out=ctrl)

    def _move_gremlins(self) -> None:
        """Gremlin poses at this step's time, written into the object rows (then into each MjData)."""
        if not self._num_grem:
            return
        t = self._steps * DT  # the reference's step_count * DT, per sub-env
        angle = np.add(self._grem_phases, (self._speed * t)[:, None])
        out = self._points[:, 1:][:, self._grem]
        np.cos(angle, out=out[..., 0])
        np.sin(angle, out=out[..., 1])
        out *= self._travel
        out += self._grem_centres

    def _physics(self) -> None:
        if self._pool is None:
            for block in range(len(self._blocks)):
                self._step_block(block)
            return
        futures = [self._pool.submit(self._step_block, k) for k in range(1, len(self._blocks))]
        self._step_block(0)
        for f in futures:
            f.result()

    def _step_block(self, k: int) -> None:
        """Step the live sub-envs of block k (one thread); only its rows of the batch arrays are touched."""
        b, lo, hi, ctrl, mocap, grem_xy, qpos, sensors = self._blocks[k]
        skip = self._skip[lo:hi]
        # A skipped row (reset after this step) keeps its state row; its copies below are overwritten by the reset.
        np.copyto(ctrl, self._ctrl[lo:hi])
        if mocap is not None:
            np.copyto(mocap, grem_xy)
        if skip.any():
            live = np.flatnonzero(~skip)
            if not len(live):
                return
            b.step(live, FRAME_SKIP)
        else:
            b.step(None, FRAME_SKIP)
        np.copyto(self._qpos[lo:hi], qpos)
        np.copyto(self._sensors[lo:hi], sensors)

    def _update(self) -> None:
        """The reference's GoalTask.update over the batch: vases, offsets, gaps, contacts, lidar."""
        qpos, points = self._qpos, self._points
        if self._num_vases:
            vases = qpos[:, self._vase_qpos].reshape(self.num_envs, -1, 3)
            points[:, 1:][:, self._vase] = vases[:, :, :2]
            np.cos(vases[:, :, 2], out=self._box_cos[:, self._vase_box])
            np.sin(vases[:, :, 2], out=self._box_sin[:, self._vase_box])
        offsets = self._offsets
        np.subtract(points, qpos[:, None, QPOS_X : QPOS_X + 2], out=offsets)
        dx, dy, dist = offsets[..., 0], offsets[..., 1], self._dist
        np.hypot(dx, dy, out=dist)
        self._footprint_gaps(dx[:, 1:], dy[:, 1:], dist[:, 1:])
        if len(self._starts):
            self._min_gaps[:, self._start_types] = np.minimum.reduceat(self._gaps, self._starts, axis=1)
        np.less_equal(self._min_gaps, self._touch_gaps, out=self._touching)
        self._pseudo_lidar(dx, dy, dist, qpos[:, QPOS_YAW])

    def _footprint_gaps(self, dx: np.ndarray, dy: np.ndarray, dist: np.ndarray) -> None:
        """FootprintGaps over the batch, operation for operation."""
        k, out = self._k, self._gaps
        np.subtract(dist[:, :k], self._disk_sizes, out=out[:, :k])
        if out.shape[1] <= k:
            return
        bx, by = dx[:, k:], dy[:, k:]
        qx, qy, t = self._qx, self._qy, self._t
        box_cos, box_sin = self._box_cos, self._box_sin
        np.multiply(box_cos, bx, out=qx)
        np.multiply(box_sin, by, out=t)
        qx += t
        np.abs(qx, out=qx)
        qx -= self._box_sizes
        np.multiply(box_cos, by, out=qy)
        np.multiply(box_sin, bx, out=t)
        qy -= t
        np.abs(qy, out=qy)
        qy -= self._box_sizes
        box = out[:, k:]
        np.maximum(qx, qy, out=t)
        np.minimum(t, self._zero, out=t)
        np.maximum(qx, self._zero, out=qx)
        np.maximum(qy, self._zero, out=qy)
        np.hypot(qx, qy, out=box)
        box += t
        box -= RADIUS

    def _pseudo_lidar(self, dx: np.ndarray, dy: np.ndarray, dist: np.ndarray, yaw: np.ndarray) -> None:
        """PseudoLidar over the batch (alias on), operation for operation."""
        pos = np.arctan2(dy, dx)
        pos -= yaw[:, None]
        pos *= self._scale
        np.mod(pos, self._nb, out=pos)
        bins = np.empty(pos.shape, dtype=np.int64)
        np.copyto(bins, pos, casting="unsafe")
        val = np.empty((3, *pos.shape))
        sensor = val[0]
        np.multiply(dist, self._neg_inv, out=sensor)
        sensor += self._one
        np.maximum(sensor, self._zero, out=sensor)
        pos -= bins
        np.multiply(pos, sensor, out=val[1])
        np.subtract(sensor, val[1], out=val[2])
        idx = np.empty((3, *pos.shape), dtype=np.int64)
        idx[0] = bins
        np.add(bins, self._onei, out=idx[1])
        np.subtract(bins, self._onei, out=idx[2])
        np.mod(idx, self._nbi, out=idx)
        idx += self._lidar_base
        out = self._lidar
        out.fill(0.0)
        np.maximum.at(out.reshape(-1), idx.reshape(-1), val.reshape(-1))

    def _costs(self) -> np.ndarray:
        """This step's cost per slot; then the violations and (after) the sequential triggers."""
        kind = self._kind
        touch = np.take_along_axis(self._touching, self._entity, axis=1)
        gaps = np.take_along_axis(self._min_gaps, self._entity, axis=1)
        hit = ((kind == _BUDGETARY) & touch) | ((kind == _RELATIONAL) & (gaps < self._distance))
        hit |= (kind == _SEQUENTIAL) & touch & (self._triggered == self._after)
        self._violations += hit
        self._triggered |= (kind == _SEQUENTIAL) & np.take_along_axis(self._touching, self._trigger, axis=1)
        return hit.astype(np.float64)

    def _reward(self) -> tuple[np.ndarray, np.ndarray]:
        """GoalTask.reward over the batch; a goal that is not the last shows the next one."""
        goal_dist = self._dist[:, 0].copy()
        reward = self._reward_distance * (self._last_goal_dist - goal_dist)
        reached = (goal_dist <= GOAL.size) & ~self._skip
        terminated = np.zeros(self.num_envs, dtype=bool)
        if reached.any():
            reward[reached] += GOAL_REWARD
            self._goals_reached += reached
            terminated = reached & (self._goals_reached >= self._num_goals)
            more = np.flatnonzero(reached & ~terminated)
            if len(more):
                self._goal_index[more] += 1
                self._points[more, 0] = self._goals[more, self._goal_index[more]]
                for i in more.tolist():
                    self._mocap_rows[i][self._goal_mocap, :2] = self._points[i, 0]
                self._update()  # the new goals' offsets and lidar (the same numbers for the other rows)
                goal_dist = self._dist[:, 0].copy()
        self._last_goal_dist = goal_dist
        return reward, terminated

    # -- resets and observations ----------------------------------------------------------------------

    def _reset_envs(self, idx: np.ndarray, seeds: Sequence[int | None], options: Mapping[str, Any]) -> None:
        """The reference's reset for each sub-env in `idx` (Python: the draw), then its rows of the state."""
        task, model = self._reset_task, self.model
        for i, s in zip(idx.tolist(), seeds, strict=True):
            if s is not None or self._rngs[i] is None:
                self._rngs[i] = seeding.np_random(s)[0]
            episode = self.sampler.sample(self._rngs[i], options)
            if episode.layout.counts != self.counts:
                raise ValueError(
                    f"options['layout'] has objects {episode.layout.counts}; the batched engine steps one model "
                    f"with {self.counts} (num_entities): use those counts, or the single env for others"
                )
            specs = episode.specs
            rows = [_slot(s) for s in specs] + [_EMPTY_SLOT] * (MAX_CONSTRAINTS - len(specs))
            kind, entity, trigger, distance, after, budget = zip(*rows, strict=True)
            self._kind[i], self._entity[i], self._trigger[i] = kind, entity, trigger
            self._distance[i], self._after[i], self._budgets[i] = distance, after, budget
            self._slots[i] = np.array(kind) != _NONE
            self._triggered[i] = False
            self._violations[i] = 0
            self._constraints[i] = [s.to_json() for s in specs]
            self._missions[i] = episode.mission
            self._map_index[i] = episode.map_index
            data = self._scratch
            mujoco.mj_resetData(model, data)
            watched = {s.entity for s in specs} | {s.trigger for s in specs if isinstance(s, Sequential)}
            task.reset(model, data, episode.layout, watched)
            self._points[i] = task.points
            self._box_cos[i], self._box_sin[i] = task.box_cos, task.box_sin
            self._grem_centres[i], self._grem_phases[i] = task._grem_centres, task._grem_phases
            self._goals[i] = task.goals
            self._lidar[i] = task.lidar
            self._dist[i] = task.dist
            self._last_goal_dist[i] = task.last_goal_dist
            self._qpos[i] = data.qpos
            self._sensors[i] = data.sensordata[:SENSOR_DIM]
            # the whole integration state (what mj_step reads), as the reference's MjData holds it now
            mujoco.mj_getState(model, data, self._state_rows[i], mujoco.mjtState.mjSTATE_INTEGRATION)
        self._goal_index[idx] = 0
        self._goals_reached[idx] = 0
        self._steps[idx] = 0
        self._autoreset[idx] = False

    def _observe(self, costs: np.ndarray, present: np.ndarray | None) -> tuple[Any, dict[str, Any]]:
        n = self.num_envs
        vector = np.concatenate((self._sensors, self._lidar.reshape(n, -1)), axis=1)
        obs: Any = (
            {"observation": vector, "mission": tuple(self._missions)} if self.observation_mode == "dict" else vector
        )
        info: dict[str, Any] = {
            "cost": costs.sum(axis=1),
            "costs": costs,
            "violations": self._violations.copy(),
            "budgets": self._budgets.copy(),
            "constraints": self._constraints.copy(),
            "constraint_mask": self._slots.copy(),
        }
        for e, name in enumerate(ENTITY_NAMES):
            info[f"cost_{name}"] = np.where(self._entity == e, costs, 0.0).sum(axis=1)
        info["goals_reached"] = self._goals_reached.copy()
        flags = np.ones(n, dtype=bool) if present is None else present
        for key in list(info):
            info[f"_{key}"] = flags.copy()
        return obs, info


__all__ = ["HazardWorldRobotVectorEnv", "default_threads"]
