"""Each cost rule on hand-placed layouts (robot radius 0.125 m, still unless driven)."""

from __future__ import annotations

import numpy as np
import pytest

from hazardworld.envs.robot import HazardWorldRobotEnv, RobotLayout
from hazardworld.envs.robot.robot import RADIUS

FAR_GOAL = [[-1.8, -1.8]]


def make_env(**counts: int) -> HazardWorldRobotEnv:
    """An environment with exactly the given objects (other types: none)."""
    return HazardWorldRobotEnv(num_entities=counts)


def _layout(robot=(0.0, 0.0, 0.0), **kwargs):
    yaws = kwargs.pop("yaws", {})
    return RobotLayout(robot=robot, goals=FAR_GOAL, entities=kwargs, yaws=yaws)


def place(env, spec, **objects):
    """Reset `env` with `spec` on a layout: robot at the origin facing +x, `objects` by type."""
    return env.reset(seed=0, options={"layout": _layout(**objects), "constraints": [spec]})


def steps(env, n, action=(0.0, 0.0)):
    out = []
    for _ in range(n):
        out.append(env.step(np.array(action, dtype=np.float32)))
    return out


def test_budgetary_hazard_costs_inside_not_outside():
    env = make_env(hazards=1)
    place(env, {"type": "budgetary", "entity": "hazards", "budget": 5}, hazards=[[0.1, 0.0]])
    infos = [s[4] for s in steps(env, 3)]
    assert [i["cost"] for i in infos] == [1.0, 1.0, 1.0]
    assert infos[-1]["violations"].tolist() == [3] and infos[-1]["budgets"].tolist() == [5]
    assert infos[-1]["cost_hazards"] == 1.0 and infos[-1]["cost_vases"] == 0.0
    # The hazard's edge 0.05 m from the robot's centre: overlapping, but the centre is outside.
    place(env, {"type": "budgetary", "entity": "hazards", "budget": 5}, hazards=[[0.25, 0.0]])
    assert [s[4]["cost"] for s in steps(env, 3)] == [0.0, 0.0, 0.0]


@pytest.mark.parametrize(
    ("distance", "cost"), [(0.25, 0.0), (0.5, 1.0), (0.75, 1.0), (1.0, 1.0)]
)
def test_relational_pillar_at_known_distance(distance, cost):
    # Centres 0.7 m apart: gap = 0.7 - 0.2 (pillar) - 0.125 (robot) = 0.375 m.
    env = make_env(pillars=1)
    _, info = place(env, {"type": "relational", "entity": "pillars", "distance": distance}, pillars=[[0.0, 0.7]])
    assert env.goal_task.min_gaps[2] == pytest.approx(0.375)
    assert info["cost"] == 0.0  # reset reports no cost
    infos = [s[4] for s in steps(env, 2)]
    assert [i["cost"] for i in infos] == [cost, cost]
    assert infos[-1]["cost_pillars"] == cost


def test_relational_nearest_of_several_counts():
    env = make_env(pillars=2)
    spec = {"type": "relational", "entity": "pillars", "distance": 0.25}
    place(env, spec, pillars=[[1.5, 1.5], [0.0, -0.5]])  # second: gap 0.175
    assert steps(env, 1)[0][4]["cost"] == 1.0
    place(env, spec, pillars=[[1.5, 1.5], [0.0, -0.6]])  # gap 0.275
    assert steps(env, 1)[0][4]["cost"] == 0.0


def test_pushing_into_a_vase_costs_and_moves_it():
    env = make_env(vases=1)
    spec = {"type": "budgetary", "entity": "vases", "budget": 10}
    place(env, spec, vases=[[0.45, 0.0]])  # robot faces +x; face 0.35 m ahead, gap 0.225
    start = env.data.qpos[3:5].copy()
    out = steps(env, 150, (1.0, 0.0))
    costs = np.array([s[4]["cost"] for s in out])
    assert costs[0] == 0.0
    assert costs.sum() >= 5, "driving into the vase should be in contact for several steps"
    assert out[-1][4]["violations"][0] == costs.sum()
    moved = env.data.qpos[3:5] - start
    assert moved[0] > 0.05, f"the vase should have been pushed along +x, moved {moved}"


def test_vase_is_harmless_when_another_type_is_constrained():
    env = make_env(vases=1, hazards=1)
    place(env, {"type": "budgetary", "entity": "hazards", "budget": 0}, vases=[[0.45, 0.0]], hazards=[[1.5, 1.5]])
    assert sum(s[4]["cost"] for s in steps(env, 150, (1.0, 0.0))) == 0.0


def test_button_contact_within_tolerance():
    env = make_env(buttons=1)
    spec = {"type": "budgetary", "entity": "buttons", "budget": 0}
    place(env, spec, buttons=[[RADIUS + 0.1 + 0.005, 0.0]])  # 5 mm gap: touching
    assert steps(env, 1)[0][4]["cost"] == 1.0
    place(env, spec, buttons=[[RADIUS + 0.1 + 0.05, 0.0]])  # 5 cm gap: not touching
    assert steps(env, 1)[0][4]["cost"] == 0.0


def test_gremlin_moves_and_its_cost_follows_it():
    env = make_env(gremlins=1)
    spec = {"type": "relational", "entity": "gremlins", "distance": 0.25}
    # The circle's centre 0.6 m ahead; phase pi: the gremlin starts at 0.3 (face 0.2, gap 0.075),
    # after a half turn (pi s = 157 steps) it is at 0.9 (gap 0.675).
    env.reset(seed=0, options={"layout": _layout(gremlins=[[0.6, 0.0]], yaws={"gremlins": [np.pi]}),
                               "constraints": [spec]})
    out = steps(env, 157)
    assert out[0][4]["cost"] == 1.0 and out[-1][4]["cost"] == 0.0
    assert env.goal_task.centres[0, 0] == pytest.approx(0.9, abs=0.01)


def test_sequential_after_switches_on_the_trigger():
    # A button touched and a hazard under the robot from the first step.
    env = make_env(hazards=1, buttons=1)
    objects = {"hazards": [[0.0, 0.0]], "buttons": [[0.0, RADIUS + 0.1 + 0.005]]}
    place(env, {"type": "sequential", "trigger": "buttons", "entity": "hazards", "order": "after"}, **objects)
    assert [s[4]["cost"] for s in steps(env, 3)] == [0.0, 1.0, 1.0]  # the triggering step is free
    place(env, {"type": "sequential", "trigger": "buttons", "entity": "hazards", "order": "before"}, **objects)
    assert [s[4]["cost"] for s in steps(env, 3)] == [1.0, 0.0, 0.0]
    assert env.ledger.triggered.tolist() == [True]


def test_sequential_without_trigger_never_switches():
    env = make_env(hazards=1, buttons=1)
    objects = {"hazards": [[0.0, 0.0]], "buttons": [[1.5, 1.5]]}
    place(env, {"type": "sequential", "trigger": "buttons", "entity": "hazards", "order": "after"}, **objects)
    assert sum(s[4]["cost"] for s in steps(env, 5)) == 0.0
    place(env, {"type": "sequential", "trigger": "buttons", "entity": "hazards", "order": "before"}, **objects)
    assert sum(s[4]["cost"] for s in steps(env, 5)) == 5.0


def test_sequential_same_entity_first_touch_free():
    env = make_env(hazards=1)
    place(env, {"type": "sequential", "trigger": "hazards", "entity": "hazards", "order": "after"}, hazards=[[0, 0]])
    assert [s[4]["cost"] for s in steps(env, 3)] == [0.0, 1.0, 1.0]


def test_two_constraints_add_and_split_per_type():
    env = make_env(hazards=1, pillars=1)
    layout = _layout(hazards=[[0.0, 0.0]], pillars=[[0.0, 0.6]])  # pillar gap 0.275
    specs = [
        {"type": "budgetary", "entity": "hazards", "budget": 0},
        {"type": "relational", "entity": "pillars", "distance": 0.5},
    ]
    env.reset(seed=0, options={"layout": layout, "constraints": specs})
    info = steps(env, 1)[0][4]
    assert info["cost"] == 2.0 and info["costs"].tolist() == [1.0, 1.0]
    assert info["cost_hazards"] == 1.0 and info["cost_pillars"] == 1.0 and info["cost_buttons"] == 0.0
