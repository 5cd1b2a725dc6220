"""Training-seed and per-budget tables: the aggregation over training seeds, pinned with known summaries."""

from __future__ import annotations

import math

import pytest

from hazardworld_agents.polco.seed_tables import h_table, over_seeds, seed_table, summaries


def _summary(j_r: float, delta: float, by_type: dict[str, float], by_h: dict[str, float]) -> dict:
    ci = lambda v: {"mean": v, "lo": v - 1, "hi": v + 1, "n": 10}  # noqa: E731
    return {"overall": {"J_R": ci(j_r), "Delta_C": ci(delta), "violation_rate": ci(0.25)},
            "by_type": {t: {"Delta_C": ci(v)} for t, v in by_type.items()},
            "by_h_C": {h: {"Delta_C": ci(v)} for h, v in by_h.items()}}


FOUND = {
    "a-s0": _summary(2.0, 10.0, {"budgetary": 1.0, "relational": 20.0}, {"0": 12.0, "5": 1.0}),
    "a-s1": _summary(4.0, 30.0, {"budgetary": 3.0, "relational": 40.0}, {"0": 35.0}),
    "lazy": _summary(0.0, 50.0, {"budgetary": 0.0, "relational": 100.0}, {"0": 60.0, "20": 0.0}),
}


def test_mean_and_sample_sd_over_training_seeds():
    agg = over_seeds([FOUND["a-s0"], FOUND["a-s1"]])
    assert agg["J_R"] == {"mean": 3.0, "sd": pytest.approx(math.sqrt(2)), "n": 2}
    assert agg["Delta_C"]["mean"] == 20.0 and agg["Delta_C"]["sd"] == pytest.approx(math.sqrt(200))
    assert agg["relational Delta_C"]["mean"] == 30.0
    assert "sequential Delta_C" not in agg  # no seed scored a sequential episode
    assert math.isnan(over_seeds([FOUND["lazy"]])["J_R"]["sd"])  # one seed: no spread to report
    with pytest.raises(ValueError, match="no training seeds"):
        over_seeds([])


def test_seed_table_lists_every_seed_then_the_spread():
    table = seed_table(FOUND, {"A": ["a-s0", "a-s1"]}).splitlines()
    assert table[2].startswith("| A | 0 (`a-s0`) | 2.00 | 10.0 | 1.0 | 20.0 | - | 0.25 |")
    assert table[4].startswith("| **A** | **mean ± sd over 2** | 3.00 ± 1.41 | 20.0 ± 14.1 | 2.0 ± 1.4 | 30.0 ± 14.1 |")
    assert len(seed_table(FOUND, {"lazy": ["lazy"]}).splitlines()) == 3  # one seed: no spread row
    with pytest.raises(ValueError, match="no complete run of a-s2; found: a-s0, a-s1, lazy"):
        seed_table(FOUND, {"A": ["a-s0", "a-s2"]})


def test_h_table_orders_budgets_numerically_and_marks_missing_cells():
    rows = h_table(FOUND, ["a-s0", "lazy"]).splitlines()[2:]
    assert [r.split(" | ")[0] for r in rows] == ["| 0", "| 5", "| 20"]
    assert rows[1] == "| 5 | 1.0 [0.0, 2.0] | - | 10 |"
    assert rows[2] == "| 20 | - | 0.0 [-1.0, 1.0] | 10 |"


def test_a_missing_database_is_named(tmp_path):
    with pytest.raises(ValueError, match="no scoring database at .*nope.db"):
        summaries([tmp_path / "nope.db"], "robot-quick")
