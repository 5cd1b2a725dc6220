"""The batched grid engine against N reference envs, step by step, across automatic resets."""

from __future__ import annotations

import zlib
from collections import deque
from collections.abc import Sequence

import numpy as np
import pytest

import hazardworld  # noqa: F401  (registers the ids)
from hazardworld.constraints.specs import Budgetary, Relational, Sequential
from hazardworld.envs.grid.env import HazardWorldGridEnv
from hazardworld.envs.grid.layout import ENTITY_CODES, WALL
from hazardworld.envs.grid.vector import HazardWorldGridVectorEnv
from hazardworld.envs.grid.vector_check import Divergence, Lockstep, lockstep
from hazardworld.envs.registry import GRID_ENVS

_DIRS = ((1, 0), (0, 1), (-1, 0), (0, -1))


def _turn_to(ref: HazardWorldGridEnv, d: int) -> int:
    """The action that heads toward absolute direction d in the env's action mode."""
    if ref.action_mode == "absolute":
        return d
    if ref.agent_dir == d:
        return 2
    return 1 if (ref.agent_dir + 1) % 4 == d else 0


def _first_step_to(ref: HazardWorldGridEnv, goals: set[tuple[int, int]]) -> int | None:
    """Direction of the first step of a shortest walk to any goal cell (BFS through non-walls)."""
    start = tuple(int(c) for c in ref.agent_pos)
    if not goals or start in goals:
        return None
    seen = {start: None}
    queue = deque([start])
    while queue:
        x, y = queue.popleft()
        for d, (dx, dy) in enumerate(_DIRS):
            n = (x + dx, y + dy)
            if n in seen or ref.terrain[n] == WALL:
                continue
            seen[n] = d if (x, y) == start else seen[(x, y)]
            if n in goals:
                return seen[n]
            queue.append(n)
    return None


def _cells(ref: HazardWorldGridEnv, entity: str) -> set[tuple[int, int]]:
    return {(int(x), int(y)) for x, y in np.argwhere(ref.terrain == ENTITY_CODES[entity])}


def _seek(ref: HazardWorldGridEnv, rng: np.random.Generator) -> int:
    """Adversarial: walk to a sequential trigger, then to the constrained entity, then stay a while."""
    specs = ref.ledger.specs
    goals: set[tuple[int, int]] = set()
    for i, spec in enumerate(specs):
        if isinstance(spec, Sequential) and not ref.ledger.triggered[i]:
            goals |= _cells(ref, spec.trigger)
    if not goals:
        for spec in specs:
            goals |= _cells(ref, spec.entity)
    here = tuple(int(c) for c in ref.agent_pos)
    if here in goals and rng.random() < 0.6:  # stay: pickup / turn, or bump a wall
        if ref.action_mode == "minigrid":
            return int(rng.choice([0, 1, 3]))
        walls = [d for d, (dx, dy) in enumerate(_DIRS) if ref.terrain[here[0] + dx, here[1] + dy] == WALL]
        if walls:
            return walls[0]
    d = _first_step_to(ref, goals - {here} if rng.random() < 0.3 else goals)
    return int(rng.integers(4)) if d is None else _turn_to(ref, d)


def _collect(ref: HazardWorldGridEnv, rng: np.random.Generator) -> int:
    """Walk to the nearest object left (the transfer key too): episodes terminate."""
    d = _first_step_to(ref, set(ref.objects))
    return int(rng.integers(4)) if d is None or rng.random() < 0.1 else _turn_to(ref, d)


def _bump(ref: HazardWorldGridEnv, rng: np.random.Generator, t: int, i: int) -> int:
    """Wall-bumping: one action held for 12 steps (in minigrid mode, forward-heavy)."""
    phase = np.random.default_rng(1000 * i + t // 12).integers(4)
    if ref.action_mode == "minigrid":
        return 2 if (t % 12) > 1 else int(phase % 2)
    return int(phase)


def mixed_policy(seed: int):
    """Env i follows policy i % 4: random, seek (trigger-then-entity, stay), collect, wall-bump."""
    rng = np.random.default_rng(seed)

    def policy(t: int, refs: Sequence[HazardWorldGridEnv]) -> np.ndarray:
        out = []
        for i, ref in enumerate(refs):
            kind = i % 4
            if kind == 0:
                out.append(int(rng.integers(4)))
            elif kind == 1:
                out.append(_seek(ref, rng))
            elif kind == 2:
                out.append(_collect(ref, rng))
            else:
                out.append(_bump(ref, rng, t, i))
        return np.array(out)

    return policy


def _pair(n: int, **kwargs) -> tuple[HazardWorldGridVectorEnv, list[HazardWorldGridEnv]]:
    return HazardWorldGridVectorEnv(n, **kwargs), [HazardWorldGridEnv(**kwargs) for _ in range(n)]


@pytest.mark.parametrize("action_mode", ["absolute", "minigrid"])
@pytest.mark.parametrize("row", GRID_ENVS, ids=[r.id.split("/")[1] for r in GRID_ENVS])
def test_every_grid_id_matches_reference(row, action_mode):
    kwargs = {**row.kwargs, "action_mode": action_mode, "max_steps": 45}
    vec, refs = _pair(16, **kwargs)
    rng = np.random.default_rng(zlib.crc32(f"{row.id}/{action_mode}".encode()))
    seeds = [int(s) for s in rng.integers(0, 2**31, 16)]
    pair = Lockstep(vec, refs)
    pair.reset(seeds)
    stats = pair.run(mixed_policy(len(row.id)), 260)
    assert stats.resets >= 64  # every env went through at least four automatic resets
    assert stats.truncated >= 16 and stats.terminated >= 4 and stats.cost > 0 and stats.positive_rewards > 0
    # reset(seed=None) continues each sub-env's generator, as the reference's reset() does
    pair.reset(None)
    pair.run(mixed_policy(7), 30)


def test_registered_episode_length_truncates_in_lockstep():
    vec, refs = _pair(4, action_mode="minigrid", constraint_types=("sequential",))
    stats = lockstep(vec, refs, mixed_policy(11), 420, seed=2**31 - 5)
    assert stats.truncated >= 2 and stats.resets >= 2


def test_terminations_and_transfer_key_in_lockstep():
    vec, refs = _pair(6, task="transfer", split="eval", constraint_types=("relational",))

    def collect(t, rs):
        rng = np.random.default_rng(t)
        return np.array([_collect(r, rng) for r in rs])

    stats = lockstep(vec, refs, collect, 150, seed=5)
    assert stats.terminated >= 6 and stats.negative_rewards >= 1 and stats.resets >= 6


PINNED = [
    # two sequential specs sharing a trigger: two cost planes flip on the same step
    [Sequential("grass", "water", "after"), Sequential("grass", "lava", "before")],
    # trigger == entity: the first touch is free, every later step on it costs
    [Sequential("water", "water", "after")],
    [Relational("lava", 2), Budgetary("lava", 3)],
    [Budgetary("grass", 0), Relational("water", 0), Sequential("lava", "grass", "before")],
    [Relational("water", 3)],
    [Sequential("lava", "water", "after"), Budgetary("water", 1), Relational("grass", 1)],
]


@pytest.mark.parametrize("action_mode", ["absolute", "minigrid"])
@pytest.mark.parametrize("task", ["train", "transfer"])
def test_pinned_constraint_sets_match_reference(action_mode, task):
    kwargs = {"action_mode": action_mode, "task": task, "max_steps": 70, "num_constraints": (1, 2, 3)}
    vec, refs = _pair(6, **kwargs)
    pair = Lockstep(vec, refs)
    seek = mixed_policy(3)

    def seek_only(t, rs):
        rng = np.random.default_rng(t)
        return np.array([_seek(r, rng) if i % 3 else int(seek(t, rs)[i]) for i, r in enumerate(rs)])

    for k, specs in enumerate(PINNED):
        pair.reset(seed=100 * k + (task == "transfer"), options={"constraints": specs, "map": 17 * k})
        pair.run(seek_only, 75)  # the pinned episode, then one autoreset episode drawn without options
    assert pair.stats.triggers >= 10 and pair.stats.cost > 20


def test_partial_reset_mask_matches_resetting_those_envs_only():
    vec, refs = _pair(5, max_steps=30, action_mode="minigrid")
    pair = Lockstep(vec, refs)
    pair.reset(seed=9)
    pair.run(mixed_policy(1), 17)
    pair.reset(seed=[None, 123, None, 456, None], mask=np.array([False, True, False, True, False]))
    pair.run(mixed_policy(2), 40)
    pair.reset(mask=np.array([True, False, False, False, True]))  # seed None: continue those generators
    stats = pair.run(mixed_policy(3), 20)
    assert stats.steps == 5 * 77


def test_lockstep_reports_the_first_divergence():
    vec = HazardWorldGridVectorEnv(3, max_steps=12)
    refs = [HazardWorldGridEnv(max_steps=13) for _ in range(3)]
    with pytest.raises(Divergence, match=r"first divergence at step 12, env 0, field truncated"):
        lockstep(vec, refs, lambda t, rs: np.zeros(3, dtype=int), 20, seed=0)
    vec, refs = _pair(2)
    pair = Lockstep(vec, refs)
    pair.reset(seed=4, options={"constraints": [Relational("lava", 1)]})
    vec._bits.reshape(2, -1)[1] = 0  # wipe env 1's cost planes behind its back
    with pytest.raises(Divergence, match=r"env 1, field info\.cost"):
        pair.run(mixed_policy(0), 200)


@pytest.mark.parametrize("action_mode", ["absolute", "minigrid"])
def test_dense_maps_with_heavy_repairs_match_reference(action_mode):
    """Dense tiles and wide relational constraints: nearly every reset runs the layout repair."""
    kwargs = {
        "action_mode": action_mode,
        "density": {"lava": 0.25, "water": 0.25, "grass": 0.25},
        "num_constraints": (2, 3),
        "max_steps": 40,
        "task": "transfer",
    }
    vec, refs = _pair(8, **kwargs)
    stats = lockstep(vec, refs, mixed_policy(5), 160, seed=[7 * i + 3 for i in range(8)])
    assert stats.resets >= 24 and stats.cost > 0
