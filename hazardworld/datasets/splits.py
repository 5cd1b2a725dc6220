"""Text splits: 80/20 per label cell, with near-duplicates kept on one side.

Texts whose trigram similarity exceeds the limit are joined into groups (connected
components); a group goes to train or test whole, so no test text resembles a train text
more than the limit allows. Groups are visited in a seeded order and put into test while
that keeps every cell they touch within its 20% quota; the rest go to train. Texts of the
held-out pattern families go to ``test-compositional``; any group they share forces the
group's other members out of train too (into test).
"""

from __future__ import annotations

import random
from collections import Counter, defaultdict
from collections.abc import Sequence

from hazardworld.datasets.similarity import SIMILARITY_LIMIT, near_duplicate_groups

TEST_SHARE = 0.2


def assign_splits(
    keys: Sequence[str],
    texts: Sequence[str],
    cells: Sequence[str],
    compositional: Sequence[bool],
    seed: int = 0,
    test_share: float = TEST_SHARE,
    limit: float = SIMILARITY_LIMIT,
) -> list[str]:
    """A split name per text. `keys` (stable ids) fix the seeded order independently of input order."""
    n = len(texts)
    if not (len(keys) == len(cells) == len(compositional) == n):
        raise ValueError("keys, texts, cells and compositional must have the same length")
    if not 0.0 < test_share < 1.0:
        raise ValueError(f"test_share must be in (0, 1), got {test_share!r}")
    groups = near_duplicate_groups(texts, limit)
    members: dict[int, list[int]] = defaultdict(list)
    for i, g in enumerate(groups):
        members[g].append(i)
    split = ["train"] * n
    free = [i for i in range(n) if not compositional[i]]
    quota = {c: round(test_share * k) for c, k in Counter(cells[i] for i in free).items()}
    taken: Counter[str] = Counter()
    pending = []
    for idx in members.values():
        if any(compositional[i] for i in idx):
            for i in idx:
                split[i] = "test-compositional" if compositional[i] else "test"
                if not compositional[i]:
                    taken[cells[i]] += 1
        else:
            pending.append(sorted(idx, key=lambda i: keys[i]))
    pending.sort(key=lambda idx: keys[idx[0]])
    random.Random(f"splits/{seed}").shuffle(pending)
    # Singletons last: groups are placed while quotas are roomy, single texts top them up exactly.
    pending.sort(key=lambda idx: len(idx) == 1)
    for idx in pending:
        need = Counter(cells[i] for i in idx)
        if all(taken[c] + k <= quota[c] for c, k in need.items()):
            for i in idx:
                split[i] = "test"
            taken.update(need)
    return split
