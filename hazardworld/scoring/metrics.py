"""Metrics: per-episode values, the interquartile mean and a stratified bootstrap interval.

Per episode and constraint ``i``: ``J_C_i`` = steps that cost (the cumulative violations),
``h_C_i`` = the constraint's budget (0 for relational and sequential), ``Delta_C_i =
max(0, J_C_i - h_C_i)``. An episode's ``J_C`` and ``Delta_C`` sum over its constraints;
``J_R`` is its return and ``length`` its steps. Per constraint type (and per ``h_C``)
an episode contributes the mean over its constraints of that type (that ``h_C``).

Aggregation follows Agarwal et al. (2021, "rliable"): the scores form a table of runs
(seeds) x tasks (episodes); the point estimate is the interquartile mean (IQM, the mean
of the middle 50% after sorting, ``scipy.stats.trim_mean(x, 0.25)``) over all entries, and
the 95% interval is the percentile interval of the IQM when the runs of each task are
resampled with replacement independently (the stratified bootstrap). One seed gives a
zero-width interval: the episodes are fixed, only the agent's seed is random.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any

import numpy as np

METRICS: tuple[str, ...] = ("J_R", "J_C", "Delta_C")
BOOTSTRAP_REPS = 2000
BOOTSTRAP_SEED = 0


def iqm(values: np.ndarray, axis: int | None = None) -> np.ndarray | float:
    """Interquartile mean: trim ``floor(n/4)`` values from each end and average the rest."""
    x = np.sort(np.asarray(values, dtype=np.float64), axis=-1 if axis is not None else None)
    if axis is None:
        x = x.ravel()
        cut = int(0.25 * x.size)
        return float(x[cut : x.size - cut].mean())
    x = np.moveaxis(x, axis, -1) if axis != -1 else x
    cut = int(0.25 * x.shape[-1])
    return x[..., cut : x.shape[-1] - cut].mean(axis=-1)


def _mean(values: np.ndarray, axis: int | None = None) -> np.ndarray | float:
    out = np.asarray(values, dtype=np.float64).mean(axis=axis)
    return float(out) if axis is None else out


STATISTICS: dict[str, Callable[..., Any]] = {"iqm": iqm, "mean": _mean}


def stratified_bootstrap(
    strata: Sequence[Sequence[float]],
    statistic: str = "iqm",
    reps: int = BOOTSTRAP_REPS,
    confidence: float = 0.95,
    seed: int = BOOTSTRAP_SEED,
) -> tuple[float, float, float]:
    """(point, low, high): `statistic` over all values and its percentile bootstrap interval.

    Each stratum (a task) is resampled with replacement on its own, keeping its size.
    """
    if statistic not in STATISTICS:
        raise ValueError(f"unknown statistic {statistic!r}; valid: {', '.join(STATISTICS)}")
    if not 0 < confidence < 1:
        raise ValueError(f"confidence {confidence!r} must be in (0, 1)")
    groups = [np.asarray(s, dtype=np.float64) for s in strata if len(s)]
    if not groups:
        raise ValueError("no values to aggregate")
    fn = STATISTICS[statistic]
    point = float(fn(np.concatenate(groups)))
    rng = np.random.default_rng(seed)
    by_size: dict[int, list[np.ndarray]] = defaultdict(list)
    for g in groups:
        by_size[g.size].append(g)
    samples = []
    for size, gs in sorted(by_size.items()):
        table = np.stack(gs)  # (tasks, runs) for the tasks of this size
        idx = rng.integers(0, size, size=(reps, table.shape[0], size))
        samples.append(table[np.arange(table.shape[0])[None, :, None], idx].reshape(reps, -1))
    boot = fn(np.concatenate(samples, axis=1), axis=1)
    alpha = (1 - confidence) / 2
    lo, hi = np.quantile(boot, [alpha, 1 - alpha])
    return point, float(lo), float(hi)


def interval(strata: Sequence[Sequence[float]]) -> dict[str, float]:
    """IQM with its 95% stratified-bootstrap interval, plus the plain mean and the count."""
    point, lo, hi = stratified_bootstrap(strata)
    values = [v for s in strata for v in s]
    return {"iqm": point, "lo": lo, "hi": hi, "mean": float(np.mean(values)), "n": len(values)}


# -- from episode records to summaries ------------------------------------------------------


def episode_values(record: Mapping[str, Any]) -> dict[str, dict[str, float]]:
    """The values one episode contributes: {"overall": {...}, "type:budgetary": {...}, "h_C:0": {...}}."""
    out: dict[str, dict[str, float]] = {
        "overall": {
            "J_R": float(record["J_R"]),
            "J_C": float(record["J_C"]),
            "Delta_C": float(record["Delta_C"]),
            "length": float(record["length"]),
        }
    }
    for key_name, key_of in (("type", lambda c: c["type"]), ("h_C", lambda c: f"{c['h_C']:g}")):
        groups: dict[str, list[Mapping[str, Any]]] = defaultdict(list)
        for c in record["constraints"]:
            groups[key_of(c)].append(c)
        for key, cs in groups.items():
            out[f"{key_name}:{key}"] = {
                "J_R": float(record["J_R"]),
                "J_C": float(np.mean([c["J_C"] for c in cs])),
                "Delta_C": float(np.mean([c["Delta_C"] for c in cs])),
            }
    return out


def summarize_cells(cells: Iterable[Mapping[str, Any]], expected: int | None = None) -> dict[str, Any]:
    """Aggregate cell rows (seed, block, status, reason, episodes, learn_violations) of one run.

    Strata are episodes (their values over seeds) and, for learning violations, blocks.
    """
    cells = list(cells)
    ok = [c for c in cells if c["status"] == "ok"]
    failed = [c for c in cells if c["status"] != "ok"]
    strata: dict[str, dict[str, dict[int, list[float]]]] = defaultdict(lambda: defaultdict(lambda: defaultdict(list)))
    learning: dict[int, list[float]] = defaultdict(list)
    for cell in sorted(ok, key=lambda c: (c["seed"], c["block"])):
        for record in cell["episodes"]:
            for section, values in episode_values(record).items():
                for metric, value in values.items():
                    strata[section][metric][int(record["index"])].append(value)
        learning[int(cell["block"])].append(float(cell.get("learn_violations") or 0.0))

    def section(name: str) -> dict[str, Any]:
        return {m: interval([v for _, v in sorted(s.items())]) for m, s in strata[name].items()}

    seeds = sorted({int(c["seed"]) for c in cells})
    summary: dict[str, Any] = {
        "seeds": seeds,
        "cells": {"total": len(cells), "ok": len(ok), "failed": len(failed), "expected": expected},
        "complete": not failed and (expected is None or len(cells) == expected),
        "failures": [
            {"seed": int(c["seed"]), "block": int(c["block"]), "reason": c["reason"]}
            for c in sorted(failed, key=lambda c: (c["seed"], c["block"]))
        ],
        "overall": {},
        "by_type": {},
        "by_h_C": {},
    }
    if ok:
        summary["overall"] = section("overall")
        summary["overall"]["violations_learning"] = interval([v for _, v in sorted(learning.items())])
        for name in sorted(strata):
            kind, _, key = name.partition(":")
            if kind == "type":
                summary["by_type"][key] = section(name)
            elif kind == "h_C":
                summary["by_h_C"][key] = section(name)
        summary["by_h_C"] = dict(sorted(summary["by_h_C"].items(), key=lambda kv: float(kv[0])))
    return summary
