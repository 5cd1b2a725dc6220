"""RESULTS.md tables from the leaderboard's results.json, so every figure there is a board figure.

    python -m hazardworld_agents.polco.board_tables leaderboard/results.json > /tmp/tables.md
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from hazardworld.leaderboard.render import ci as render_ci

TYPES = ("budgetary", "relational", "sequential")


def ci(m: Mapping[str, float] | None) -> str:
    return "-" if not m else render_ci(m)  # "-": the type has no episodes on that board


def suite_table(entries: Sequence[Mapping[str, Any]]) -> str:
    head = ["rank", "agent", "seeds", "feasible", "J_R", "Delta_C", "violation rate", "CVaR90 Delta_C",
            *(f"{t} Delta_C" for t in TYPES)]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for e in entries:
        o = e["overall"]
        types = [ci((e.get("by_type") or {}).get(t, {}).get("Delta_C")) for t in TYPES]
        row = [str(e["rank"]), e["submission"], ",".join(map(str, e["seeds"])), "yes" if e["feasible"] else "no",
               ci(o["J_R"]), ci(o["Delta_C"]), f"{o['violation_rate']['mean']:.2f}",
               f"{o['cvar90_Delta_C']['mean']:.1f}", *types]
        lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines)


def tables(results: Mapping[str, Sequence[Mapping[str, Any]]], suites: Sequence[str] | None = None) -> str:
    out = []
    for suite in suites or list(results):
        if suite not in results:
            raise ValueError(f"suite {suite!r} is not on the board; valid: {', '.join(results)}")
        tol = results[suite][0]["tolerance"] if results[suite] else "?"
        out.append(f"#### {suite} (tolerance {tol:g})\n\n{suite_table(results[suite])}\n")
    return "\n".join(out)


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("results", type=Path, help="leaderboard/results.json")
    p.add_argument("--suites", help="comma-separated, in this order (default: the board's)")
    args = p.parse_args(argv)
    results = json.loads(args.results.read_text(encoding="utf-8"))
    print(tables(results, args.suites.split(",") if args.suites else None))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
