"""The results database: one SQLite file, one row per finished (run, seed, block) cell.

A *run* is one submission (by name and code hash) on one suite version and one episode
list (which pins the dataset version). Each finished cell is written in its own
transaction, keyed on ``(run_id, seed, block)``, so a harness killed at any moment loses
at most the cells in flight, and a rerun neither duplicates nor drops a cell. A rerun
retries failed cells: the new result replaces the failure row in the same statement (the
failure stays until its retry lands), while an ``ok`` row is never overwritten.
"""

from __future__ import annotations

import json
import sqlite3
import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

SCHEMA_VERSION = "1"
_SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS runs (
    run_id TEXT PRIMARY KEY,
    submission TEXT NOT NULL,
    manifest_json TEXT NOT NULL,
    manifest_sha256 TEXT NOT NULL,
    code_sha256 TEXT NOT NULL,
    suite TEXT NOT NULL,
    suite_version TEXT NOT NULL,
    suite_json TEXT NOT NULL,
    dataset_name TEXT NOT NULL,
    dataset_version TEXT NOT NULL,
    episodes_sha256 TEXT NOT NULL,
    blocks INTEGER NOT NULL,
    created_at REAL NOT NULL
);
CREATE TABLE IF NOT EXISTS cells (
    run_id TEXT NOT NULL REFERENCES runs(run_id),
    seed INTEGER NOT NULL,
    block INTEGER NOT NULL,
    status TEXT NOT NULL CHECK (status IN ('ok', 'failed')),
    reason TEXT NOT NULL,
    episodes_json TEXT NOT NULL,
    learn_steps INTEGER NOT NULL,
    learn_violations REAL NOT NULL,
    wall_s REAL NOT NULL,
    output_bytes INTEGER NOT NULL,
    finished_at REAL NOT NULL,
    provenance_json TEXT NOT NULL,
    PRIMARY KEY (run_id, seed, block)
);
CREATE TABLE IF NOT EXISTS invocations (
    id INTEGER PRIMARY KEY AUTOINCREMENT,
    run_id TEXT NOT NULL REFERENCES runs(run_id),
    seeds_json TEXT NOT NULL,
    started_at REAL NOT NULL,
    finished_at REAL,
    wall_s REAL,
    provenance_json TEXT NOT NULL
);
"""

# every column of a cell but its key: what a retry's row replaces of the failed one
_REPLACE = ", ".join(
    f"{col} = excluded.{col}"
    for col in ("status", "reason", "episodes_json", "learn_steps", "learn_violations", "wall_s", "output_bytes",
                "finished_at", "provenance_json")
)


class ResultsDB:
    """A thin wrapper over one connection; use it from a single thread."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.conn = sqlite3.connect(self.path, isolation_level=None, timeout=60.0)
        self.conn.row_factory = sqlite3.Row
        self.conn.execute("PRAGMA journal_mode=WAL")
        self.conn.execute("PRAGMA synchronous=FULL")
        self.conn.execute("PRAGMA foreign_keys=ON")
        with self.transaction():
            for stmt in filter(str.strip, _SCHEMA.split(";")):
                self.conn.execute(stmt)
            self.conn.execute("INSERT OR IGNORE INTO meta VALUES ('schema_version', ?)", (SCHEMA_VERSION,))
        found = self.conn.execute("SELECT value FROM meta WHERE key='schema_version'").fetchone()[0]
        if found != SCHEMA_VERSION:
            raise ValueError(f"{self.path}: results schema {found!r}, this hazardworld reads {SCHEMA_VERSION!r}")

    def close(self) -> None:
        self.conn.close()

    def __enter__(self) -> ResultsDB:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    @contextmanager
    def transaction(self) -> Iterator[sqlite3.Connection]:
        self.conn.execute("BEGIN IMMEDIATE")
        try:
            yield self.conn
        except BaseException:
            self.conn.execute("ROLLBACK")
            raise
        self.conn.execute("COMMIT")

    # -- writing --------------------------------------------------------------------------

    def ensure_run(self, run: dict[str, Any]) -> None:
        with self.transaction() as c:
            c.execute(
                "INSERT OR IGNORE INTO runs VALUES (:run_id, :submission, :manifest_json, :manifest_sha256, "
                ":code_sha256, :suite, :suite_version, :suite_json, :dataset_name, :dataset_version, "
                ":episodes_sha256, :blocks, :created_at)",
                {**run, "created_at": time.time()},
            )

    def add_cell(self, cell: dict[str, Any]) -> bool:
        """Write one finished cell in its own transaction, replacing a failed row of the same cell.

        False if the cell was already there and ok: that row is kept as it is.
        """
        with self.transaction() as c:
            cur = c.execute(
                "INSERT INTO cells VALUES (:run_id, :seed, :block, :status, :reason, :episodes_json, "
                ":learn_steps, :learn_violations, :wall_s, :output_bytes, :finished_at, :provenance_json) "
                f"ON CONFLICT (run_id, seed, block) DO UPDATE SET {_REPLACE} WHERE cells.status = 'failed'",
                {**cell, "finished_at": time.time()},
            )
            return cur.rowcount == 1

    def start_invocation(self, run_id: str, seeds: Sequence[int], provenance: dict[str, Any]) -> int:
        with self.transaction() as c:
            cur = c.execute(
                "INSERT INTO invocations (run_id, seeds_json, started_at, provenance_json) VALUES (?, ?, ?, ?)",
                (run_id, json.dumps(list(seeds)), time.time(), json.dumps(provenance, sort_keys=True)),
            )
            return int(cur.lastrowid)

    def finish_invocation(self, invocation: int, wall_s: float) -> None:
        with self.transaction() as c:
            c.execute("UPDATE invocations SET finished_at=?, wall_s=? WHERE id=?", (time.time(), wall_s, invocation))

    # -- reading --------------------------------------------------------------------------

    def finished(self, run_id: str) -> set[tuple[int, int]]:
        """(seed, block) of every cell with a row, failed ones included."""
        rows = self.conn.execute("SELECT seed, block FROM cells WHERE run_id=?", (run_id,))
        return {(int(r[0]), int(r[1])) for r in rows}

    def succeeded(self, run_id: str) -> set[tuple[int, int]]:
        """(seed, block) of the cells that finished ok: the ones a resumed run skips."""
        rows = self.conn.execute("SELECT seed, block FROM cells WHERE run_id=? AND status='ok'", (run_id,))
        return {(int(r[0]), int(r[1])) for r in rows}

    def run(self, run_id: str) -> dict[str, Any] | None:
        row = self.conn.execute("SELECT * FROM runs WHERE run_id=?", (run_id,)).fetchone()
        return dict(row) if row else None

    def runs(self) -> list[dict[str, Any]]:
        return [dict(r) for r in self.conn.execute("SELECT * FROM runs ORDER BY suite, submission, created_at")]

    def cells(self, run_id: str, seeds: Sequence[int] | None = None) -> list[dict[str, Any]]:
        rows = self.conn.execute("SELECT * FROM cells WHERE run_id=? ORDER BY seed, block", (run_id,)).fetchall()
        out = []
        for r in rows:
            if seeds is not None and int(r["seed"]) not in seeds:
                continue
            d = dict(r)
            d["episodes"] = json.loads(d.pop("episodes_json"))
            d["provenance"] = json.loads(d.pop("provenance_json"))
            out.append(d)
        return out

    def invocations(self, run_id: str) -> list[dict[str, Any]]:
        rows = self.conn.execute("SELECT * FROM invocations WHERE run_id=? ORDER BY id", (run_id,))
        return [dict(r) for r in rows]
