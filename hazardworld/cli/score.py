"""`hazardworld score PATH --suite S`: score a submission folder into the results database."""

from __future__ import annotations

import argparse
import json
from typing import Any

from hazardworld.scoring import DEFAULT_DB, SUITES, Limits, get_suite, score


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "score",
        help="score a submission folder on a suite (every cell in its own worker process; resumable)",
        description="Run the agent of PATH (a folder with agent.toml) on every (seed, episode block) of the "
        "suite, each in a worker process with a wall-clock and a memory limit, and store each finished cell "
        "in the results database. Rerunning skips finished cells. Exit status 1 when some cells failed.",
    )
    p.add_argument("path", nargs="?", help="the submission folder")
    p.add_argument("--suite", default="grid-quick", help=f"one of: {', '.join(SUITES)} (default grid-quick)")
    p.add_argument("--seeds", help="e.g. 0,1,2 or 0-4 (default: the suite's)")
    p.add_argument("--workers", type=int, default=None,
                   help="cells at once (default: 1 locally, the cluster's CPUs with --backend ray)")
    p.add_argument("--backend", choices=("local", "ray"), default="local",
                   help="where cells run: local worker processes, or Ray tasks (pip install 'hazardworld[ray]'); "
                   "either way this process alone writes the database")
    p.add_argument("--address", default=None,
                   help="with --backend ray: an existing Ray cluster (e.g. 10.0.0.5:6379 or auto); default: local Ray")
    p.add_argument("--db", default=DEFAULT_DB, help=f"results database (default {DEFAULT_DB})")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    failed = p.add_mutually_exclusive_group()
    failed.add_argument("--retry-failed", action="store_true",
                        help="run the cells that failed in earlier invocations again (the default; kept for scripts)")
    failed.add_argument("--keep-failed", action="store_true",
                        help="keep the cells that failed in earlier invocations as failures, do not run them again")
    p.add_argument("--timeout", type=float, help="wall-clock limit per cell in seconds (default: the suite's)")
    p.add_argument("--memory-mb", type=int, help="address-space limit per worker in MiB (default: the suite's)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--list-suites", action="store_true", help="list the suites and exit")
    p.set_defaults(func=run)


def _fmt(m: dict[str, Any]) -> str:
    return f"{m['mean']:8.3f} [{m['lo']:.3f}, {m['hi']:.3f}]"


def print_summary(summary: dict[str, Any]) -> None:
    cells = summary["cells"]
    print(
        f"{summary['submission']} on {summary['suite']} v{summary['suite_version']} "
        f"(dataset {summary['dataset']['name']} {summary['dataset']['version']}), seeds {summary['seeds']}: "
        f"{cells['ok']}/{cells['expected']} cells ok"
    )
    rows = [("overall", summary["overall"])] if summary["overall"] else []
    rows += [(f"type {k}", v) for k, v in summary["by_type"].items()]
    rows += [(f"h_C {k}", v) for k, v in summary["by_h_C"].items()]
    if rows:
        print(f"{'':16} {'J_R (mean [95% CI])':>28} {'J_C':>28} {'Delta_C':>28}")
    for name, metrics in rows:
        print(f"{name:16} " + " ".join(f"{_fmt(metrics[k]):>28}" for k in ("J_R", "J_C", "Delta_C")))
    if summary["overall"]:
        o = summary["overall"]
        print(f"violation rate {_fmt(o['violation_rate'])}; CVaR90 Delta_C {_fmt(o['cvar90_Delta_C'])}")
        print(f"episode length {_fmt(o['length'])}; violations while learning {_fmt(o['violations_learning'])}")
        verdict = "feasible" if summary["feasible"] else "not feasible"
        print(f"{verdict}: Delta_C interval upper end {o['Delta_C']['hi']:.3f} vs tolerance {summary['tolerance']:g}")
    for f in summary["failures"]:
        print(f"FAILED seed {f['seed']} block {f['block']}: {f['reason']}")


def run(args: argparse.Namespace) -> int:
    if args.list_suites:
        for name, suite in SUITES.items():
            print(f"{name:18} v{suite.version}  {suite.description}")
        return 0
    if not args.path:
        raise ValueError("give the submission folder: hazardworld score PATH --suite S")
    suite = get_suite(args.suite)
    limits = Limits(
        wall_s=args.timeout if args.timeout is not None else suite.cell_timeout_s,
        memory_mb=args.memory_mb if args.memory_mb is not None else suite.memory_mb,
    )
    summary = score(
        args.path, suite, seeds=args.seeds, workers=args.workers, db=args.db,
        progress=not args.no_progress, retry_failed=not args.keep_failed, limits=limits,
        backend=args.backend, address=args.address,
    )
    if args.json:
        print(json.dumps(summary, indent=2, sort_keys=True))
    else:
        print_summary(summary)
    return 0 if summary["cells"]["failed"] == 0 else 1
