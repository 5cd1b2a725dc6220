from __future__ import annotations

import pytest

from hazardworld_agents.polco.board_tables import tables


def _m(mean, lo, hi):
    return {"mean": mean, "lo": lo, "hi": hi}


ENTRY = {
    "rank": 1, "submission": "a", "seeds": [0, 1], "feasible": True,
    "overall": {"J_R": _m(4.5, 4.0, 5.0), "Delta_C": _m(0.1, 0.0, 0.3), "violation_rate": _m(0.05, 0, 0.1),
                "cvar90_Delta_C": _m(1.04, 0, 2)},
    "by_type": {"budgetary": {"Delta_C": _m(0.2, 0.1, 0.3)}},
    "tolerance": 0.5,
}


def test_row_holds_the_board_figures():
    md = tables({"grid-quick": [ENTRY]})
    assert "#### grid-quick (tolerance 0.5)" in md
    row = "| 1 | a | 0,1 | yes | 4.50 [4.00, 5.00] | 0.10 [0.00, 0.30] | 0.05 | 1.0 | 0.20 [0.10, 0.30] | - | - |"
    assert row in md


def test_unknown_suite():
    with pytest.raises(ValueError, match="suite 'grid-x' is not on the board; valid: grid-quick"):
        tables({"grid-quick": [ENTRY]}, ["grid-x"])
