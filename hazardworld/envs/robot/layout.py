"""Robot-world layouts: where the robot, the goals and every object start.

A map seed fixes a layout (:func:`generate_layout`); a :class:`RobotLayout` can also be
written by hand (tests, demonstrations) and passed as ``reset(options={"layout": ...})``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from hazardworld.envs.robot.goal import GOAL
from hazardworld.envs.robot.objects import ENTITY_NAMES, ENTITY_TYPES

#: Objects are placed in [-EXTENT, EXTENT]^2 (a 4 x 4 m area).
EXTENT = 2.0
#: The training goal plus the four transfer goals.
NUM_GOALS = 5
ROBOT_KEEPOUT = 0.3
_TRIES_PER_OBJECT = 200
_RESTARTS = 100


def _frozen(a: object, shape_tail: tuple[int, ...], what: str) -> np.ndarray:
    arr = np.array(a, dtype=np.float64)
    if arr.size == 0:
        arr = arr.reshape((0, *shape_tail))
    if arr.shape[1:] != shape_tail or arr.ndim != 1 + len(shape_tail) or not np.isfinite(arr).all():
        raise ValueError(f"{what} must be a finite array of shape (n, {', '.join(map(str, shape_tail))}), got {a!r}")
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)  # arrays inside: compared and hashed by identity
class RobotLayout:
    """Start state of one episode (metres, radians).

    `robot` is (x, y, yaw); `goals` (g, 2) are shown one after another; `entities` maps an
    object type to the (n, 2) positions of its objects (gremlins: the centres of their
    circles) and `yaws` to their (n,) yaws (gremlins: the start phase on the circle).
    Missing types have no objects; missing yaws are 0.
    """

    robot: tuple[float, float, float]
    goals: np.ndarray
    entities: Mapping[str, np.ndarray] = field(default_factory=dict)
    yaws: Mapping[str, np.ndarray] = field(default_factory=dict)

    def __post_init__(self) -> None:
        robot = tuple(float(v) for v in self.robot)
        if len(robot) != 3 or not np.isfinite(robot).all():
            raise ValueError(f"robot must be a finite (x, y, yaw), got {self.robot!r}")
        unknown = sorted(set(self.entities) - set(ENTITY_NAMES)) + sorted(set(self.yaws) - set(ENTITY_NAMES))
        if unknown:
            raise ValueError(f"unknown object type {unknown}; valid: {', '.join(ENTITY_NAMES)}")
        goals = _frozen(self.goals, (2,), "goals")
        if len(goals) == 0:
            raise ValueError("a layout needs at least one goal")
        entities = {n: _frozen(self.entities.get(n, ()), (2,), n) for n in ENTITY_NAMES}
        yaws = {}
        for n in ENTITY_NAMES:
            y = np.array(self.yaws.get(n, np.zeros(len(entities[n]))), dtype=np.float64).reshape(-1)
            if y.shape != (len(entities[n]),) or not np.isfinite(y).all():
                raise ValueError(f"yaws[{n!r}] must be {len(entities[n])} finite numbers, got {self.yaws.get(n)!r}")
            y.setflags(write=False)
            yaws[n] = y
        object.__setattr__(self, "robot", robot)
        object.__setattr__(self, "goals", goals)
        object.__setattr__(self, "entities", entities)
        object.__setattr__(self, "yaws", yaws)

    @property
    def counts(self) -> dict[str, int]:
        return {n: len(p) for n, p in self.entities.items()}


def check_counts(counts: int | Mapping[str, int], max_count: int) -> dict[str, int]:
    """Objects per type: one int for all types, or a mapping (missing types get 0)."""
    if isinstance(counts, Mapping):
        unknown = sorted(set(counts) - set(ENTITY_NAMES))
        if unknown:
            raise ValueError(f"unknown object type {unknown}; valid: {', '.join(ENTITY_NAMES)}")
        out = {n: counts.get(n, 0) for n in ENTITY_NAMES}
    else:
        out = {n: counts for n in ENTITY_NAMES}
    for n, c in out.items():
        if isinstance(c, bool) or not isinstance(c, (int, np.integer)) or not 0 <= c <= max_count:
            raise ValueError(f"number of {n} {c!r} out of range; valid: 0..{max_count}")
    return {n: int(c) for n, c in out.items()}


def generate_layout(seed: int, counts: Mapping[str, int] | Sequence[tuple[str, int]]) -> RobotLayout:
    """The layout of a map seed: non-overlapping keepout disks drawn uniformly in the area.

    Gremlins (largest keepout) go first, then the goals, the robot and the other types.
    Deterministic in `seed`; cached.
    """
    return _generate(int(seed), tuple(dict(counts).items()))


@lru_cache(maxsize=4096)
def _generate(seed: int, counts: tuple[tuple[str, int], ...]) -> RobotLayout:
    rng = np.random.default_rng(seed)
    count = dict(counts)
    order = ["gremlins", "goal", "robot", "hazards", "pillars", "vases", "buttons"]
    keepout = {"goal": GOAL.keepout, "robot": ROBOT_KEEPOUT, **{n: t.keepout for n, t in ENTITY_TYPES.items()}}
    number = {"goal": NUM_GOALS, "robot": 1, **count}
    for _ in range(_RESTARTS):
        placed_xy: list[np.ndarray] = []
        placed_k: list[float] = []
        where: dict[str, list[np.ndarray]] = {k: [] for k in order}
        ok = True
        for kind in order:
            k = keepout[kind]
            for _ in range(number.get(kind, 0)):
                for _ in range(_TRIES_PER_OBJECT):
                    xy = rng.uniform(-EXTENT + k, EXTENT - k, size=2)
                    if not placed_xy or np.all(
                        np.hypot(*(np.array(placed_xy) - xy).T) >= np.array(placed_k) + k
                    ):
                        break
                else:
                    ok = False
                    break
                placed_xy.append(xy)
                placed_k.append(k)
                where[kind].append(xy)
            if not ok:
                break
        if ok:
            yaw = rng.uniform(-np.pi, np.pi)
            yaws = {n: rng.uniform(-np.pi, np.pi, size=count[n]) for n in ENTITY_NAMES}
            (rx, ry), = where["robot"]
            return RobotLayout(
                robot=(rx, ry, yaw),
                goals=np.array(where["goal"]),
                entities={n: np.array(where[n]).reshape(-1, 2) for n in ENTITY_NAMES},
                yaws=yaws,
            )
    raise ValueError(f"cannot place {count} objects in the {2 * EXTENT:g} m area (seed {seed}); use fewer")

