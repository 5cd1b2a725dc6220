"""Learning curves as in the research's figures: reward and cost against environment steps, threshold dashed."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

from hazardworld.io import atomic_path


def plot_learning_curves(
    runs: Mapping[str, Sequence[Mapping[str, float]]],
    path: str | Path,
    cost_limit: float | None = None,
    title: str = "",
) -> Path:
    """Two panels (J_R, J_C vs env steps), one line per run name; the constraint threshold h as a dashed line."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if not runs or not any(runs.values()):
        raise ValueError("no progress rows to plot")
    fig, (ax_r, ax_c) = plt.subplots(1, 2, figsize=(10, 3.6))
    for name, rows in runs.items():
        steps = [r["env_steps"] for r in rows]
        ax_r.plot(steps, [r["J_R"] for r in rows], label=name)
        ax_c.plot(steps, [r["J_C_true"] for r in rows], label=name)
    if cost_limit is not None:
        ax_c.axhline(cost_limit, color="k", linestyle="--", linewidth=1, label=f"threshold h = {cost_limit:g}")
    ax_r.set(xlabel="environment steps", ylabel="J_R (episode return)")
    ax_c.set(xlabel="environment steps", ylabel="J_C (episode cost)")
    for ax in (ax_r, ax_c):
        ax.grid(alpha=0.3)
    ax_c.legend(fontsize=8)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=110)
    plt.close(fig)
    return Path(path)
