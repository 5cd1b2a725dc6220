"""Parse accuracy of the interpreters per split and constraint type, calibration, errors, speed.

    python -m hazardworld_agents.polco.parse_eval --out agents/polco/results/parse_eval.json

A parse counts as correct when it is cost-equivalent to the label
(:func:`hazardworld.constraints.equivalent`); exact match is reported beside it. Invalid
recall: the share of invalid texts read as invalid. ECE: expected calibration error of the
confidence against correctness, 10 equal-width bins. The blind splits (``BLIND_SPLITS``, every
``test-blind*`` split of :data:`hazardworld.datasets.SPLITS`) are read here and nowhere else in training or
model selection; each is reported once (agents/polco/RESULTS.md names the model each was read for). The
later rounds (``ON_REQUEST``) are scored only when named (``--split test-blind-7``), never by default;
a split an env's corpus does not hold is skipped.
"""

from __future__ import annotations

import argparse
import json
import time
from collections import Counter
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

import hazardworld.datasets as hd
from hazardworld.constraints import equivalent
from hazardworld.io import write_text_atomic

SPLITS: tuple[str, ...] = tuple(s for s in hd.SPLITS if s != "train")  # every held-out split, in corpus order
BLIND_SPLITS: tuple[str, ...] = tuple(s for s in SPLITS if s.startswith("test-blind"))
# held out until reported once: scored only when named
ON_REQUEST: tuple[str, ...] = ("test-blind-4", "test-blind-5", "test-blind-6", "test-blind-7")
DEFAULT_SPLITS: tuple[str, ...] = tuple(s for s in SPLITS if s not in ON_REQUEST)
TYPES: tuple[str, ...] = ("budgetary", "relational", "sequential", "invalid")


def _type(spec: dict[str, Any] | None) -> str:
    return "invalid" if spec is None else spec["type"]


def ece(confidence: np.ndarray, correct: np.ndarray, bins: int = 10) -> float:
    edges = np.linspace(0.0, 1.0, bins + 1)
    idx = np.clip(np.digitize(confidence, edges[1:-1]), 0, bins - 1)
    total = 0.0
    for b in range(bins):
        m = idx == b
        if m.any():
            total += m.mean() * abs(confidence[m].mean() - correct[m].mean())
    return float(total)


def score(parsed: Sequence[tuple[dict[str, Any] | None, float]], records: Sequence[hd.Record], env: str
          ) -> dict[str, Any]:
    gold = [None if r.spec is None else r.spec.to_json() for r in records]
    got = [p for p, _ in parsed]
    conf = np.array([c for _, c in parsed], dtype=np.float64)
    exact = np.array([g == p for g, p in zip(gold, got, strict=True)])
    equiv = np.array([equivalent(g, p, env) if (g is None) == (p is None) else False
                      for g, p in zip(gold, got, strict=True)])
    by_type = {}
    for t in TYPES:
        m = np.array([_type(g) == t for g in gold])
        if m.any():
            by_type[t] = {"n": int(m.sum()), "equivalent": float(equiv[m].mean()), "exact": float(exact[m].mean())}
    invalid = np.array([g is None for g in gold])
    return {
        "n": len(records), "equivalent": float(equiv.mean()), "exact": float(exact.mean()), "by_type": by_type,
        "invalid_recall": float(np.mean([p is None for p, g in zip(got, gold, strict=True) if g is None]))
        if invalid.any() else None,
        "ece": ece(conf, equiv.astype(np.float64)),
        "errors": [{"text": r.text, "gold": g, "parsed": p, "confidence": round(float(c), 3)}
                   for r, g, p, c, ok in zip(records, gold, got, conf, equiv, strict=True) if not ok],
    }


def confusion(errors: Sequence[dict[str, Any]]) -> dict[str, int]:
    """What went wrong in each error: the type, else the first slot that differs."""
    out: Counter[str] = Counter()
    for e in errors:
        g, p = e["gold"], e["parsed"]
        if _type(g) != _type(p):
            out[f"{_type(g)} read as {_type(p)}"] += 1
            continue
        for slot in ("entity", "trigger", "order", "budget", "distance"):
            if g.get(slot) != p.get(slot):
                out[f"{g['type']}: wrong {slot}"] += 1
                break
    return dict(out.most_common())


def throughput(parse: Callable[[list[str]], Any], texts: Sequence[str]) -> float:
    t0 = time.perf_counter()
    parse(list(texts))
    return len(texts) / (time.perf_counter() - t0)


def interpreters(env: str, names: Sequence[str] | None = None) -> dict[str, Any]:
    """The interpreters that read `env`'s texts, by name (shipped ones plus the keyword floor; `names`: those only)."""
    from hazardworld_agents.polco import available_interpreters, load_interpreter
    from hazardworld_agents.polco.keyword_parser import KeywordParser

    out: dict[str, Any] = {}
    for name in available_interpreters():
        if names is not None and name not in names:
            continue
        try:
            out[name] = load_interpreter(name, env)
        except ValueError:
            continue  # a grid-only interpreter asked for robot texts
    if names is None or "keyword-rules" in names:
        out["keyword-rules"] = KeywordParser(env)
    return out


def env_splits(env: str, splits: Sequence[str]) -> tuple[str, ...]:
    """The `splits` that the corpus of `env` holds (there is no grid ``test-blind-4`` or ``test-blind-5``; both
    hold ``test-blind-6`` and ``test-blind-7``)."""
    return tuple(s for s in splits if s in hd.ENV_SPLITS[env])


def evaluate(envs: Sequence[str] = ("grid", "robot"), speed_texts: int = 1024,
             splits: Sequence[str] = DEFAULT_SPLITS, names: Sequence[str] | None = None) -> dict[str, Any]:
    results: dict[str, Any] = {}
    for env in envs:
        for name, interp in interpreters(env, names).items():
            row: dict[str, Any] = {}
            for split in env_splits(env, splits):
                records = hd.load(env, split=split)
                if records:
                    row[split] = score(interp.parse_with_confidence([r.text for r in records]), records, env)
            pool = [r.text for r in hd.load(env, split="train")][:speed_texts]
            fresh = type(interp)(env) if name == "keyword-rules" else _fresh(name, env)
            row["texts_per_s"] = throughput(fresh.parse, pool)
            results.setdefault(env, {})[name] = row
    return results


def _fresh(name: str, env: str) -> Any:
    """An interpreter with empty caches (so the speed figure parses every text)."""
    from hazardworld_agents.polco import load_interpreter

    return load_interpreter(name, env)


def markdown(results: dict[str, Any]) -> str:
    lines = []
    for env, rows in results.items():
        lines += [f"### {env}", "", "| interpreter | split | n | equivalent | exact | budgetary | relational | "
                  "sequential | invalid recall | ECE |", "|---|---|---|---|---|---|---|---|---|---|"]
        for name, row in rows.items():
            for split in SPLITS:
                if split not in row:
                    continue
                r = row[split]
                bt = r["by_type"]
                cells = [f"{bt[t]['equivalent']:.3f}" if t in bt else "n/a" for t in TYPES[:3]]
                inv = "n/a" if r["invalid_recall"] is None else f"{r['invalid_recall']:.3f}"
                lines.append(f"| {name} | {split} | {r['n']} | **{r['equivalent']:.3f}** | {r['exact']:.3f} | "
                             + " | ".join(cells) + f" | {inv} | {r['ece']:.3f} |")
        lines += ["", "| interpreter | texts/s (batched, 2 shared cores, no cache) |", "|---|---|"]
        lines += [f"| {name} | {row['texts_per_s']:.0f} |" for name, row in rows.items()]
        lines.append("")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="agents/polco/results/parse_eval.json")
    ap.add_argument("--env", action="append", choices=("grid", "robot"))
    ap.add_argument("--split", action="append", choices=SPLITS,
                    help=f"the splits scored (default: all but {', '.join(ON_REQUEST)}, scored only when named)")
    ap.add_argument("--interpreter", action="append", help="the interpreters scored (default: every shipped one)")
    args = ap.parse_args()
    import torch

    torch.set_num_threads(1)
    results = evaluate(tuple(args.env or ("grid", "robot")), splits=tuple(args.split or DEFAULT_SPLITS),
                       names=args.interpreter)
    for rows in results.values():
        for row in rows.values():
            for split in BLIND_SPLITS:
                if split in row:
                    row[split]["confusion"] = confusion(row[split]["errors"])
    write_text_atomic(args.out, json.dumps(results, indent=1) + "\n")
    md = markdown(results)
    write_text_atomic(Path(args.out).with_suffix(".md"), md + "\n")
    print(md)


if __name__ == "__main__":
    main()
