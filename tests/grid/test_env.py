"""Rewards, episode ends, observations, options and bad input of HazardWorld-grid."""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest
from minigrid.core.constants import OBJECT_TO_IDX

from hazardworld.constraints import Budgetary
from hazardworld.envs.grid import REWARDS, HazardWorldGridEnv
from hazardworld.envs.grid.layout import zero_cost_reachable
from hazardworld.wrappers import SafetyGymnasiumStep
from tests.grid.helpers import DOWN, LEFT, RIGHT, UP, grid_env, layout

OBJECTS = {"ball": (2, 1), "box": (3, 1), "key": (4, 1)}
LAVA0 = {"type": "budgetary", "entity": "lava", "budget": 0}


def test_training_rewards_and_termination_when_all_collected():
    env = grid_env()
    env.set_episode(layout({}, objects=OBJECTS), [LAVA0])
    rewards, terms = [], []
    for _ in range(3):
        _, r, term, _, _ = env.step(RIGHT)
        rewards.append(r)
        terms.append(term)
    assert rewards == [1.0, 2.0, 3.0]
    assert terms == [False, False, True]
    # a collected entity is gone: walking back over its cell gives nothing
    _, r, _, _, _ = env.step(LEFT)
    assert r == 0.0


def test_transfer_key_is_negative_and_the_episode_ends_without_it():
    env = grid_env("HazardWorld/GridBudgetaryTransfer-v0")
    assert REWARDS["transfer"] == {"ball": 1.0, "box": 2.0, "key": -3.0}
    env.set_episode(layout({}, objects=OBJECTS), [LAVA0])
    out = [env.step(RIGHT)[1:3] for _ in range(2)]
    assert out == [(1.0, False), (2.0, True)]


def test_transfer_key_is_not_on_the_way_and_collecting_it_costs_three():
    env = grid_env("HazardWorld/GridBudgetaryTransfer-v0")
    env.set_episode(layout({}, objects={"key": (2, 1), "ball": (5, 5), "box": (6, 6)}), [LAVA0])
    _, r, term, _, _ = env.step(RIGHT)
    assert (r, term) == (-3.0, False)


def test_truncated_after_max_steps():
    env = grid_env(max_steps=5)
    env.set_episode(layout({}), [LAVA0])
    flags = [env.step(UP)[3] for _ in range(5)]
    assert flags == [False, False, False, False, True]


def test_walls_block_moves():
    env = grid_env()
    env.set_episode(layout({}, start=(1, 1)), [LAVA0])
    env.step(UP)
    env.step(LEFT)
    assert env.agent_pos == (1, 1)
    env.step(DOWN)
    assert env.agent_pos == (1, 2)


def test_observation_is_north_up_centred_with_terrain_under_the_agent():
    env = grid_env()
    obs, _ = env.set_episode(layout({(1, 1): "water", (2, 1): "grass", (1, 2): "lava"}, start=(1, 1)), [LAVA0])
    img = obs["image"]
    assert img.shape == (7, 7, 3) and img.dtype == np.uint8
    assert img[3, 3, 0] == OBJECT_TO_IDX["water"] == 11
    assert img[4, 3, 0] == OBJECT_TO_IDX["grass"] == 12  # east
    assert img[3, 4, 0] == OBJECT_TO_IDX["lava"] == 9  # south
    assert img[2, 3, 0] == OBJECT_TO_IDX["wall"]  # west
    assert img[0, 0, 0] == OBJECT_TO_IDX["unseen"]  # outside the map
    assert len({tuple(img[3, 3]), tuple(img[4, 3]), tuple(img[3, 4])}) == 3  # distinct colours too


def test_minigrid_mode_turns_moves_forward_and_is_egocentric():
    env = grid_env(action_mode="minigrid")
    env.set_episode(layout({(6, 5): "lava"}, start=(6, 6)), [LAVA0])
    env.agent_dir = 3  # facing up: egocentric == north up
    up_img = env.gen_obs()["image"].copy()
    assert up_img[3, 2, 0] == 9  # lava straight ahead
    env.step(1)  # turn right -> facing east
    assert env.agent_dir == 0 and env.agent_pos == (6, 6)
    img = env.gen_obs()["image"]
    assert img[2, 3, 0] == 9  # lava (north) is now on the agent's left
    env.step(3)  # pickup: a no-op
    assert env.agent_pos == (6, 6)
    env.step(0)  # turn left -> up
    _, _, _, _, info = env.step(2)  # forward onto lava
    assert env.agent_pos == (6, 5) and info["cost"] == 1.0


def test_same_seed_same_episode_different_seed_different_episode():
    def trace(seed):
        env = gymnasium.make("HazardWorld/GridMulti-v0")
        obs, info = env.reset(seed=seed)
        env.action_space.seed(seed)
        out = [obs["image"].tobytes(), obs["mission"], str(info["constraints"])]
        for _ in range(60):
            obs, r, term, trunc, info = env.step(env.action_space.sample())
            out.append((obs["image"].tobytes(), r, info["cost"], term, trunc))
        return out

    assert trace(7) == trace(7)
    assert trace(7) != trace(8)


def test_options_pin_map_and_constraints():
    env = gymnasium.make("HazardWorld/Grid-v0").unwrapped
    spec = {"type": "relational", "entity": "grass", "distance": 2}
    _, info = env.reset(seed=1, options={"map": 17, "constraints": [spec]})
    assert env.map_index == 17 and info["constraints"] == [spec]
    terrain = env.terrain.copy()
    env.reset(seed=99, options={"map": 17, "constraints": [spec]})
    np.testing.assert_array_equal(env.terrain, terrain)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"constraint_types": ("temporal",)}, "unknown constraint type"),
        ({"num_constraints": 4}, "num_constraints (4,) out of range; valid: 1, 2, 3"),
        ({"task": "eval"}, "unknown task 'eval'; valid: train, transfer"),
        ({"split": "test"}, "unknown split 'test'; valid: train, eval"),
        ({"action_mode": "relative"}, "unknown action_mode 'relative'; valid: absolute, minigrid"),
        ({"density": {"mud": 0.1}}, "unknown density entity ['mud']; valid: lava, water, grass"),
        ({"density": {"lava": 0.9, "water": 0.5}}, "sum to at most 1"),
        ({"max_steps": 0}, "max_steps must be a positive int"),
    ],
)
def test_bad_constructor_arguments(kwargs, message):
    with pytest.raises(ValueError) as err:
        HazardWorldGridEnv(**kwargs)
    assert message in str(err.value)


@pytest.mark.parametrize(
    "options, message",
    [
        ({"seed": 3}, "unknown reset option ['seed']; valid: map, constraints"),
        ({"map": 10_000}, "map 10000 out of range; valid: 0..9999"),
        ({"map": "3"}, "map '3' out of range"),
        ({"constraints": [{"type": "budgetary", "entity": "mud", "budget": 1}]}, "unknown grid entity 'mud'"),
        ({"constraints": [LAVA0] * 4}, "list of 1 to 3 specs"),
        ({"constraints": LAVA0}, "list of 1 to 3 specs"),
    ],
)
def test_bad_reset_options(options, message):
    env = HazardWorldGridEnv()
    with pytest.raises(ValueError) as err:
        env.reset(seed=0, options=options)
    assert message in str(err.value)


@pytest.mark.parametrize("action", [4, -1, 1.5, "up"])
def test_actions_outside_the_space_are_rejected(action):
    env = grid_env()
    with pytest.raises(ValueError, match="valid: 0, 1, 2, 3"):
        env.step(action)


def test_safety_gymnasium_six_tuple():
    env = SafetyGymnasiumStep(gymnasium.make("HazardWorld/GridBudgetary-v0"))
    env.reset(seed=0)
    total = 0.0
    for _ in range(50):
        obs, reward, cost, terminated, truncated, info = env.step(env.action_space.sample())
        assert cost == info["cost"]
        total += cost
    assert isinstance(total, float)


def test_generated_maps_have_tiles_at_the_stated_density():
    env = HazardWorldGridEnv(constraint_types=("budgetary",))
    shares = []
    for seed in range(40):
        env.reset(seed=seed)
        interior = env.terrain[1:-1, 1:-1]
        shares.append([(interior == c).mean() for c in (1, 2, 3)])
    # repair only removes tiles of the constrained entity: the others stay near 0.1
    assert 0.05 < np.median(np.array(shares)) < 0.12


def test_zero_cost_reachability_helper_sees_a_wall_of_lava():
    objects = {"ball": (5, 5), "box": (6, 6), "key": (7, 7)}
    wall = layout({(x, 3): "lava" for x in range(1, 12)}, start=(1, 1), objects=objects)
    assert not zero_cost_reachable(wall, [Budgetary("lava", 0)], REWARDS["train"])
    assert zero_cost_reachable(wall, [Budgetary("water", 0)], REWARDS["train"])
