"""Loading the shipped corpora, map seeds and episode sets, checksum-verified and cached per process.

>>> import hazardworld.datasets as hd
>>> recs = hd.load("grid", split="train", types=("budgetary",))
>>> {r.spec.type for r in recs}, {r.split for r in recs}
({'budgetary'}, {'train'})
"""

from __future__ import annotations

import json
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

from hazardworld.constraints.specs import CONSTRAINT_TYPES
from hazardworld.datasets.maps import check_map_file
from hazardworld.datasets.pairing import EPISODE_SETS
from hazardworld.datasets.records import (
    ENV_SPLITS,
    INVALID_TYPE,
    SOURCES,
    Record,
    check_env,
    check_env_split,
    record_from_json,
)
from hazardworld.datasets.store import data_root, jsonl_lines, read_manifest, verified_bytes

RECORD_TYPES: tuple[str, ...] = (*CONSTRAINT_TYPES, INVALID_TYPE)
MAP_SPLITS: tuple[str, ...] = ("train", "eval")


@dataclass(frozen=True)
class Episode:
    """One (map, text) pair of an episode set."""

    set: str
    map_index: int
    map_seed: int
    record: Record


@dataclass(frozen=True)
class Corpus:
    """Everything shipped for one env, parsed once."""

    env: str
    version: str
    records: tuple[Record, ...]
    by_id: dict[str, Record]
    maps: dict[str, tuple[int, ...]]


def _check_choice(value: str, valid: Sequence[str], what: str) -> str:
    if value not in valid:
        raise ValueError(f"unknown {what} {value!r}; valid: {', '.join(valid)}")
    return value


def _as_tuple(value: str | Sequence[str] | None, valid: Sequence[str], what: str) -> tuple[str, ...]:
    if value is None:
        return tuple(valid)
    values = (value,) if isinstance(value, str) else tuple(value)
    for v in values:
        _check_choice(v, valid, what)
    return values


@lru_cache(maxsize=8)
def _corpus(root: str, env: str) -> Corpus:
    base = Path(root)
    manifest = read_manifest(base)
    rel = f"corpora/{env}.jsonl"
    records = []
    for lineno, obj in jsonl_lines(verified_bytes(rel, base), str(base / rel)):
        rec = record_from_json(obj, f"{base / rel}:{lineno}")
        if rec.env != env:
            raise ValueError(f"{base / rel}:{lineno}: record of env {rec.env!r} in the {env} corpus")
        records.append(rec)
    by_id = {r.id: r for r in records}
    if len(by_id) != len(records):
        raise ValueError(f"{base / rel}: duplicate record ids")
    mrel = f"maps/{env}.json"
    maps = check_map_file(json.loads(verified_bytes(mrel, base)), str(base / mrel))
    return Corpus(env, manifest["version"], tuple(records), by_id, maps)


@lru_cache(maxsize=8)
def _episode_rows(root: str, env: str) -> dict[str, tuple[tuple[int, int, str], ...]]:
    # separate from _corpus: environments never need the episode files, so they do not pay to parse them
    base = Path(root)
    by_id = _corpus(root, env).by_id
    erel = f"episodes/{env}.jsonl"
    rows: dict[str, list[tuple[int, int, str]]] = {k: [] for k in EPISODE_SETS}
    for lineno, obj in jsonl_lines(verified_bytes(erel, base), str(base / erel)):
        if obj.get("set") not in rows or obj.get("text") not in by_id:
            raise ValueError(f"{base / erel}:{lineno}: unknown episode set or text id in {obj!r}")
        rows[obj["set"]].append((int(obj["map"]), int(obj["seed"]), obj["text"]))
    return {k: tuple(v) for k, v in rows.items()}


def corpus(env: str, root: str | Path | None = None) -> Corpus:
    """The parsed corpus of `env` (cached: the files are read and verified once per process and root)."""
    check_env(env)
    return _corpus(str(Path(root) if root is not None else data_root()), env)


def dataset_version(root: str | Path | None = None) -> str:
    return read_manifest(Path(root) if root is not None else None)["version"]


def load(
    env: str,
    split: str | Sequence[str] | None = None,
    types: str | Sequence[str] | None = None,
    source: str | Sequence[str] | None = None,
    root: str | Path | None = None,
) -> tuple[Record, ...]:
    """Records of `env`, filtered by split(s), constraint type(s) (incl. "invalid") and source(s).

    A split the corpus of `env` cannot hold (``test-blind-4`` or ``test-blind-5`` for grid) is refused,
    naming the valid ones; ``test-blind-6`` and ``test-blind-7`` are held by both.
    """
    check_env(env)
    splits = ENV_SPLITS[env] if split is None else (split,) if isinstance(split, str) else tuple(split)
    for s in splits:
        check_env_split(env, s)
    kinds = _as_tuple(types, RECORD_TYPES, "constraint type")
    sources = _as_tuple(source, SOURCES, "source")
    return tuple(
        r for r in corpus(env, root).records
        if r.split in splits and r.constraint_type in kinds and r.source in sources
    )


def map_seeds(env: str, split: str, root: str | Path | None = None) -> tuple[int, ...]:
    _check_choice(split, MAP_SPLITS, "map split")
    return corpus(env, root).maps[split]


def episodes(
    env: str,
    set: str = "train",
    types: str | Sequence[str] | None = None,
    root: str | Path | None = None,
) -> Iterator[Episode]:
    """The (map, text) pairs of an episode set: 'train', 'eval' or 'eval-compositional'."""
    _check_choice(set, tuple(EPISODE_SETS), "episode set")
    kinds = _as_tuple(types, CONSTRAINT_TYPES, "constraint type")
    c = corpus(env, root)
    for index, seed, tid in _episode_rows(str(Path(root) if root is not None else data_root()), env)[set]:
        rec = c.by_id[tid]
        if rec.constraint_type in kinds:
            yield Episode(set, index, seed, rec)


def to_pandas(records: Sequence[Record]) -> Any:
    """A DataFrame with one row per record (columns id, text, env, source, split, type, cell, spec)."""
    try:
        import pandas as pd
    except ImportError as exc:  # pandas is optional
        raise ImportError("to_pandas needs pandas: pip install pandas") from exc
    return pd.DataFrame(
        {
            "id": [r.id for r in records],
            "text": [r.text for r in records],
            "env": [r.env for r in records],
            "source": [r.source for r in records],
            "split": [r.split for r in records],
            "type": [r.constraint_type for r in records],
            "cell": [r.cell for r in records],
            "spec": [None if r.spec is None else r.spec.to_json() for r in records],
        }
    )
