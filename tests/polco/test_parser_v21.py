"""polco-minilm-ft2, the slot parser retrained on corpus 2.1: shipped small, weights-only, trained on 2.1's train
split only, and as accurate on a grid test sample as its measured evaluation says."""

from __future__ import annotations

import pytest
import torch

import hazardworld.datasets as hd
from hazardworld_agents.polco import CHECKPOINTS, available_interpreters, load_interpreter
from hazardworld_agents.polco.parse_eval import score

NAME = "polco-minilm-ft2"


@pytest.fixture(scope="module")
def parser():
    return load_interpreter(NAME, "grid")  # the engine parses on one torch thread per call


def test_shipped_small_weights_only_and_trained_on_corpus_2_1(parser):
    assert NAME in available_interpreters()
    path = CHECKPOINTS / f"{NAME}.pt"
    assert path.stat().st_size < 20_000_000
    assert torch.load(path, weights_only=True)["format"] == "polco-slot-parser-1"
    meta = parser.metadata
    assert meta["name"] == NAME and meta["dataset_version"].startswith("2.1+")
    # corpus 2.1's grid train split, dev held back inside it; data 2.2 only added train texts after it
    assert meta["train_texts"]["grid"] + meta["dev_texts"]["grid"] == 7_609 <= len(hd.load("grid", split="train"))
    assert (meta["epochs"], meta["lr"], meta["batch"]) == (6, 2e-3, 64)  # the 2.0 parser's recipe, unchanged


def test_accuracy_on_a_grid_test_sample(parser):
    records = hd.load("grid", split="test")
    sample = records[:: len(records) // 200][:200]
    result = score(parser.parse_with_confidence([r.text for r in sample]), sample, "grid")
    # the full grid test split: 0.957 cost-equivalent (agents/polco/results/parse_eval_2.1.md)
    assert result["equivalent"] >= 0.92
    assert parser.parse(["once you have walked on grass, water is forbidden"])[0] == {
        "type": "sequential", "trigger": "grass", "entity": "water", "order": "after"}
    robot = load_interpreter(NAME, "robot")
    assert robot.parse(["Never touch the hazard zones."])[0] == {"type": "budgetary", "entity": "hazards", "budget": 0}
