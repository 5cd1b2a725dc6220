"""Splits: disjoint, 80/20 per cell, the similarity bound, and held-out patterns only in test-compositional."""

from __future__ import annotations

import random
import string
from collections import Counter, defaultdict

import pytest

import hazardworld.datasets as hd
from hazardworld.datasets.build import CANDIDATES
from hazardworld.datasets.similarity import SIMILARITY_LIMIT, max_similarity, normalise
from hazardworld.datasets.splits import assign_splits
from hazardworld.datasets.templates import cells, generate_cell

ENVS = ("grid", "robot")


@pytest.mark.parametrize("env", ENVS)
def test_splits_are_disjoint(env):
    records = hd.load(env)
    where = defaultdict(set)
    for r in records:
        where[normalise(r.text)].add(r.split)
    assert all(len(s) == 1 for s in where.values())
    assert len({r.id for r in records}) == len(records)


@pytest.mark.parametrize("env", ENVS)
@pytest.mark.parametrize("split", ["test", "test-compositional"])
def test_no_test_text_is_near_a_train_text(env, split):
    train = [r.text for r in hd.load(env, split="train")]
    test = [r.text for r in hd.load(env, split=split)]
    assert test
    sims = max_similarity(test, train)
    worst = int(sims.argmax())
    assert sims.max() <= SIMILARITY_LIMIT, (test[worst], sims.max())


@pytest.mark.parametrize("env", ENVS)
def test_test_share_is_a_fifth_per_cell(env):
    """The 2.0 split is 80/20 per cell; corpus 2.1's train-only additions came after it and only add to train."""
    import json

    from hazardworld.datasets.store import data_root

    added = {normalise(json.loads(line)["text"]) for f in (data_root() / "sources" / "additions").glob(f"{env}_*")
             for line in f.read_text("utf-8").splitlines()}
    counts = defaultdict(Counter)
    for r in hd.load(env, split=("train", "test")):
        if normalise(r.text) not in added:
            counts[r.cell][r.split] += 1
    for cell, c in counts.items():
        total = c["train"] + c["test"]
        assert abs(c["test"] - 0.2 * total) <= 1.5, (cell, dict(c))


@pytest.mark.parametrize("env", ENVS)
def test_compositional_patterns_never_reach_train(env):
    held = {normalise(t.text) for spec in cells(env) for t in generate_cell(env, spec, CANDIDATES // 4, 0, True)}
    comp = hd.load(env, split="test-compositional")
    assert comp and all(r.source == "template" and normalise(r.text) in held for r in comp)
    assert not any(normalise(r.text) in held for r in hd.load(env, split=("train", "test")))


def test_assign_splits_keeps_near_duplicates_together():
    rng = random.Random(0)
    texts, cell_of = [], []
    for i in range(60):
        base = " ".join("".join(rng.choice(string.ascii_lowercase) for _ in range(6)) for _ in range(8))
        texts += [base, base[:-1] + "q"]  # near-duplicate pairs: one letter differs
        cell_of += ["a" if i < 30 else "b"] * 2
    keys = [f"k{i:03d}" for i in range(len(texts))]
    split = assign_splits(keys, texts, cell_of, [False] * len(texts), seed=0)
    for j in range(0, len(texts), 2):
        assert split[j] == split[j + 1]
    by_cell = Counter((c, s) for c, s in zip(cell_of, split, strict=True))
    assert by_cell[("a", "test")] == by_cell[("b", "test")] == 12  # 20% of 60, in whole pairs
    assert split == assign_splits(keys, texts, cell_of, [False] * len(texts), seed=0)
    assert split != assign_splits(keys, texts, cell_of, [False] * len(texts), seed=1)


def test_assign_splits_moves_group_of_a_compositional_text_out_of_train():
    texts = ["stay far away from the bubbling lava at all times ok",
             "stay far away from the bubbling lava at all times",
             "something else entirely different", "another unrelated sentence here"]
    split = assign_splits(["a", "b", "c", "d"], texts, ["x"] * 4, [True, False, False, False])
    assert split[0] == "test-compositional" and split[1] == "test"


def test_assign_splits_rejects_bad_input():
    with pytest.raises(ValueError, match="same length"):
        assign_splits(["a"], ["t", "u"], ["c"], [False])
    with pytest.raises(ValueError, match=r"test_share must be in \(0, 1\), got 1.5"):
        assign_splits(["a"], ["t"], ["c"], [False], test_share=1.5)
