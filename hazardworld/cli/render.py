"""`hazardworld render`: a PNG of an environment after reset."""

from __future__ import annotations

import argparse

import gymnasium

from hazardworld.io import save_png


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("render", help="write a PNG of an environment id at a given seed and map")
    p.add_argument("env_id", help="a registered id, see `hazardworld envs`")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--map", type=int, default=None, help="map index of the split (default: drawn from the seed)")
    p.add_argument("--out", default="render.png", help="PNG path (default: render.png)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    env = make_env(args.env_id, render_mode="rgb_array")
    options = {} if args.map is None else {"map": args.map}
    env.reset(seed=args.seed, options=options)
    path = save_png(args.out, env.render())
    print(f"wrote {path}  ({args.env_id}, seed {args.seed}, map {env.unwrapped.map_index})")
    for text in str(getattr(env.unwrapped, "mission", "")).splitlines():
        print(f"constraint: {text}")
    env.close()
    return 0


def make_env(env_id: str, **kwargs):
    """gymnasium.make with a clear error for an unknown id."""
    import hazardworld.envs.registry as registry

    if env_id not in gymnasium.registry:
        raise ValueError(f"unknown env id {env_id!r}; valid: {', '.join(registry.registered_ids())}")
    return gymnasium.make(env_id, **kwargs)
