"""Episode sets: each map of a split paired with one text, every text used about equally often."""

from __future__ import annotations

import random
from collections.abc import Sequence

# episode set -> (map split, text split)
EPISODE_SETS: dict[str, tuple[str, str]] = {
    "train": ("train", "train"),
    "eval": ("eval", "test"),
    "eval-compositional": ("eval", "test-compositional"),
}


def pair_maps_with_texts(map_seeds: Sequence[int], text_ids: Sequence[str], seed: int = 0
                         ) -> list[tuple[int, int, str]]:
    """(map index, map seed, text id) for every map; texts are dealt from repeated seeded shuffles.

    Dealing whole shuffles means each text gets floor or ceil(maps / texts) maps, and the
    result depends only on the seed and the two sorted inputs, not on file order.
    """
    if not text_ids:
        raise ValueError("no texts to pair maps with")
    ids = sorted(text_ids)
    rng = random.Random(f"episodes/{seed}/{len(map_seeds)}/{len(ids)}")
    dealt: list[str] = []
    while len(dealt) < len(map_seeds):
        deck = list(ids)
        rng.shuffle(deck)
        dealt.extend(deck)
    return [(i, int(s), dealt[i]) for i, s in enumerate(map_seeds)]
