from __future__ import annotations

import json

import pytest

from hazardworld.constraints import (
    GRID,
    ROBOT,
    Budgetary,
    ConstraintLedger,
    Relational,
    Sequential,
    all_specs,
    as_spec,
    spec_from_json,
)


@pytest.mark.parametrize("domain", [GRID, ROBOT], ids=lambda d: d.name)
def test_json_round_trip_of_every_cell(domain):
    specs = all_specs(domain)
    # budgetary, relational, sequential after (incl. T == E) and before (T != E)
    n = len(domain.entities)
    assert len(specs) == n * len(domain.budgets) + n * len(domain.distances) + n * n + n * (n - 1)
    for spec in specs:
        assert spec_from_json(json.dumps(spec.to_json()), domain) == spec
    assert len(set(specs)) == len(specs)


def test_grid_cell_counts_match_the_corpus_issue():
    by_type = {}
    for s in all_specs(GRID):
        by_type[s.type] = by_type.get(s.type, 0) + 1
    assert by_type == {"budgetary": 18, "relational": 12, "sequential": 15}


@pytest.mark.parametrize(
    "data, message",
    [
        ({"type": "budgetary", "entity": "magma", "budget": 1}, "unknown grid entity 'magma'; valid: lava, water"),
        ({"type": "budgetary", "entity": "lava", "budget": 6}, "budget 6 out of range for grid; valid: 0, 1, 2"),
        ({"type": "budgetary", "entity": "lava", "budget": True}, "budget True"),
        ({"type": "relational", "entity": "water", "distance": 4}, "distance 4 out of range for grid; valid: 0, 1"),
        ({"type": "temporal", "entity": "water"}, "unknown constraint type 'temporal'; valid: budgetary, relational"),
        ({"type": "budgetary", "entity": "lava"}, "missing ['budget']"),
        ({"type": "budgetary", "entity": "lava", "budget": 1, "x": 2}, "unexpected ['x']"),
        ({"type": "sequential", "trigger": "grass", "entity": "water", "order": "during"}, "unknown order 'during'"),
        ({"type": "sequential", "trigger": "water", "entity": "water", "order": "before"}, "needs trigger != entity"),
        ("[1, 2]", "must be a JSON object"),
        ("{not json", "malformed spec JSON"),
    ],
)
def test_bad_specs_name_the_value_and_the_valid_ones(data, message):
    with pytest.raises(ValueError, match=None) as err:
        spec_from_json(data, "grid")
    assert message in str(err.value)


def test_robot_domain_values():
    assert spec_from_json({"type": "relational", "entity": "pillars", "distance": 0.5}, "robot") == Relational(
        "pillars", 0.5
    )
    with pytest.raises(ValueError, match="budget 3 out of range for robot; valid: 0, 5, 10, 15, 20"):
        as_spec(Budgetary("vases", 3), "robot")
    with pytest.raises(ValueError, match="unknown domain 'moon'"):
        spec_from_json({"type": "budgetary", "entity": "lava", "budget": 1}, "moon")


def test_thresholds_are_the_budget_or_zero():
    assert Budgetary("lava", 4).threshold == 4
    assert Relational("lava", 2).threshold == 0
    assert Sequential("grass", "water", "after").threshold == 0


def test_sequential_forbidden_switches_on_the_trigger():
    after, before = Sequential("grass", "water", "after"), Sequential("grass", "water", "before")
    assert (after.entity_forbidden(False), after.entity_forbidden(True)) == (False, True)
    assert (before.entity_forbidden(False), before.entity_forbidden(True)) == (True, False)


def test_ledger_counts_violations_and_triggers():
    import numpy as np

    ledger = ConstraintLedger([Budgetary("lava", 2), Sequential("grass", "water", "after")])
    assert ledger.update_triggers({"lava"}) == []
    assert ledger.update_triggers({"grass"}) == [1]
    assert ledger.update_triggers({"grass"}) == []
    ledger.record(np.array([1.0, 1.0]))
    ledger.record(np.array([1.0, 0.0]))
    info = ledger.info(np.array([1.0, 0.0]))
    assert info["cost"] == 1.0
    assert info["violations"].tolist() == [2, 1]
    assert info["budgets"].tolist() == [2, 0]
    assert info["constraints"][1] == {"type": "sequential", "trigger": "grass", "entity": "water", "order": "after"}
