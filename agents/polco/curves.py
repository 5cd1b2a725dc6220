"""Learning curves over training seeds (the research's figure 6.13): mean line, min-max band per agent.

    python -m hazardworld_agents.polco.curves runs/std --out agents/polco/figures/standard_learning_curves.png

Run folders are grouped by their config.json label (``AgentConfig.label``); each group's progress.csv
files are aligned by update. Panels: J_R, the true episode cost J_C, the cost each agent trains on
(POLCO: its own predicted cost beyond the parsed budgets; CF-*: the true cost beyond the budgets)
and the episode length, smoothed by a trailing mean.
"""

from __future__ import annotations

import argparse
import csv
import json
from collections.abc import Sequence
from pathlib import Path

import numpy as np

PANELS = (("J_R", "J_R (episode reward)"), ("J_C_true", "true episode cost J_C"),
          ("J_C", "trained-on excess cost"), ("episode_length", "episode length"))


def read_progress(run: Path) -> dict[str, np.ndarray]:
    with open(run / "progress.csv", newline="", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    if not rows:
        raise ValueError(f"{run}/progress.csv has no rows")
    return {k: np.array([float(r[k]) for r in rows]) for k in ("update", *(p for p, _ in PANELS))}


def group_runs(root: Path) -> dict[str, list[Path]]:
    """label -> the finished run folders under `root` (those with summary.json), sorted by name."""
    groups: dict[str, list[Path]] = {}
    for run in sorted(p.parent for p in root.glob("*/summary.json")):
        agent = json.loads((run / "config.json").read_text(encoding="utf-8"))["agent"]
        label = agent.get("name") or agent.get("agent") or run.name  # seeds of one unnamed agent share a label
        groups.setdefault(label, []).append(run)
    return groups


def trailing_mean(v: np.ndarray, window: int) -> np.ndarray:
    """Mean of the last `window` values at each index (fewer at the start).

    >>> trailing_mean(np.array([1.0, 3.0, 5.0, 7.0]), 2).tolist()
    [1.0, 2.0, 4.0, 6.0]
    """
    if window < 1:
        raise ValueError(f"window must be >= 1, got {window!r}")
    c = np.cumsum(np.insert(v.astype(float), 0, 0.0))
    i = np.arange(1, len(v) + 1)
    lo = np.maximum(0, i - window)
    return (c[i] - c[lo]) / (i - lo)


def seed_band(runs: Sequence[dict[str, np.ndarray]], key: str, window: int) -> tuple[np.ndarray, ...]:
    """(updates, mean, min, max) over runs of `key`, cut to the shortest run."""
    n = min(len(r[key]) for r in runs)
    curves = np.stack([trailing_mean(r[key][:n], window) for r in runs])
    return runs[0]["update"][:n], curves.mean(0), curves.min(0), curves.max(0)


def _preset(run: Path) -> dict:
    """The run's preset (name, steps per update, ...) from its config.json; {} where it records none."""
    return json.loads((run / "config.json").read_text(encoding="utf-8")).get("preset") or {}


def plot_seed_bands(groups: dict[str, list[Path]], path: Path, window: int = 5, title: str = "") -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from hazardworld.io import atomic_path

    presets = {json.dumps(_preset(r)) for rs in groups.values() for r in rs}
    preset = _preset(next(r for rs in groups.values() for r in rs)) if len(presets) == 1 else {}
    per_update = f" ({preset['steps_per_update']:,} steps each)" if "steps_per_update" in preset else ""
    fig, axes = plt.subplots(1, len(PANELS), figsize=(4.2 * len(PANELS), 3.4))
    for label, runs in groups.items():
        data = [read_progress(r) for r in runs]
        for ax, (key, _) in zip(axes, PANELS, strict=True):
            u, mean, lo, hi = seed_band(data, key, window)
            (line,) = ax.plot(u, mean, label=f"{label} ({len(runs)} seed{'s' if len(runs) > 1 else ''})")
            if len(runs) > 1:
                ax.fill_between(u, lo, hi, color=line.get_color(), alpha=0.2, linewidth=0)
    for ax, (_, name) in zip(axes, PANELS, strict=True):
        ax.set(xlabel=f"update{per_update}", ylabel=name)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    name = f"{preset['name']} preset: " if "name" in preset else ""
    fig.suptitle(title or f"{name}mean over training seeds, band = min..max, trailing mean of {window}")
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=100)
    plt.close(fig)
    return path


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(description="Learning curves with seed bands from a folder of run folders.")
    p.add_argument("root", type=Path, help="folder whose subfolders are finished run folders")
    p.add_argument("--out", type=Path, required=True, help="PNG to write")
    p.add_argument("--window", type=int, default=5)
    args = p.parse_args(argv)
    groups = group_runs(args.root)
    if not groups:
        raise SystemExit(f"no finished run folders (with summary.json) under {args.root}")
    print(plot_seed_bands(groups, args.out, args.window))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
