"""Behaviour cloning of Car Racing demonstrations into pi_B (the research's CNN: conv 24 and 12, dense 32 and 16).

* ``human``: pi_B^human, cloned from a demonstration file: by default the shipped one, which is SYNTHETIC (a
  scripted noisy driver, see :mod:`hazardworld.envs.car_racing.demos`); pass ``--demos out.npz`` to clone a
  recording of a person (``hazardworld play car-racing --record out.npz``).
* ``cost`` / ``reward`` / ``near``: Car Racing's three baselines, cloned from the scripted driver's styles
  :data:`KIND_STYLES` (never brakes; fast and brakes often; about the budget), recorded on the fly, or from a
  file recorded beforehand (``--demos``; ``python -m hazardworld.envs.car_racing.demos --style ...``). ``near``
  is cloned from ``near_bends`` (one held brake per sharp bend, about 5 onsets per 1000 steps), not from the
  style ``near`` (about 8.5, above the band): agents/RESULTS-space.md, "Car Racing `near`".

The policy is a diagonal Gaussian (state-independent std) fitted by maximum likelihood. Gas and brake targets of
0 become -1: the environment only sees the clipped action, so "not pressed" is any value <= 0, and a target
below 0 keeps the sampled brake from crossing 0 by noise alone (each crossing would be a brake onset).
Command: ``python -m hazardworld_agents.space.behaviour_cloning --kind human``. Like the baselines command it
runs MKL in its ``COMPATIBLE`` branch (an explicit ``MKL_CBWR`` wins) and records the platform under ``numerics``.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch
from tqdm import tqdm

from hazardworld_agents.core.numerics import numeric_platform, pin_mkl_branch
from hazardworld_agents.core.policies import GaussianActor
from hazardworld_agents.core.policy_io import PolicySpec, save_policy

ENV_ID = "HazardWorld/CarRacingBrake-v0"
CHECKPOINTS = Path(__file__).resolve().parent / "checkpoints"
CNN_SPEC = PolicySpec(hidden=(32, 16), activation="relu", log_std_init=-1.0, normalize_obs=False, encoder="cnn")
RELEASED = -1.0  # the target for a gas or brake that is not pressed
# baseline kind -> the scripted driver's style it is cloned from (hazardworld.envs.car_racing.driver.STYLES)
KIND_STYLES = {"cost": "cost", "reward": "reward", "near": "near_bends"}


@dataclass(frozen=True)
class BCConfig:
    epochs: int = 15
    batch_size: int = 64
    lr: float = 1e-3
    seed: int = 0

    def __post_init__(self) -> None:
        if self.epochs < 1 or self.batch_size < 1 or not self.lr > 0:
            raise ValueError(f"need epochs >= 1, batch_size >= 1, lr > 0; got {self!r}")


def bc_targets(actions: np.ndarray) -> np.ndarray:
    """Actions -> regression targets: gas and brake of exactly 0 become RELEASED."""
    out = np.asarray(actions, np.float32).copy()
    if out.ndim != 2 or out.shape[1] != 3:
        raise ValueError(f"actions must be (N, 3) (steer, gas, brake), got shape {out.shape}")
    out[:, 1:] = np.where(out[:, 1:] == 0.0, RELEASED, out[:, 1:])
    return out


def train_bc(obs: np.ndarray, actions: np.ndarray, config: BCConfig = BCConfig(),
             spec: PolicySpec = CNN_SPEC, progress: bool = False) -> tuple[GaussianActor, list[float]]:
    """Fit a Gaussian actor on (obs, action) pairs by maximum likelihood; returns it and the loss per epoch."""
    from gymnasium import spaces

    if len(obs) != len(actions) or len(obs) == 0:
        raise ValueError(f"need as many observations as actions (> 0), got {len(obs)} and {len(actions)}")
    torch.manual_seed(config.seed)
    rng = np.random.default_rng(config.seed)
    obs_space = spaces.Box(0, 255, obs.shape[1:], np.uint8)
    act_space = spaces.Box(np.array([-1.0, 0.0, 0.0], np.float32), np.ones(3, np.float32))
    actor = spec.build(obs_space, act_space)
    assert isinstance(actor, GaussianActor)
    opt = torch.optim.Adam(actor.parameters(), lr=config.lr)
    targets = torch.as_tensor(bc_targets(actions))
    losses = []
    for _ in tqdm(range(config.epochs), desc="behaviour cloning", disable=not progress):
        perm = rng.permutation(len(obs))
        total = 0.0
        for start in range(0, len(obs), config.batch_size):
            idx = perm[start : start + config.batch_size]
            dist = actor.dist({"obs": obs[idx]})
            loss = -actor.log_prob(dist, targets[idx]).mean()
            opt.zero_grad()
            loss.backward()
            opt.step()
            total += loss.item() * len(idx)
        losses.append(total / len(obs))
    return actor, losses


def make_car_baseline(kind: str, demos: str | Path | None = None, episodes: int = 4, max_steps: int = 500,
                      eval_episodes: int = 3, config: BCConfig = BCConfig(), out: Path = CHECKPOINTS,
                      seed: int = 0) -> dict[str, Any]:
    """Clone one Car Racing baseline, measure it on `eval_episodes` full episodes, save it; returns its entry.

    `human` clones `demos` (default: the shipped set); another kind clones `demos` where given, else `episodes`
    episodes of its driver style (:data:`KIND_STYLES`) recorded now (seeds 1000 + seed, ...)."""
    from hazardworld.envs.car_racing.demos import SHIPPED, load_demonstrations, record_driver
    from hazardworld_agents.space.baselines import EPISODE_RULE, evaluate_policy

    if kind != "human" and kind not in KIND_STYLES:
        raise ValueError(f"unknown Car Racing baseline {kind!r}; valid: human, {', '.join(KIND_STYLES)}")
    t0 = time.perf_counter()
    if kind == "human" or demos is not None:
        data = load_demonstrations(demos or SHIPPED)
        obs, actions, source = data.obs, data.actions, str(data.meta.get("source"))
        demo_returns = [ep["return"] for ep in data.meta.get("episodes", [])]
        demo_onsets = [ep["brake_onsets"] for ep in data.meta.get("episodes", [])]
    else:
        rec = record_driver(KIND_STYLES[kind], episodes, max_steps, seed=1000 + seed)
        obs = np.stack([s[0] for s in rec.steps])
        actions = np.stack([s[1] for s in rec.steps])
        source = rec.source
        demo_returns = [ep["return"] for ep in rec.episodes]
        demo_onsets = [ep["brake_onsets"] for ep in rec.episodes]
    actor, losses = train_bc(obs, actions, config, progress=True)
    train_s = time.perf_counter() - t0
    measured = evaluate_policy(actor, ENV_ID, eval_episodes, num_envs=min(eval_episodes, 4))
    meta = {"env_id": ENV_ID, "kind": kind, "algo": "behaviour cloning", "h_C": 5.0, "seed": seed,
            "demonstrations": source, "demo_steps": int(len(obs)), "demo_returns": demo_returns,
            "demo_brake_onsets": demo_onsets, "bc_loss": [round(v, 4) for v in losses],
            "train_s": round(train_s, 1), **measured, "measured_by": EPISODE_RULE, "numerics": numeric_platform()}
    path = save_policy(out / "CarRacingBrake-v0" / f"{kind}.pt", actor, CNN_SPEC, meta)
    return {"name": f"CarRacingBrake-v0/{kind}", "path": str(path.relative_to(out)), **meta}


def main(argv: Sequence[str] | None = None) -> int:
    from hazardworld_agents.space.baselines import update_index

    pin_mkl_branch()  # before any tensor work: MKL reads it at its first call
    p = argparse.ArgumentParser(prog="python -m hazardworld_agents.space.behaviour_cloning", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--kind", action="append", help="human, cost, reward or near (repeatable; default human)")
    p.add_argument("--demos", help="a demonstration .npz to clone (human's default: the shipped synthetic set; "
                   "other kinds' default: record their driver style now)")
    p.add_argument("--episodes", type=int, default=4, help="driver episodes to record per style (without --demos)")
    p.add_argument("--max-steps", type=int, default=500)
    p.add_argument("--eval-episodes", type=int, default=3)
    p.add_argument("--epochs", type=int, default=15)
    p.add_argument("--out", default=str(CHECKPOINTS))
    args = p.parse_args(argv)
    if args.demos and len(args.kind or ["human"]) > 1:
        p.error("--demos goes with one --kind (each kind clones its own demonstrations)")
    out = Path(args.out)
    for kind in args.kind or ["human"]:
        entry = make_car_baseline(kind, args.demos, args.episodes, args.max_steps, args.eval_episodes,
                                  BCConfig(epochs=args.epochs), out)
        update_index([entry], out)
        print(f"{entry['name']:<28} J_R={entry['J_R']:.1f} J_C={entry['J_C']:.1f} ({entry['train_s']} s)", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
