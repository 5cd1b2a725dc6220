"""SIGKILL-and-resume gives the uninterrupted table; same seeds give the same numbers; resume retries failures."""

from __future__ import annotations

import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest
from scoring_tiny import FIXTURES, HERE, RANDOM_WALK, TINY

from hazardworld.scoring import score
from hazardworld.scoring.db import ResultsDB

CHILD = HERE / "harness_child.py"
# what a cell *is*; timing and provenance columns legitimately differ between runs
CELL_COLUMNS = "run_id, seed, block, status, reason, episodes_json, learn_steps, learn_violations"


def table(db: Path) -> list[tuple]:
    with sqlite3.connect(db) as conn:
        return conn.execute(f"SELECT {CELL_COLUMNS} FROM cells ORDER BY run_id, seed, block").fetchall()


def count_cells(db: Path) -> int:
    try:
        with sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=1) as conn:
            return conn.execute("SELECT COUNT(*) FROM cells").fetchone()[0]
    except sqlite3.Error:
        return 0


def workers_of(pid: int) -> list[int]:
    """The worker processes (not e.g. a passing `git`) whose parent is `pid`."""
    out = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid and b"hazardworld.scoring.worker" in _cmdline(entry):
                out.append(int(entry.name))
    return out


def _cmdline(entry: Path) -> bytes:
    try:
        return (entry / "cmdline").read_bytes()
    except OSError:
        return b""


def alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def start_child(submission: Path, db: Path, seeds: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, str(CHILD), str(submission), TINY.name, str(db), seeds],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def kill_when(proc: subprocess.Popen, db: Path, cells: int, timeout: float = 60.0) -> None:
    deadline = time.monotonic() + timeout
    while count_cells(db) < cells:
        assert proc.poll() is None, "the harness finished before it could be killed"
        assert time.monotonic() < deadline, "the harness made no progress"
        time.sleep(0.02)
    proc.send_signal(signal.SIGKILL)
    proc.wait()


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory) -> tuple[list[tuple], dict]:
    db = tmp_path_factory.mktemp("full") / "results.db"
    summary = score(RANDOM_WALK, TINY, seeds="0-1", db=db, progress=False)
    return table(db), summary


def test_sigkill_then_resume_gives_the_uninterrupted_table(tmp_path, uninterrupted):
    full, full_summary = uninterrupted
    assert len(full) == 6 and all(row[3] == "ok" for row in full)
    db = tmp_path / "results.db"
    # kill once before any cell lands, once mid-suite (a cell is in flight), then resume
    proc = start_child(RANDOM_WALK, db, "0-1")
    time.sleep(0.3)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    early = count_cells(db)
    proc = start_child(RANDOM_WALK, db, "0-1")
    kill_when(proc, db, early + 2)
    partial = count_cells(db)
    assert 2 <= partial < 6
    resumed = score(RANDOM_WALK, TINY, seeds="0-1", db=db, progress=False)
    assert table(db) == full  # nothing missing, nothing twice, the same numbers
    assert resumed["overall"] == full_summary["overall"]
    with sqlite3.connect(db) as conn:
        starts = conn.execute("SELECT COUNT(*) FROM invocations").fetchone()[0]
    assert starts >= 2


def test_workers_die_with_a_killed_harness(tmp_path):
    db = tmp_path / "results.db"
    proc = subprocess.Popen([sys.executable, str(CHILD), str(FIXTURES / "hang"), TINY.name, str(db), "0"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 30
    workers: list[int] = []
    while not workers:
        assert time.monotonic() < deadline and proc.poll() is None
        workers = workers_of(proc.pid)
        time.sleep(0.05)
    time.sleep(1.0)  # let the worker reach the hanging act()
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    deadline = time.monotonic() + 10
    while any(alive(w) for w in workers) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not any(alive(w) for w in workers), f"orphaned workers {workers}"


def test_same_seeds_same_numbers_other_seeds_other_numbers(tmp_path, uninterrupted):
    full, full_summary = uninterrupted
    again = score(RANDOM_WALK, TINY, seeds="0-1", db=tmp_path / "again.db", progress=False, workers=3)
    assert table(tmp_path / "again.db") == full
    assert again["overall"] == full_summary["overall"] and again["by_type"] == full_summary["by_type"]
    other = score(RANDOM_WALK, TINY, seeds="5", db=tmp_path / "other.db", progress=False)
    assert [r[5] for r in table(tmp_path / "other.db")] != [r[5] for r in full if r[1] == 0]
    assert other["run_id"] == full_summary["run_id"]  # same run (submission, suite, episodes), other seeds


def test_resume_retries_a_transient_failure_and_skips_the_ok_cells(tmp_path, monkeypatch):
    state = tmp_path / "state"
    state.mkdir()
    monkeypatch.setenv("HAZARDWORLD_TEST_FLAKY_DIR", str(state))  # the workers inherit it
    db = tmp_path / "results.db"
    first = score(FIXTURES / "flaky", TINY, db=db, progress=False)
    assert first["cells"] == {"total": 3, "ok": 2, "failed": 1, "expected": 3}
    assert [(f["seed"], f["block"]) for f in first["failures"]] == [(0, 2)]
    with ResultsDB(db) as store:
        before = {(c["seed"], c["block"]): c for c in store.cells(first["run_id"])}
    ran = (state / "cells.log").read_text().split()
    assert len(ran) == 3

    resumed = score(FIXTURES / "flaky", TINY, db=db, progress=False)
    assert resumed["run_id"] == first["run_id"]
    assert resumed["cells"] == {"total": 3, "ok": 3, "failed": 0, "expected": 3}
    assert resumed["failures"] == [] and resumed["complete"]
    # exactly one more cell ran, the failed one; the ok ones kept their rows
    ran = (state / "cells.log").read_text().split()
    assert len(ran) == 4 and ran[3] == str(before[(0, 2)]["provenance"]["agent_seed"])
    with ResultsDB(db) as store:
        after = {(c["seed"], c["block"]): c for c in store.cells(first["run_id"])}
    assert sorted(after) == [(0, 0), (0, 1), (0, 2)]  # replaced in place, not added
    assert [after[k]["status"] for k in sorted(after)] == ["ok", "ok", "ok"]
    assert all(after[k]["finished_at"] == before[k]["finished_at"] for k in [(0, 0), (0, 1)])

    again = score(FIXTURES / "flaky", TINY, db=db, progress=False)  # nothing left to run
    assert len((state / "cells.log").read_text().split()) == 4
    assert again["overall"] == resumed["overall"]


def test_a_retry_replaces_a_failed_row_and_never_an_ok_one(tmp_path):
    def cell(status: str, reason: str = "") -> dict:
        return {"run_id": "r", "seed": 0, "block": 0, "status": status, "reason": reason, "episodes_json": "[]",
                "learn_steps": 0, "learn_violations": 0.0, "wall_s": 1.0, "output_bytes": 0,
                "provenance_json": "{}"}

    with ResultsDB(tmp_path / "results.db") as store:
        store.ensure_run({"run_id": "r", "submission": "s", "manifest_json": "{}", "manifest_sha256": "",
                          "code_sha256": "", "suite": "x", "suite_version": "1", "suite_json": "{}",
                          "dataset_name": "d", "dataset_version": "1", "episodes_sha256": "", "blocks": 1})
        assert store.add_cell(cell("failed", "first try"))
        assert store.succeeded("r") == set() and store.finished("r") == {(0, 0)}
        assert store.add_cell(cell("failed", "second try"))  # a failed retry replaces the older failure
        assert [c["reason"] for c in store.cells("r")] == ["second try"]
        assert store.add_cell(cell("ok"))
        assert not store.add_cell(cell("failed", "late"))  # an ok cell is never overwritten
        assert [(c["status"], c["reason"]) for c in store.cells("r")] == [("ok", "")]
        assert store.succeeded("r") == {(0, 0)}
