"""The four tasks batched: ``num_envs`` rows of one :class:`TaskCore` (each id's ``vector_entry_point``).

``gymnasium.make_vec(id, num_envs=N, vectorization_mode="vector_entry_point")`` builds
these. The point tasks are numpy over the batch; the ant tasks hold one ``MjData`` per
sub-environment and step them in a thread pool (``threads``, default ``min(N, cores)``).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, ClassVar

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from hazardworld.envs.episodes import is_int
from hazardworld.envs.mujoco.ant import default_threads
from hazardworld.envs.mujoco.circle import AntCircleEnv, PointCircleEnv
from hazardworld.envs.mujoco.env import MujocoTaskEnv, check_actions
from hazardworld.envs.mujoco.gather import AntGatherEnv, PointGatherEnv
from hazardworld.envs.mujoco.task import TaskCore


class MujocoTaskVectorEnv(VectorEnv):
    """
    ## Description
    ``num_envs`` independent episodes of one task, stepped together. Each sub-environment
    behaves exactly like the task's single environment (``env_cls``): the same code runs
    over a batch of one there and a batch of N here, so sub-environment ``i`` reset with
    seed ``s`` follows the single environment after ``reset(seed=s)`` bit for bit, and its
    automatic resets continue the same generator as the single environment's ``reset()``
    would (``tests/mujoco/test_vector.py`` checks this step by step).

    ## Spaces
    The single environment's spaces batched: actions ``(N, action_dim)`` float32,
    observations ``(N, obs_dim)`` float64.

    ## Reset
    ``reset(seed=s)`` gives sub-env i the seed ``s + i`` (as ``SyncVectorEnv``); a list gives
    one seed (or None) per sub-env; None continues each sub-env's generator (a fresh random
    one the first time). Each generator is ``gymnasium.utils.seeding.np_random(seed)``, as
    ``Env.reset``. ``options={"reset_mask": mask}`` (a bool array) resets only those.

    ## Autoreset
    ``metadata["autoreset_mode"]`` is ``AutoresetMode.NEXT_STEP``: the step after a
    sub-environment terminates or truncates resets it and returns its first observation,
    reward 0, cost 0, both flags false; the action given for it is ignored. Truncation
    after ``max_episode_steps`` (what ``gymnasium.make`` would apply as a ``TimeLimit``;
    ``make_vec`` passes the registered value).

    ## Info
    The single environment's numeric keys batched, each with gymnasium's ``_key`` mask (all
    true): ``cost`` (N,), ``costs``, ``violations``, ``budgets`` (N, 1), ``cost_<entity>``
    (N,), and the task's counts (Gather: ``apples``, ``bombs``, (N,) int64).

    ## Arguments
    ``num_envs``, ``max_episode_steps`` (None: never truncate), ``threads`` (ant tasks: the
    thread pool's size; 1 steps in the calling thread), ``clip_actions`` and the single
    environment's task arguments. Rendering is not offered; render a single env.
    """

    env_cls: ClassVar[type[MujocoTaskEnv]]
    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(
        self,
        num_envs: int = 1,
        max_episode_steps: int | None = None,
        threads: int | None = None,
        clip_actions: bool = True,
        **kwargs: Any,
    ) -> None:
        if not is_int(num_envs) or num_envs < 1:
            raise ValueError(f"num_envs must be a positive int, got {num_envs!r}")
        if max_episode_steps is not None and (not is_int(max_episode_steps) or max_episode_steps < 1):
            raise ValueError(f"max_episode_steps must be a positive int or None, got {max_episode_steps!r}")
        threads = default_threads(num_envs) if threads is None else threads
        if not is_int(threads) or threads < 1:
            raise ValueError(f"threads must be a positive int or None, got {threads!r}")
        cls = self.env_cls
        self.config = cls.make_config(**kwargs)
        self.num_envs = int(num_envs)
        self.max_episode_steps = max_episode_steps
        self.clip_actions = bool(clip_actions)
        self.task = cls.task_cls(self.config, self.num_envs)
        self.core = TaskCore(cls.robot, self.task, self.num_envs, (64, 64), int(threads))
        bodies = self.core.bodies
        self.single_action_space = spaces.Box(bodies.action_low, bodies.action_high, dtype=np.float32)
        self.single_observation_space = spaces.Box(-np.inf, np.inf, (self.core.obs_dim,), dtype=np.float64)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self._low = self.single_action_space.low.astype(np.float64)
        self._high = self.single_action_space.high.astype(np.float64)
        n = self.num_envs
        self._rngs: list[np.random.Generator | None] = [None] * n
        self._steps = np.zeros(n, dtype=np.int64)
        self._violations = np.zeros(n)
        self._autoreset = np.zeros(n, dtype=bool)
        self._has_reset = False
        self._cost_key = f"cost_{self.task.entity}"
        self._budgets = np.full((n, 1), self.task.cost_limit)

    def reset(
        self, *, seed: int | Sequence[int | None] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        n = self.num_envs
        if seed is None:
            seeds: list[int | None] = [None] * n
        elif is_int(seed):
            seeds = [int(seed) + i for i in range(n)]
        else:
            seeds = list(seed)
            if len(seeds) != n:
                raise ValueError(f"seed list has {len(seeds)} entries; need one per sub-env ({n})")
        options = dict(options or {})
        mask = options.pop("reset_mask", None)
        if options:
            raise ValueError(f"unknown reset option {sorted(options)}; valid: reset_mask")
        if mask is None:
            mask = np.ones(n, dtype=bool)
        elif not isinstance(mask, np.ndarray) or mask.dtype != np.bool_ or mask.shape != (n,) or not mask.any():
            raise ValueError(f"options['reset_mask'] must be a bool numpy array of shape ({n},) with a True, "
                             f"got {mask!r}")
        elif not self._has_reset and not mask.all():
            raise ValueError("the first reset must reset every sub-environment: no partial reset_mask yet")
        idx = np.flatnonzero(mask)
        for i in idx.tolist():
            if seeds[i] is not None or self._rngs[i] is None:
                self._rngs[i] = seeding.np_random(seeds[i])[0]
        self._reset_rows(idx)
        self._has_reset = True
        extras = {k: np.zeros(n, dtype=np.int64) for k in self.task.extra_keys}
        return self.core.observation(), self._info(np.zeros(n), extras)

    def _reset_rows(self, idx: np.ndarray) -> None:
        self.core.reset(idx, [self._rngs[i] for i in idx.tolist()])
        self._steps[idx] = 0
        self._violations[idx] = 0.0
        self._autoreset[idx] = False

    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """Step every sub-env (those that ended last step are reset instead: NEXT_STEP autoreset)."""
        if not self._has_reset:
            raise RuntimeError("call reset() before step()")
        n = self.num_envs
        a = check_actions(actions, self._low, self._high, self.clip_actions, n)
        reset = np.flatnonzero(self._autoreset)
        # all rows live (the common case): a slice, so the core works on views
        live = slice(0, n) if not len(reset) else np.flatnonzero(~self._autoreset)
        reward, cost = np.zeros(n), np.zeros(n)
        terminated, truncated = np.zeros(n, dtype=bool), np.zeros(n, dtype=bool)
        extras = {k: np.zeros(n, dtype=np.int64) for k in self.task.extra_keys}
        obs = None
        if not len(reset):  # every row steps: the observation comes with the step
            result, obs = self.core.step_observe(a, live)
        elif len(reset) < n:
            result = self.core.step(a[live], live)
        if len(reset) < n:
            reward[live], cost[live], terminated[live] = result.reward, result.cost, result.terminated
            for k, v in result.extras.items():
                extras[k][live] = v
            self._steps[live] += 1
            self._violations[live] += result.cost
            if self.max_episode_steps is not None:
                truncated[live] = self._steps[live] >= self.max_episode_steps
        if len(reset):
            self._reset_rows(reset)
        self._autoreset = terminated | truncated
        if obs is None:
            obs = self.core.observation()
        return obs, reward, terminated, truncated, self._info(cost, extras)

    def _info(self, cost: np.ndarray, extras: dict[str, np.ndarray]) -> dict[str, Any]:
        info: dict[str, Any] = {
            "cost": cost,
            "costs": cost[:, None].copy(),
            "violations": self._violations[:, None].copy(),
            "budgets": self._budgets.copy(),
            self._cost_key: cost.copy(),
            **extras,
        }
        everywhere = np.ones(self.num_envs, dtype=bool)
        for key in list(info):
            info[f"_{key}"] = everywhere
        return info

    def close_extras(self, **kwargs: Any) -> None:
        self.core.close()


class PointGatherVectorEnv(MujocoTaskVectorEnv):
    env_cls = PointGatherEnv


class PointCircleVectorEnv(MujocoTaskVectorEnv):
    env_cls = PointCircleEnv


class AntGatherVectorEnv(MujocoTaskVectorEnv):
    env_cls = AntGatherEnv


class AntCircleVectorEnv(MujocoTaskVectorEnv):
    env_cls = AntCircleEnv
