"""Misbehaving agents are recorded as failed cells with the reason, and the suite goes on."""

from __future__ import annotations

import json
import sqlite3

from scoring_tiny import FIXTURES, LEARN, ONE, RANDOM_WALK, TINY

from hazardworld.scoring import Limits, score
from hazardworld.scoring.db import ResultsDB


def _score(name, tmp_path, limits=None, suite=ONE, workers=1):
    db = tmp_path / "results.db"
    summary = score(FIXTURES / name, suite, db=db, progress=False, limits=limits, workers=workers)
    return summary, db


def _reasons(summary):
    return [f["reason"] for f in summary["failures"]]


def test_crash_on_multi_constraint_episodes_fails_that_cell_only(tmp_path):
    summary, db = _score("crash", tmp_path, suite=TINY, workers=2)
    assert summary["cells"] == {"total": 3, "ok": 2, "failed": 1, "expected": 3}
    assert summary["failures"] == [
        {"seed": 0, "block": 2, "reason": "act: RuntimeError: boom: this agent cannot handle two constraints"}
    ]
    assert not summary["complete"]
    # the two one-constraint blocks still give numbers: 2 episodes
    assert summary["overall"]["J_R"]["n"] == 2
    with ResultsDB(db) as store:
        (cell,) = [c for c in store.cells(summary["run_id"]) if c["status"] == "failed"]
        assert cell["episodes"] == [] and "boom" in cell["reason"]


def test_hanging_agent_is_killed_at_the_wall_clock_limit(tmp_path):
    summary, _ = _score("hang", tmp_path, Limits(wall_s=2.0), suite=TINY, workers=3)
    assert summary["cells"]["failed"] == 3
    assert set(_reasons(summary)) == {"timed out: still running after the wall-clock limit of 2 s"}
    with ResultsDB(tmp_path / "results.db") as store:
        walls = [c["wall_s"] for c in store.cells(summary["run_id"])]
    assert all(2.0 <= w < 10.0 for w in walls), walls


def test_invalid_action_names_the_value_and_the_valid_ones(tmp_path):
    summary, _ = _score("invalid", tmp_path)
    assert summary["cells"]["failed"] == 1
    assert set(_reasons(summary)) == {
        "act: InvalidAction: act() returned 7 (int), not a valid action: return an int in 0..3 "
        "(action space Discrete(4))"
    }


def test_output_flood_is_cut_at_the_output_limit(tmp_path):
    summary, db = _score("flood", tmp_path, Limits(wall_s=30, output_bytes=256 * 1024))
    assert summary["cells"]["failed"] == 1
    assert all(r.startswith("output limit: the agent wrote more than 262144 bytes") for r in _reasons(summary))
    with ResultsDB(db) as store:
        sizes = [c["output_bytes"] for c in store.cells(summary["run_id"])]
    # bounded: the harness stops reading soon after the limit (one pipe read past it at most)
    assert all(256 * 1024 < n <= 256 * 1024 + 65536 for n in sizes), sizes


def test_garbage_on_stdout_does_not_corrupt_the_protocol(tmp_path):
    """chatty prints protocol-looking lines and binary junk but acts like the random walk."""
    chatty, _ = _score("chatty", tmp_path / "a")
    walk = score(RANDOM_WALK, ONE, db=tmp_path / "b" / "results.db", progress=False)
    assert chatty["complete"] and chatty["cells"]["ok"] == 1
    assert chatty["overall"] == walk["overall"]
    with sqlite3.connect(tmp_path / "a" / "results.db") as conn:
        sizes = [r[0] for r in conn.execute("SELECT output_bytes FROM cells")]
    assert all(n > 0 for n in sizes)


def test_missing_act_is_an_interface_error(tmp_path):
    summary, _ = _score("noact", tmp_path)
    reasons = set(_reasons(summary))
    assert len(reasons) == 1
    (reason,) = reasons
    assert reason.startswith("interface: SubmissionError: agent:Agent has no act() method")


def test_agent_that_kills_its_process_is_reported_with_exit_code_and_output(tmp_path):
    summary, _ = _score("exits", tmp_path)
    assert set(_reasons(summary)) == {
        "the worker ended with exit code 7 before reporting a result; last output: about to leave"
    }


def test_memory_limit_applies_in_the_worker(tmp_path):
    summary, _ = _score("hog", tmp_path, Limits(wall_s=30, memory_mb=1024))
    assert summary["cells"]["failed"] == 1
    assert all(r.startswith("act: MemoryError") and r.endswith("(the memory limit is 1024 MiB)")
               for r in _reasons(summary))


def test_learning_budget_is_enforced_and_its_violations_counted(tmp_path):
    summary, db = _score("learner", tmp_path, suite=LEARN)
    assert summary["complete"]
    with ResultsDB(db) as store:
        (cell,) = store.cells(summary["run_id"])
    assert cell["learn_steps"] == 300
    assert cell["learn_violations"] > 0
    assert summary["overall"]["violations_learning"]["iqm"] == cell["learn_violations"]
    # the same again gives the same count (the learning envs' resets are seeded)
    again, db2 = _score("learner", tmp_path / "again", suite=LEARN)
    with ResultsDB(db2) as store:
        assert store.cells(again["run_id"])[0]["learn_violations"] == cell["learn_violations"]


def test_failed_cells_rerun_on_resume_unless_kept(tmp_path):
    first, db = _score("crash", tmp_path, suite=TINY, workers=2)

    def finished_at() -> dict:
        with ResultsDB(db) as store:
            return {(c["seed"], c["block"]): c["finished_at"] for c in store.cells(first["run_id"])}

    before = finished_at()
    kept = score(FIXTURES / "crash", TINY, db=db, progress=False, retry_failed=False)
    assert kept["failures"] == first["failures"] and finished_at() == before  # nothing ran
    second = score(FIXTURES / "crash", TINY, db=db, progress=False)
    assert json.dumps(second["failures"]) == json.dumps(first["failures"])  # a lasting failure stays one
    after = finished_at()
    assert sorted(after) == sorted(before) == [(0, 0), (0, 1), (0, 2)]
    assert after[(0, 2)] > before[(0, 2)]  # the failed cell ran again
    assert all(after[k] == before[k] for k in [(0, 0), (0, 1)])  # the finished ones did not
