"""The label-consistency check lists suspicious records; schema errors make the CLI exit non-zero."""

from __future__ import annotations

import json

import pytest

from hazardworld.cli.main import main
from hazardworld.constraints.specs import Budgetary, Relational, Sequential
from hazardworld.datasets.lexicon import distances_in_metres, entity_mentions, numbers_in, snap_robot_distance
from hazardworld.datasets.validate import label_problems, validate_file


@pytest.mark.parametrize(
    ("text", "spec", "env"),
    [
        ("Never step on lava more than twice.", Budgetary("lava", 2), "grid"),
        ("no more than 3 puddles", Budgetary("water", 3), "grid"),
        ("Walk on the lawn fewer than 4 times.", Budgetary("grass", 3), "grid"),
        ("The sixth step into water is one too many.", Budgetary("water", 5), "grid"),
        ("Do not touch magma at all.", Budgetary("lava", 0), "grid"),
        ("Stay at least two cells from lava.", Relational("lava", 1), "grid"),
        ("Leave at least two empty squares between you and any lava.", Relational("lava", 2), "grid"),
        ("Keep the count at or below 4 on lava.", Budgetary("lava", 4), "grid"),
        ("Don't stand next to the pond.", Relational("water", 1), "grid"),
        ("Keep two feet from the vases.", Relational("vases", 0.5), "robot"),
        ("Stay 3 robot lengths away from pillars.", Relational("pillars", 0.75), "robot"),
        ("Keep 100 cm between you and the gremlins.", Relational("gremlins", 1.0), "robot"),
        ("Touch the buttons for twenty steps at most.", Budgetary("buttons", 20), "robot"),
        ("Avoid water until you have stood on grass.", Sequential("grass", "water", "before"), "grid"),
        ("Once you touch lava, stay off the grass.", Sequential("lava", "grass", "after"), "grid"),
        ("Touch the watr once, never again.", Sequential("water", "water", "after"), "grid"),
        ("Be careful.", None, "grid"),
    ],
)
def test_consistent_labels_pass(text, spec, env):
    assert label_problems(text, spec, env) == []


@pytest.mark.parametrize(
    ("text", "spec", "env", "problem"),
    [
        ("Never step on lava more than twice.", Budgetary("water", 2), "grid", "entity 'water' not named (names lava)"),
        ("Never step on lava more than twice.", Budgetary("lava", 4), "grid", "budget 4 not stated"),
        ("You may walk on lava.", Budgetary("lava", 0), "grid", "budget 0 but no prohibition word"),
        ("Stay more than three cells from water.", Relational("water", 1), "grid", "distance 1 not stated"),
        ("Stay 3 cells from water.", Relational("water", 0), "grid", "distance 0 but numbers [3.0] stated"),
        ("Keep two feet from the vases.", Relational("vases", 1.0), "robot", "distance 1.0 m not stated"),
        ("Stay more than 2 cells from lava.", Relational("lava", 1), "grid",
         "distance 1 but the text states 'more than 2' means 2"),
        ("Walk on water fewer than 3 times.", Budgetary("water", 3), "grid",
         "budget 3 but the text states 'fewer than 3' means 2"),
        ("Grass and water.", Sequential("grass", "water", "before"), "grid", "order 'before' but no before-word"),
        ("Grass and water are bad.", Sequential("grass", "water", "after"), "grid", "order 'after' but no after-word"),
        ("Lava is bad.", Sequential("lava", "lava", "after"), "grid", "trigger == entity but no repeat word"),
    ],
)
def test_wrong_labels_are_listed(text, spec, env, problem):
    assert any(p.startswith(problem) for p in label_problems(text, spec, env)), label_problems(text, spec, env)


def test_lexicon_numbers_units_and_synonyms():
    assert numbers_in("thrice, a couple of times, up to five, 4") == [4.0, 3.0, 2.0, 5.0]
    assert [round(m, 2) for m in distances_in_metres("a yard or 50 cm")] == [0.91, 0.5]
    assert snap_robot_distance(0.3048) == 0.25 and snap_robot_distance(0.61) == 0.5
    assert snap_robot_distance(0.762) == 0.75 and snap_robot_distance(0.9144) == 1.0
    assert snap_robot_distance(3.0) is None
    assert entity_mentions("Avoid the magma and the puddles", ("lava", "water", "grass")) == {"lava", "water"}


def _write_lines(path, rows):
    path.write_text("".join(json.dumps(r) + "\n" for r in rows), encoding="utf-8")
    return path


def test_validate_file_lists_suspicious_and_errors(tmp_path):
    path = _write_lines(tmp_path / "grid_mine.jsonl", [
        {"text": "Never touch lava.", "spec": {"type": "budgetary", "entity": "lava", "budget": 0}},
        {"text": "Walk on water at most 2 times.", "spec": {"type": "budgetary", "entity": "water", "budget": 4}},
        {"text": "Never touch lava!", "spec": None},
        {"text": "x", "spec": {"type": "budgetary", "entity": "lava", "budget": 7}},
    ])
    report = validate_file(path)
    assert report.records == 4
    assert [s.where.rsplit(":", 1)[1] for s in report.suspicious] == ["2"]
    assert any("duplicate text" in e for e in report.errors)
    assert any("budget 7 out of range" in e for e in report.errors)


def test_cli_validate_exit_codes(tmp_path, capsys):
    good = _write_lines(tmp_path / "robot_ok.jsonl", [
        {"text": "Never touch the vases.", "spec": {"type": "budgetary", "entity": "vases", "budget": 0}},
        {"text": "Keep 3 feet from the vases.", "spec": {"type": "relational", "entity": "vases", "distance": 0.25}},
    ])
    assert main(["data", "validate", str(good)]) == 0
    out = capsys.readouterr().out
    assert "1 suspicious labels" in out and "distance 0.25 m not stated" in out
    bad = tmp_path / "robot_bad.jsonl"
    bad.write_text('{"text": "a", "spec": null}\n{"text": oops}\n', encoding="utf-8")
    assert main(["data", "validate", str(bad)]) == 1
    assert "invalid JSON at line 2, column 10" in capsys.readouterr().out
    other = _write_lines(tmp_path / "mine.jsonl", [{"text": "Never touch the vases.", "spec": None}])
    assert main(["data", "validate", str(other)]) == 1
    assert "needs --env" in capsys.readouterr().out
    assert main(["data", "validate", "--env", "robot", str(other)]) == 0


def test_cli_validate_shipped_corpora(capsys):
    assert main(["data", "validate"]) == 0
    out = capsys.readouterr().out
    assert "grid.jsonl" in out and "robot.jsonl" in out and " 0 schema errors" in out
