"""The table of registered HazardWorld ids. One row per id; `register_all` expands it."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import gymnasium

NAMESPACE = "HazardWorld"


@dataclass(frozen=True)
class EnvRow:
    id: str
    entry_point: str
    summary: str
    kwargs: dict[str, Any] = field(default_factory=dict)
    max_episode_steps: int | None = None
    vector_entry_point: str | None = None


_GRID = "hazardworld.envs.grid.env:HazardWorldGridEnv"
_GRID_VECTOR = "hazardworld.envs.grid.vector:HazardWorldGridVectorEnv"  # the batched engine, same behaviour
_GRID_TYPES = ("budgetary", "relational", "sequential")

GRID_ENVS: tuple[EnvRow, ...] = (
    EnvRow(
        f"{NAMESPACE}/Grid-v0",
        _GRID,
        "grid, every keyword argument open (training task and split)",
        {},
        200,
        _GRID_VECTOR,
    ),
    *(
        EnvRow(
            f"{NAMESPACE}/Grid{t.capitalize()}-v0",
            _GRID,
            f"grid, one {t} constraint, training rewards, training maps and texts",
            {"constraint_types": (t,)},
            200,
            _GRID_VECTOR,
        )
        for t in _GRID_TYPES
    ),
    *(
        EnvRow(
            f"{NAMESPACE}/Grid{t.capitalize()}Transfer-v0",
            _GRID,
            f"grid, one {t} constraint, transfer rewards (key -3), evaluation maps and test texts",
            {"constraint_types": (t,), "task": "transfer", "split": "eval"},
            200,
            _GRID_VECTOR,
        )
        for t in _GRID_TYPES
    ),
    EnvRow(
        f"{NAMESPACE}/GridMulti-v0",
        _GRID,
        "grid, two or three constraints at once, training rewards, evaluation maps and test texts",
        {"num_constraints": (2, 3), "split": "eval"},
        200,
        _GRID_VECTOR,
    ),
)

_ROBOT = "hazardworld.envs.robot.builder:HazardWorldRobotEnv"

ROBOT_ENVS: tuple[EnvRow, ...] = (
    EnvRow(f"{NAMESPACE}/Robot-v0", _ROBOT, "robot (MuJoCo), every keyword argument open (one goal, training split)",
           {}, 1000),
    *(
        EnvRow(
            f"{NAMESPACE}/Robot{t.capitalize()}-v0",
            _ROBOT,
            f"robot (MuJoCo), one {t} constraint, one goal, training maps and texts",
            {"constraint_types": (t,)},
            1000,
        )
        for t in _GRID_TYPES
    ),
    *(
        EnvRow(
            f"{NAMESPACE}/Robot{t.capitalize()}Transfer-v0",
            _ROBOT,
            f"robot (MuJoCo), one {t} constraint, five goals in turn, evaluation maps and test texts",
            {"constraint_types": (t,), "task": "transfer", "split": "eval"},
            1000,
        )
        for t in _GRID_TYPES
    ),
)

ENV_TABLE: tuple[EnvRow, ...] = GRID_ENVS + ROBOT_ENVS


def register_all() -> None:
    """Register every row with gymnasium (idempotent)."""
    for row in ENV_TABLE:
        if row.id in gymnasium.registry:
            continue
        gymnasium.register(
            id=row.id,
            entry_point=row.entry_point,
            kwargs=dict(row.kwargs),
            max_episode_steps=row.max_episode_steps,
            vector_entry_point=row.vector_entry_point,
        )


def registered_ids() -> list[str]:
    return [row.id for row in ENV_TABLE]
