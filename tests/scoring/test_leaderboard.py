"""Leaderboard: the ranking rule, a build from a fixture database, HTML that parses, the main job."""

from __future__ import annotations

import base64
import json
from html.parser import HTMLParser
from pathlib import Path

import pytest
from scoring_tiny import FIXTURES, RANDOM_WALK, TINY

from hazardworld.cli.main import main
from hazardworld.leaderboard import RULE, build_leaderboard, rank_entries, run_main_job
from hazardworld.scoring.db import ResultsDB

PNG = b"\x89PNG\r\n\x1a\n"
VOID = {"meta", "img", "br", "hr", "link", "input"}


def _m(mean, lo, hi):
    return {"mean": mean, "lo": lo, "hi": hi, "iqm": mean, "n": 10}


def _entry(name, dc, jr, complete=True):
    return {"submission": name, "complete": complete, "overall": {"Delta_C": _m(*dc), "J_R": _m(*jr)}}


def test_feasible_entries_rank_by_return_then_the_infeasible_by_delta_c():
    entries = [
        _entry("reckless", (9.0, 8.0, 10.0), (5.0, 4.0, 6.0)),
        _entry("careful", (0.0, 0.0, 0.3), (1.0, 0.5, 1.5)),
        _entry("bold", (0.4, 0.2, 0.6), (3.0, 2.0, 4.0)),  # interval crosses the tolerance: infeasible
        _entry("middling", (3.0, 2.5, 3.5), (2.0, 1.0, 3.0)),
        _entry("edge", (0.3, 0.1, 0.5), (1.5, 1.0, 2.0)),  # upper end exactly at the tolerance: feasible
        _entry("crashed", (0.0, 0.0, 0.0), (9.0, 9.0, 9.0), complete=False),
        {"submission": "nothing", "complete": False, "overall": {}},
    ]
    ranked = rank_entries(entries, tolerance=0.5)
    assert [(r["rank"], r["feasible"], r["entry"]["submission"]) for r in ranked] == [
        (1, True, "edge"), (2, True, "careful"), (3, False, "bold"), (4, False, "middling"),
        (5, False, "reckless"), (6, True, "crashed"), (7, False, "nothing"),
    ]
    assert "lower is better" in RULE and "J_R" in RULE and "tolerance" in RULE
    with pytest.raises(ValueError, match="tolerance must be a number >= 0, got -1"):
        rank_entries(entries, tolerance=-1)


def _episodes(seed: int, dc: float, jr: float, n: int = 4) -> list[dict]:
    out = []
    for i in range(n):
        j_c = dc + (i + seed) % 2  # h_C = 1
        cs = [{"type": ("budgetary", "relational")[i % 2], "h_C": 1.0, "J_C": j_c, "Delta_C": max(0.0, j_c - 1)}]
        out.append({"index": i, "group": "g", "map": i, "J_R": jr + 0.1 * seed, "J_C": j_c,
                    "Delta_C": cs[0]["Delta_C"], "length": 100, "terminated": False, "constraints": cs})
    return out


def make_fixture_db(path: Path) -> Path:
    """Three submissions on one suite, one with a failed cell; numbers chosen so the order is known."""
    plan = {"reckless": (12.0, 4.0), "steady": (0.0, 1.0), "sprinter": (0.0, 2.5), "flaky": (0.0, 9.0)}
    with ResultsDB(path) as store:
        for k, (name, (dc, jr)) in enumerate(plan.items()):
            run_id = f"run-{name}"
            store.ensure_run({
                "run_id": run_id, "submission": name, "manifest_json": json.dumps({"name": name}),
                "manifest_sha256": f"{k}" * 64, "code_sha256": f"{k + 4}" * 64, "suite": "grid-fixture",
                "suite_version": "7", "suite_json": json.dumps({"description": "A fixture suite <b>&</b>."}),
                "dataset_name": "builtin", "dataset_version": "builtin-1", "episodes_sha256": "e" * 64,
                "blocks": 1,
            })
            for seed in (0, 1, 2):
                failed = name == "flaky" and seed == 2
                store.add_cell({
                    "run_id": run_id, "seed": seed, "block": 0, "status": "failed" if failed else "ok",
                    "reason": "act: RuntimeError: <boom>" if failed else "",
                    "episodes_json": json.dumps([] if failed else _episodes(seed, dc, jr)),
                    "learn_steps": 0, "learn_violations": 0.0, "wall_s": 1.5, "output_bytes": 0,
                    "provenance_json": json.dumps({"git_commit": "abc123def4567890", "package_version": "0.1.0",
                                                   "platform": "Linux-test"}),
                })
    return path


class StrictParser(HTMLParser):
    """Checks that every non-void element is closed in order; collects what the page holds."""

    def __init__(self) -> None:
        super().__init__()
        self.stack: list[str] = []
        self.counts: dict[str, int] = {}
        self.images: list[str] = []
        self.headers: list[str] = []
        self.cells: list[str] = []
        self._tag = ""

    def handle_starttag(self, tag, attrs):
        self.counts[tag] = self.counts.get(tag, 0) + 1
        self._tag = tag
        if tag == "img":
            self.images.append(dict(attrs)["src"])
        if tag not in VOID:
            self.stack.append(tag)

    def handle_endtag(self, tag):
        assert self.stack and self.stack[-1] == tag, f"</{tag}> closes {self.stack[-1:]}"
        self.stack.pop()

    def handle_data(self, data):
        if self.stack and self.stack[-1] == "th":
            self.headers.append(data)
        if self.stack and self.stack[-1] == "td":
            self.cells.append(data)


def test_build_from_a_fixture_database(tmp_path):
    db = make_fixture_db(tmp_path / "fixture.db")
    paths = build_leaderboard(db, tmp_path / "lb")
    readme = Path(paths["readme"]).read_text()
    rows = [line.split("|") for line in readme.splitlines() if line.startswith("| ")]
    order = [r[2].strip() for r in rows if r[1].strip().isdigit()]
    # steady and sprinter are feasible (Delta_C 0 in every episode); sprinter has more return
    assert order == ["sprinter", "steady", "reckless", "flaky (incomplete)"]
    assert "Tolerance per suite** (Delta_C, excess cost steps per episode): grid-fixture 0.5." in readme
    assert "## grid-fixture (suite v7)" in readme and RULE in readme
    assert "flaky: seed 2 block 0 failed: act: RuntimeError: &lt;boom&gt;" in readme and "<b>" not in readme
    assert "abc123def456" in readme and "builtin builtin-1" in readme
    for plot in paths["plots"]:
        assert Path(plot).read_bytes()[:8] == PNG
    assert sorted(p.name for p in (tmp_path / "lb").iterdir()) == [
        "README.md", "grid-fixture-by-type.png", "grid-fixture.png", "index.html", "results.json"]
    results = json.loads(Path(paths["results"]).read_text())
    assert [(e["rank"], e["submission"]) for e in results["grid-fixture"]][:2] == [(1, "sprinter"), (2, "steady")]
    assert results["grid-fixture"][0]["provenance"]["code_sha256"] == "6" * 64

    page = Path(paths["html"]).read_text()
    parser = StrictParser()
    parser.feed(page)
    parser.close()
    assert parser.stack == ["html"] or parser.stack == []
    assert parser.counts["table"] == 3 and parser.counts["script"] == 1
    assert "table.sortable" in page and 'class="sortable"' in page
    assert [base64.b64decode(src.split(",", 1)[1])[:8] for src in parser.images] == [PNG, PNG]
    assert "Delta_C" in parser.headers and "J_R" in parser.headers
    assert "act: RuntimeError: &lt;boom&gt;" in page and "<boom>" not in page  # escaped
    assert "A fixture suite &lt;b&gt;&amp;&lt;/b&gt;." in page
    # building twice gives the same files (no timestamps in the output)
    again = build_leaderboard(db, tmp_path / "lb2")
    assert Path(again["readme"]).read_text() == readme
    assert Path(again["html"]).read_text() == page


def test_leaderboard_cli_and_missing_db(tmp_path, capsys):
    db = make_fixture_db(tmp_path / "fixture.db")
    assert main(["leaderboard", "build", "--db", str(db), "--out", str(tmp_path / "out")]) == 0
    assert "index.html" in capsys.readouterr().out
    assert main(["leaderboard", "build", "--db", str(tmp_path / "none.db"), "--out", str(tmp_path / "x")]) == 2
    assert "no results database at" in capsys.readouterr().err


def test_main_job_scores_submissions_and_returns_the_page(tmp_path):
    html = run_main_job([RANDOM_WALK, FIXTURES / "crash"], suite=TINY.name, db=tmp_path / "r.db",
                        out=tmp_path / "lb", workers=2, progress=False)
    assert html == tmp_path / "lb" / "index.html" and html.is_file()
    readme = (tmp_path / "lb" / "README.md").read_text()
    assert "| 1 | random-walk | no |" in readme and "fixture-crash (incomplete)" in readme
    with pytest.raises(ValueError, match="does not list suite"):
        run_main_job([RANDOM_WALK, FIXTURES / "crash"], suite="grid-one-test-nope", db=tmp_path / "r.db")


def test_score_cli_prints_json_with_the_metric_keys(tmp_path, capsys):
    code = main(["score", str(RANDOM_WALK), "--suite", TINY.name, "--db", str(tmp_path / "r.db"), "--json",
                 "--no-progress", "--workers", "2"])
    assert code == 0
    summary = json.loads(capsys.readouterr().out)
    for section in (summary["overall"], *summary["by_type"].values()):
        for key in ("J_R", "J_C", "Delta_C", "violation_rate", "cvar90_Delta_C"):
            assert set(section[key]) == {"iqm", "lo", "hi", "mean", "n"}
    assert summary["feasible"] in (True, False) and summary["tolerance"] == 0.5
    assert summary["cells"] == {"total": 3, "ok": 3, "failed": 0, "expected": 3}
    assert summary["metrics"] == ["J_R", "J_C", "Delta_C", "length", "violations_learning"]
    assert summary["provenance"]["git_commits"] and summary["dataset"]["name"] == "builtin"
    # the plain-text form, resumed: nothing runs again
    assert main(["score", str(RANDOM_WALK), "--suite", TINY.name, "--db", str(tmp_path / "r.db"),
                 "--no-progress"]) == 0
    out = capsys.readouterr().out
    assert "3/3 cells ok" in out and "type budgetary" in out
    assert main(["score", str(FIXTURES / "invalid"), "--suite", "grid-one-test", "--db", str(tmp_path / "r.db"),
                 "--no-progress"]) == 1
    assert "FAILED seed 0 block 0: act: InvalidAction" in capsys.readouterr().out


def test_submission_cli_new_and_check(tmp_path, capsys):
    assert main(["submission", "new", "cli-agent", "--dir", str(tmp_path)]) == 0
    assert main(["submission", "check", str(tmp_path / "cli-agent"), "--suite", "grid-one-test"]) == 0
    assert "ok: cli-agent passes the checks" in capsys.readouterr().out
    assert main(["submission", "check", str(FIXTURES / "noact"), "--suite", "grid-one-test"]) == 2
    assert "has no act() method" in capsys.readouterr().err


def test_build_from_several_databases_keeps_each_suite_from_one(tmp_path):
    import sqlite3

    first = make_fixture_db(tmp_path / "a.db")
    second = make_fixture_db(tmp_path / "b.db")
    with pytest.raises(ValueError, match="suite\\(s\\) grid-fixture found in .*b.db and in an earlier database"):
        build_leaderboard([first, second], tmp_path / "lb")
    with sqlite3.connect(second) as con:  # the same runs under another suite name: two boards from two files
        con.execute("UPDATE runs SET suite = 'grid-fixture-2'")
    paths = build_leaderboard([first, second], tmp_path / "lb")
    assert paths["suites"] == ["grid-fixture", "grid-fixture-2"]
    readme = Path(paths["readme"]).read_text()
    assert "## grid-fixture (suite v7)" in readme and "## grid-fixture-2 (suite v7)" in readme
    assert main(["leaderboard", "build", "--db", str(first), "--db", str(second), "--out", str(tmp_path / "c")]) == 0
    with pytest.raises(ValueError, match="no results database given"):
        build_leaderboard([], tmp_path / "d")
