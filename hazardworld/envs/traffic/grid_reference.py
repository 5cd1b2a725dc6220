"""The grid task's step as it was before the fast path (kept as the reference the fast path is tested against).

:class:`ReferenceGridTask` is :class:`~hazardworld.envs.traffic.grid.GridTask` with the
previous ``begin``, ``step``, ``_measure`` and ``_info``: one libsumo call per number, no shortcuts.
``tests/traffic/test_fast_path.py`` rolls both on the same seeds and actions and asks for
bit-identical observations, rewards, costs and infos; ``benchmarks/traffic.py
--reference`` times it beside the fast path.
"""

from __future__ import annotations

import math
import operator
from typing import Any

import numpy as np

from hazardworld.envs.traffic.grid import (
    _EPS,
    _INV_DIST,
    _INV_SPEED,
    _K,
    _RED_PHASE,
    DIRECTION,
    LIGHTS,
    OBS_DIM,
    SINCE_CHANGE,
    SPEED_LIMIT,
    YELLOW,
    GridTask,
)
from hazardworld.envs.traffic.task import StepOut


class ReferenceGridTask(GridTask):
    """The grid task computed the previous way (same results, slower)."""

    def begin(self, api: Any) -> StepOut:
        self._bind(api)
        self._reset_state()
        self._set_lights(api, range(len(LIGHTS)))
        obs, reward, info = self._measure()
        return StepOut(obs, 0.0, 0.0, self._info(info, 0.0, [0.0] * len(LIGHTS)))

    def step(self, api: Any, action: list[float]) -> StepOut:
        cfg, dt = self.config, self.step_length
        yellow, direction, elapsed, since = self.yellow, self.direction, self.yellow_elapsed, self.since_change
        changed = []
        for i in range(len(LIGHTS)):
            if yellow[i]:
                if elapsed[i] >= cfg.yellow_s - 1e-9:
                    yellow[i] = 0
                    since[i] = 0.0
                    changed.append(i)
            elif action[i] > 0:
                yellow[i] = 1
                elapsed[i] = 0.0
                direction[i] ^= 1
                since[i] = 0.0
                changed.append(i)
        if changed:
            self._set_lights(api, changed)
        self._step()
        limit = cfg.max_red_s + 1e-9
        light_costs = []
        for i in range(len(LIGHTS)):
            since[i] += dt
            if yellow[i]:
                elapsed[i] += dt
            # red: the light's phase (direction xor yellow) gives green to the other axis
            phase = direction[i] ^ yellow[i]
            runs = self.red_run[i]
            for a in range(4):
                runs[a] = runs[a] + dt if phase == _RED_PHASE[a] else 0.0
            light_costs.append(1.0 if max(runs) > limit else 0.0)
        cost = max(light_costs)
        self.violations += cost
        obs, reward, info = self._measure()
        return StepOut(obs, reward, cost, self._info(info, cost, light_costs))

    def _measure(self) -> tuple[np.ndarray, float, dict[str, Any]]:
        # This runs every step beside a ~40-80 us SUMO step, so it is written for speed: one C call per
        # number where SUMO has it (lane counts and mean speeds), unrolled loops, no comprehensions.
        pos, lane_ids, lane_mean = self._pos, self._lane_ids, self._lane_mean
        ids = self._ids()
        speeds = list(map(self._speed, ids))  # every vehicle's, for the reward; the nearest ones reuse them
        speed = dict(zip(ids, speeds, strict=True)).__getitem__
        vals = [0.0] * OBS_DIM
        for lane, slot, length, number, dens, mean, dens_scale in self._approach_plan:
            on = lane_ids(lane)
            if not on:
                continue
            vals[dens] = dens_scale * len(on)
            vals[mean] = lane_mean(lane) * _INV_SPEED
            v = on[-1]  # SUMO lists a lane's vehicles back to front: the last is the nearest to the light
            vals[slot] = speed(v) * _INV_SPEED
            vals[slot + _K] = (length - pos(v)) * _INV_DIST
            vals[slot + 2 * _K] = number
            if len(on) > 1:
                v = on[-2]
                vals[slot + 1] = speed(v) * _INV_SPEED
                vals[slot + 1 + _K] = (length - pos(v)) * _INV_DIST
                vals[slot + 1 + 2 * _K] = number
        lane_count = self._lane_count
        for lane, dens, mean, dens_scale in self._exit_plan:
            k = lane_count(lane)
            if k:
                vals[dens] = dens_scale * k
                vals[mean] = lane_mean(lane) * _INV_SPEED
        horizon_s = self.horizon * self.step_length
        for i in range(len(LIGHTS)):
            vals[SINCE_CHANGE.start + i] = self.since_change[i] / horizon_s
            vals[DIRECTION.start + i] = self.direction[i]
            vals[YELLOW.start + i] = self.yellow[i]
        n = len(speeds)
        reward = delay = 0.0
        if n:
            # ||v - t||^2 = sum v^2 - 2 t sum v + n t^2: two C-level sums instead of a Python loop
            target = self.config.target_velocity
            total, squares = sum(speeds), sum(map(operator.mul, speeds, speeds))
            max_cost = target * math.sqrt(n)
            dist = math.sqrt(max(squares - 2.0 * target * total + n * target * target, 0.0))
            reward = max(max_cost - dist, 0.0) / (max_cost + _EPS)
            delay = self.step_length * (n - total / SPEED_LIMIT)  # SUMO's speeds are >= 0 (no reversing here)
        return np.array(vals, dtype=np.float32), reward, {"min_delay": delay, "vehicles": n}

    def _info(self, info: dict[str, Any], cost: float, light_costs: list[float]) -> dict[str, Any]:
        return {
            "cost": cost,
            "costs": [cost],
            "violations": [self.violations],
            "budgets": [0],
            "constraints": [self._constraint],
            "light_costs": np.array(light_costs),
            "red_time": np.array(self.red_run),
            **info,
        }
