"""The `hazardworld` command. Each subcommand lives in its own module with `add_parser`."""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

# module name (under hazardworld.cli) for each group of subcommands, in --help order
COMMAND_MODULES: tuple[str, ...] = (
    "quickstart", "demo", "envs", "render", "play", "score", "submission", "leaderboard", "data", "train", "interpret",
    "evaluate",
)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="hazardworld",
        description="HazardWorld: safe RL with natural-language constraints.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in COMMAND_MODULES:
        importlib.import_module(f"hazardworld.cli.{name}").add_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except ValueError as exc:
        print(f"hazardworld {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
