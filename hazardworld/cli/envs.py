"""`hazardworld envs`: list the registered environment ids."""

from __future__ import annotations

import argparse

from hazardworld.envs.registry import ENV_TABLE


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("envs", help="list registered environment ids, one line each")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    width = max(len(r.id) for r in ENV_TABLE)
    for row in ENV_TABLE:
        print(f"{row.id:<{width}}  {row.summary}")
    return 0
