"""Read the results database, rank each suite's entries, write README.md, index.html and PNGs."""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from hazardworld.io import write_text_atomic
from hazardworld.leaderboard import plots, render
from hazardworld.leaderboard.ranking import rank_entries
from hazardworld.scoring.db import ResultsDB
from hazardworld.scoring.harness import run_summary
from hazardworld.scoring.suites import suite_tolerance


def latest_runs(store: ResultsDB) -> dict[str, list[dict[str, Any]]]:
    """Per suite, the latest run of each submission (by name) that has at least one cell.

    A run of the suite's current version wins over any run of an older version.
    """
    from hazardworld.scoring.suites import SUITES

    def current(run: dict[str, Any]) -> bool:
        return run["suite"] not in SUITES or SUITES[run["suite"]].version == run["suite_version"]

    chosen: dict[tuple[str, str], dict[str, Any]] = {}
    for run in store.runs():
        if not store.finished(run["run_id"]):
            continue
        key = (run["suite"], run["submission"])
        rank = (current(run), run["created_at"])
        if key not in chosen or rank >= (current(chosen[key]), chosen[key]["created_at"]):
            chosen[key] = run

    order = {name: i for i, name in enumerate(SUITES)}  # the registry's order, then any others by name
    out: dict[str, list[dict[str, Any]]] = {}
    for (suite, _), run in sorted(chosen.items(), key=lambda kv: (order.get(kv[0][0], len(order)), kv[0])):
        out.setdefault(suite, []).append(run)
    return out


def collect(store: ResultsDB) -> dict[str, dict[str, Any]]:
    suites: dict[str, dict[str, Any]] = {}
    for suite, runs in latest_runs(store).items():
        entries = [run_summary(store, r["run_id"]) for r in runs]
        latest = max(runs, key=lambda r: r["created_at"])
        spec = json.loads(latest["suite_json"])
        tolerance = suite_tolerance(suite, spec)
        suites[suite] = {
            "version": latest["suite_version"],
            "description": spec.get("description", ""),
            "tolerance": tolerance,
            "ranked": rank_entries(entries, tolerance),
        }
    return suites


def build_leaderboard(db: str | Path | Sequence[str | Path] = "results.db", out: str | Path = "leaderboard"
                      ) -> dict[str, Any]:
    """Write `out`/README.md, index.html, results.json and two PNGs per suite; return their paths.

    `db` may name several databases (e.g. one per suite family); each suite is ranked from one of them.
    """
    dbs = [Path(db)] if isinstance(db, (str, Path)) else [Path(d) for d in db]
    if not dbs:
        raise ValueError("no results database given")
    out = Path(out)
    suites: dict[str, dict[str, Any]] = {}
    for path in dbs:
        if not path.is_file():
            raise ValueError(f"no results database at {path}; run `hazardworld score PATH --db {path}` first")
        with ResultsDB(path) as store:
            found = collect(store)
        twice = sorted(set(found) & set(suites))
        if twice:  # one ranking per suite: its entries must be comparable runs from one database
            raise ValueError(f"suite(s) {', '.join(twice)} found in {path} and in an earlier database; "
                             "score each suite into one database")
        suites.update(found)
    written = []
    for name, s in suites.items():
        s["plots"] = [f"{name}.png", f"{name}-by-type.png"]
        written.append(plots.overall_chart(name, s["ranked"], out / s["plots"][0]))
        written.append(plots.by_type_chart(name, s["ranked"], out / s["plots"][1]))
    readme = write_text_atomic(out / "README.md", render.markdown(suites))
    # the same entries, machine-readable, with their provenance (what the tables were built from)
    entries = {name: [{"rank": r["rank"], **r["entry"], "feasible": r["feasible"]} for r in s["ranked"]]
               for name, s in suites.items()}
    results = write_text_atomic(out / "results.json", json.dumps(entries, indent=1, sort_keys=True) + "\n")
    html_path = write_text_atomic(out / "index.html", render.page(suites, out))
    return {"readme": readme, "html": html_path, "results": results, "plots": written, "suites": list(suites)}
