"""Batched inference of a trained slot parser: LoRA merged, Q/K/V fused, length-sorted dynamic padding.

Training needs the adapters as separate modules; inference does not, so :class:`ParserEngine`
adds them into the base Linear weights once, at load time (``W + s * B @ A``, as peft's
``merge_and_unload`` does, but into new tensors: the net keeps its adapters), and runs a plain
BERT forward with one Q/K/V product per layer.
Texts (5-47 tokens) are sorted by token count and cut into batches of about
``EngineConfig.tokens`` tokens, so a batch pads to its own longest text only and its activations
stay in the core's L2 cache. A call runs on one torch thread unless ``EngineConfig.threads`` says
otherwise.

``precision="fp32"`` (the default) is the training model's arithmetic, up to float rounding: it
parses every grid and robot test text as the peft model does. ``precision="bf16"`` runs the
matrix products and attention in bfloat16 (AMX / AVX-512-BF16 on recent x86 CPUs; slow where
neither exists) with LayerNorm, the residual stream and the slot heads in fp32, about 3x faster
again, at a small, measured change of the parses (``benchmarks/parser_throughput.py``).
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np
import torch
from torch import nn
from torch.nn import functional as F

from hazardworld_agents.polco.slots import SLOTS

PRECISIONS: dict[str, torch.dtype] = {"fp32": torch.float32, "bf16": torch.bfloat16}
ATTENTION: tuple[str, ...] = ("bmm", "sdpa")
# "addmm": torch.addmm on (in, out) weights; "mkl": MKL's packed sgemm (fp32 only); "onednn": weights
# prepacked for oneDNN (AMX in bf16), bias and the exact gelu fused into the product
GEMMS: tuple[str, ...] = ("addmm", "mkl", "onednn")


@dataclass(frozen=True)
class EngineConfig:
    precision: str = "fp32"
    # tokens (texts x longest text) per forward pass: 512 x 1536 FFN activations fit a 2 MB L2
    tokens: int = 512
    max_tokens: int = 64  # truncation, as ParserConfig.max_tokens
    # torch intra-op threads during a call (restored after); None: the caller's setting. One, because
    # these ~1 ms ops gain little from a second thread and lose 3-10x when it shares a busy core
    threads: int | None = 1
    attention: str = "bmm"  # "sdpa": torch's scaled_dot_product_attention on strided Q/K/V views
    gemm: str | None = None  # None: "addmm" in fp32, "onednn" in bf16 (the fastest measured of each)
    # Python threads that run whole batches side by side, each on one torch thread (ops release the GIL):
    # on two cores this beats two intra-op threads, which synchronise inside every ~1 ms product
    workers: int = 1

    def __post_init__(self) -> None:
        if self.precision not in PRECISIONS:
            raise ValueError(f"unknown precision {self.precision!r}; valid: {', '.join(PRECISIONS)}")
        if self.gemm is None:
            object.__setattr__(self, "gemm", "addmm" if self.precision == "fp32" else "onednn")
        if self.attention not in ATTENTION or self.gemm not in GEMMS:
            raise ValueError(f"attention must be one of {', '.join(ATTENTION)} and gemm one of {', '.join(GEMMS)}, "
                             f"got {self.attention!r}, {self.gemm!r}")
        if self.gemm == "mkl" and self.precision != "fp32":
            raise ValueError("gemm 'mkl' is MKL's fp32 sgemm; use 'onednn' for bf16")
        if self.tokens < 1 or self.max_tokens < 2:
            raise ValueError(f"tokens must be >= 1 and max_tokens >= 2, got {self.tokens}, {self.max_tokens}")
        if self.threads is not None and self.threads < 1:
            raise ValueError(f"threads must be >= 1 or None, got {self.threads}")
        if self.workers < 1:
            raise ValueError(f"workers must be >= 1, got {self.workers}")
        if self.workers > 1 and self.threads != 1:
            raise ValueError(f"workers={self.workers} runs each batch on one torch thread: threads must be 1, "
                             f"got {self.threads}")


class _Dense:
    """y = x @ W.T + b (then the exact gelu if asked), by one of the GEMMS."""

    def __init__(self, weight: torch.Tensor, bias: torch.Tensor, dtype: torch.dtype, gemm: str, rows: int) -> None:
        self.gemm, self.rows = gemm, rows
        self.wt, self.b = weight.t().contiguous().to(dtype), bias.to(dtype)  # (in, out): addmm's fast layout
        if gemm == "mkl":
            self.w = weight.contiguous()
            self.packed = torch.ops.mkl._mkl_reorder_linear_weight(self.w, rows)
        elif gemm == "onednn":
            self.packed = torch.ops.mkldnn._reorder_linear_weight(weight.to(dtype), rows)

    def __call__(self, x: torch.Tensor, gelu: bool = False) -> torch.Tensor:
        if self.gemm == "onednn":
            return torch.ops.mkldnn._linear_pointwise(x, self.packed, self.b, "gelu" if gelu else "none", [],
                                                      "none" if gelu else "")
        if self.gemm == "mkl":
            y = torch.ops.mkl._mkl_linear(x, self.packed, self.w, self.b, self.rows)
        else:
            y = _dense(x, (self.wt, self.b))
        return F.gelu(y) if gelu else y


@dataclass(frozen=True)
class _Layer:
    """One BERT layer's weights: a _Dense per product, (gamma, beta) per LayerNorm."""

    qkv: _Dense
    out: _Dense
    norm1: tuple[torch.Tensor, torch.Tensor]
    up: _Dense
    down: _Dense
    norm2: tuple[torch.Tensor, torch.Tensor]


def merged(linear: nn.Module) -> tuple[torch.Tensor, torch.Tensor]:
    """(W, b) of a Linear; for a peft LoRA wrapper, W + s * B @ A of its active adapters (the module is untouched)."""
    base = getattr(linear, "base_layer", linear)
    weight = base.weight.detach()
    if base is not linear and not linear.disable_adapters and not linear.merged:
        for name in linear.active_adapters:
            if name not in linear.lora_A:
                continue
            if linear.use_dora.get(name) or getattr(linear, "lora_bias", {}).get(name):
                raise ValueError(f"adapter {name!r}: the engine merges plain LoRA only (no DoRA, no LoRA bias)")
            with torch.no_grad():
                weight = weight + linear.get_delta_weight(name)
    return weight, base.bias.detach()


def _dense(x: torch.Tensor, weight_bias: tuple[torch.Tensor, torch.Tensor]) -> torch.Tensor:
    # W stored transposed (in, out): measured 5-10% faster than F.linear's (out, in) on these shapes
    return torch.addmm(weight_bias[1], x, weight_bias[0])


def _layer(block: nn.Module, dtype: torch.dtype, gemm: str = "addmm", rows: int = 512) -> _Layer:
    def dense(*linears: nn.Module) -> _Dense:
        pairs = [merged(m) for m in linears]
        return _Dense(torch.cat([w for w, _ in pairs]), torch.cat([b for _, b in pairs]), dtype, gemm, rows)

    def norm(m: nn.LayerNorm) -> tuple[torch.Tensor, torch.Tensor]:
        return m.weight.detach(), m.bias.detach()  # fp32 in both precisions

    s, out = block.attention.self, block.attention.output
    return _Layer(dense(s.query, s.key, s.value), dense(out.dense), norm(out.LayerNorm),
                  dense(block.intermediate.dense), dense(block.output.dense), norm(block.output.LayerNorm))


@contextmanager
def _threads(n: int | None) -> Iterator[None]:
    before = torch.get_num_threads()
    if n is None or n == before:
        yield
        return
    torch.set_num_threads(n)
    try:
        yield
    finally:
        torch.set_num_threads(before)


def _softmax(score: torch.Tensor) -> torch.Tensor:
    # by hand: torch.softmax over a last dim that is not a multiple of 16 is 4-6x slower on CPU
    e = torch.exp(score - score.amax(-1, keepdim=True))
    return e / e.sum(-1, keepdim=True)


class ParserEngine:
    """Slot probabilities of a :class:`~hazardworld_agents.polco.parser.SlotParserNet`, for inference only.

    A snapshot of the net's weights when built: a net that trains on afterwards needs a new engine.
    """

    def __init__(self, net: nn.Module, config: EngineConfig | None = None) -> None:
        self.config = config or EngineConfig(max_tokens=net.config.max_tokens)
        self.dtype = PRECISIONS[self.config.precision]
        self.tokenizer = net.tokenizer
        bert = net._bert()  # the BertModel inside the peft wrapper: its embeddings are shared, not copied
        cfg = bert.config
        if cfg.hidden_act != "gelu" or getattr(cfg, "position_embedding_type", "absolute") != "absolute":
            raise ValueError(f"the engine runs BERT with exact gelu and absolute positions, got {cfg.hidden_act!r}")
        self.heads_n, self.eps = cfg.num_attention_heads, cfg.layer_norm_eps
        self.embeddings = bert.embeddings.eval()
        emb = self.embeddings
        # word + token type 0 + position, as BertEmbeddings adds them (same order, same float results)
        self._word, self._type0 = emb.word_embeddings.weight.detach(), emb.token_type_embeddings.weight.detach()[0]
        self._position = emb.position_embeddings.weight.detach()
        self._emb_norm = (emb.LayerNorm.weight.detach(), emb.LayerNorm.bias.detach(), emb.LayerNorm.eps)
        self.layers = [_layer(b, self.dtype, self.config.gemm, self.config.tokens) for b in bert.encoder.layer]
        # a domain's six slot heads as one product per batch
        self.heads = {env: (torch.cat([h[f"{s}_head"].weight.detach() for s in SLOTS]).t().contiguous(),
                            torch.cat([h[f"{s}_head"].bias.detach() for s in SLOTS]),
                            [h[f"{s}_head"].out_features for s in SLOTS])
                      for env, h in net.heads.items()}
        # a frozen-MiniLM head's shared Linear + ReLU before the slot heads (None: the heads read the pooled vector)
        self.proj = {env: (h["proj"][0].weight.detach().t().contiguous(), h["proj"][0].bias.detach())
                     if "proj" in h else None for env, h in net.heads.items()}

    def token_ids(self, texts: Sequence[str]) -> list[list[int]]:
        if not texts:
            return []  # the tokenizer refuses an empty batch
        return self.tokenizer(list(texts), truncation=True, max_length=self.config.max_tokens)["input_ids"]

    def encode(self, texts: Sequence[str]) -> tuple[np.ndarray, np.ndarray]:
        """(ids padded to the longest text, (N, width) int64; token counts (N,)): one tokenizer call, no lists."""
        if not texts:
            return np.zeros((0, 0), dtype=np.int64), np.zeros(0, dtype=np.int64)
        tok = self.tokenizer(list(texts), truncation=True, max_length=self.config.max_tokens, padding=True,
                             return_tensors="np", return_token_type_ids=False)
        return tok["input_ids"].astype(np.int64, copy=False), tok["attention_mask"].sum(1).astype(np.int64)

    def batches(self, ids: Sequence[Sequence[int]]) -> list[tuple[np.ndarray, torch.Tensor, torch.Tensor]]:
        """(text indices, padded ids, mask) per batch: texts by token count, about `tokens` tokens a batch."""
        lengths = np.array([len(i) for i in ids], dtype=np.int64)
        padded = np.zeros((len(ids), int(lengths.max(initial=0))), dtype=np.int64)  # 0 = [PAD]
        for row, i in enumerate(ids):
            padded[row, : lengths[row]] = i
        return self.padded_batches(padded, lengths)

    def padded_batches(self, padded: np.ndarray, lengths: np.ndarray
                       ) -> list[tuple[np.ndarray, torch.Tensor, torch.Tensor]]:
        """`batches` on ids already padded (as `encode` gives them): rows sliced, no per-text loop."""
        order = np.argsort(lengths, kind="stable")
        out, start = [], 0
        while start < len(order):
            # sorted, so the last text is the longest: the batch grows while count x it fits the budget
            stop = start + 1
            while stop < len(order) and (stop + 1 - start) * lengths[order[stop]] <= self.config.tokens:
                stop += 1
            idx, start = order[start:stop], stop
            width = int(lengths[idx[-1]])
            tok = padded[idx, :width]  # fancy indexing: a fresh contiguous array
            mask = torch.from_numpy(np.arange(width)[None, :] < lengths[idx][:, None])
            out.append((idx, torch.from_numpy(tok), mask))
        return out

    def embed(self, input_ids: torch.Tensor) -> torch.Tensor:
        """BertEmbeddings' output (eval mode) without its module call: word + type 0 + position, LayerNorm."""
        n = input_ids.shape[1]
        x = F.embedding(input_ids, self._word) + self._type0
        x = x + self._position[:n]
        return F.layer_norm(x, (x.shape[-1],), self._emb_norm[0], self._emb_norm[1], self._emb_norm[2])

    def pooled(self, input_ids: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
        """Mean over each text's tokens of the last layer's output (fp32), as ``SlotParserNet.pooled``."""
        x = self.embed(input_ids)
        b, n = mask.shape
        if self.config.attention == "sdpa":
            bias = mask[:, None, None, :]  # True: attend; broadcast over heads and queries
        else:
            # additive key mask, one (n, n) block per (text, head): padding gets no attention
            bias = torch.zeros(b, n, dtype=self.dtype).masked_fill_(~mask, float("-inf"))
            bias = bias[:, None, None, :].expand(b, self.heads_n, n, n).reshape(b * self.heads_n, n, n)
        for w in self.layers:
            x = self._block(x, bias, w)
        m = mask.unsqueeze(-1).to(x.dtype)
        return (x * m).sum(1) / m.sum(1).clamp(min=1.0)

    def _block(self, x: torch.Tensor, bias: torch.Tensor, w: _Layer) -> torch.Tensor:
        b, n, d = x.shape
        h, dh = self.heads_n, d // self.heads_n
        x = x.view(b * n, d)
        if self.config.attention == "sdpa":
            # strided (b, h, n, dh) views of the fused product: no copy before the kernel
            q, k, v = w.qkv(x.to(self.dtype)).view(b, n, 3, h, dh).permute(2, 0, 3, 1, 4).unbind(0)
            ctx = F.scaled_dot_product_attention(q, k, v, attn_mask=bias).transpose(1, 2).reshape(b * n, d)
        else:
            qkv = w.qkv(x.to(self.dtype)).view(b, n, 3, h, dh).permute(2, 0, 3, 1, 4).reshape(3, b * h, n, dh)
            # plain batched products: on 5-47 tokens they beat the flash-attention kernel 1.2-2x
            score = torch.baddbmm(bias, qkv[0], qkv[1].transpose(1, 2), alpha=dh**-0.5)
            att = _softmax(score.float()).to(self.dtype)
            ctx = torch.bmm(att, qkv[2]).view(b, h, n, dh).transpose(1, 2).reshape(b * n, d)
        x = F.layer_norm(torch.add(x, w.out(ctx)), (d,), *w.norm1, self.eps)  # fp32 residual
        up = w.up(x.to(self.dtype), gelu=True)
        return F.layer_norm(torch.add(x, w.down(up)), (d,), *w.norm2, self.eps).view(b, n, d)

    @torch.inference_mode()
    def slot_probs(self, texts: Sequence[str], env: str, temperature: float = 1.0) -> dict[str, np.ndarray]:
        """Per slot, (len(texts), classes) calibrated probabilities, as ``SlotParser.slot_probs``."""
        weight, bias, sizes = self.heads[env]
        probs = np.zeros((len(texts), sum(sizes)), dtype=np.float32)

        @torch.inference_mode()  # thread-local: a pool thread needs its own
        def run(batch: tuple[np.ndarray, torch.Tensor, torch.Tensor]) -> None:
            idx, tok, mask = batch
            pooled = self.pooled(tok, mask)
            if self.proj[env] is not None:
                pooled = torch.relu(_dense(pooled, self.proj[env]))
            logits = torch.addmm(bias, pooled, weight) / temperature
            probs[idx] = torch.cat([torch.softmax(z, dim=-1) for z in logits.split(sizes, dim=-1)], -1).numpy()

        batches = self.padded_batches(*self.encode(texts))
        with _threads(self.config.threads):
            if self.config.workers > 1 and len(batches) > 1:
                # longest batches first, so the last to start is short and the threads finish together
                list(self._pool().map(run, sorted(batches, key=lambda b: -b[1].numel())))
            else:
                for batch in batches:
                    run(batch)
        edges = np.cumsum([0, *sizes])
        return {s: probs[:, edges[i] : edges[i + 1]] for i, s in enumerate(SLOTS)}

    def _pool(self) -> ThreadPoolExecutor:
        if getattr(self, "_executor", None) is None:
            self._executor = ThreadPoolExecutor(self.config.workers, thread_name_prefix="parser-engine")
        return self._executor
