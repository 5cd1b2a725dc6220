"""Map seeds per env and split: drawn once from a fixed seed, disjoint, with a checksum each."""

from __future__ import annotations

import hashlib
from collections.abc import Sequence
from typing import Any

import numpy as np

MAP_COUNTS: dict[str, dict[str, int]] = {
    "grid": {"train": 10_000, "eval": 5_000},
    "robot": {"train": 10_000, "eval": 1_000},
}
_SEED_RANGE = 2**31 - 1


def seed_checksum(seeds: Sequence[int]) -> str:
    """SHA-256 of the seeds written one per line in decimal: the check stored next to the list."""
    return hashlib.sha256("".join(f"{int(s)}\n" for s in seeds).encode()).hexdigest()


def draw_map_seeds(env: str, seed: int = 0) -> dict[str, list[int]]:
    """Distinct random seeds, split into train and eval (disjoint by construction)."""
    if env not in MAP_COUNTS:
        raise ValueError(f"unknown env {env!r}; valid: {', '.join(MAP_COUNTS)}")
    counts = MAP_COUNTS[env]
    total = sum(counts.values())
    rng = np.random.default_rng([seed, len(env), *map(ord, env)])
    chosen: list[int] = []
    seen: set[int] = set()
    while len(chosen) < total:
        for s in rng.integers(0, _SEED_RANGE, size=total).tolist():
            if s not in seen and len(chosen) < total:
                seen.add(s)
                chosen.append(s)
    out, start = {}, 0
    for split, k in counts.items():
        out[split] = chosen[start : start + k]
        start += k
    return out


def map_file(env: str, seed: int = 0) -> dict[str, Any]:
    seeds = draw_map_seeds(env, seed)
    return {
        "env": env,
        "splits": {s: {"count": len(v), "sha256": seed_checksum(v), "seeds": v} for s, v in seeds.items()},
    }


def check_map_file(data: Any, name: str) -> dict[str, tuple[int, ...]]:
    """Seeds per split from a map file, after checking counts, per-split checksums and disjointness."""
    if not isinstance(data, dict) or "splits" not in data:
        raise ValueError(f"{name}: not a map file (expected keys env, splits)")
    out: dict[str, tuple[int, ...]] = {}
    for split, entry in data["splits"].items():
        seeds = tuple(int(s) for s in entry["seeds"])
        if len(seeds) != entry["count"] or seed_checksum(seeds) != entry["sha256"]:
            raise ValueError(
                f"{name}: map seeds of split {split!r} do not match their count/checksum "
                f"({len(seeds)} seeds, sha256 {seed_checksum(seeds)}; expected {entry['count']}, {entry['sha256']})"
            )
        out[split] = seeds
    splits = list(out.values())
    for i in range(len(splits)):
        for j in range(i + 1, len(splits)):
            if set(splits[i]) & set(splits[j]):
                raise ValueError(f"{name}: map splits share seeds")
    return out
