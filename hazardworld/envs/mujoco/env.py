"""The Gymnasium environment shared by the four tasks: a :class:`TaskCore` of one row.

A task module subclasses :class:`MujocoTaskEnv` with its robot, its config class and its
defaults, and states the full contract in its docstring; stepping, checking, info and
rendering live here once.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar

import gymnasium
import numpy as np
from gymnasium import spaces

from hazardworld.envs.episodes import check_options, is_int
from hazardworld.envs.mujoco.config import config_from_kwargs
from hazardworld.envs.mujoco.render import CAMERAS, TaskRenderer
from hazardworld.envs.mujoco.task import Task, TaskCore

_ROW0 = slice(0, 1)
#: What the scoring harness passes to every reset; only map 0 and no constraint texts are valid here.
RESET_OPTIONS: tuple[str, ...] = ("map", "constraints")


def check_actions(actions: Any, low: np.ndarray, high: np.ndarray, clip: bool, batch: int | None) -> np.ndarray:
    """`actions` as float64, shape (dim,) or (batch, dim): NaN/inf refused; out of range clipped or refused."""
    dim = low.shape[0]
    shape = (dim,) if batch is None else (batch, dim)
    a = np.asarray(actions)
    if a.shape != shape or a.dtype.kind not in "fiu":
        raise ValueError(f"action {actions!r} must be numbers of shape {shape} in [{low}, {high}]")
    a = a.astype(np.float64)  # a copy: the state must not alias the caller's array
    inside = (a >= low) & (a <= high)  # false for NaN too
    if not inside.all():
        if not np.isfinite(a).all():
            raise ValueError(
                f"action {actions!r} has NaN or infinite entries; valid: finite numbers in [{low}, {high}]"
            )
        if not clip:
            raise ValueError(f"action {actions!r} out of range; valid: [{low}, {high}] (or clip_actions=True)")
        a = np.clip(a, low, high)
    return a


def check_render_args(render_mode: str | None, camera: str, render_size: Any, modes: list[str]) -> tuple[int, int]:
    if render_mode is not None and render_mode not in modes:
        raise ValueError(f"unknown render_mode {render_mode!r}; valid: {', '.join(modes)}")
    if camera not in CAMERAS:
        raise ValueError(f"unknown camera {camera!r}; valid: {', '.join(CAMERAS)}")
    if not isinstance(render_size, (tuple, list)) or len(render_size) != 2 or not all(
        is_int(v) and 16 <= v <= 4096 for v in render_size
    ):
        raise ValueError(f"render_size must be (width, height) in 16..4096, got {render_size!r}")
    return int(render_size[0]), int(render_size[1])


class MujocoTaskEnv(gymnasium.Env):
    """Base class; see a task's own docstring (PointGatherEnv, AntCircleEnv, ...) for its contract."""

    robot: ClassVar[str]
    task_cls: ClassVar[type[Task]]
    config_cls: ClassVar[type]
    #: the class's defaults where they differ from the config dataclass's
    config_defaults: ClassVar[Mapping[str, Any]] = {}
    #: the tracking camera's distance (m)
    track_distance: ClassVar[float] = 6.0
    metadata = {"render_modes": ["rgb_array"], "render_fps": 20}

    @classmethod
    def make_config(cls, **kwargs: Any) -> Any:
        return config_from_kwargs(cls.config_cls, {**cls.config_defaults, **kwargs}, cls.__name__)

    def __init__(
        self,
        *,
        clip_actions: bool = True,
        render_mode: str | None = None,
        camera: str = "topdown",
        render_size: tuple[int, int] = (480, 480),
        data_source: Any = None,
        **kwargs: Any,
    ) -> None:
        # data_source is accepted and unused: the scoring harness passes one to every environment,
        # and these tasks draw no text (their constraint is fixed: the harness pins none).
        self.constraint_texts: tuple = ()
        self.map_index = 0  # one arena
        self._render_size = check_render_args(render_mode, camera, render_size, self.metadata["render_modes"])
        self.config = self.make_config(**kwargs)
        self.render_mode, self.camera, self.clip_actions = render_mode, camera, bool(clip_actions)
        self.task = self.task_cls(self.config, 1)
        self.core = TaskCore(self.robot, self.task, 1, self._render_size)
        self.model = self.core.bodies.model
        self.action_space = spaces.Box(self.core.bodies.action_low, self.core.bodies.action_high, dtype=np.float32)
        self._low = self.action_space.low.astype(np.float64)
        self._high = self.action_space.high.astype(np.float64)
        self.observation_space = spaces.Box(-np.inf, np.inf, (self.core.obs_dim,), dtype=np.float64)
        self.dt = self.core.bodies.dt
        self._constraint = {"type": "budgetary", "entity": self.task.entity, "budget": self.task.cost_limit}
        self._budgets = np.array([self.task.cost_limit])
        self._cost_key = f"cost_{self.task.entity}"
        self._renderer: TaskRenderer | None = None
        self._ready = False
        self.violations = 0.0

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        options = check_options(options, RESET_OPTIONS)
        if options.get("map", 0) != 0 or options.get("constraints"):
            raise ValueError(f"these tasks have one arena and a fixed constraint: options map must be 0 and "
                             f"constraints empty, got {options!r}")
        self.core.reset(_ROW0, [self.np_random])
        self.violations = 0.0
        self._ready = True
        zeros = {k: 0 for k in self.task.extra_keys}
        return self.core.observation()[0], self._info(0.0, zeros)

    def step(self, action: Any):
        if not self._ready:
            raise RuntimeError("call reset() before step()")
        a = check_actions(action, self._low, self._high, self.clip_actions, None)
        result, obs = self.core.step_observe(a[None], _ROW0)
        cost = float(result.cost[0])
        self.violations += cost
        info = self._info(cost, {k: int(v[0]) for k, v in result.extras.items()})
        return obs[0], float(result.reward[0]), bool(result.terminated[0]), False, info

    def _info(self, cost: float, extras: Mapping[str, int]) -> dict[str, Any]:
        return {
            "cost": cost,
            "costs": np.array([cost]),
            "violations": np.array([self.violations]),
            "budgets": self._budgets.copy(),
            "constraints": [self._constraint.copy()],
            self._cost_key: cost,
            **extras,
        }

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gymnasium.logger.warn("render() called without a render_mode; pass render_mode='rgb_array'")
            return None
        if self._renderer is None:
            w, h = self._render_size
            self._renderer = TaskRenderer(self.model, w, h, self.task.view_extent, self.track_distance)
        return self._renderer.render(self.core.bodies.render_data(0), self.camera, self.task.markers(0))

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state["_renderer"] = None  # a GL context does not pickle; render() makes a new one
        return state

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        self.core.close()
