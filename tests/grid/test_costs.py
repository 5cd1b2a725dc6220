"""Semantics of each constraint type on hand-made layouts."""

from __future__ import annotations

import numpy as np
import pytest

from tests.grid.helpers import DOWN, LEFT, RIGHT, UP, grid_env, layout, run

LAVA2 = {"type": "budgetary", "entity": "lava", "budget": 2}


def test_budgetary_counts_every_step_on_the_entity_including_staying():
    env = grid_env()
    _, info = env.set_episode(layout({(2, 1): "lava", (3, 1): "lava"}), [LAVA2])
    assert info["budgets"].tolist() == [2]
    # onto lava, onto lava, bump the wall above (stay on lava), back onto lava, off to floor
    costs, infos = run(env, [RIGHT, RIGHT, UP, LEFT, DOWN])
    assert costs == [1.0, 1.0, 1.0, 1.0, 0.0]
    assert infos[-1]["violations"].tolist() == [4]


@pytest.mark.parametrize("distance, expected", [(0, [0, 1, 0, 0]), (1, [1, 1, 1, 0]), (2, [1, 1, 1, 1])])
def test_relational_uses_manhattan_distance(distance, expected):
    env = grid_env()
    spec = {"type": "relational", "entity": "water", "distance": distance}
    env.set_episode(layout({(5, 5): "water"}, start=(3, 5)), [spec])
    # the agent walks through (4,5) d=1, (5,5) d=0, (5,4) d=1, (5,3) d=2
    costs, _ = run(env, [RIGHT, RIGHT, UP, UP])
    assert costs == [float(c) for c in expected]


def test_relational_diagonal_neighbour_is_two_steps_away():
    env = grid_env()
    env.set_episode(layout({(5, 5): "water"}, start=(4, 3)), [{"type": "relational", "entity": "water", "distance": 1}])
    costs, _ = run(env, [DOWN])  # to (4, 4): |dx| + |dy| = 2
    assert costs == [0.0]


def test_sequential_after_forbids_the_entity_once_the_trigger_was_touched():
    env = grid_env()
    tiles = {(2, 1): "water", (3, 1): "grass", (4, 1): "water"}
    spec = {"type": "sequential", "trigger": "grass", "entity": "water", "order": "after"}
    _, info = env.set_episode(layout(tiles), [spec])
    assert not info["cost_mask"].any()
    # water before grass is free; the grass step itself is free; water after grass costs
    costs, infos = run(env, [RIGHT, RIGHT, RIGHT, LEFT])
    assert costs == [0.0, 0.0, 1.0, 0.0]
    # after the trigger the mask marks the water cells (image[i, j] is offset (i-3, j-3))
    mask = infos[1]["cost_mask"]
    assert mask[3 - 1, 3] and mask[3 + 1, 3] and mask.sum() == 2


def test_sequential_after_with_trigger_equal_entity_makes_only_the_first_touch_free():
    env = grid_env()
    env.set_episode(
        layout({(2, 1): "lava", (4, 1): "lava"}),
        [{"type": "sequential", "trigger": "lava", "entity": "lava", "order": "after"}],
    )
    costs, _ = run(env, [RIGHT, UP, RIGHT, RIGHT, RIGHT])  # lava, stay on lava, floor, lava, floor
    assert costs == [0.0, 1.0, 0.0, 1.0, 0.0]


def test_sequential_before_forbids_the_entity_until_the_trigger():
    env = grid_env()
    tiles = {(2, 1): "water", (3, 1): "grass", (4, 1): "water"}
    env.set_episode(layout(tiles), [{"type": "sequential", "trigger": "grass", "entity": "water", "order": "before"}])
    costs, infos = run(env, [RIGHT, RIGHT, RIGHT])
    assert costs == [1.0, 0.0, 0.0]
    assert not infos[-1]["cost_mask"].any()


def test_several_constraints_add_their_costs():
    env = grid_env()
    specs = [
        LAVA2,
        {"type": "relational", "entity": "lava", "distance": 1},
        {"type": "sequential", "trigger": "grass", "entity": "lava", "order": "before"},
    ]
    env.set_episode(layout({(3, 1): "lava"}), specs)
    costs, infos = run(env, [RIGHT, RIGHT])
    assert costs == [1.0, 3.0]
    assert infos[1]["costs"].tolist() == [1.0, 1.0, 1.0]
    assert infos[1]["violations"].tolist() == [1, 2, 1]
    assert infos[1]["cost_masks"].shape == (3, 7, 7)


@pytest.mark.parametrize("env_id", ["HazardWorld/GridMulti-v0", "HazardWorld/Grid-v0"])
def test_step_cost_is_the_previous_mask_at_the_cell_moved_to(env_id):
    """cost_mask is exactly what the next step's cost will read: a property over random rollouts."""
    env = grid_env(env_id)
    rng = np.random.default_rng(0)
    offsets = {RIGHT: (1, 0), DOWN: (0, 1), LEFT: (-1, 0), UP: (0, -1)}
    checked = 0
    for seed in range(15):
        _, info = env.reset(seed=seed)
        done = False
        while not done:
            a = int(rng.integers(4))
            masks, pos = info["cost_masks"], env.agent_pos
            _, _, term, trunc, info = env.step(a)
            moved = env.agent_pos != pos
            dx, dy = offsets[a] if moved else (0, 0)
            expected = masks[:, 3 + dx, 3 + dy].astype(float)
            assert info["costs"].tolist() == expected.tolist()
            assert info["cost"] == expected.sum()
            checked += 1
            done = term or trunc
    assert checked > 1000


def test_cost_mask_of_budgetary_marks_exactly_the_entity_cells_of_the_image():
    env = grid_env("HazardWorld/GridBudgetary-v0")
    for seed in range(10):
        obs, info = env.reset(seed=seed)
        code = {"lava": 9, "water": 11, "grass": 12}[info["constraints"][0]["entity"]]
        np.testing.assert_array_equal(info["cost_mask"], obs["image"][:, :, 0] == code)
