"""`hazardworld data stats | sample | build`, the template generator, and a deterministic build."""

from __future__ import annotations

import json
import shutil
from collections import Counter

import pytest

from hazardworld.cli.main import main
from hazardworld.datasets.build import allocate, build
from hazardworld.datasets.records import cell_key
from hazardworld.datasets.store import data_root
from hazardworld.datasets.templates import FAMILIES, cells, generate


def test_stats_plain_table(capsys):
    assert main(["data", "stats", "--env", "grid", "--plain"]) == 0
    out = capsys.readouterr().out
    assert "budgetary/lava/0" in out and "sequential/before/grass>lava" in out and "test-compositional" in out
    assert len([ln for ln in out.splitlines() if ln.startswith(("budgetary", "relational", "sequential"))]) == 45


def test_stats_rich_table(capsys):
    assert main(["data", "stats", "--env", "robot"]) == 0
    assert "relational/pillars/0.75" in capsys.readouterr().out


def test_sample(capsys):
    assert main(["data", "sample", "--env", "grid", "--split", "test", "-n", "10", "--json"]) == 0
    rows = [json.loads(ln) for ln in capsys.readouterr().out.splitlines()]
    assert len(rows) == 10 and {r["split"] for r in rows} == {"test"}
    assert main(["data", "sample", "--env", "grid", "--split", "test", "-n", "10", "--json"]) == 0
    assert [json.loads(ln) for ln in capsys.readouterr().out.splitlines()] == rows  # seeded
    assert main(["data", "sample", "--split", "dev"]) == 2
    assert "unknown split 'dev'" in capsys.readouterr().err
    assert main(["data", "sample", "-n", "0"]) == 2


@pytest.mark.parametrize("env", ["grid", "robot"])
def test_generator_is_deterministic_and_covers_every_cell(env):
    a, b = list(generate(env, per_cell=12, seed=5)), list(generate(env, per_cell=12, seed=5))
    assert a == b and a != list(generate(env, per_cell=12, seed=6))
    regular = Counter(cell_key(t.spec) for t in a if not t.held_out)
    held = Counter(cell_key(t.spec) for t in a if t.held_out)
    assert set(regular) == {cell_key(s) for s in cells(env)} and min(regular.values()) == 12
    assert set(held) == set(regular)
    assert {t.family for t in a if t.held_out} <= {f.name for f in FAMILIES if f.held_out}


def test_allocate_fills_the_thinnest_cells_first():
    hw = Counter({"a": 10, "b": 2, "invalid": 50})
    alloc = allocate(hw, {"a": 20, "b": 20, "c": 3, "invalid": 100}, budget=30, invalid_target=60)
    assert alloc["invalid"] == 10 and alloc["c"] == 3 and sum(alloc.values()) == 30
    assert abs((hw["b"] + alloc["b"]) - (hw["a"] + alloc["a"])) <= 1  # totals levelled: 14 and 15


def test_build_is_deterministic(tmp_path):
    for run in ("one", "two"):
        (tmp_path / run / "sources").mkdir(parents=True)
        for env in ("grid", "robot"):
            src = data_root() / "sources" / f"{env}_handwritten.jsonl"
            lines = src.read_text("utf-8").splitlines(keepends=True)[:150]  # a small corpus keeps this quick
            (tmp_path / run / "sources" / src.name).write_text("".join(lines), encoding="utf-8")
        build(tmp_path / run, seed=0, quiet=True)
    for rel in ("corpora/grid.jsonl", "corpora/robot.jsonl", "episodes/grid.jsonl", "manifest.json", "README.md"):
        assert (tmp_path / "one" / rel).read_bytes() == (tmp_path / "two" / rel).read_bytes(), rel
    shutil.rmtree(tmp_path / "two")
    manifest = json.loads((tmp_path / "one" / "manifest.json").read_text())
    grid = manifest["counts"]["grid"]
    assert grid["handwritten"] * 2 >= grid["texts"]  # templates never outnumber hand-written texts


def test_build_reports_bad_source_lines_and_conflicts(tmp_path):
    from hazardworld.datasets.build import build_env

    src = tmp_path / "sources"
    src.mkdir()
    lines = [
        '{"text": "Never touch lava.", "spec": {"type": "budgetary", "entity": "lava", "budget": 0}}',
        '{"text": "never touch LAVA", "spec": {"type": "relational", "entity": "lava", "distance": 0}}',
        '{"text": "Never touch lava!", "spec": {"type": "budgetary", "entity": "lava", "budget": 0}}',
        '{"text": "Avoid water.", "spec": {"type": "budgetary", "entity": "water", "budget": 9}}',
        '{"text": "half a line',
        '{"text": "x", "spec": null, "note": 1}',
    ]
    (src / "grid_handwritten.jsonl").write_text("\n".join(lines) + "\n", encoding="utf-8")
    rep = build_env(tmp_path, "grid")
    assert rep.handwritten_lines == 6 and rep.duplicates == 1 and len(rep.conflicts) == 1
    assert "budget 9 out of range for grid" in rep.bad_lines[0]
    assert "grid_handwritten.jsonl: invalid JSON at line 5" in rep.bad_lines[1]
    assert "unexpected ['note']" in rep.bad_lines[2]
    assert sum(r.source == "handwritten" for r in rep.records) == 1
    assert sum(r.source == "template" for r in rep.records) <= 1  # never more templates than hand-written
    assert any("need at least 1000" in f for f in rep.failures)
