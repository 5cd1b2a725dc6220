"""Texts/s of the fine-tuned constraint parser (polco-minilm-ft), the shipped path against the new ones, same run.

    .venv/bin/python benchmarks/parser_throughput.py [--rounds 5] [--threads 1 2] [--paths ...] [--out FILE.json]

(about 10 minutes on two shared cores). The thread-count comparison times the main paths on the
split's first ``--thread-texts`` texts at each count, one round each.

Every path parses all grid ``test`` texts through ``SlotParser.parse`` on a fresh parser (no
parse cache), in rounds that alternate between the paths so a noisy neighbour hits them all;
a path's figure is its median round (best round beside it), and the ratio is the median of
same-round ratios to the shipped path. The paths, one lever at a time:

* ``peft``: the shipped path before this benchmark (LoRA adapters unmerged, 256 texts a batch
  sorted by characters, ``torch.no_grad``);
* ``hf-merged``: the same with the adapters merged into the weights (peft's ``merge_and_unload``);
* ``hf-merged-int8``: that, with ``torch.ao.quantization.quantize_dynamic`` int8 on every Linear;
* ``engine-fp32-pad64``: :class:`ParserEngine` with every text padded to 64 tokens (no dynamic padding);
* ``engine-s3-fp32`` / ``engine-s3-bf16``: :class:`ParserEngine` as session 3 shipped it (merged,
  fused Q/K/V, token-sorted batches of ~512 tokens, ``torch.inference_mode``; token ids as Python
  lists padded per text, BertEmbeddings called as a module): the old default and the old bf16;
* ``engine-fp32``: the engine now (ids padded by the tokenizer into one array and batches sliced
  from it, embeddings summed without the module call; the same arithmetic): what
  ``load_interpreter("polco-minilm-ft")`` returns (one torch thread whatever the caller's setting:
  the one-thread rows are its figures);
* ``engine-fp32-sdpa``: attention by ``torch.nn.functional.scaled_dot_product_attention`` on
  strided Q/K/V views (no copies, no additive-mask tensor);
* ``engine-fp32-mkl`` / ``engine-fp32-onednn``: the products by MKL's packed sgemm, or by
  oneDNN on prepacked weights with bias and the exact gelu fused;
* ``engine-bf16``: bfloat16, ``load_interpreter("polco-minilm-ft", precision="bf16")``;
* ``engine-bf16-addmm``: bf16 with torch.addmm products (the s3 arithmetic, the new input path);
* ``engine-bf16-sdpa``, ``engine-bf16-t1024``, ``engine-bf16-t256``: bf16 with SDPA, or with
  batches of about 1,024 / 256 tokens;
* ``engine-fp32-w2`` / ``engine-bf16-w2``: whole batches on two Python threads side by side, one torch
  thread each (``load_interpreter(..., workers=2)``), where the 2-thread rows split every product in two.

Every ratio is the median of same-round ratios: ``x peft`` to ``peft``, ``x s3`` to the old default
``engine-s3-fp32``. Then, for the candidates, agreement with ``peft`` and with ``engine-s3-fp32`` on
the grid and robot ``test`` splits: the share of identical parsed specs, and each path's
cost-equivalent accuracy against the gold labels (:func:`hazardworld.constraints.equivalent`, as
``parse_eval``). No other split is read.
"""

from __future__ import annotations

import argparse
import copy
import json
import os
import platform
import statistics
import time
import warnings
from collections.abc import Callable, Sequence

import numpy as np
import torch

import hazardworld.datasets as hd
from hazardworld.io import write_text_atomic
from hazardworld_agents.polco import load_interpreter
from hazardworld_agents.polco.parse_eval import score
from hazardworld_agents.polco.parser import SlotParser
from hazardworld_agents.polco.parser_engine import EngineConfig, ParserEngine

NAME = "polco-minilm-ft"
BASE = "peft"
OLD = "engine-s3-fp32"  # the default before this benchmark's second version
ENGINES: dict[str, EngineConfig] = {
    "engine-fp32": EngineConfig(threads=None),  # threads=None: the thread count under test
    "engine-fp32-sdpa": EngineConfig(threads=None, attention="sdpa"),
    "engine-fp32-mkl": EngineConfig(threads=None, gemm="mkl"),
    "engine-fp32-onednn": EngineConfig(threads=None, gemm="onednn"),
    "engine-bf16": EngineConfig("bf16", threads=None),
    "engine-bf16-addmm": EngineConfig("bf16", threads=None, gemm="addmm"),
    "engine-bf16-sdpa": EngineConfig("bf16", threads=None, attention="sdpa"),
    "engine-bf16-t1024": EngineConfig("bf16", threads=None, tokens=1024),
    "engine-bf16-t256": EngineConfig("bf16", threads=None, tokens=256),
    # batches on two Python threads side by side, each on one torch thread (timed at --threads 1 only)
    "engine-fp32-w2": EngineConfig(threads=1, workers=2),
    "engine-bf16-w2": EngineConfig("bf16", threads=1, workers=2),
}
TIMED = (BASE, OLD, "engine-s3-bf16", *ENGINES)
OPTIONAL = ("hf-merged", "hf-merged-int8", "engine-fp32-pad64")  # the first version's rows (--paths)
THREAD_PATHS = (BASE, "engine-fp32", "engine-bf16")  # also timed at the other thread counts


class _Session3(ParserEngine):
    """The engine's input path as session 3 shipped it: id lists padded text by text, the embeddings module."""

    def encode(self, texts):
        ids = self.token_ids(texts)
        lengths = np.array([len(i) for i in ids], dtype=np.int64)
        padded = np.zeros((len(ids), int(lengths.max(initial=0))), dtype=np.int64)
        for row, i in enumerate(ids):
            padded[row, : lengths[row]] = i
        return padded, lengths

    def embed(self, input_ids):
        return self.embeddings(input_ids=input_ids)


class _PadTo64(ParserEngine):
    """The engine without dynamic padding: every batch as wide as the truncation length."""

    def batches(self, ids):
        out = []
        for idx, tok, mask in super().batches(ids):
            pad = self.config.max_tokens - tok.shape[1]
            out.append((idx, torch.nn.functional.pad(tok, (0, pad)), torch.nn.functional.pad(mask, (0, pad))))
        return out


def _merged_net(net: torch.nn.Module, int8: bool) -> torch.nn.Module:
    merged = copy.deepcopy(net)
    merged.encoder = merged.encoder.merge_and_unload()
    if int8:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # torch.ao's notice that the API moves to torchao
            merged.encoder = torch.ao.quantization.quantize_dynamic(merged.encoder, {torch.nn.Linear},
                                                                    dtype=torch.qint8)
    return merged


def path_factories(parser: SlotParser, names: Sequence[str]) -> dict[str, Callable[[str], SlotParser]]:
    """A fresh parser (empty cache) per path and env; networks and engines are built once and shared."""
    net, t, meta = parser.net, parser.temperature, parser.metadata
    out: dict[str, Callable[[str], SlotParser]] = {BASE: lambda env: SlotParser(net, t, meta, env)}
    for name in names:
        if name in (BASE, *out):
            continue
        if name.startswith("hf-merged"):
            merged = _merged_net(net, name.endswith("int8"))
            out[name] = lambda env, merged=merged: SlotParser(merged, t, meta, env)
            continue
        if name == "engine-fp32-pad64":
            engine = _PadTo64(net, EngineConfig(threads=None, gemm="addmm"))
        elif name.startswith("engine-s3-"):
            engine = _Session3(net, EngineConfig(name.removeprefix("engine-s3-"), threads=None, gemm="addmm"))
        else:
            engine = ParserEngine(net, ENGINES[name])
        out[name] = lambda env, engine=engine: SlotParser(net, t, meta, env, engine)
    return out


def timed(make: Callable[[str], SlotParser], texts: Sequence[str]) -> tuple[float, float]:
    """(texts/s wall-clock, texts/s of process CPU time) of one fresh parse of every text."""
    parser = make("grid")
    t, c = time.perf_counter(), time.process_time()
    parser.parse(list(texts))
    return len(texts) / (time.perf_counter() - t), len(texts) / (time.process_time() - c)


def throughput(paths: dict[str, Callable[[str], SlotParser]], texts: Sequence[str], rounds: int,
               threads: int) -> dict[str, dict[str, float]]:
    torch.set_num_threads(threads)
    for make in paths.values():
        make("grid").parse(list(texts[:64]))  # warm-up: allocator, oneDNN kernels
    wall: dict[str, list[float]] = {n: [] for n in paths}
    cpu: dict[str, list[float]] = {n: [] for n in paths}
    for r in range(rounds):
        for name, make in paths.items():
            w, c = timed(make, texts)
            wall[name].append(w)
            cpu[name].append(c)
        print(f"  round {r + 1}/{rounds} ({threads} thread{'s' * (threads > 1)}): "
              + ", ".join(f"{n} {wall[n][-1]:.0f}" for n in paths), flush=True)
    return {n: {"threads": threads, "texts_per_s": round(statistics.median(wall[n]), 1),
                "texts_per_s_best": round(max(wall[n]), 1),
                "cpu_texts_per_s": round(statistics.median(cpu[n]), 1),
                "ratio_to_peft": round(statistics.median(w / b for w, b in zip(wall[n], wall[BASE], strict=True)), 2),
                **({"ratio_to_s3": round(statistics.median(w / b for w, b in zip(wall[n], wall[OLD], strict=True)), 2)}
                   if OLD in wall else {})}
            for n in paths}


def agreement(paths: dict[str, Callable[[str], SlotParser]], names: Sequence[str]) -> dict[str, dict[str, object]]:
    out: dict[str, dict[str, object]] = {}
    for env in ("grid", "robot"):
        records = hd.load(env, split="test")
        texts = [r.text for r in records]
        base = paths[BASE](env).parse_with_confidence(texts)
        old = paths[OLD](env).parse_with_confidence(texts) if OLD in paths else base
        row: dict[str, object] = {"n": len(texts),
                                  BASE: {"equivalent": round(score(base, records, env)["equivalent"], 4)}}
        for name in names:
            got = paths[name](env).parse_with_confidence(texts)
            pairs = list(zip(base, got, strict=True))
            differ = [i for i, (a, b) in enumerate(pairs) if a[0] != b[0]]
            row[name] = {"identical": round(1 - len(differ) / len(texts), 4), "differ": len(differ),
                         "identical_to_s3": round(float(np.mean([a[0] == b[0] for a, b in zip(old, got, strict=True)])),
                                                  4),
                         "equivalent": round(score(got, records, env)["equivalent"], 4),
                         "max_confidence_change": float(f"{max(abs(a[1] - b[1]) for a, b in pairs):.2g}"),
                         "differing_texts": [texts[i] for i in differ][:10]}
        out[env] = row
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--paths", nargs="+", default=list(TIMED), choices=(*TIMED, *OPTIONAL),
                    help="the paths timed (peft always)")
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2],
                    help="torch intra-op threads; every path at the first, the main paths at the others")
    ap.add_argument("--thread-rounds", type=int, default=1, help="rounds at the other thread counts")
    ap.add_argument("--thread-texts", type=int, default=400,
                    help="texts (the split's first) timed at the other thread counts, and at the first beside them")
    ap.add_argument("--out", default="benchmarks/results/parser_throughput.json")
    args = ap.parse_args()
    load_before = os.getloadavg()
    print(f"cores: {os.cpu_count()}; load average before: {load_before[0]:.2f} (a shared machine)", flush=True)
    torch.set_num_threads(args.threads[0])
    parser = load_interpreter(NAME, "grid")
    paths = path_factories(parser, args.paths)
    candidates = [n for n in paths if n != BASE]
    texts = [r.text for r in hd.load("grid", split="test")]
    rows = throughput(paths, texts, args.rounds, args.threads[0])
    by_threads: dict[str, dict[str, dict[str, float]]] = {}
    if args.threads[1:]:
        sample, main_paths = texts[: args.thread_texts], {n: paths[n] for n in THREAD_PATHS if n in paths}
        for k in args.threads:
            by_threads[str(k)] = throughput(main_paths, sample, args.thread_rounds, k)
    torch.set_num_threads(args.threads[0])
    agree = agreement(paths, candidates)
    result = {
        "interpreter": NAME, "texts": f"grid test ({len(texts)} texts, no parse cache)", "rounds": args.rounds,
        "cpu": platform.processor() or platform.machine(), "cores": os.cpu_count(), "torch": torch.__version__,
        "throughput": rows, "threads_texts": min(args.thread_texts, len(texts)), "threads": by_threads,
        "agreement_with_peft": agree,
        "load_average_before": [round(v, 2) for v in load_before],
        "load_average_after": [round(v, 2) for v in os.getloadavg()],
    }
    print(f"\n| path ({args.threads[0]} thread) | texts/s (median) | best | CPU-time texts/s | x peft | x s3 |")
    print("|---|---|---|---|---|---|")
    for name, r in rows.items():
        print(f"| {name} | {r['texts_per_s']:.0f} | {r['texts_per_s_best']:.0f} | {r['cpu_texts_per_s']:.0f} | "
              f"{r['ratio_to_peft']:.2f} | {r.get('ratio_to_s3', float('nan')):.2f} |")
    for k, table in by_threads.items():
        print(f"{k} thread(s), first {result['threads_texts']} texts: "
              + ", ".join(f"{n} {r['texts_per_s']:.0f} texts/s" for n, r in table.items()))
    print("\n| path | grid identical (to peft / s3) | grid equivalent | robot identical (to peft / s3) | "
          "robot equivalent |")
    print("|---|---|---|---|---|")
    print(f"| {BASE} | 1 | {agree['grid'][BASE]['equivalent']:.4f} | 1 | {agree['robot'][BASE]['equivalent']:.4f} |")
    for name in candidates:
        g, r = agree["grid"][name], agree["robot"][name]
        print(f"| {name} | {g['identical']:.4f} / {g['identical_to_s3']:.4f} | {g['equivalent']:.4f} | "
              f"{r['identical']:.4f} / {r['identical_to_s3']:.4f} | {r['equivalent']:.4f} |")
    print(f"load average after: {result['load_average_after'][0]:.2f}")
    write_text_atomic(args.out, json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    np.random.seed(0)
    main()
