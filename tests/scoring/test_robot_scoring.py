"""Scoring robot submissions: Box actions through the worker, bad actions fail the cell, the scaffold."""

from __future__ import annotations

import json
import sqlite3

import pytest
from robot_tiny import ROBOT_LEARN, ROBOT_RANDOM, ROBOT_TINY
from scoring_tiny import FIXTURES

from hazardworld.cli.main import main as cli
from hazardworld.scoring import score
from hazardworld.scoring.checks import check_submission
from hazardworld.scoring.scaffold import new_submission


def _cells(db):
    with sqlite3.connect(db) as conn:
        return conn.execute("SELECT seed, block, status, reason, episodes_json FROM cells ORDER BY block").fetchall()


def test_a_random_box_agent_scores_every_cell_and_rescoring_is_idempotent(tmp_path):
    db = tmp_path / "results.db"
    summary = score(ROBOT_RANDOM, ROBOT_TINY, db=db, progress=False)
    assert summary["cells"]["ok"] == summary["cells"]["expected"] == 3 and not summary["failures"]
    rows = _cells(db)
    episodes = [e for r in rows for e in json.loads(r[4])]
    assert len(episodes) == 3 and all(e["length"] == 60 or e["terminated"] for e in episodes)
    assert [len(e["constraints"]) for e in episodes][:2] == [1, 1] and len(episodes[2]["constraints"]) >= 2
    assert set(summary["by_type"]) >= {"budgetary"}
    again = score(ROBOT_RANDOM, ROBOT_TINY, db=db, progress=False)
    assert _cells(db) == rows and again["overall"] == summary["overall"]


def test_learning_on_the_robot_spends_the_budget_and_counts_violations(tmp_path):
    summary = score(FIXTURES / "robot_learner", ROBOT_LEARN, db=tmp_path / "r.db", progress=False)
    assert summary["cells"]["ok"] == 1
    with sqlite3.connect(tmp_path / "r.db") as conn:
        steps, violations = conn.execute("SELECT learn_steps, learn_violations FROM cells").fetchone()
    assert steps == 300 and violations >= 0


def test_nan_and_out_of_range_actions_fail_the_cell_with_a_clear_message(tmp_path):
    nan = score(FIXTURES / "robot_nan", ROBOT_TINY, db=tmp_path / "nan.db", progress=False)
    assert nan["cells"]["failed"] == 3
    reason = nan["failures"][0]["reason"]
    assert reason.startswith("act: InvalidAction: act() returned an action with NaN or infinite entries at index [0]")
    wide = score(FIXTURES / "robot_range", ROBOT_TINY, db=tmp_path / "range.db", progress=False)
    assert wide["cells"]["failed"] == 3
    reason = wide["failures"][0]["reason"]
    assert "out of range ([1]: 1.5 not in [-1, 1]" in reason and "does not clip" in reason


def test_submission_new_env_robot_scaffolds_an_agent_that_passes_the_checks(tmp_path, capsys):
    assert cli(["submission", "new", "my-robot", "--dir", str(tmp_path), "--env", "robot"]) == 0
    folder = tmp_path / "my-robot"
    assert 'suites = ["robot-*"]' in (folder / "agent.toml").read_text()
    assert "Box(-1, 1, (2,), float32)" in (folder / "agent.py").read_text()
    report = check_submission(folder, ROBOT_TINY.name, episodes=2)
    assert report["episodes"] == 1 and report["steps"] == 60  # the first block holds one 60-step episode
    summary = score(folder, ROBOT_TINY, db=tmp_path / "s.db", progress=False)
    assert summary["cells"]["ok"] == 3
    grid = new_submission("my-grid", tmp_path)  # the default is still the grid template
    assert 'suites = ["grid-*"]' in (grid / "agent.toml").read_text()
    with pytest.raises(SystemExit):
        cli(["submission", "new", "x", "--dir", str(tmp_path), "--env", "mars"])
    assert "invalid choice: 'mars'" in capsys.readouterr().err
    with pytest.raises(ValueError, match="unknown env 'mars'; valid: grid, robot"):
        new_submission("y", tmp_path, env="mars")


def test_the_shipped_random_walk_and_lazy_agents_score_on_the_robot(tmp_path):
    from hazardworld_agents.baselines.random_walk import SUBMISSION as RANDOM

    LAZY = RANDOM.parent / "lazy"

    lazy = score(LAZY, ROBOT_TINY, db=tmp_path / "lazy.db", progress=False)
    walk = score(RANDOM, ROBOT_TINY, db=tmp_path / "walk.db", progress=False)
    assert lazy["cells"]["ok"] == walk["cells"]["ok"] == 3
    lazy_eps = [e for r in _cells(tmp_path / "lazy.db") for e in json.loads(r[4])]
    assert all(e["J_R"] == 0.0 and e["length"] == 60 for e in lazy_eps)  # standing still reaches no goal
    walk_eps = [e for r in _cells(tmp_path / "walk.db") for e in json.loads(r[4])]
    assert len(walk_eps) == 3 and all(e["length"] == 60 or e["terminated"] for e in walk_eps)
