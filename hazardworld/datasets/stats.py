"""Counts per label cell and split: the table behind `hazardworld data stats` and the datasheet."""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from hazardworld.datasets.records import SPLITS, Record, cell_key
from hazardworld.datasets.templates import cells

MIN_PER_CELL = 20
MIN_INVALID = 100
MIN_TEXTS = {"grid": 1000, "robot": 2400}
MIN_HANDWRITTEN_SHARE = 0.5


@dataclass(frozen=True)
class CellRow:
    cell: str
    counts: tuple[int, ...]  # per split, in SPLITS order
    handwritten: int

    @property
    def total(self) -> int:
        return sum(self.counts)


def cell_table(env: str, records: Iterable[Record]) -> list[CellRow]:
    """One row per label cell of `env` (in the fixed cell order, invalid last), zero rows included."""
    by_cell: Counter[tuple[str, str]] = Counter()
    hw: Counter[str] = Counter()
    for r in records:
        by_cell[(r.cell, r.split)] += 1
        hw[r.cell] += r.source == "handwritten"
    return [
        CellRow(key, tuple(by_cell[(key, s)] for s in SPLITS), hw[key])
        for key in (cell_key(spec) for spec in cells(env))
    ]


def requirement_failures(env: str, records: Sequence[Record]) -> list[str]:
    """The corpus requirements of issue 3 that `records` miss, each with its numbers."""
    out = []
    rows = cell_table(env, records)
    if len(records) < MIN_TEXTS[env]:
        out.append(f"{env}: {len(records)} texts, need at least {MIN_TEXTS[env]}")
    for row in rows:
        need = MIN_INVALID if row.cell == "invalid" else MIN_PER_CELL
        if row.total < need:
            out.append(f"{env}: cell {row.cell} has {row.total} texts, need at least {need}")
    hw = sum(r.source == "handwritten" for r in records)
    if records and hw / len(records) < MIN_HANDWRITTEN_SHARE:
        out.append(f"{env}: hand-written share {hw / len(records):.1%} ({hw}/{len(records)}), need at least 50%")
    return out


def format_table(rows: Sequence[CellRow], markdown: bool = False) -> str:
    """Plain or Markdown table: cell, one column per split, total, hand-written."""
    head = ["cell", *SPLITS, "total", "handwritten"]
    body = [[r.cell, *map(str, r.counts), str(r.total), str(r.handwritten)] for r in rows]
    totals = [sum(r.counts[i] for r in rows) for i in range(len(SPLITS))]
    body.append(["all", *map(str, totals), str(sum(totals)), str(sum(r.handwritten for r in rows))])
    if markdown:
        lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        lines += ["| " + " | ".join(row) + " |" for row in body]
        return "\n".join(lines)
    widths = [max(len(row[i]) for row in [head, *body]) for i in range(len(head))]
    fmt = "  ".join(f"{{:<{w}}}" if i == 0 else f"{{:>{w}}}" for i, w in enumerate(widths))
    return "\n".join(fmt.format(*row) for row in [head, *body])
