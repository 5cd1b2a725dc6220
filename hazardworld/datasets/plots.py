"""The counts picture next to the datasheet: texts per label cell, stacked by split."""

from __future__ import annotations

from pathlib import Path

from hazardworld.datasets.records import SPLITS, Record
from hazardworld.datasets.stats import MIN_PER_CELL, cell_table
from hazardworld.io import atomic_path


def plot_cell_counts(env: str, records: list[Record], path: Path) -> Path:
    """Horizontal bars, one per cell, stacked train / test / test-compositional, with the 20-text line."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = cell_table(env, records)
    fig, ax = plt.subplots(figsize=(8, 0.16 * len(rows) + 1.2))
    left = [0] * len(rows)
    for i, split in enumerate(SPLITS):
        widths = [r.counts[i] for r in rows]
        ax.barh(range(len(rows)), widths, left=left, label=split, height=0.8)
        left = [a + b for a, b in zip(left, widths, strict=True)]
    ax.axvline(MIN_PER_CELL, color="black", lw=0.8, ls="--", label=f"{MIN_PER_CELL} texts")
    ax.set_yticks(range(len(rows)), [r.cell for r in rows], fontsize=5)
    ax.invert_yaxis()
    ax.set_xlabel("texts")
    ax.set_title(f"{env} corpus: texts per label cell and split ({len(records)} texts)")
    ax.legend(fontsize=7, loc="center right")
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=110)
    plt.close(fig)
    return path
