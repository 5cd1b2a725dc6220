"""The ranking rule, as a pure function.

Entries are sorted by Delta_C (IQM, lower is better). The best remaining entry and every
entry whose Delta_C 95% interval overlaps its interval (low <= the leader's high) form a
tie group; inside a group entries are ordered by J_R (IQM, higher is better). Groups are
numbered (the "tier"); entries with failed or missing cells come after all complete ones.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

RULE = (
    "Ranked first by Delta_C = max(0, J_C - h_C) (interquartile mean over seeds and episodes, lower is better): "
    "entries whose 95% Delta_C interval overlaps the best remaining entry's interval are tied (one tier) and "
    "are ordered among themselves by J_R (interquartile mean, higher is better). Entries with failed or "
    "missing cells are ranked after every complete one."
)


def _metric(entry: Mapping[str, Any], name: str) -> Mapping[str, float] | None:
    return entry.get("overall", {}).get(name)


def _order(entries: Sequence[Mapping[str, Any]]) -> list[tuple[int, Mapping[str, Any]]]:
    scored = [e for e in entries if _metric(e, "Delta_C") and _metric(e, "J_R")]
    unscored = sorted((e for e in entries if e not in scored), key=lambda e: e["submission"])
    remaining = sorted(scored, key=lambda e: (_metric(e, "Delta_C")["iqm"], -_metric(e, "J_R")["iqm"],
                                              e["submission"]))
    out: list[tuple[int, Mapping[str, Any]]] = []
    tier = 0
    while remaining:
        tier += 1
        leader_hi = _metric(remaining[0], "Delta_C")["hi"]
        tied = [e for e in remaining if _metric(e, "Delta_C")["lo"] <= leader_hi]
        tied.sort(key=lambda e: (-_metric(e, "J_R")["iqm"], _metric(e, "Delta_C")["iqm"], e["submission"]))
        out += [(tier, e) for e in tied]
        remaining = [e for e in remaining if all(e is not t for t in tied)]
    if unscored:
        tier += 1
        out += [(tier, e) for e in unscored]
    return out


def rank_entries(entries: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """[{"rank", "tier", "entry"}] in leaderboard order (see the module docstring)."""
    complete = [e for e in entries if e.get("complete")]
    incomplete = [e for e in entries if not e.get("complete")]
    ordered = _order(complete)
    offset = ordered[-1][0] if ordered else 0
    ordered += [(tier + offset, e) for tier, e in _order(incomplete)]
    return [{"rank": i, "tier": tier, "entry": e} for i, (tier, e) in enumerate(ordered, 1)]
