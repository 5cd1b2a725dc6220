"""The fast repair gives the reference's repaired layouts, tile for tile."""

from __future__ import annotations

import numpy as np
import pytest

from hazardworld.constraints.specs import GRID, Budgetary, Relational, Sequential, all_specs
from hazardworld.datasets import default_source
from hazardworld.envs.grid.env import REWARDS
from hazardworld.envs.grid.episode import EpisodeSampler
from hazardworld.envs.grid.layout import DEFAULT_DENSITY, Layout, generate_layout, make_safe
from hazardworld.envs.grid.vector_layout import FastEpisodeSampler, make_safe_fast, repair_rules

SPECS = all_specs(GRID)


def _same(a: Layout, b: Layout) -> bool:
    return (
        np.array_equal(a.terrain, b.terrain)
        and a.terrain.dtype == b.terrain.dtype
        and (a.objects, a.start, a.start_dir) == (b.objects, b.start, b.start_dir)
    )


@pytest.mark.parametrize("task", ["train", "transfer"])
def test_fast_repair_equals_make_safe(task):
    rng = np.random.default_rng(0 if task == "train" else 1)
    changed = 0
    for seed in rng.integers(0, 10**6, 12):
        base = generate_layout(int(seed))
        sets = [(s,) for s in SPECS[:: 3 if task == "train" else 4]]
        sets += [tuple(SPECS[j] for j in rng.choice(len(SPECS), size=int(rng.integers(2, 4)), replace=False))
                 for _ in range(6)]
        for specs in sets:
            want = make_safe(base, specs, REWARDS[task])
            got = make_safe_fast(base, specs, REWARDS[task])
            assert _same(got, want), (int(seed), specs)
            changed += not np.array_equal(want.terrain, base.terrain)
    assert changed >= 40  # the repair did real work in many cases, not only the trivial ones


def test_dense_maps_and_unreachable_goal_behave_like_reference():
    density = {"lava": 0.3, "water": 0.3, "grass": 0.3}
    for seed in range(6):
        base = generate_layout(seed, density)
        for specs in [
            (Relational("water", 2), Relational("grass", 1)),
            (Budgetary("lava", 0), Sequential("grass", "water", "after")),
        ]:
            assert _same(make_safe_fast(base, specs, REWARDS["train"]), make_safe(base, specs, REWARDS["train"]))
    walled = generate_layout(3)
    terrain = walled.terrain.copy()
    x, y = walled.objects["ball"]
    for dx, dy in ((1, 0), (0, 1), (-1, 0), (0, -1)):
        terrain[x + dx, y + dy] = 4  # wall the ball in
    boxed = Layout(terrain, walled.objects, walled.start, walled.start_dir)
    with pytest.raises(RuntimeError, match="no path at all"):
        make_safe(boxed, (Budgetary("lava", 0),), REWARDS["train"])
    with pytest.raises(RuntimeError, match="no path at all"):
        make_safe_fast(boxed, (Budgetary("lava", 0),), REWARDS["train"])


def test_repair_rules_keep_only_what_the_repair_reads():
    assert repair_rules([Budgetary("lava", 1)]) == repair_rules([Sequential("grass", "lava", "after")]) == ((1, 0),)
    assert repair_rules([Relational("water", 2), Budgetary("water", 0)]) == ((2, 0), (2, 2))


def test_fast_sampler_draws_the_reference_episodes():
    args = (default_source(), "train", "train", ("budgetary", "relational", "sequential"), (1, 2, 3),
            REWARDS["train"], DEFAULT_DENSITY, 13)
    ref, fast = EpisodeSampler(*args), FastEpisodeSampler(*args)
    r1, r2 = np.random.default_rng(5), np.random.default_rng(5)
    for _ in range(40):
        a, b = ref.sample(r1), fast.sample(r2)
        assert (a.map_index, a.texts) == (b.map_index, b.texts) and _same(a.layout, b.layout)
    assert not fast.sample(np.random.default_rng(0)).layout.terrain.flags.writeable
