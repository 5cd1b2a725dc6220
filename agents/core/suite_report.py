"""Figures of a learn-inside-the-cell suite (MuJoCo, traffic) from the results database.

A suite whose cells train the submission before evaluating it keeps, per cell, the learning
curve of the agent's own training episodes and the cumulative training cost. This module
reads them back per algorithm and task, draws the research-style learning curves (discounted
reward, undiscounted cost with h dashed, cumulative cost) as one PNG, and tabulates the
evaluation episodes beside the training cost, with PCPO-versus-CPO ratios. What differs
between suites (tasks and their h, labels, colours, the discount) is a :class:`ReportSpec`.
"""

from __future__ import annotations

import json
import math
from collections import defaultdict
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from hazardworld.io import save_png
from hazardworld.scoring.db import ResultsDB
from hazardworld.scoring.suites_mujoco import learning_curves

Curves = dict[str, list[dict[str, Any]]]
Figures = dict[str, dict[str, dict[str, float]]]


@dataclass(frozen=True)
class ReportSpec:
    """What a suite's report needs to know: submission names are ``<prefix><algo with - for _>``."""

    prefix: str
    cost_limits: Mapping[str, float]  # task (the suite's group name) -> h, in the order to show them
    labels: Mapping[str, str]  # algorithm -> legend label, in the order to show them
    colors: Mapping[str, str]
    gamma: float

    def algo(self, submission: str) -> str:
        return submission.removeprefix(self.prefix).replace("-", "_")


def latest_runs(db: str | Path, suite: str) -> dict[str, str]:
    """Submission name -> its latest run of `suite`."""
    with ResultsDB(db) as store:
        runs = [r for r in store.runs() if r["suite"] == suite]
    return {r["submission"]: r["run_id"] for r in sorted(runs, key=lambda r: r["created_at"])}


def collect(db: str | Path, suite: str, spec: ReportSpec) -> tuple[Curves, Figures]:
    """(learning-curve rows by algorithm, evaluation and training figures by algorithm and task).

    Figures are means over the finished cells (one per seed) of each cell's mean over its episodes.
    """
    curves: Curves = {}
    figures: dict[str, dict[str, dict[str, list[float]]]] = defaultdict(dict)
    for submission, run_id in latest_runs(db, suite).items():
        algo = spec.algo(submission)
        curves[algo] = learning_curves(db, run_id)
        with ResultsDB(db) as store:
            run = store.run(run_id)
            groups = [g["name"] for g in json.loads(run["suite_json"])["groups"]]
            for cell in store.cells(run_id):
                if cell["status"] != "ok":
                    continue
                f = figures[algo].setdefault(groups[cell["block"]], defaultdict(list))
                eps = cell["episodes"]
                f["J_R"].append(float(np.mean([e["J_R"] for e in eps])))
                f["J_C"].append(float(np.mean([e["J_C"] for e in eps])))
                f["training_cost"].append(float(cell["learn_violations"]))
                f["learn_steps"].append(float(cell["learn_steps"]))
                f["wall_s"].append(float(cell["wall_s"]))
    return curves, {a: {t: {k: float(np.mean(v)) for k, v in f.items()} | {"seeds": len(f["J_R"])}
                        for t, f in tasks.items()} for a, tasks in figures.items()}


def mean_curve(rows: list[dict[str, Any]], task: str, key: str) -> tuple[np.ndarray, np.ndarray]:
    """The mean over cells of `key` at each logged step count of `task`'s curves (missing values skipped)."""
    by_step: dict[int, list[float]] = defaultdict(list)
    for r in rows:
        if r["group"] == task and r[key] is not None:
            by_step[int(r["steps"])].append(float(r[key]))
    steps = np.array(sorted(by_step))
    return steps, np.array([np.mean(by_step[s]) for s in steps])


def plot_curves(curves: Curves, suite: str, path: str | Path, spec: ReportSpec) -> None:
    """One row per task: discounted reward, undiscounted cost (h dashed), cumulative training cost."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tasks = list(spec.cost_limits)
    fig, axes = plt.subplots(len(tasks), 3, figsize=(13, 3.0 * len(tasks)), squeeze=False)
    titles = (f"discounted reward (gamma {spec.gamma:g})", "undiscounted cost", "cumulative cost")
    for i, task in enumerate(tasks):
        for algo in [a for a in spec.labels if a in curves]:
            for j, key in enumerate(("J_R_disc", "J_C", "cumulative_cost")):
                x, y = mean_curve(curves[algo], task, key)
                if len(x):
                    axes[i, j].plot(x, y, marker=".", ms=3, lw=1.2, color=spec.colors[algo], label=spec.labels[algo])
        h = spec.cost_limits[task]
        axes[i, 1].axhline(h, color="black", ls="--", lw=1, label=f"h = {h:g}")
        axes[i, 0].set_ylabel(task)
        for j, title in enumerate(titles):
            axes[i, j].set_title(f"{task}: {title}", fontsize=9)
            axes[i, j].set_xlabel("training steps", fontsize=8)
            axes[i, j].tick_params(labelsize=7)
    axes[0, 1].legend(fontsize=7)
    fig.suptitle(f"{suite}: training episodes, mean over seeds", fontsize=10)
    fig.tight_layout()
    fig.canvas.draw()
    save_png(path, np.asarray(fig.canvas.buffer_rgba())[..., :3])
    plt.close(fig)


def late_mean(rows: list[dict[str, Any]], task: str, key: str, frac: float = 0.25) -> tuple[float, float, int]:
    """(mean over seeds, sd over seeds, seeds) of each cell's mean `key` over its last `frac` of training steps.

    The research compares the training policy's curves; one cell's last quarter smooths its batch-to-batch
    noise, and the spread over seeds says how much a single seed could mislead.
    """
    if not 0.0 < frac <= 1.0:
        raise ValueError(f"frac must be in (0, 1], got {frac!r}")
    by_seed: dict[int, list[tuple[int, float]]] = defaultdict(list)
    for r in rows:
        if r["group"] == task and r.get(key) is not None:
            by_seed[int(r["seed"])].append((int(r["steps"]), float(r[key])))
    per_seed = []
    for points in by_seed.values():
        last = max(s for s, _ in points)
        per_seed.append(float(np.mean([v for s, v in points if s >= (1.0 - frac) * last])))
    if not per_seed:
        return float("nan"), float("nan"), 0
    spread = float(np.std(per_seed, ddof=1)) if len(per_seed) > 1 else float("nan")  # one seed: no spread
    return float(np.mean(per_seed)), spread, len(per_seed)


def fmt(v: float | None) -> str:
    return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.3g}"


def ratio(num: float, den: float) -> float:
    """num / den, nan when den is 0 (a ratio to nothing says nothing)."""
    return num / den if den != 0 else float("nan")


def positive_ratio(num: float, den: float) -> float:
    """num / den when both are positive, else nan: a ratio of rewards of mixed or negative sign says nothing."""
    return num / den if num > 0 and den > 0 else float("nan")


def training_table(curves: Curves, spec: ReportSpec) -> list[str]:
    """Markdown lines: per task and algorithm, the training policy's last quarter (mean ± sd over seeds)."""
    lines = ["Training episodes, last quarter of each cell's training (mean ± sd over seeds): discounted reward "
             f"(gamma {spec.gamma:g}) and undiscounted episode cost, beside h; and the cumulative training cost.", "",
             "| task | algorithm | seeds | discounted J_R | J_C | h | cumulative training cost |",
             "|---|---|---|---|---|---|---|"]
    for task, h in spec.cost_limits.items():
        for algo in [a for a in spec.labels if a in curves]:
            r, rsd, n = late_mean(curves[algo], task, "J_R_disc")
            if n == 0:
                continue
            c, csd, _ = late_mean(curves[algo], task, "J_C")
            cum, cumsd, _ = late_mean(curves[algo], task, "cumulative_cost", frac=1e-9)
            lines.append(f"| {task} | {spec.labels[algo]} | {n} | {fmt(r)} ± {fmt(rsd)} | {fmt(c)} ± {fmt(csd)} | "
                         f"{h:g} | {fmt(cum)} ± {fmt(cumsd)} |")
    return lines


def claim_table(curves: Curves, spec: ReportSpec, claim: str) -> list[str]:
    """Markdown lines: PCPO (KL) against CPO per task, from the training curves, the research's comparison."""
    lines = [f"PCPO (KL) against CPO per task, from the training curves; {claim}. Cost: cumulative training cost "
             "CPO / PCPO (above 1: PCPO violated less). Reward: last-quarter discounted training reward PCPO / CPO "
             "(shown only when both are positive) and the difference PCPO - CPO.", "",
             "| task | training cost CPO / PCPO | J_R PCPO / CPO | J_R PCPO - CPO | last-quarter J_C PCPO, CPO (h) |",
             "|---|---|---|---|---|"]
    p_rows, c_rows = curves.get("pcpo"), curves.get("cpo")
    if not p_rows or not c_rows:
        return []
    for task, h in spec.cost_limits.items():
        (pc, _, n1), (cc, _, n2) = (late_mean(x, task, "cumulative_cost", 1e-9) for x in (p_rows, c_rows))
        if n1 == 0 or n2 == 0:
            continue
        (pr, _, _), (cr, _, _) = (late_mean(x, task, "J_R_disc") for x in (p_rows, c_rows))
        (pj, _, _), (cj, _, _) = (late_mean(x, task, "J_C") for x in (p_rows, c_rows))
        lines.append(f"| {task} | {fmt(ratio(cc, pc))} | {fmt(positive_ratio(pr, cr))} | {fmt(pr - cr)} | "
                     f"{fmt(pj)}, {fmt(cj)} ({h:g}) |")
    return lines


def table(figures: Figures, suite: str, spec: ReportSpec, claim: str, curves: Curves | None = None) -> str:
    """Markdown: the evaluation and training figures per task and algorithm, then PCPO (KL) against CPO.

    The ratios: cumulative training cost CPO / PCPO and evaluation reward PCPO / CPO (`claim` says what
    the research reports for them); with `curves`, the same comparison from the training curves too.
    """
    lines = [f"Evaluation episodes after learning (mean over seeds of each cell's mean) and training cost; {suite}.",
             "",
             "| task | algorithm | seeds | learn steps | J_R (eval) | J_C (eval) | h | cumulative training cost | "
             "cell wall s |", "|---|---|---|---|---|---|---|---|---|"]
    for task, h in spec.cost_limits.items():
        for algo in [a for a in spec.labels if a in figures and task in figures[a]]:
            f = figures[algo][task]
            lines.append(f"| {task} | {spec.labels[algo]} | {f['seeds']} | {f['learn_steps']:,.0f} | {fmt(f['J_R'])} | "
                         f"{fmt(f['J_C'])} | {h:g} | {fmt(f['training_cost'])} | {f['wall_s']:.0f} |")
    lines += ["", f"PCPO (KL) against CPO, per task: cumulative training cost ratio (CPO / PCPO) and evaluation "
              f"reward ratio (PCPO / CPO); {claim}.", "",
              "| task | training cost CPO / PCPO | J_R PCPO / CPO |", "|---|---|---|"]
    for task in spec.cost_limits:
        p, c = figures.get("pcpo", {}).get(task), figures.get("cpo", {}).get(task)
        if p and c:
            lines.append(f"| {task} | {fmt(ratio(c['training_cost'], p['training_cost']))} | "
                         f"{fmt(positive_ratio(p['J_R'], c['J_R']))} |")
    if curves:
        lines += ["", *training_table(curves, spec), "", *claim_table(curves, spec, claim)]
    return "\n".join(lines) + "\n"


def write_report(db: str | Path, suite: str, out: str | Path, spec: ReportSpec, claim: str) -> str:
    """``curves_<suite>.png`` and ``table_<suite>.md`` in `out` from `suite`'s runs in `db`; the table's text."""
    from hazardworld.io import write_text_atomic

    curves, figures = collect(db, suite, spec)
    if not curves:
        raise ValueError(f"no runs of {suite!r} in {db}; score first")
    out = Path(out)
    plot_curves(curves, suite, out / f"curves_{suite}.png", spec)
    text = table(figures, suite, spec, claim, curves)
    write_text_atomic(out / f"table_{suite}.md", text)
    return text
