"""`hazardworld demo`: the random agent over the three constraint types (the main job's default)."""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path

from hazardworld.demo import DEMO_ENVS, RolloutStats, run_demo


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("demo", help="random-agent rollouts per constraint type, with episode PNGs")
    p.add_argument("--episodes", type=int, default=20, help="episodes per constraint type (default 20)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", default="out", help="folder for the episode PNGs (default: out)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    stats = run_demo(args.episodes, args.seed, args.out)
    print_demo_table(stats, args.episodes, args.seed, args.out)
    return 0


def print_demo_table(stats: Sequence[RolloutStats], episodes: int, seed: int, out: str | Path) -> None:
    """The per-type reward/cost table of `run_demo` and where its episode pictures are."""
    print(f"\nrandom agent, {episodes} episodes per type, seeds {seed}..{seed + episodes - 1}")
    print(f"{'type':<11} {'J_R':>6} {'J_C':>7} {'Delta_C':>8} {'violating':>9} {'length':>7}")
    for s in stats:
        print(
            f"{s.constraint_type:<11} {s.mean_return:6.2f} {s.mean_cost:7.2f} {s.mean_delta_c:8.2f} "
            f"{s.violating_share:9.0%} {s.mean_length:7.1f}"
        )
    for ctype in DEMO_ENVS:
        print(f"episode picture: {Path(out) / f'episode_{ctype}.png'}")
