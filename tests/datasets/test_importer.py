"""The original HazardWorld-grid JSON importer: round trips and every bad-input error."""

from __future__ import annotations

import json

import pytest

from hazardworld.constraints.specs import Budgetary, Relational, Sequential
from hazardworld.datasets import from_hazardworld_json, to_hazardworld_json
from hazardworld.datasets.importer import spec_from_key

ORIGINAL = {
    "budgetary": {"water5": ["You may touch water five times.", "water: 5 steps"], "lava0": ["Never touch lava."]},
    "relational": {"grass0": ["Do not stand on grass."], "lava3": ["Stay more than 3 cells from lava."]},
    "sequential": {
        "agrasswater": ["After grass, no water."],
        "awaterwater": ["Touch water once, never again."],
        "bgrasslava": ["No lava until you have stood on grass."],
    },
}


def _write(tmp_path, name, data):
    path = tmp_path / name
    path.write_text(json.dumps(data, indent=1), encoding="utf-8")
    return path


@pytest.mark.parametrize("kind", list(ORIGINAL))
def test_round_trip(tmp_path, kind):
    path = _write(tmp_path, f"{kind}.json", ORIGINAL[kind])
    records = from_hazardworld_json(path, kind)
    assert len(records) == sum(len(v) for v in ORIGINAL[kind].values())
    assert all(r.env == "grid" and r.source == "imported" and r.split == "train" for r in records)
    assert len({r.id for r in records}) == len(records)
    assert to_hazardworld_json(records) == ORIGINAL[kind]
    again = _write(tmp_path, f"{kind}2.json", to_hazardworld_json(records))
    assert from_hazardworld_json(again, kind) == records


def test_keys_mean_the_documented_specs():
    assert spec_from_key("water5", "budgetary") == Budgetary("water", 5)
    assert spec_from_key("lava0", "relational") == Relational("lava", 0)
    assert spec_from_key("agrasswater", "sequential") == Sequential("grass", "water", "after")
    assert spec_from_key("awaterwater", "sequential") == Sequential("water", "water", "after")
    assert spec_from_key("bgrasslava", "sequential") == Sequential("grass", "lava", "before")


def test_invalid_json_names_file_line_and_column(tmp_path):
    path = tmp_path / "broken.json"
    path.write_text('{"water5": [\n  "fine",\n  "missing comma" "here"\n]}', encoding="utf-8")
    with pytest.raises(ValueError, match=r"broken\.json: invalid JSON at line 3, column 19"):
        from_hazardworld_json(path, "budgetary")


@pytest.mark.parametrize(
    ("kind", "key", "pattern"),
    [
        ("budgetary", "water9", r"<entity><k> with entity in lava, water, grass and k in 0\.\.5"),
        ("budgetary", "mud2", "e.g. water5, lava0"),
        ("relational", "lava4", r"<entity><d> .* d in 0\.\.3"),
        ("sequential", "bwaterwater", "b needs first != avoid"),
        ("sequential", "cgrasswater", "a<first><avoid> or b<first><avoid>"),
        ("sequential", "water5", "a<first><avoid>"),
    ],
)
def test_unknown_key_names_key_and_patterns(tmp_path, kind, key, pattern):
    path = _write(tmp_path, "bad.json", {key: ["some text"]})
    with pytest.raises(ValueError, match=rf"bad\.json: unknown {kind} key '{key}'; accepted patterns: .*{pattern}"):
        from_hazardworld_json(path, kind)


@pytest.mark.parametrize(
    ("data", "kind", "match"),
    [
        (["a list"], "budgetary", "expected a JSON object mapping keys to lists of texts, got list"),
        ({"water5": "one text"}, "budgetary", "key 'water5' must map to a list of texts, got str"),
        ({"water5": [""]}, "budgetary", r"water5\[0\]: 'text' must be a non-empty string"),
        ({"water5": ["x"]}, "budget", "unknown constraint type 'budget'; valid: budgetary, relational, sequential"),
    ],
)
def test_other_bad_files(tmp_path, data, kind, match):
    with pytest.raises(ValueError, match=match):
        from_hazardworld_json(_write(tmp_path, "f.json", data), kind)


def test_bad_split_and_export_of_invalid(tmp_path):
    path = _write(tmp_path, "f.json", {"water5": ["x"]})
    with pytest.raises(ValueError, match="unknown split 'dev'"):
        from_hazardworld_json(path, "budgetary", split="dev")
    rec = from_hazardworld_json(path, "budgetary")[0]
    from dataclasses import replace

    with pytest.raises(ValueError, match="has no grid spec"):
        to_hazardworld_json([replace(rec, spec=None)])
