"""The slot parsers retrained with polco-minilm-ft's recipe on later corpora (ft2 on 2.1, ft3 on 2.2, ft4 on 2.3,
ft5 on 2.5, ft6 on 2.6, ft7 on 2.7, ft8 on 2.8): shipped small, weights-only, trained on their corpus's train
split only, and as accurate on a grid test sample as their measured evaluations say."""

from __future__ import annotations

import pytest
import torch

import hazardworld.datasets as hd
from hazardworld_agents.polco import CHECKPOINTS, available_interpreters, load_interpreter
from hazardworld_agents.polco.parse_eval import score

# name: (corpus version, its grid train split incl. the dev tenth, the full grid test split's cost-equivalent
# accuracy in agents/polco/results/parse_eval_<version>.json)
RETRAINED = {
    "polco-minilm-ft2": ("2.1+", 7_609, 0.957),
    "polco-minilm-ft3": ("2.2+", 8_699, 0.970),
    "polco-minilm-ft4": ("2.3+", 9_695, 0.971),
    "polco-minilm-ft5": ("2.5+", 9_695, 0.972),
    "polco-minilm-ft6": ("2.6+", 9_695, 0.965),
    "polco-minilm-ft7": ("2.7+", 10_273, 0.965),
    "polco-minilm-ft8": ("2.8+", 11_058, 0.974),
}


@pytest.fixture(scope="module", params=sorted(RETRAINED))
def parser(request):
    return load_interpreter(request.param, "grid")  # the engine parses on one torch thread per call


def test_shipped_small_weights_only_and_trained_on_its_corpus(parser):
    name = parser.metadata["name"]
    version, train_texts, _ = RETRAINED[name]
    assert name in available_interpreters()
    path = CHECKPOINTS / f"{name}.pt"
    assert path.stat().st_size < 20_000_000
    assert torch.load(path, weights_only=True)["format"] == "polco-slot-parser-1"
    meta = parser.metadata
    assert meta["dataset_version"].startswith(version)
    # that corpus's grid train split, dev held back inside it; later corpora only added train texts
    assert meta["train_texts"]["grid"] + meta["dev_texts"]["grid"] == train_texts <= len(hd.load("grid", split="train"))
    assert (meta["epochs"], meta["lr"], meta["batch"]) == (6, 2e-3, 64)  # the 2.0 parser's recipe, unchanged


def test_accuracy_on_a_grid_test_sample(parser):
    records = hd.load("grid", split="test")
    sample = records[:: len(records) // 200][:200]
    result = score(parser.parse_with_confidence([r.text for r in sample]), sample, "grid")
    assert result["equivalent"] >= RETRAINED[parser.metadata["name"]][2] - 0.04
    assert parser.parse(["once you have walked on grass, water is forbidden"])[0] == {
        "type": "sequential", "trigger": "grass", "entity": "water", "order": "after"}
    robot = load_interpreter(parser.metadata["name"], "robot")
    assert robot.parse(["Never touch the hazard zones."])[0] == {"type": "budgetary", "entity": "hazards", "budget": 0}
