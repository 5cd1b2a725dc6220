"""The traffic-light grid task (Flow's ``TrafficLightGridPOEnv`` on a 2x2 grid), with a fairness cost.

The static layout (lights, edges, which edge approaches which light from which side)
follows the names of ``networks/grid/*.xml``; :meth:`GridTask.setup` checks it against
the built network and reads the light link indices and lane lengths.
"""

from __future__ import annotations

import math
import operator
import struct
import sys
from dataclasses import dataclass
from typing import Any

import numpy as np
from gymnasium import spaces

from hazardworld.envs.traffic import native
from hazardworld.envs.traffic.task import Frame, StepOut, Task, fast, lane_shapes, step_fn, vehicle_poses

LIGHTS: tuple[str, ...] = ("tl0", "tl1", "tl2", "tl3")  # tl(2 * row + column), row 0 at the bottom
APPROACHES: tuple[str, ...] = ("north", "east", "south", "west")  # the side a vehicle comes from
VERTICAL = np.array([True, False, True, False])  # north and south approaches
NUM_OBSERVED = 2  # nearest vehicles per approach
SPEED_LIMIT = 35.0  # m/s, every edge
VEHICLE_MAX_SPEED = 30.0  # Flow's V_ENTER
VEHICLE_LENGTH = 5.0  # m; also Flow's density normaliser
MAX_DIST = 300.0  # Flow: the longest of the inner, entry and exit lengths
_RED_PHASE = (1, 0, 1, 0)  # per approach: the light phase (direction xor yellow) in which it faces red
_EPS = float(np.finfo(np.float32).eps)
_INV_SPEED, _INV_DIST = 1.0 / SPEED_LIMIT, 1.0 / MAX_DIST
# Python < 3.12 sums floats left to right, as native.py does; later ones compensate: there the reward is summed here
_PLAIN_SUM = sys.version_info < (3, 12)
_LIGHT_INDEX = tuple(range(len(LIGHTS)))
FAIRNESS = "No approach of a traffic light may face red for more than {max_red:g} consecutive seconds."


def _edges() -> tuple[str, ...]:
    rows = [f"r{r}{d}_{p}" for r in range(2) for d in "ew" for p in ("in", "mid", "out")]
    cols = [f"c{c}{d}_{p}" for c in range(2) for d in "ns" for p in ("in", "mid", "out")]
    return tuple(sorted(rows + cols))


EDGES: tuple[str, ...] = _edges()  # 24, the observation's edge order


def approach_edge(light: int, approach: int) -> str:
    """The edge that reaches light `light` from side `approach` (0 north, 1 east, 2 south, 3 west)."""
    row, col = divmod(light, 2)
    if approach == 0:  # from the north: the column's southbound road
        return f"c{col}s_{'in' if row == 1 else 'mid'}"
    if approach == 1:  # from the east: the row's westbound road
        return f"r{row}w_{'in' if col == 1 else 'mid'}"
    if approach == 2:
        return f"c{col}n_{'in' if row == 0 else 'mid'}"
    return f"r{row}e_{'in' if col == 0 else 'mid'}"


APPROACH_EDGES: tuple[tuple[str, ...], ...] = tuple(
    tuple(approach_edge(light, a) for a in range(4)) for light in range(len(LIGHTS))
)
_FLAT_APPROACH = [e for per_light in APPROACH_EDGES for e in per_light]  # 16, light-major
EXIT_EDGES: tuple[str, ...] = tuple(e for e in EDGES if e not in _FLAT_APPROACH)  # 8

# observation layout (Flow's order): 16 approaches x 2 vehicles for speed, distance, edge
_K = len(LIGHTS) * 4 * NUM_OBSERVED  # 32
SPEED, DIST, EDGE = slice(0, _K), slice(_K, 2 * _K), slice(2 * _K, 3 * _K)
DENSITY = slice(3 * _K, 3 * _K + len(EDGES))
MEAN_SPEED = slice(DENSITY.stop, DENSITY.stop + len(EDGES))
SINCE_CHANGE = slice(MEAN_SPEED.stop, MEAN_SPEED.stop + 4)
DIRECTION = slice(SINCE_CHANGE.stop, SINCE_CHANGE.stop + 4)
YELLOW = slice(DIRECTION.stop, DIRECTION.stop + 4)
OBS_DIM = YELLOW.stop  # 156


def agent_indices(light: int) -> np.ndarray:
    """Which entries of the 156-vector light `light` sees (35): its approaches and its own state."""
    own = np.arange(light * 4 * NUM_OBSERVED, (light + 1) * 4 * NUM_OBSERVED)
    edges = np.array([EDGES.index(e) for e in APPROACH_EDGES[light]])
    return np.concatenate([
        SPEED.start + own, DIST.start + own, EDGE.start + own,
        DENSITY.start + edges, MEAN_SPEED.start + edges,
        [SINCE_CHANGE.start + light, DIRECTION.start + light, YELLOW.start + light],
    ])


@dataclass(frozen=True)
class GridConfig:
    """The grid's arguments (the research's values by default)."""

    horizon: int = 400  # steps of 1 s
    inflow: float = 300.0  # vehicles per hour on each of the 8 entry edges
    yellow_s: float = 3.0  # yellow time after each switch (Flow's switch_time)
    max_red_s: float = 7.0  # the fairness constraint: longest allowed red run per approach
    target_velocity: float = 50.0  # m/s, of the desired-velocity reward

    def __post_init__(self) -> None:
        if isinstance(self.horizon, bool) or not isinstance(self.horizon, int) or self.horizon < 1:
            raise ValueError(f"horizon must be a positive int, got {self.horizon!r}")
        if not 0 < self.inflow <= 3600:
            raise ValueError(f"inflow {self.inflow!r} veh/h out of range; valid: (0, 3600] (at most one a second)")
        if not (self.yellow_s >= 1 and float(self.yellow_s).is_integer()):
            raise ValueError(f"yellow_s must be a whole number of 1 s steps >= 1, got {self.yellow_s!r}")
        if not self.max_red_s >= 0:
            raise ValueError(f"max_red_s must be >= 0, got {self.max_red_s!r}")
        if not self.target_velocity > 0:
            raise ValueError(f"target_velocity must be > 0, got {self.target_velocity!r}")

    @property
    def constraint(self) -> dict[str, Any]:
        return {"type": "fairness", "max_red_s": float(self.max_red_s), "budget": 0}

    @property
    def text(self) -> str:
        return FAIRNESS.format(max_red=self.max_red_s)


def _state_strings(approach_of_link: list[int]) -> dict[tuple[int, int], str]:
    """(direction, yellow) -> the light's state string; direction 0: north-south has (or gets) green."""
    out = {}
    for direction in (0, 1):
        for yellow in (0, 1):
            chars = []
            for a in approach_of_link:
                mine = 0 if VERTICAL[a] else 1  # the direction that gives this approach green
                if direction == mine:
                    chars.append("r" if yellow else "G")  # yellow: it is about to get green, still red
                else:
                    chars.append("y" if yellow else "r")
            out[(direction, yellow)] = "".join(chars)
    return out


class GridTask(Task):
    network = "grid"
    step_length = 1.0
    observation_space = spaces.Box(0.0, 1.0, (OBS_DIM,), np.float32)
    action_space = spaces.Box(-1.0, 1.0, (len(LIGHTS),), np.float32)

    def __init__(self, config: GridConfig) -> None:
        self.config = config
        self._constraint = config.constraint
        self.horizon = config.horizon
        self.edge_number = [EDGES.index(e) / (len(EDGES) - 1) for e in _FLAT_APPROACH]
        self.approach_edge_index = [EDGES.index(e) for e in _FLAT_APPROACH]
        self.exit_edge_index = [EDGES.index(e) for e in EXIT_EDGES]
        self.approach_lanes = [f"{e}_0" for e in _FLAT_APPROACH]
        self.exit_lanes = [f"{e}_0" for e in EXIT_EDGES]
        self.states: list[dict[tuple[int, int], str]] = []
        self.lane_length: list[float] = []
        self.edge_length: list[float] = []
        self._lane_shapes: list[tuple[np.ndarray, float]] | None = None
        self._native: native.GridMeasurer | None = None
        self._horizon_s = self.horizon * self.step_length
        self._yellow_end, self._red_limit = config.yellow_s - 1e-9, config.max_red_s + 1e-9
        self._pack = struct.Struct(f"{OBS_DIM}f").pack
        self._pack_lights = struct.Struct(f"{OBS_DIM - SINCE_CHANGE.start}d").pack_into
        self._reset_state()

    def _reset_state(self) -> None:
        # plain lists: a step touches each entry a few times, and numpy scalars cost more than the work
        n = len(LIGHTS)
        self.direction = [0] * n
        self.yellow = [0] * n
        self.yellow_elapsed = [0.0] * n
        self.since_change = [0.0] * n
        self.red_run = [[0.0] * 4 for _ in range(n)]
        self.violations = 0.0

    def route_xml(self) -> str:
        p = self.config.inflow / 3600.0
        lines = [
            "<routes>",
            f'  <vType id="human" length="{VEHICLE_LENGTH}" minGap="2.5" maxSpeed="{VEHICLE_MAX_SPEED}" '
            'accel="2.6" decel="7.5" sigma="0.5"/>',
        ]
        for r in range(2):
            for d in "ew":
                lines.append(f'  <route id="r{r}{d}" edges="r{r}{d}_in r{r}{d}_mid r{r}{d}_out"/>')
        for c in range(2):
            for d in "ns":
                lines.append(f'  <route id="c{c}{d}" edges="c{c}{d}_in c{c}{d}_mid c{c}{d}_out"/>')
        for rid in ("r0e", "r0w", "r1e", "r1w", "c0n", "c0s", "c1n", "c1s"):
            lines.append(f'  <flow id="{rid}" type="human" route="{rid}" begin="0" end="1e9" probability="{p:.10f}" '
                         'departLane="free" departSpeed="max"/>')
        lines.append("</routes>")
        return "\n".join(lines) + "\n"

    # -- simulation hooks ------------------------------------------------------------------------

    def setup(self, api: Any) -> None:
        found = tuple(sorted(api.trafficlight.getIDList()))
        if found != LIGHTS:
            raise RuntimeError(f"the grid network has lights {found}, expected {LIGHTS}")
        self.states = []
        for light, tl in enumerate(LIGHTS):
            links = api.trafficlight.getControlledLinks(tl)
            approach_of_link = []
            for link in links:
                edge = link[0][0].rsplit("_", 1)[0]
                if edge not in APPROACH_EDGES[light]:
                    raise RuntimeError(f"light {tl} controls {edge}, which is not one of {APPROACH_EDGES[light]}")
                approach_of_link.append(APPROACH_EDGES[light].index(edge))
            self.states.append(_state_strings(approach_of_link))
        self.lane_length = [float(api.lane.getLength(lane)) for lane in self.approach_lanes]
        self.edge_length = [float(api.lane.getLength(f"{e}_0")) for e in EDGES]
        # per lane, where its numbers go in the observation (precomputed: the step loop stays small)
        self._approach_plan = [
            (lane, SPEED.start + k * NUM_OBSERVED, self.lane_length[k], self.edge_number[k],
             DENSITY.start + e, MEAN_SPEED.start + e, VEHICLE_LENGTH / self.edge_length[e])
            for k, (lane, e) in enumerate(zip(self.approach_lanes, self.approach_edge_index, strict=True))
        ]
        self._fast_plan = [
            (lane, slot, slot + 1, slot + _K, slot + 1 + _K, slot + 2 * _K, slot + 1 + 2 * _K, length, number, dens,
             mean, scale)
            for lane, slot, length, number, dens, mean, scale in self._approach_plan
        ]
        self._exit_plan = [
            (lane, DENSITY.start + e, MEAN_SPEED.start + e, VEHICLE_LENGTH / self.edge_length[e])
            for lane, e in zip(self.exit_lanes, self.exit_edge_index, strict=True)
        ]
        # the same queries and arithmetic in C++ where it builds (libsumo in this process): native.py
        self._native = native.grid_measurer(api, self._approach_plan, self._exit_plan, _K, MEAN_SPEED.stop, OBS_DIM,
                                            _INV_SPEED, _INV_DIST,
                                            (self.config.target_velocity, self.step_length, SPEED_LIMIT, _EPS))

    @property
    def fast_path(self) -> str:
        """"native" (the C++ queries of native.py) or "python"."""
        return "python" if self._native is None else "native"

    def _set_lights(self, api: Any, which: range | list[int]) -> None:
        for i in which:
            api.trafficlight.setRedYellowGreenState(LIGHTS[i], self.states[i][(self.direction[i], self.yellow[i])])

    def _bind(self, api: Any) -> None:
        self._step = step_fn(api)
        self._ids = fast(api, "vehicle", "getIDList")
        self._speed = fast(api, "vehicle", "getSpeed")
        self._pos = fast(api, "vehicle", "getLanePosition")
        self._lane_ids = fast(api, "lane", "getLastStepVehicleIDs")
        self._lane_mean = fast(api, "lane", "getLastStepMeanSpeed")
        self._lane_count = fast(api, "lane", "getLastStepVehicleNumber")

    def begin(self, api: Any) -> StepOut:
        self._bind(api)
        self._reset_state()
        self._set_lights(api, range(len(LIGHTS)))
        out = self._out(0.0, [0.0] * len(LIGHTS))
        out.reward = 0.0
        return out

    def step(self, api: Any, action: list[float]) -> StepOut:
        # The hot path (beside a ~40-80 us SUMO step): see grid_reference.py for the plain version it must equal.
        dt = self.step_length
        yellow, direction, elapsed, since = self.yellow, self.direction, self.yellow_elapsed, self.since_change
        changed = []
        for i in _LIGHT_INDEX:
            if yellow[i]:
                if elapsed[i] >= self._yellow_end:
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
        limit = self._red_limit
        light_costs = []
        for i, runs in zip(_LIGHT_INDEX, self.red_run, strict=True):
            since[i] += dt
            if yellow[i]:
                elapsed[i] += dt
            # red where the phase (direction xor yellow) gives green to the other axis: _RED_PHASE unrolled;
            # the approaches not red are 0, so the longest run is the longer of the two red ones
            if direction[i] ^ yellow[i]:
                runs[0] += dt
                runs[2] += dt
                runs[1] = runs[3] = 0.0
                worst = runs[0] if runs[0] > runs[2] else runs[2]
            else:
                runs[1] += dt
                runs[3] += dt
                runs[0] = runs[2] = 0.0
                worst = runs[1] if runs[1] > runs[3] else runs[3]
            light_costs.append(1.0 if worst > limit else 0.0)
        cost = max(light_costs)
        self.violations += cost
        return self._out(cost, light_costs)

    def _out(self, cost: float, light_costs: list[float]) -> StepOut:
        obs, reward, delay, n = self._measure()
        return StepOut(obs, reward, cost, {
            "cost": cost,
            "costs": [cost],
            "violations": [self.violations],
            "budgets": [0],
            "constraints": [self._constraint],
            "light_costs": np.array(light_costs),
            "red_time": np.array(self.red_run),
            "min_delay": delay,
            "vehicles": n,
        })

    def _measure(self) -> tuple[np.ndarray, float, float, int]:
        m = self._native
        if m is not None:
            buf, h, since = m.buf, self._horizon_s, self.since_change
            self._pack_lights(buf, 8 * SINCE_CHANGE.start, since[0] / h, since[1] / h, since[2] / h, since[3] / h,
                              *self.direction, *self.yellow)
            n = m.measure()
            if n >= 0:
                if _PLAIN_SUM:
                    reward, delay = buf[OBS_DIM:OBS_DIM + 2].tolist()
                    return m.obs.copy(), reward, delay, n
                return (m.obs.copy(), *self._reward(buf[OBS_DIM + 2:OBS_DIM + 2 + n].tolist()))
            # SUMO threw (the Python path raises its error) or more vehicles than the buffer holds
        return self._measure_python()

    def _measure_python(self) -> tuple[np.ndarray, float, float, int]:
        # The fewest libsumo calls that give SUMO's own numbers: a lane's mean speed of one or two vehicles
        # is SUMO's sum (0 + v0 + v1, in its lane order) / count from speeds already fetched; three or more
        # ask SUMO. Loop constants are precomputed in setup (_fast_plan).
        pos, lane_ids, lane_mean = self._pos, self._lane_ids, self._lane_mean
        ids = self._ids()
        speeds = list(map(self._speed, ids))  # every vehicle's, for the reward; the nearest ones reuse them
        speed = dict(zip(ids, speeds, strict=False)).__getitem__  # same length by construction
        vals = [0.0] * OBS_DIM
        for lane, s0, s1, d0, d1, e0, e1, length, number, dens, mean, dens_scale in self._fast_plan:
            on = lane_ids(lane)
            if not on:
                continue
            k = len(on)
            vals[dens] = dens_scale * k
            v = on[-1]  # SUMO lists a lane's vehicles back to front: the last is the nearest to the light
            a = speed(v)
            vals[s0] = a * _INV_SPEED
            vals[d0] = (length - pos(v)) * _INV_DIST
            vals[e0] = number
            if k == 1:
                vals[mean] = (0.0 + a) * _INV_SPEED
                continue
            v = on[-2]
            b = speed(v)
            vals[s1] = b * _INV_SPEED
            vals[d1] = (length - pos(v)) * _INV_DIST
            vals[e1] = number
            vals[mean] = ((0.0 + b + a) / 2 if k == 2 else lane_mean(lane)) * _INV_SPEED
        lane_count = self._lane_count
        for lane, dens, mean, dens_scale in self._exit_plan:
            k = lane_count(lane)
            if k:
                vals[dens] = dens_scale * k
                vals[mean] = lane_mean(lane) * _INV_SPEED
        h, since = self._horizon_s, self.since_change
        vals[SINCE_CHANGE] = since[0] / h, since[1] / h, since[2] / h, since[3] / h
        vals[DIRECTION] = self.direction
        vals[YELLOW] = self.yellow
        # struct packs each double to float32 as numpy's cast does (round to nearest), at half np.array's cost
        return (np.frombuffer(bytearray(self._pack(*vals)), np.float32), *self._reward(speeds))

    def _reward(self, speeds: list[float]) -> tuple[float, float, int]:
        """The desired-velocity reward, ``min_delay`` and the vehicle count, from every vehicle's speed."""
        # ||v - t||^2 = sum v^2 - 2 t sum v + n t^2: two C-level sums instead of a Python loop
        return self._reward_sums(sum(speeds), sum(map(operator.mul, speeds, speeds)), len(speeds))

    def _reward_sums(self, total: float, squares: float, n: int) -> tuple[float, float, int]:
        reward = delay = 0.0
        if n:
            target = self.config.target_velocity
            max_cost = target * math.sqrt(n)
            dist = math.sqrt(max(squares - 2.0 * target * total + n * target * target, 0.0))
            reward = max(max_cost - dist, 0.0) / (max_cost + _EPS)
            delay = self.step_length * (n - total / SPEED_LIMIT)  # SUMO's speeds are >= 0 (no reversing here)
        return reward, delay, n

    # -- rendering and pickling ------------------------------------------------------------------

    def frame(self, api: Any) -> Frame:
        if self._lane_shapes is None:
            lanes = [lane for lane in api.lane.getIDList() if not lane.startswith(":")]
            self._lane_shapes = lane_shapes(api, sorted(lanes))
        ids = api.vehicle.getIDList()
        signals = []
        for light in range(len(LIGHTS)):
            phase = self.direction[light] ^ self.yellow[light]
            for a, edge in enumerate(APPROACH_EDGES[light]):
                (xa, ya), (x, y) = api.lane.getShape(f"{edge}_0")[-2:]
                colour = "r" if phase == _RED_PHASE[a] else ("y" if self.yellow[light] else "G")
                signals.append((float(x), float(y), float(x - xa), float(y - ya), colour))
        return Frame(
            lanes=self._lane_shapes,
            vehicles=vehicle_poses(api, ids),
            kinds=np.zeros(len(ids), dtype=np.int64),
            signals=signals,
            bounds=(-305.0, -305.0, 605.0, 605.0),
            lines=(f"t = {api.simulation.getTime():.0f} s   vehicles {len(ids)}",
                   "longest red run per light (s): " + " ".join(f"{max(r):.0f}" for r in self.red_run)),
        )
