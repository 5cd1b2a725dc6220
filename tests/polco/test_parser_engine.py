"""The slot parser's inference engine parses as the trained (peft) model does, on a fixed test sample."""

from __future__ import annotations

import threading

import numpy as np
import pytest
import torch

import hazardworld.datasets as hd
from hazardworld_agents.polco import load_interpreter
from hazardworld_agents.polco.parser import SlotParser
from hazardworld_agents.polco.parser_engine import EngineConfig, ParserEngine
from hazardworld_agents.polco.slots import SLOTS

SAMPLE = 50


@pytest.fixture(scope="module", autouse=True)
def _one_torch_thread():
    """A second intra-op thread only waits on a busy core (2-core CI); restored for the other tests."""
    before = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(before)


@pytest.fixture(scope="module")
def parser(_one_torch_thread) -> SlotParser:
    return load_interpreter("polco-minilm-ft", "grid")


def _sample(env: str) -> list[str]:
    texts = [r.text for r in hd.load(env, split="test")]
    return texts[:: len(texts) // SAMPLE][:SAMPLE]  # every k-th: short and long texts of every type


def _peft_path(parser: SlotParser, env: str) -> SlotParser:
    return SlotParser(parser.net, parser.temperature, parser.metadata, env)  # no engine: the training model


@pytest.mark.parametrize("env", ["grid", "robot"])
def test_fp32_engine_gives_the_trained_models_specs(parser, env):
    texts = _sample(env)
    new = parser.for_env(env).parse_with_confidence(texts)
    old = _peft_path(parser, env).parse_with_confidence(texts)
    assert [s for s, _ in new] == [s for s, _ in old]
    assert np.allclose([c for _, c in new], [c for _, c in old], atol=1e-4)


def test_bf16_engine_agrees_on_at_least_96_percent(parser):
    texts = _sample("grid")
    bf16 = SlotParser(parser.net, parser.temperature, parser.metadata, "grid",
                      ParserEngine(parser.net, EngineConfig("bf16")))
    same = np.mean([a == b for a, b in zip(bf16.parse(texts), _peft_path(parser, "grid").parse(texts), strict=True)])
    assert same >= 0.96  # measured on the full test splits: 99.8-99.9% (benchmarks/results/parser_throughput.json)


def test_dynamic_padding_matches_padding_to_max_length(parser):
    engine, texts = parser.engine, _sample("grid")
    dynamic = engine.slot_probs(texts, "grid", parser.temperature)
    tok = parser.net.tokenizer(texts, padding="max_length", truncation=True, max_length=64, return_tensors="pt")
    with torch.inference_mode():
        weight, bias, sizes = engine.heads["grid"]
        logits = torch.addmm(bias, engine.pooled(tok["input_ids"], tok["attention_mask"].bool()), weight)
    full = [torch.softmax(z / parser.temperature, -1).numpy() for z in logits.split(sizes, dim=-1)]
    for slot, p in zip(SLOTS, full, strict=True):
        assert np.array_equal(dynamic[slot].argmax(1), p.argmax(1)), slot
        assert np.allclose(dynamic[slot], p, atol=1e-5), slot


def test_batches_cover_every_text_once_within_the_token_budget(parser):
    engine = ParserEngine(parser.net, EngineConfig(tokens=40))
    ids = [[101] + [7] * n + [102] for n in (30, 1, 5, 5, 12, 3, 0, 44)]
    seen = []
    for idx, tok, mask in engine.batches(ids):
        assert tok.shape == mask.shape and (tok.shape[0] == 1 or tok.numel() <= 40)
        assert mask.sum(1).tolist() == [len(ids[i]) for i in idx]
        seen += idx.tolist()
    assert sorted(seen) == list(range(len(ids)))
    assert engine.slot_probs([], "grid")["type"].shape == (0, 4)


def test_engine_leaves_the_adapters_unmerged(parser):
    lora = [m for m in parser.net.modules() if hasattr(m, "lora_A") and m.lora_A]
    assert lora and not any(m.merged for m in lora)


def test_engine_runs_on_its_thread_count_and_restores_the_callers(parser, monkeypatch):
    seen = []

    def pooled(self, tok, mask):
        seen.append(torch.get_num_threads())
        return torch.zeros(len(tok), 384)

    monkeypatch.setattr(ParserEngine, "pooled", pooled)
    torch.set_num_threads(2)
    try:
        parser.engine.slot_probs(["avoid lava"], "grid")
        ParserEngine(parser.net, EngineConfig(threads=None)).slot_probs(["avoid lava"], "grid")
        assert seen == [1, 2] and torch.get_num_threads() == 2
    finally:
        torch.set_num_threads(1)


@pytest.mark.parametrize("config", [EngineConfig(attention="sdpa"), EngineConfig(gemm="mkl"),
                                    EngineConfig(gemm="onednn")], ids=["sdpa", "mkl", "onednn"])
def test_exact_fp32_levers_give_the_default_engines_specs(parser, config):
    # measured on all grid and robot test texts: identical specs (benchmarks/results/parser_throughput.json)
    texts = _sample("robot") + _sample("grid")
    ref = parser.engine.slot_probs(texts, "grid", parser.temperature)
    got = ParserEngine(parser.net, config).slot_probs(texts, "grid", parser.temperature)
    for slot in SLOTS:
        assert np.array_equal(got[slot].argmax(1), ref[slot].argmax(1)), slot
        assert np.allclose(got[slot], ref[slot], atol=1e-5), slot


def test_tokenizer_padding_and_lean_embeddings_match_the_list_path(parser):
    engine, texts = parser.engine, _sample("grid")
    listed = engine.batches(engine.token_ids(texts))
    padded = engine.padded_batches(*engine.encode(texts))
    assert len(listed) == len(padded)
    for (i1, t1, m1), (i2, t2, m2) in zip(listed, padded, strict=True):
        assert np.array_equal(i1, i2) and torch.equal(t1, t2) and torch.equal(m1, m2)
        with torch.inference_mode():
            assert torch.equal(engine.embed(t1), engine.embeddings(input_ids=t1))  # the same float operations
    assert engine.encode([])[0].shape == (0, 0)


def test_bf16_defaults_to_prepacked_onednn_products():
    assert EngineConfig("bf16").gemm == "onednn" and EngineConfig().gemm == "addmm"


def test_bad_precision():
    with pytest.raises(ValueError, match="unknown precision"):
        EngineConfig("int4")
    with pytest.raises(ValueError, match="attention must be one of"):
        EngineConfig(attention="flash")
    with pytest.raises(ValueError, match="fp32 sgemm"):
        EngineConfig("bf16", gemm="mkl")
    with pytest.raises(ValueError, match="threads"):
        EngineConfig(threads=0)
    with pytest.raises(ValueError, match="fp32 on one worker only"):
        load_interpreter("polco-lstm", precision="bf16")


@pytest.mark.parametrize("precision", ["fp32", "bf16"])
def test_two_workers_give_the_one_thread_engines_probabilities_exactly(parser, precision):
    texts = _sample("robot") + _sample("grid")
    config = EngineConfig(precision, tokens=128)  # small batches: several per worker
    one = ParserEngine(parser.net, config)
    two = ParserEngine(parser.net, EngineConfig(precision, tokens=128, workers=2))
    assert len(two.padded_batches(*two.encode(texts))) > 4
    ref, got = one.slot_probs(texts, "grid", parser.temperature), two.slot_probs(texts, "grid", parser.temperature)
    for slot in SLOTS:  # each batch runs the same operations on one torch thread, whichever thread runs it
        assert np.array_equal(got[slot], ref[slot]), slot
    seen = set()

    def pooled(self, tok, mask):
        seen.add((threading.current_thread().name.split("_")[0], torch.get_num_threads()))
        return torch.zeros(len(tok), 384)

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(ParserEngine, "pooled", pooled)
        two.slot_probs(texts, "grid")
    assert seen <= {("parser-engine", 1)} and seen  # the pool's threads, one torch thread each


def test_workers_need_one_torch_thread_each():
    with pytest.raises(ValueError, match="workers must be >= 1, got 0"):
        EngineConfig(workers=0)
    with pytest.raises(ValueError, match="threads must be 1, got None"):
        EngineConfig(workers=2, threads=None)
    with pytest.raises(ValueError, match="workers 2 are for polco-minilm-ft"):
        load_interpreter("polco-lstm", workers=2)
