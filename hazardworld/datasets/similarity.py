"""Normalised character-trigram Jaccard similarity, computed in bulk.

Texts become rows of a sparse 0/1 matrix over trigrams; one sparse product gives every
pairwise intersection, so comparing a thousand test texts with four thousand train texts
takes a fraction of a second instead of twenty million Python set operations.
"""

from __future__ import annotations

import re
import unicodedata
from collections.abc import Sequence

import numpy as np
from scipy import sparse

SIMILARITY_LIMIT = 0.8
_BLOCK = 512


def normalise(text: str) -> str:
    """Case-folded, accents and punctuation removed, whitespace collapsed."""
    text = unicodedata.normalize("NFKD", text)
    text = "".join(c for c in text if not unicodedata.combining(c)).casefold()
    text = re.sub(r"[^\w]+", " ", text)
    return re.sub(r"\s+", " ", text).strip()


def trigrams(text: str) -> set[str]:
    """Character trigrams of the normalised text, padded with one space on each side."""
    s = f" {normalise(text)} "
    if len(s) < 3:
        return {s}
    return {s[i : i + 3] for i in range(len(s) - 2)}


def jaccard(a: str, b: str) -> float:
    """Trigram Jaccard similarity of two texts (the reference the bulk version is tested against)."""
    ta, tb = trigrams(a), trigrams(b)
    return len(ta & tb) / len(ta | tb)


def _matrices(groups: Sequence[Sequence[str]]) -> list[sparse.csr_matrix]:
    vocab: dict[str, int] = {}
    mats = []
    for texts in groups:
        rows, cols = [], []
        for r, text in enumerate(texts):
            for g in trigrams(text):
                rows.append(r)
                cols.append(vocab.setdefault(g, len(vocab)))
        mats.append((rows, cols, len(texts)))
    out = []
    for rows, cols, n in mats:
        data = np.ones(len(rows), dtype=np.float64)
        out.append(sparse.csr_matrix((data, (rows, cols)), shape=(n, max(len(vocab), 1))))
    return out


def _similarity_blocks(a: sparse.csr_matrix, b: sparse.csr_matrix):
    """(first row, dense similarity block) over row blocks of `a` against all of `b`."""
    size_a = np.asarray(a.sum(axis=1)).ravel()
    size_b = np.asarray(b.sum(axis=1)).ravel()
    bt = b.T.tocsc()
    for start in range(0, a.shape[0], _BLOCK):
        inter = (a[start : start + _BLOCK] @ bt).toarray()
        union = size_a[start : start + _BLOCK, None] + size_b[None, :] - inter
        sim = inter / np.maximum(union, 1.0)
        yield start, sim


def max_similarity(queries: Sequence[str], references: Sequence[str]) -> np.ndarray:
    """For each query text, the highest trigram Jaccard similarity to any reference text."""
    if not queries:
        return np.zeros(0)
    if not references:
        return np.zeros(len(queries))
    a, b = _matrices([queries, references])
    out = np.zeros(len(queries))
    for start, sim in _similarity_blocks(a, b):
        out[start : start + sim.shape[0]] = sim.max(axis=1)
    return out


def similar_pairs(
    queries: Sequence[str], references: Sequence[str], limit: float = SIMILARITY_LIMIT
) -> list[tuple[int, int, float]]:
    """Every (query index, reference index, similarity) with similarity above `limit`."""
    if not queries or not references:
        return []
    a, b = _matrices([queries, references])
    pairs = []
    for start, sim in _similarity_blocks(a, b):
        for i, j in zip(*np.nonzero(sim > limit), strict=True):
            pairs.append((start + int(i), int(j), float(sim[i, j])))
    return pairs


def near_duplicate_groups(texts: Sequence[str], limit: float = SIMILARITY_LIMIT) -> list[int]:
    """A group label per text: connected components of the graph 'similarity > limit'."""
    parent = list(range(len(texts)))

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    if texts:
        (m,) = _matrices([texts])
        for start, sim in _similarity_blocks(m, m):
            for i, j in zip(*np.nonzero(sim > limit), strict=True):
                gi, gj = start + int(i), int(j)
                if gi < gj:
                    ri, rj = find(gi), find(gj)
                    if ri != rj:
                        parent[max(ri, rj)] = min(ri, rj)
    return [find(i) for i in range(len(texts))]
