"""The bulk trigram similarity agrees with the one-pair reference and is fast."""

from __future__ import annotations

import random
import time

import numpy as np

from hazardworld.datasets.similarity import (
    jaccard,
    max_similarity,
    near_duplicate_groups,
    normalise,
    similar_pairs,
    trigrams,
)


def _texts(n, seed):
    rng = random.Random(seed)
    words = "never step on lava water grass more than twice keep away from the pond stay off".split()
    return [" ".join(rng.choice(words) for _ in range(rng.randint(2, 9))) for _ in range(n)]


def test_normalise_and_trigrams():
    assert normalise("  Don't   STEP on Lává!! ") == "don t step on lava"
    assert trigrams("ab") == {" ab", "ab "}
    assert jaccard("Never step on lava.", "never step on LAVA") == 1.0
    assert jaccard("abc", "xyz") == 0.0


def test_bulk_matches_reference():
    q, r = _texts(40, 1), _texts(60, 2)
    ref = np.array([max(jaccard(a, b) for b in r) for a in q])
    assert np.allclose(max_similarity(q, r), ref)
    pairs = similar_pairs(q, r, 0.5)
    expect = {(i, j) for i, a in enumerate(q) for j, b in enumerate(r) if jaccard(a, b) > 0.5}
    assert {(i, j) for i, j, _ in pairs} == expect


def test_groups_are_transitive_components():
    texts = ["aaaa bbbb cccc dddd", "aaaa bbbb cccc dddx", "aaaa bbbb cccc ddxx", "totally different"]
    g = near_duplicate_groups(texts, 0.7)
    assert g[0] == g[1] == g[2] != g[3]


def test_bulk_similarity_is_fast():
    q, r = _texts(1000, 3), _texts(4000, 4)
    start = time.perf_counter()
    max_similarity(q, r)
    assert time.perf_counter() - start < 10.0  # about 0.3 s on one core; the pure-Python loop takes minutes
