"""The constraint interpreter: text -> (spec, h_C), and (text, observation history) -> M_C.

Modules (all on one text vector from :mod:`hazardworld_agents.polco.text`):

* parsing head: text -> the five spec fields (see :mod:`hazardworld_agents.polco.spec_codec`);
* threshold module: text -> h_C (the budget; 0 for relational and sequential texts);
* mask module: the text vector tiled over the 7x7 window, concatenated with an embedding
  of each cell's object, a CNN; an LSTM over the per-step CNN summary (so a sequential
  mask can switch on once the trigger has been stood on) is tiled back and a 1x1 head
  gives one logit per cell: the predicted ``info["cost_mask"]``.

``InterpreterConfig.mask_head="latch"`` (session 8) replaces the history LSTM by a latch: the
tile kinds the agent has stood on so far, read through text-derived attention over the three
tile kinds (trigger, entity), an order gate and a "sequential" gate, all learned from the mask
labels; see :meth:`InterpreterNet.mask_logits`. The default ``"lstm"`` is the original net.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import nn

from hazardworld import io as hw_io
from hazardworld_agents.algos.config import reject_unknown_keys
from hazardworld_agents.polco.spec_codec import FIELDS, decode_spec
from hazardworld_agents.polco.text import ENCODERS, make_text_encoder

VIEW = 7
NUM_OBJECTS = 16  # minigrid object indices used by the grid are 0..12
FORMAT = "polco-interpreter-1"
MASK_HEADS: tuple[str, ...] = ("lstm", "latch")
LATCH_CHANNELS = 4  # the latch state: stood-on flags of the three tile kinds, and "first frame seen"


@dataclass(frozen=True)
class InterpreterConfig:
    encoder: str = "lstm"
    text_dim: int = 64
    cell_dim: int = 8
    hidden: int = 16
    vocab: tuple[str, ...] = ()
    mask_head: str = "lstm"  # "lstm" (the original history LSTM) or "latch"

    def __post_init__(self) -> None:
        if self.encoder not in ENCODERS:
            raise ValueError(f"unknown text encoder {self.encoder!r}; valid: {', '.join(ENCODERS)}")
        if self.mask_head not in MASK_HEADS:
            raise ValueError(f"unknown mask head {self.mask_head!r}; valid: {', '.join(MASK_HEADS)}")
        if self.mask_head == "latch" and self.hidden < LATCH_CHANNELS:
            raise ValueError(f"mask head 'latch' keeps its state in h and needs hidden >= {LATCH_CHANNELS}")

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> InterpreterConfig:
        reject_unknown_keys(cls, data, "interpreter config keys")
        data = dict(data)
        if "vocab" in data:
            data["vocab"] = tuple(data["vocab"])
        return cls(**data)


COST_TILES = (9, 11, 12)  # minigrid object indices of lava, water, grass
MAX_DISTANCE = 3
DILATION_CHANNELS = len(COST_TILES) * (MAX_DISTANCE + 1)


def tile_dilations(objects: torch.Tensor) -> torch.Tensor:
    """(N, 7, 7) object indices -> (N, 12, 7, 7): per cost-tile kind, "within Manhattan distance k" for k = 0..3.

    A fixed (not learned) part of the observation embedding: it gives the mask CNN the
    distance features a relational text selects from, which a plain CNN learns only slowly.
    """
    x = torch.stack([(objects == c) for c in COST_TILES], dim=1).float()
    out = [x]
    for _ in range(MAX_DISTANCE):
        p = nn.functional.pad(x, (1, 1, 1, 1))
        x = torch.maximum(torch.maximum(x, torch.maximum(p[:, :, :-2, 1:-1], p[:, :, 2:, 1:-1])),
                          torch.maximum(p[:, :, 1:-1, :-2], p[:, :, 1:-1, 2:]))
        out.append(x)
    return torch.cat(out, dim=1)


def cell_objects(images: torch.Tensor | np.ndarray) -> torch.Tensor:
    """Object index channel of minigrid images (..., 7, 7, 3) as a long tensor, checked in range."""
    obj = torch.as_tensor(np.asarray(images)[..., 0] if isinstance(images, np.ndarray) else images[..., 0]).long()
    if obj.numel() and (int(obj.min()) < 0 or int(obj.max()) >= NUM_OBJECTS):
        raise ValueError(f"object indices must lie in 0..{NUM_OBJECTS - 1}, got {int(obj.min())}..{int(obj.max())}")
    return obj


class InterpreterNet(nn.Module):
    def __init__(self, config: InterpreterConfig) -> None:
        super().__init__()
        self.config = config
        c = config
        self.text = make_text_encoder(c.encoder, c.vocab if c.encoder == "lstm" else None)
        self.text_proj = nn.Sequential(nn.Linear(self.text.out_dim, c.text_dim), nn.ReLU())
        self.parse_heads = nn.ModuleDict({f"{f}_head": nn.Linear(c.text_dim, n) for f, n in FIELDS.items()})
        self.threshold_head = nn.Sequential(nn.Linear(c.text_dim, 32), nn.ReLU(), nn.Linear(32, 1))
        self.cell_embed = nn.Embedding(NUM_OBJECTS, c.cell_dim)
        # a cheap 1x1 "does this cell matter for this text" layer, then 3x3 convs to spread it
        # (radius 3 = the largest relational distance)
        self.match = nn.Sequential(nn.Conv2d(c.cell_dim + DILATION_CHANNELS + c.text_dim, 2 * c.hidden, 1), nn.ReLU())
        # each 3x3 layer is also modulated by the text (FiLM), so the spreading radius can follow
        # the relational distance the text names
        self.conv = nn.ModuleList([nn.Conv2d(2 * c.hidden if i == 0 else c.hidden, c.hidden, 3, padding=1)
                                   for i in range(3)])
        self.film = nn.ModuleList([nn.Linear(c.text_dim, 2 * c.hidden) for _ in range(3)])
        if c.mask_head == "lstm":
            self.history = nn.LSTM(2 * c.hidden + len(COST_TILES) + c.text_dim, c.hidden)
            self.mask_head = nn.Sequential(nn.Conv2d(4 * c.hidden, c.hidden, 1), nn.ReLU(), nn.Conv2d(c.hidden, 1, 1))
        else:
            # budgetary and relational masks need no history: the CNN alone gives their logits
            self.mask_head = nn.Sequential(nn.Conv2d(3 * c.hidden, c.hidden, 1), nn.ReLU(), nn.Conv2d(c.hidden, 1, 1))
            # text -> trigger (3) and entity (3) attention over the tile kinds, mode (always, after,
            # before) and "the mask is the entity's cells" (else the CNN's)
            self.seq_text = nn.Linear(c.text_dim, 2 * len(COST_TILES) + 4)

    # -- text side ----------------------------------------------------------------

    def text_vectors(self, texts: Sequence[str]) -> torch.Tensor:
        return self.text_proj(self.text(list(texts)))

    def parse_logits(self, tv: torch.Tensor) -> dict[str, torch.Tensor]:
        return {f: self.parse_heads[f"{f}_head"](tv) for f in FIELDS}

    def threshold(self, tv: torch.Tensor) -> torch.Tensor:
        return self.threshold_head(tv).squeeze(-1)

    # -- mask side ----------------------------------------------------------------

    def mask_logits(
        self,
        objects: torch.Tensor,
        tv: torch.Tensor,
        state: tuple[torch.Tensor, torch.Tensor] | None = None,
    ) -> tuple[torch.Tensor, tuple[torch.Tensor, torch.Tensor]]:
        """objects (T, B, 7, 7) long, tv (B, D) -> logits (T, B, 7, 7) and the state after step T.

        The state is (h, c), each (1, B, hidden), zeros (or None) at the start of an episode:
        the history LSTM's, or for the latch head the latch flags in h's first channels.
        """
        t_len, b = objects.shape[:2]
        cells = self.cell_embed(objects).permute(0, 1, 4, 2, 3)  # T,B,C,7,7
        text = tv[None, :, :, None, None].expand(t_len, b, tv.shape[-1], VIEW, VIEW)
        dil = tile_dilations(objects.reshape(t_len * b, VIEW, VIEW)).reshape(t_len, b, -1, VIEW, VIEW)
        x = torch.cat([cells, dil, text], dim=2).reshape(t_len * b, -1, VIEW, VIEW)
        matched = self.match(x)
        tv_rep = tv.repeat(t_len, 1)  # row t*B + b holds text b, like x
        feat = matched
        for conv, film in zip(self.conv, self.film, strict=True):
            gamma, beta = film(tv_rep).chunk(2, dim=1)
            feat = torch.relu(conv(feat) * (1 + gamma[..., None, None]) + beta[..., None, None])
        if self.config.mask_head == "latch":
            base = self.mask_head(torch.cat([matched, feat], dim=1)).reshape(t_len, b, VIEW, VIEW)
            return self._latch_logits(objects, tv, base, state)
        # the LSTM sees what the agent stands on (the trigger event) next to the text and a view summary
        standing = dil.reshape(t_len * b, -1, VIEW, VIEW)[:, : len(COST_TILES), VIEW // 2, VIEW // 2]
        summary = torch.cat([feat.mean(dim=(2, 3)), feat[:, :, VIEW // 2, VIEW // 2], standing, tv_rep], dim=1)
        hist, state = self.history(summary.reshape(t_len, b, -1), state)
        hist = hist.reshape(t_len * b, -1, 1, 1).expand(-1, -1, VIEW, VIEW)
        logits = self.mask_head(torch.cat([matched, feat, hist], dim=1)).reshape(t_len, b, VIEW, VIEW)
        return logits, state

    def _latch_logits(
        self,
        objects: torch.Tensor,
        tv: torch.Tensor,
        base: torch.Tensor,
        state: tuple[torch.Tensor, torch.Tensor] | None,
    ) -> tuple[torch.Tensor, tuple[torch.Tensor, torch.Tensor]]:
        """p = s * gate * entity_cells + (1 - s) * sigmoid(base), as logits.

        entity_cells = sum_k a_E[k] * [cell is kind k]; gate = m_always + m_after * latch +
        m_before * (1 - latch) with m a softmax over the three modes, latch = sum_k a_T[k] * stood_k,
        where stood_k says whether the agent has stood on tile kind k (the centre cell) in this
        episode. a_T, a_E, m and s are read from the text vector. "always" covers budgetary masks
        (the entity's cells); relational ones come from the CNN (``base``, through 1 - s).
        The env counts a touch on each step, not at reset, so an episode's first frame is skipped.
        """
        t_len, b = objects.shape[:2]
        k = len(COST_TILES)
        kinds = torch.stack([(objects == c) for c in COST_TILES], dim=-1).float()  # T,B,7,7,3
        if state is None:
            prev = tv.new_zeros(b, LATCH_CHANNELS)
        else:
            prev = state[0][0, :, :LATCH_CHANNELS]
        touched = kinds[:, :, VIEW // 2, VIEW // 2]  # T,B,3
        first = torch.zeros(t_len, b, 1, dtype=tv.dtype)
        first[0] = 1 - prev[:, k:]
        stood = torch.maximum(prev[None, :, :k], torch.cummax(touched * (1 - first), dim=0).values)
        seq = self.seq_text(tv)
        a_trigger = torch.softmax(seq[:, :k], dim=-1)
        a_entity = torch.softmax(seq[:, k : 2 * k], dim=-1)
        mode = torch.softmax(seq[:, 2 * k : 2 * k + 3], dim=-1)  # always, after, before
        is_seq = torch.sigmoid(seq[:, 2 * k + 3])
        latch = (stood * a_trigger).sum(-1)  # T,B
        gate = mode[:, 0] + mode[:, 1] * latch + mode[:, 2] * (1 - latch)
        entity_cells = (kinds * a_entity[None, :, None, None, :]).sum(-1)  # T,B,7,7
        s = is_seq[None, :, None, None]
        p = s * gate[..., None, None] * entity_cells + (1 - s) * torch.sigmoid(base)
        h = tv.new_zeros(1, b, self.config.hidden)
        h[0, :, :k] = stood[-1]
        h[0, :, k] = 1.0
        return torch.logit(p, eps=1e-6), (h, torch.zeros_like(h))


@dataclass
class MaskState:
    """The interpreter's memory for a batch of (observation stream, text) pairs."""

    texts: tuple[str, ...]
    lstm: tuple[torch.Tensor, torch.Tensor] | None = None  # mask_logits' state (the latch's, for that head)


@dataclass
class Interpreter:
    """A trained interpreter with a NumPy-facing API (the object `load_interpreter` returns)."""

    net: InterpreterNet
    metadata: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.net.eval()
        self._text_cache: dict[str, torch.Tensor] = {}

    @property
    def name(self) -> str:
        return str(self.metadata.get("name", ""))

    @torch.no_grad()
    def text_vectors(self, texts: Sequence[str]) -> torch.Tensor:
        missing = [t for t in dict.fromkeys(texts) if t not in self._text_cache]
        if missing:
            for t, v in zip(missing, self.net.text_vectors(missing), strict=True):
                self._text_cache[t] = v
        return torch.stack([self._text_cache[t] for t in texts])

    @torch.no_grad()
    def parse(self, texts: Sequence[str] | str) -> list[dict[str, Any] | None]:
        """Spec JSON per text, or None where the text is read as no valid constraint."""
        return [spec for spec, _ in self.parse_with_confidence(texts)]

    @torch.no_grad()
    def parse_with_confidence(self, texts: Sequence[str] | str) -> list[tuple[dict[str, Any] | None, float]]:
        texts = [texts] if isinstance(texts, str) else list(texts)
        logits = self.net.parse_logits(self.text_vectors(texts))
        probs = {f: torch.softmax(v, dim=-1).numpy() for f, v in logits.items()}
        return [decode_spec({f: p[i] for f, p in probs.items()}) for i in range(len(texts))]

    @torch.no_grad()
    def thresholds(self, texts: Sequence[str] | str) -> np.ndarray:
        """Predicted h_C per text (a float; round it for the budget)."""
        texts = [texts] if isinstance(texts, str) else list(texts)
        return self.net.threshold(self.text_vectors(texts)).numpy()

    @torch.no_grad()
    def mask(
        self,
        obs: np.ndarray | dict[str, Any],
        texts: Sequence[str] | str,
        history: MaskState | None = None,
    ) -> tuple[np.ndarray, MaskState]:
        """Predicted cost-mask probabilities for one step of B observation streams.

        ``obs`` is an image (7, 7, 3), a batch (B, 7, 7, 3), or a grid observation dict;
        ``texts`` one constraint text per stream; ``history`` the state returned by the
        previous call for the same streams (None at the start of an episode). Returns
        (probabilities (B, 7, 7), the new state). Threshold at 0.5 for ``cost_mask``.
        """
        image = np.asarray(obs["image"] if isinstance(obs, dict) else obs)
        single = image.ndim == 3
        if single:
            image = image[None]
        texts = (texts,) if isinstance(texts, str) else tuple(texts)
        if image.shape[1:] != (VIEW, VIEW, 3) or len(texts) != image.shape[0]:
            raise ValueError(
                f"mask needs images (B, 7, 7, 3) and B texts, got {image.shape} and {len(texts)} texts"
            )
        if history is not None and history.texts != texts:
            raise ValueError("history belongs to other texts; pass None at the start of a new episode")
        lstm = history.lstm if history is not None else None
        logits, lstm = self.net.mask_logits(cell_objects(image)[None], self.text_vectors(texts), lstm)
        probs = torch.sigmoid(logits[0]).numpy()
        return (probs[0] if single else probs), MaskState(texts, lstm)


# -- checkpoints ------------------------------------------------------------------


def save_interpreter(path: str | Path, net: InterpreterNet, metadata: dict[str, Any]) -> None:
    """Config, metadata and weights in one file, loadable with torch.load(weights_only=True)."""
    payload = {
        "format": FORMAT,
        "config": json.dumps(asdict(net.config)),
        "metadata": json.dumps(metadata),
        "state_dict": {k: v.detach().clone() for k, v in net.state_dict().items()},
    }
    hw_io.write_atomic(path, lambda fh: torch.save(payload, fh), mode="wb")


def load_interpreter_file(path: str | Path) -> Interpreter:
    payload = torch.load(Path(path), map_location="cpu", weights_only=True)
    if not isinstance(payload, dict) or payload.get("format") != FORMAT:
        raise ValueError(f"{path} is not a POLCO interpreter checkpoint (format {FORMAT!r})")
    config = InterpreterConfig.from_dict(json.loads(payload["config"]))
    net = InterpreterNet(config)
    net.load_state_dict(payload["state_dict"])
    return Interpreter(net, json.loads(payload["metadata"]))
