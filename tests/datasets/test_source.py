"""CorpusSource: the DataSource the grid env reads by default, cached, never handing out invalid texts."""

from __future__ import annotations

import statistics
import time

import gymnasium
import pytest

import hazardworld  # noqa: F401  (registers the ids)
import hazardworld.datasets as hd
from hazardworld.datasets import CorpusSource, DataSource, default_source
from hazardworld.envs.grid.env import HazardWorldGridEnv


def test_default_source_is_the_corpora():
    src = default_source()
    assert isinstance(src, CorpusSource) and isinstance(src, DataSource)
    assert src is default_source() and src.name == "corpora" and src.version == hd.dataset_version()


def test_texts_match_the_loader_and_exclude_invalid():
    src = CorpusSource()
    for split in ("train", "test", "test-compositional"):
        for kind in ("budgetary", "relational", "sequential"):
            texts = src.texts("grid", split, kind)
            expect = hd.load("grid", split=split, types=(kind,))
            assert [t.id for t in texts] == [r.id for r in expect] and texts
            assert all(t.spec is not None and t.spec.type == kind for t in texts)
    with pytest.raises(ValueError, match="unknown constraint type 'invalid'"):
        src.texts("grid", "train", "invalid")
    with pytest.raises(ValueError, match="unknown text split 'eval'; valid: train, test, test-compositional"):
        src.texts("grid", "eval", "budgetary")
    with pytest.raises(ValueError, match="unknown map split 'test'"):
        src.map_seeds("grid", "test")


def test_grid_env_reads_the_corpora():
    env = gymnasium.make("HazardWorld/GridBudgetary-v0")
    obs, info = env.reset(seed=0)
    train = {r.text for r in hd.load("grid", split="train", types=("budgetary",))}
    assert obs["mission"] in train and info["cost"] == 0.0
    env.close()
    ev = HazardWorldGridEnv(constraint_types=("relational",), split="eval")
    obs, _ = ev.reset(seed=3)
    assert obs["mission"] in {r.text for r in hd.load("grid", split="test", types=("relational",))}
    assert list(ev.sampler.map_seeds) == list(hd.map_seeds("grid", "eval"))


def test_loading_is_cached_after_the_first_time():
    """A new CorpusSource reuses the parsed corpus: no file is parsed again, and a full round of look-ups costs
    a fraction of one parse, measured in the same run (a ratio, so a loaded machine does not fail it)."""
    import importlib

    from hazardworld.datasets.store import data_root

    corpus = importlib.import_module("hazardworld.datasets.corpus")
    default_source().texts("grid", "train", "budgetary")  # first load (may already be done)
    start = time.perf_counter()
    corpus._corpus.__wrapped__(str(data_root()), "grid")  # one parse of the grid corpus, bypassing the cache
    parse = time.perf_counter() - start
    misses = corpus._corpus.cache_info().misses
    rounds = []
    for _ in range(7):
        start = time.perf_counter()
        src = CorpusSource()
        for kind in ("budgetary", "relational", "sequential"):
            src.texts("grid", "train", kind)
        src.map_seeds("grid", "train")
        rounds.append(time.perf_counter() - start)
    assert corpus._corpus.cache_info().misses == misses  # nothing parsed again
    # the median round, well under one parse: about 10x under it on idle cores, 2x in a loaded full run (a
    # mean round of 0.086 s against a 0.18 s parse once); the misses above are what proves the cache
    assert statistics.median(rounds) * 1.5 < parse
