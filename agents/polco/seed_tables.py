"""RESULTS tables over training seeds and budgets, read from scoring databases.

The board ranks one shipped submission per agent; the training-seed study scores one submission per
(agent, training seed) into a database of its own. This module reads both back:

    python -m hazardworld_agents.polco.seed_tables --db runs/boards.db --db runs/robot_seeds.db \\
        --suite robot-quick --agent POLCO-robot=polco-robot-quick,polco-robot-quick-s1,polco-robot-quick-s2

prints each agent's J_R and Delta_C per training seed, then their mean and sample standard deviation
over training seeds (each seed's figure is the mean over its scored episodes, as on the board);
``--by-h`` prints Delta_C per constraint budget h_C for the named submissions instead.
"""

from __future__ import annotations

import argparse
import statistics
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from hazardworld.scoring.db import ResultsDB
from hazardworld.scoring.harness import run_summary

METRICS = ("J_R", "Delta_C")
TYPES = ("budgetary", "relational", "sequential")


def summaries(dbs: Sequence[Path], suite: str) -> dict[str, dict[str, Any]]:
    """The newest complete run's summary per submission on `suite`, over every database (later ones win)."""
    out: dict[str, dict[str, Any]] = {}
    for path in dbs:
        if not Path(path).exists():
            raise ValueError(f"no scoring database at {path}")
        with ResultsDB(path) as store:
            for run in store.runs():  # ordered by creation: a newer run of a submission replaces an older one
                if run["suite"] != suite:
                    continue
                s = run_summary(store, run["run_id"])
                if s["complete"]:
                    out[run["submission"]] = s
    return out


def over_seeds(per_seed: Sequence[Mapping[str, Any]]) -> dict[str, dict[str, float]]:
    """Mean and sample standard deviation over training seeds of each seed's overall and per-type means."""
    if not per_seed:
        raise ValueError("no training seeds to aggregate")
    out: dict[str, dict[str, float]] = {}
    keys = [(m, ("overall", m)) for m in METRICS] + [(f"{t} Delta_C", ("by_type", t)) for t in TYPES]
    for name, (section, key) in keys:
        if section == "overall":
            values = [float(s["overall"][key]["mean"]) for s in per_seed]
        else:
            values = [float(s["by_type"][key]["Delta_C"]["mean"]) for s in per_seed if key in s["by_type"]]
        if values:
            out[name] = {"mean": statistics.fmean(values),
                         "sd": statistics.stdev(values) if len(values) > 1 else float("nan"), "n": len(values)}
    return out


def seed_table(found: Mapping[str, Mapping[str, Any]], agents: Mapping[str, Sequence[str]]) -> str:
    head = ["agent", "training seed", "J_R", "Delta_C", *(f"{t} Delta_C" for t in TYPES), "violation rate"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for agent, names in agents.items():
        missing = [n for n in names if n not in found]
        if missing:
            raise ValueError(f"{agent}: no complete run of {', '.join(missing)}; found: {', '.join(sorted(found))}")
        for seed, name in enumerate(names):
            s = found[name]
            types = [f"{s['by_type'][t]['Delta_C']['mean']:.1f}" if t in s["by_type"] else "-" for t in TYPES]
            lines.append(f"| {agent} | {seed} (`{name}`) | {s['overall']['J_R']['mean']:.2f} | "
                         f"{s['overall']['Delta_C']['mean']:.1f} | {' | '.join(types)} | "
                         f"{s['overall']['violation_rate']['mean']:.2f} |")
        if len(names) < 2:
            continue  # one seed: its row is the whole story
        agg = over_seeds([found[n] for n in names])
        keys = ("J_R", "Delta_C", *(f"{t} Delta_C" for t in TYPES))
        cells = [_spread(agg.get(k), 2 if k == "J_R" else 1) for k in keys]
        lines.append(f"| **{agent}** | **mean ± sd over {len(names)}** | " + " | ".join(cells) + " | |")
    return "\n".join(lines)


def _spread(value: Mapping[str, float] | None, digits: int) -> str:
    return "-" if value is None else f"{value['mean']:.{digits}f} ± {value['sd']:.{digits}f}"


def h_table(found: Mapping[str, Mapping[str, Any]], names: Sequence[str]) -> str:
    """Delta_C (and the episodes' J_R) per constraint budget h_C, one column pair per submission."""
    missing = [n for n in names if n not in found]
    if missing:
        raise ValueError(f"no complete run of {', '.join(missing)}; found: {', '.join(sorted(found))}")
    budgets = sorted({h for n in names for h in found[n]["by_h_C"]}, key=float)
    head = ["h_C", *(f"{n} Delta_C" for n in names), "episodes"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for h in budgets:
        row = [h]
        for n in names:
            d = found[n]["by_h_C"].get(h, {}).get("Delta_C")
            row.append(f"{d['mean']:.1f} [{d['lo']:.1f}, {d['hi']:.1f}]" if d else "-")
        row.append(str(next(found[n]["by_h_C"][h]["Delta_C"]["n"] for n in names if h in found[n]["by_h_C"])))
        lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines)


def _agent(spec: str) -> tuple[str, list[str]]:
    label, sep, names = spec.partition("=")
    if not sep or not names:
        raise argparse.ArgumentTypeError(f"--agent wants LABEL=SUB0,SUB1,..., got {spec!r}")
    return label, names.split(",")


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--db", type=Path, action="append", required=True, help="scoring database (repeat)")
    p.add_argument("--suite", required=True)
    p.add_argument("--agent", type=_agent, action="append", default=[],
                   help="LABEL=SUB_SEED0,SUB_SEED1,...: one agent's submissions by training seed")
    p.add_argument("--by-h", nargs="+", metavar="SUB", help="Delta_C per h_C for these submissions")
    args = p.parse_args(argv)
    found = summaries(args.db, args.suite)
    if args.by_h:
        print(h_table(found, args.by_h))
    if args.agent:
        print(seed_table(found, dict(args.agent)))
    if not args.by_h and not args.agent:
        p.error("give --agent and/or --by-h")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
