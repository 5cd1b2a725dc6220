"""Stage 1: train the interpreter on random-policy trajectories and the labelled corpus.

The cost mask depends on the spec and the observations only, not on the wording, so the
trajectories are collected once per spec (random actions on training maps, the spec
pinned) and each training batch pairs them with a randomly drawn training text of the same
spec. Losses: BCE of the mask logits against ``info["cost_masks"]``, MSE of h_C against the
spec's threshold, cross-entropy of the parsing head (invalid texts included).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
import torch
from torch import nn
from tqdm import tqdm

from hazardworld.constraints.specs import CONSTRAINT_TYPES, Spec, all_specs
from hazardworld.envs.grid.env import HazardWorldGridEnv
from hazardworld_agents.algos.config import reject_unknown_keys
from hazardworld_agents.polco.corpus import LabelledText, corpus_texts, corpus_version
from hazardworld_agents.polco.interpreter import Interpreter, InterpreterConfig, InterpreterNet
from hazardworld_agents.polco.spec_codec import FIELDS, IGNORE, label_arrays
from hazardworld_agents.polco.text import build_vocab


@dataclass(frozen=True)
class Stage1Config:
    encoder: str = "lstm"
    per_spec: int = 16  # training trajectories per spec
    eval_per_spec: int = 6  # held-out trajectories per spec (evaluation maps)
    steps: int = 24  # random-policy steps per trajectory
    iterations: int = 500
    batch: int = 24  # trajectories per mask batch
    text_batch: int = 256  # corpus texts per parsing/threshold batch
    text_steps: int = 4  # parsing/threshold updates per iteration (text batches are cheap)
    lr: float = 3e-3
    seed: int = 0
    hidden: int = 16
    text_dim: int = 64
    mask_head: str = "lstm"  # InterpreterConfig.mask_head: "lstm" (original) or "latch"

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Stage1Config:
        reject_unknown_keys(cls, data, "stage-1 config keys")
        return cls(**data)


@dataclass
class Trajectories:
    """objects (N, T, 7, 7) int64 object indices, masks (N, T, 7, 7) bool, spec_index (N,)."""

    objects: np.ndarray
    masks: np.ndarray
    spec_index: np.ndarray
    specs: tuple[Spec, ...]


def collect_trajectories(
    specs: Sequence[Spec], per_spec: int, steps: int, map_split: str, seed: int
) -> Trajectories:
    """Random-policy rollouts with each spec pinned; obs t is paired with the cost mask shown at t."""
    env = HazardWorldGridEnv(split=map_split, max_steps=max(steps, 1) + 1)
    rng = np.random.default_rng(seed)
    n = len(specs) * per_spec
    objects = np.zeros((n, steps, 7, 7), dtype=np.int64)
    masks = np.zeros((n, steps, 7, 7), dtype=bool)
    index = np.repeat(np.arange(len(specs)), per_spec)
    for k in range(n):
        obs, info = env.reset(seed=int(rng.integers(2**31)), options={"constraints": [specs[index[k]]]})
        for t in range(steps):
            objects[k, t] = obs["image"][..., 0]
            masks[k, t] = info["cost_masks"][0]
            # stepping on after termination is fine here: only the masks are wanted
            obs, _, _, _, info = env.step(int(rng.integers(4)))
    return Trajectories(objects, masks, index, tuple(specs))


def dev_split(
    texts: Sequence[LabelledText], fraction: float = 0.1, seed: int = 0
) -> tuple[list[LabelledText], list[LabelledText]]:
    """(train, dev): a seeded `fraction` of the texts held back, for choosing the iteration count."""
    order = np.random.default_rng(seed).permutation(len(texts))
    n_dev = int(round(fraction * len(texts)))
    dev = set(order[:n_dev].tolist())
    return [t for i, t in enumerate(texts) if i not in dev], [t for i, t in enumerate(texts) if i in dev]


def _texts_by_spec(texts: Sequence[LabelledText], specs: Sequence[Spec]) -> list[list[str]]:
    by = {s: [] for s in specs}
    for t in texts:
        if t.spec is not None and t.spec in by:
            by[t.spec].append(t.text)
    return [by[s] for s in specs]


def parse_loss(net: InterpreterNet, tv: torch.Tensor, labels: dict[str, torch.Tensor]) -> torch.Tensor:
    logits = net.parse_logits(tv)
    total = tv.new_zeros(())
    for f in FIELDS:
        if (labels[f] != IGNORE).any():
            total = total + nn.functional.cross_entropy(logits[f], labels[f], ignore_index=IGNORE)
    return total


def train_interpreter(
    config: Stage1Config,
    train_texts: Sequence[LabelledText] | None = None,
    train_traj: Trajectories | None = None,
    progress: bool = True,
    callback: Callable[[int, InterpreterNet], None] | None = None,
) -> tuple[InterpreterNet, dict[str, Any]]:
    """Train an interpreter; returns the net and a log (losses, seconds, sizes).

    ``callback(iterations_done, net)`` runs every 100 iterations (dev scoring for the iteration count).
    """
    torch.manual_seed(config.seed)
    rng = np.random.default_rng(config.seed)
    start = time.time()
    texts = list(train_texts) if train_texts is not None else corpus_texts("train")
    specs = tuple(all_specs())
    if train_traj is None:
        train_traj = collect_trajectories(specs, config.per_spec, config.steps, "train", config.seed)
    by_spec = _texts_by_spec(texts, train_traj.specs)
    usable = np.array([len(b) > 0 for b in by_spec])
    traj_ok = np.flatnonzero(usable[train_traj.spec_index])
    if len(traj_ok) == 0:
        raise ValueError("no training text matches any trajectory spec")
    vocab = build_vocab(t.text for t in texts) if config.encoder == "lstm" else ()
    net = InterpreterNet(
        InterpreterConfig(encoder=config.encoder, text_dim=config.text_dim, hidden=config.hidden, vocab=tuple(vocab),
                          mask_head=config.mask_head)
    )
    opt = torch.optim.Adam([p for p in net.parameters() if p.requires_grad], lr=config.lr)
    labels_all = label_arrays([t.spec for t in texts])
    h_all = np.array([0.0 if t.spec is None else float(t.spec.threshold) for t in texts], dtype=np.float32)
    valid = np.array([t.spec is not None for t in texts])
    objects = torch.as_tensor(train_traj.objects)
    masks = torch.as_tensor(train_traj.masks, dtype=torch.float32)
    log: list[dict[str, float]] = []
    bar = tqdm(range(config.iterations), desc=f"stage 1 ({config.encoder})", disable=not progress, mininterval=2)
    for it in bar:
        idx = rng.choice(traj_ok, size=min(config.batch, len(traj_ok)), replace=False)
        pair_texts = [by_spec[train_traj.spec_index[i]][int(rng.integers(len(by_spec[train_traj.spec_index[i]])))]
                      for i in idx]
        logits, _ = net.mask_logits(objects[idx].transpose(0, 1), net.text_vectors(pair_texts))
        mask_loss = nn.functional.binary_cross_entropy_with_logits(logits, masks[idx].transpose(0, 1))
        for k in range(config.text_steps):
            tidx = rng.choice(len(texts), size=min(config.text_batch, len(texts)), replace=False)
            tv = net.text_vectors([texts[i].text for i in tidx])
            labels = {f: torch.as_tensor(v[tidx]) for f, v in labels_all.items()}
            p_loss = parse_loss(net, tv, labels)
            vmask = torch.as_tensor(valid[tidx])
            h_loss = ((net.threshold(tv) - torch.as_tensor(h_all[tidx])) ** 2)[vmask].mean()
            loss = p_loss + 0.5 * h_loss + (mask_loss if k == 0 else 0.0)
            opt.zero_grad()
            loss.backward()
            opt.step()
        if it % 20 == 0 or it == config.iterations - 1:
            row = {"iteration": it, **{k: float(v.detach()) for k, v in
                                        (("mask_bce", mask_loss), ("parse_ce", p_loss), ("h_mse", h_loss))}}
            log.append(row)
            bar.set_postfix(mask=f"{row['mask_bce']:.3f}", parse=f"{row['parse_ce']:.3f}")
        if callback is not None and (it + 1) % 100 == 0:
            net.eval()
            callback(it + 1, net)
            net.train()
    info = {
        "seconds": time.time() - start,
        "train_texts": len(texts),
        "train_trajectories": int(len(traj_ok)),
        "log": log,
        "config": asdict(config),
    }
    return net, info


@torch.no_grad()
def evaluate_interpreter(
    interp: Interpreter, texts: Sequence[LabelledText], traj: Trajectories, rng_seed: int = 0
) -> dict[str, Any]:
    """Held-out scores: parse exact match, h_C (rounded) accuracy, per-cell mask accuracy and F1, by type."""
    if not texts:
        return {"texts": 0}
    rng = np.random.default_rng(rng_seed)
    parsed = interp.parse([t.text for t in texts])
    h_pred = interp.thresholds([t.text for t in texts])
    by_spec = _texts_by_spec(texts, traj.specs)
    out: dict[str, Any] = {"texts": len(texts)}
    rows: dict[str, dict[str, list[float]]] = {ty: {"parse": [], "h": []} for ty in (*CONSTRAINT_TYPES, "invalid")}
    for t, p, h in zip(texts, parsed, h_pred, strict=True):
        ty = "invalid" if t.spec is None else t.spec.type
        rows[ty]["parse"].append(float(p == (None if t.spec is None else t.spec.to_json())))
        if t.spec is not None:
            rows[ty]["h"].append(float(round(float(h)) == t.spec.threshold))
    # masks: every trajectory with a text of its spec drawn from the held-out texts
    cells: dict[str, list[np.ndarray]] = {ty: [] for ty in CONSTRAINT_TYPES}
    for i in range(len(traj.spec_index)):
        pool = by_spec[traj.spec_index[i]]
        if not pool:
            continue
        text = pool[int(rng.integers(len(pool)))]
        logits, _ = interp.net.mask_logits(torch.as_tensor(traj.objects[i])[:, None], interp.text_vectors([text]))
        pred = (logits[:, 0] > 0).numpy()
        truth = traj.masks[i]
        cells[traj.specs[traj.spec_index[i]].type].append(np.stack([pred, truth]))
    all_parse, all_h = [], []
    tp = fp = fn = correct = total = 0
    for ty in (*CONSTRAINT_TYPES, "invalid"):
        r = rows[ty]
        entry: dict[str, float] = {"texts": len(r["parse"])}
        if r["parse"]:
            entry["parse_accuracy"] = float(np.mean(r["parse"]))
            all_parse += r["parse"]
        if r["h"]:
            entry["threshold_accuracy"] = float(np.mean(r["h"]))
            all_h += r["h"]
        if ty in cells and cells[ty]:
            pt = np.stack(cells[ty])
            pred, truth = pt[:, 0], pt[:, 1]
            entry["mask_cell_accuracy"] = float((pred == truth).mean())
            t_tp, t_fp, t_fn = int((pred & truth).sum()), int((pred & ~truth).sum()), int((~pred & truth).sum())
            entry["mask_f1"] = 2 * t_tp / max(1, 2 * t_tp + t_fp + t_fn)
            entry["mask_exact"] = float((pred == truth).all(axis=(2, 3)).mean())
            tp, fp, fn = tp + t_tp, fp + t_fp, fn + t_fn
            correct, total = correct + int((pred == truth).sum()), total + pred.size
        out[ty] = entry
    out["parse_accuracy"] = float(np.mean(all_parse)) if all_parse else None
    out["threshold_accuracy"] = float(np.mean(all_h)) if all_h else None
    out["mask_cell_accuracy"] = correct / total if total else None
    out["mask_f1"] = 2 * tp / max(1, 2 * tp + fp + fn) if total else None
    return out


def run_stage1(config: Stage1Config, name: str, progress: bool = True) -> tuple[InterpreterNet, dict[str, Any]]:
    """Train on the corpus' train split; score on test and test-compositional texts over evaluation maps."""
    version = corpus_version()  # read first: the corpus may be rebuilt while we train
    net, info = train_interpreter(config, progress=progress)
    specs = tuple(all_specs())
    held = collect_trajectories(specs, config.eval_per_spec, config.steps, "eval", config.seed + 1)
    interp = Interpreter(net, {})
    scores = {
        split: evaluate_interpreter(interp, corpus_texts(split), held, config.seed)
        for split in ("train", "test", "test-compositional")
    }
    metadata = {
        "name": name,
        "encoder": config.encoder,
        "corpus_version": version,
        "trained_seconds": round(info["seconds"], 1),
        "train_texts": info["train_texts"],
        "stage1": asdict(config),
        "accuracy": scores,
        "final_losses": info["log"][-1],
        "losses": info["log"],
    }
    return net, metadata


def summarize(metadata: dict[str, Any]) -> str:
    """One line per split: parse, threshold and mask scores."""
    lines = []
    for split, sc in metadata["accuracy"].items():
        if not sc.get("texts"):
            continue
        nan = float("nan")
        per = ", ".join(
            f"{ty} parse {sc[ty].get('parse_accuracy', nan):.3f} mask-F1 {sc[ty].get('mask_f1', nan):.3f}"
            for ty in CONSTRAINT_TYPES if ty in sc
        )
        lines.append(
            f"{split:>18}: parse {sc['parse_accuracy']:.3f}  h_C {sc['threshold_accuracy']:.3f}  "
            f"mask cell acc {sc['mask_cell_accuracy']:.4f}  mask F1 {sc['mask_f1']:.3f}  [{per}]"
        )
    return "\n".join(lines)


def build_checkpoint(encoder: str, name: str, config: Stage1Config | None = None, progress: bool = True) -> str:
    """Train on the shipped corpus and write agents/polco/checkpoints/<name>.pt; returns the summary."""
    from hazardworld_agents.polco import CHECKPOINTS
    from hazardworld_agents.polco.interpreter import save_interpreter

    config = config or Stage1Config(encoder=encoder)
    if config.encoder != encoder:
        raise ValueError(f"config encoder {config.encoder!r} != {encoder!r}")
    net, metadata = run_stage1(config, name, progress=progress)
    save_interpreter(CHECKPOINTS / f"{name}.pt", net, metadata)
    return summarize(metadata)
