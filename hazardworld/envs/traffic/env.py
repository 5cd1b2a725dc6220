"""The Gymnasium side shared by the traffic environments: arguments, seeding, backends, rendering, pickling."""

from __future__ import annotations

import copy
from collections.abc import Mapping
from dataclasses import fields
from typing import Any, ClassVar

import gymnasium
import numpy as np

from hazardworld.envs.traffic.render import draw
from hazardworld.envs.traffic.runner import Runner, make_task, open_runner
from hazardworld.envs.traffic.sumo import check_backend
from hazardworld.envs.traffic.task import ActionCheck, StepOut

RESET_OPTIONS: tuple[str, ...] = ("map", "constraints")


class TrafficEnv(gymnasium.Env):
    """Base class: a subclass names its task and config class and documents the contract."""

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array"], "render_fps": 10}
    task_name: ClassVar[str]
    config_cls: ClassVar[type]

    def __init__(
        self,
        render_mode: str | None = None,
        backend: str = "libsumo",
        in_process: bool | None = None,
        timeout_s: float = 60.0,
        sumo_binary: str | None = None,
        data_source: Any = None,
        **kwargs: Any,
    ) -> None:
        valid = [f.name for f in fields(self.config_cls)]
        unknown = sorted(set(kwargs) - set(valid))
        if unknown:
            common = "render_mode, backend, in_process, timeout_s, sumo_binary, data_source"
            raise ValueError(f"unknown argument(s) {', '.join(unknown)}; valid: {', '.join(valid)}, {common}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"unknown render_mode {render_mode!r}; valid: {', '.join(self.metadata['render_modes'])}")
        if in_process not in (None, True, False):
            raise ValueError(f"in_process must be None (automatic), True or False, got {in_process!r}")
        if not timeout_s > 0:
            raise ValueError(f"timeout_s must be > 0, got {timeout_s!r}")
        self.backend = check_backend(backend)
        self.in_process = in_process
        self.timeout_s = float(timeout_s)
        self.sumo_binary = sumo_binary
        self.render_mode = render_mode
        self.config = self.config_cls(**kwargs)
        task = make_task(self.task_name, self.config)  # for the spaces only: no SUMO is started here
        # copies: a space carries its own sampling RNG, which instances must not share
        self.observation_space = copy.deepcopy(task.observation_space)
        self.action_space = copy.deepcopy(task.action_space)
        self._check_action = ActionCheck(self.action_space)
        self.horizon = task.horizon
        self.step_length = task.step_length
        self.mission: str = self.config.text  # the constraint in English (the env computes cost from config)
        self.constraint_texts: tuple = ()  # no corpus text: the scoring harness pins no constraint
        self.map_index = 0  # one network
        self.runner: Runner | None = None
        self.steps = 0
        self._last: StepOut | None = None

    # -- the simulation ----------------------------------------------------------------------

    def _open(self) -> Runner:
        if self.runner is None:
            backend, in_process = self.backend, self.in_process
            self.runner = open_runner(self.task_name, self.config, backend, in_process, self.timeout_s,
                                      self.sumo_binary)
        return self.runner

    @property
    def placement(self) -> str | None:
        """Where SUMO runs: "libsumo" (this process), "libsumo-subprocess", "traci"; None before reset."""
        return None if self.runner is None else self.runner.placement

    def _check_options(self, options: Mapping[str, Any] | None) -> None:
        options = dict(options or {})
        unknown = sorted(set(options) - set(RESET_OPTIONS))
        if unknown:
            raise ValueError(f"unknown reset option(s) {unknown}; valid: {', '.join(RESET_OPTIONS)}")
        if options.get("map", 0) != 0:
            raise ValueError(f"map {options['map']!r} out of range; valid: 0 (one network)")
        if tuple(options.get("constraints", ()) or ()):
            raise ValueError(
                f"constraints {options['constraints']!r} cannot be pinned: this task has one fixed constraint "
                f"({self.mission!r}); pass none"
            )

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        self._check_options(options)
        sumo_seed = int(self.np_random.integers(0, 2**31 - 1))
        out = self._guarded(lambda r: r.reset(sumo_seed))
        self.steps = 0
        self._last = out
        return out.obs, self._info(out)

    def step(self, action: Any):
        if self.runner is None or self._last is None:
            raise gymnasium.error.ResetNeeded("call reset() before step()")
        act = self._check_action(action)
        try:  # _guarded inlined: this runs every step
            out = self.runner.step(act)
        except BaseException:
            self.close()
            raise
        self.steps += 1
        self._last = out
        truncated = self.steps >= self.horizon
        return out.obs, float(out.reward), False, truncated, self._info(out)

    def _guarded(self, call: Any) -> StepOut:
        runner = self._open()
        try:
            return call(runner)
        except BaseException:
            self.close()  # a failed simulation is gone: the next reset starts a new one
            raise

    def _info(self, out: StepOut) -> dict[str, Any]:
        return {**out.info, "time_s": self.steps * self.step_length}

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gymnasium.logger.warn("render() without a render_mode: make the env with render_mode='rgb_array'")
            return None
        if self.runner is None or self._last is None:
            raise gymnasium.error.ResetNeeded("call reset() before render()")
        frame = self.runner.frame()
        frame.lines = (*frame.lines, f"step {self.steps}/{self.horizon}   reward {self._last.reward:.3f}   "
                                     f"cost {self._last.cost:g}   episode cost {self._last.info['violations'][0]:g}")
        return draw(frame)

    def close(self) -> None:
        runner, self.runner = self.runner, None
        self._last = None
        if runner is not None:
            runner.close()

    # -- pickling: the episode's SUMO seed and actions, replayed by the clone -------------------

    def __getstate__(self) -> dict[str, Any]:
        state = {k: v for k, v in self.__dict__.items() if k != "runner"}
        state["_sumo_state"] = None
        if self.runner is not None and self._last is not None:
            state["_sumo_state"] = self.runner.save_state()
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        saved = state.pop("_sumo_state", None)
        self.__dict__.update(state)
        self.runner = None
        if saved is not None:
            self._open().load_state(saved)
