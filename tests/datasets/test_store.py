"""Versioning and checksums: a shipped file that changed after the build is refused, with a clear error."""

from __future__ import annotations

import json
import shutil

import pytest

import hazardworld.datasets as hd
from hazardworld.datasets.records import record_from_json
from hazardworld.datasets.store import ChecksumError, data_root, read_manifest, verified_bytes


@pytest.fixture()
def data_copy(tmp_path):
    root = tmp_path / "data"
    for sub in ("corpora", "maps", "episodes"):
        shutil.copytree(data_root() / sub, root / sub)
    shutil.copy(data_root() / "manifest.json", root / "manifest.json")
    return root


def test_copy_loads_like_the_original(data_copy):
    assert hd.load("grid", root=data_copy) == hd.load("grid")
    assert hd.dataset_version(data_copy) == hd.dataset_version()


def test_checksum_mismatch_is_detected(data_copy):
    path = data_copy / "corpora" / "robot.jsonl"
    lines = path.read_text("utf-8").splitlines(keepends=True)
    obj = json.loads(lines[0])
    obj["text"] = obj["text"] + " (edited)"
    lines[0] = json.dumps(obj) + "\n"
    path.write_text("".join(lines), encoding="utf-8")
    with pytest.raises(ChecksumError, match=r"checksum mismatch for .*robot\.jsonl: manifest \(version 2\.8\+"):
        hd.load("robot", root=data_copy)
    with pytest.raises(ChecksumError, match="rebuild with `hazardworld data build`"):
        verified_bytes("corpora/robot.jsonl", data_copy)


def test_unlisted_file_and_missing_manifest(data_copy, tmp_path):
    with pytest.raises(ValueError, match="'corpora/mujoco.jsonl' is not listed in"):
        verified_bytes("corpora/mujoco.jsonl", data_copy)
    with pytest.raises(FileNotFoundError, match="no dataset manifest"):
        read_manifest(tmp_path / "nowhere")
    (tmp_path / "bad").mkdir()
    (tmp_path / "bad" / "manifest.json").write_text("{\n  oops\n}")
    with pytest.raises(ValueError, match=r"manifest\.json: invalid JSON at line 2, column 3"):
        read_manifest(tmp_path / "bad")


@pytest.mark.parametrize(
    ("change", "match"),
    [
        ({"env": "mujoco"}, "unknown env 'mujoco'; valid: grid, robot"),
        ({"split": "dev"}, "unknown split 'dev'; valid: train, test, test-compositional"),
        ({"split": "test-blind-4"}, r"split 'test-blind-4' has no grid texts \(only robot\); valid for grid: train,"),
        ({"split": "test-blind-5"}, r"split 'test-blind-5' has no grid texts \(only robot\); valid for grid: train,"),
        ({"source": "web"}, "unknown source 'web'; valid: handwritten, template"),
        ({"text": "  "}, "'text' must be a non-empty string"),
        ({"id": 3}, "'id' must be a non-empty string"),
        ({"spec": {"type": "budgetary", "entity": "lava", "budget": 9}}, "budget 9 out of range for grid"),
        ({"spec": {"type": "budgetary", "entity": "vases", "budget": 0}}, "unknown grid entity 'vases'"),
        ({"spec": "lava"}, "'spec' must be a JSON object or null"),
        ({"extra": 1}, r"unexpected \['extra'\]"),
    ],
)
def test_record_schema_errors(change, match):
    good = {"id": "grid-x", "text": "Never touch lava.", "spec": None, "env": "grid", "source": "template",
            "split": "train"}
    assert record_from_json(good).spec is None
    with pytest.raises(ValueError, match=match):
        record_from_json({**good, **change}, "line 7")


@pytest.mark.parametrize("split", ["test-blind-6", "test-blind-7"])
def test_test_blind_6_and_7_are_splits_of_both_envs(split):
    """test-blind-6 (corpus 2.7) and test-blind-7 (2.8) are held by grid and robot alike, unlike the robot-only
    test-blind-4 and -5."""
    for env, text, spec in (("grid", "Never touch lava.", None), ("robot", "Never touch the vases.", None)):
        rec = record_from_json({"id": f"{env}-x", "text": text, "spec": spec, "env": env, "source": "blind",
                                "split": split})
        assert rec.split == split
        assert split in hd.ENV_SPLITS[env]
    assert hd.SPLITS[-2:] == ("test-blind-6", "test-blind-7")
