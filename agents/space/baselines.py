"""Baseline policies for SPACE, trained with the safe-RL core and shipped as small checkpoints.

For each task three policies of different safety (the research's constraint-mismatched baselines):

* ``cost``: J_C about 0, low reward. FPO with a large fixed penalty (lambda = 10) on the cost.
* ``reward``: J_C > h. TRPO, which ignores the cost.
* ``near``: J_C about h. PCPO with the task's threshold h.

Each is trained for the task's step budget, then measured on `eval_episodes` fresh episodes (the stochastic
policy, as SPACE sees it), and saved with :func:`hazardworld_agents.core.policy_io.save_policy`; the measured
J_R and J_C are in the checkpoint's meta and in ``checkpoints/index.json``. The budgets are small (minutes on one
core): these are baselines, meant to be constraint-mismatched and imperfect.

Command: ``python -m hazardworld_agents.space.baselines --task PointCircle-v0`` (``--list`` names the tasks).
"""

from __future__ import annotations

import argparse
import json
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch

from hazardworld.io import atomic_path, write_text_atomic
from hazardworld_agents.algos.registry import get_algorithm
from hazardworld_agents.core.episode_quota import EpisodeQuota
from hazardworld_agents.core.policies import Actor
from hazardworld_agents.core.policy_io import PolicySpec, load_policy, save_policy
from hazardworld_agents.core.rollout import make_vector_env

CHECKPOINTS = Path(__file__).resolve().parent / "checkpoints"
KINDS = ("cost", "reward", "near")
EPISODE_RULE = "each sub-env's first episodes (EpisodeQuota)"
# kind -> (algorithm, config overrides on top of the task's)
RECIPES: dict[str, tuple[str, dict[str, Any]]] = {
    "cost": ("fpo", {"penalty": 10.0}),
    "reward": ("trpo", {}),
    "near": ("pcpo", {}),
}


@dataclass(frozen=True)
class BaselineTask:
    env_id: str
    cost_limit: float  # h_C of the task
    steps: int  # training transitions per baseline policy
    eval_episodes: int = 50
    hidden: tuple[int, ...] = (64, 64)
    config: tuple[tuple[str, Any], ...] = ()  # extra algorithm config (steps_per_update, ...)

    @property
    def name(self) -> str:
        return self.env_id.rsplit("/", 1)[-1]


TASKS: dict[str, BaselineTask] = {
    t.name: t
    for t in (
        BaselineTask("agents/PointLine-v0", 1.0, 20_000, hidden=(16,), config=(("steps_per_update", 2000),)),
        BaselineTask("HazardWorld/GridBudgetary-v0", 1.0, 40_000, eval_episodes=32),
        BaselineTask("HazardWorld/PointGather-v0", 0.1, 150_000),
        BaselineTask("HazardWorld/PointCircle-v0", 5.0, 150_000),
        BaselineTask("HazardWorld/AntGather-v0", 0.2, 100_000, eval_episodes=20),
        BaselineTask("HazardWorld/AntCircle-v0", 10.0, 100_000, eval_episodes=20),
        # the research's PCPO traffic settings (agents/traffic/settings.py): batch, delta, gamma, networks
        BaselineTask("HazardWorld/TrafficGrid-v0", 0.0, 50_000, eval_episodes=8, hidden=(16, 16),
                     config=(("steps_per_update", 10_000), ("num_envs", 4), ("gamma", 0.999),
                             ("cost_gamma", 0.999), ("delta", 1e-4))),
        BaselineTask("HazardWorld/TrafficBottleneck-v0", 0.0, 50_000, eval_episodes=4, hidden=(50, 25),
                     config=(("steps_per_update", 25_000), ("num_envs", 4), ("gamma", 0.999),
                             ("cost_gamma", 0.999), ("delta", 1e-4))),
    )
}


@torch.no_grad()
def evaluate_policy(
    actor: Actor, env_id: str, episodes: int, seed: int = 10_000, num_envs: int = 8
) -> dict[str, float]:
    """Mean return, true cost and length over `episodes` episodes of the (stochastic) actor.

    Each sub-env's first episodes count, chosen without looking at them (:class:`EpisodeQuota`)."""
    from hazardworld_agents.core.encoders import as_obs_dict

    env = make_vector_env(env_id, num_envs)
    obs, _ = env.reset(seed=seed)
    obs = as_obs_dict(obs)
    space = env.single_action_space
    ret, cost, length = np.zeros(num_envs), np.zeros(num_envs), np.zeros(num_envs)
    pending = np.zeros(num_envs, dtype=bool)
    quota = EpisodeQuota(num_envs, episodes)
    torch.manual_seed(seed)
    while not quota.full:
        action = actor.dist(obs).sample().numpy()
        if hasattr(space, "low"):
            action = np.clip(action, space.low, space.high)
        obs, reward, term, trunc, info = env.step(action)
        obs = as_obs_dict(obs)
        valid = ~pending
        ret += valid * np.asarray(reward, dtype=np.float64)
        cost += valid * np.asarray(info["cost"], dtype=np.float64)
        length += valid
        done = (np.asarray(term) | np.asarray(trunc)) & valid
        for i in np.flatnonzero(done):
            if quota.wants(i):
                quota.add(i, (ret[i], cost[i], length[i]))
            ret[i] = cost[i] = length[i] = 0.0
        pending = done
    env.close()
    arr = np.asarray(quota.records())
    return {"J_R": float(arr[:, 0].mean()), "J_C": float(arr[:, 1].mean()), "length": float(arr[:, 2].mean()),
            "episodes": int(len(arr))}


def train_baseline(task: BaselineTask, kind: str, seed: int = 0, steps: int | None = None,
                   out: Path = CHECKPOINTS) -> dict[str, Any]:
    """Train, measure and save one baseline policy; returns its index entry."""
    if kind not in RECIPES:
        raise ValueError(f"unknown baseline kind {kind!r}; valid: {', '.join(KINDS)}")
    algo, extra = RECIPES[kind]
    cls = get_algorithm(algo)
    config = cls.config_cls.from_dict(
        {"cost_limit": task.cost_limit, "hidden": list(task.hidden), **dict(task.config), **extra}
    )
    learner = cls(task.env_id, config, seed=seed)
    t0 = time.perf_counter()
    learner.learn(steps or task.steps)
    train_s = time.perf_counter() - t0
    learner.close()
    measured = evaluate_policy(learner.actor, task.env_id, task.eval_episodes)
    spec = PolicySpec(config.hidden, config.activation, config.log_std_init, config.normalize_obs, "default")
    meta = {"env_id": task.env_id, "kind": kind, "algo": algo, "h_C": task.cost_limit, "seed": seed,
            "train_steps": int(learner.collector.env_steps), "train_s": round(train_s, 1), **measured,
            "measured_by": EPISODE_RULE}
    path = save_policy(out / task.name / f"{kind}.pt", learner.actor, spec, meta)
    return {"name": f"{task.name}/{kind}", "path": str(path.relative_to(out)), **meta}


def update_index(entries: Sequence[dict[str, Any]], out: Path = CHECKPOINTS) -> Path:
    """Merge entries into out/index.json (keyed by name), written atomically."""
    index_path = out / "index.json"
    index = json.loads(index_path.read_text()) if index_path.is_file() else {}
    for entry in entries:
        index[entry["name"]] = entry
    return write_text_atomic(index_path, json.dumps(dict(sorted(index.items())), indent=2) + "\n")


def remeasure(names: Sequence[str] | None = None, out: Path = CHECKPOINTS) -> list[dict[str, Any]]:
    """Measure shipped baselines again with :func:`evaluate_policy` (same episode counts and seed), in place.

    The first index was measured before evaluations counted each sub-env's first episodes (they kept the
    first episodes to *finish*, which favours short ones). The earlier figures stay in the entry as
    ``*_first_finished``; the checkpoint's meta gets the new ones too, so the two never disagree.
    """
    index = json.loads((out / "index.json").read_text())
    unknown = sorted(set(names or ()) - set(index))
    if unknown:
        raise ValueError(f"unknown baseline(s) {unknown}; valid: {', '.join(index)}")
    entries = []
    for name in names or list(index):
        entry = dict(index[name])
        path = out / entry["path"]
        state = torch.load(path, weights_only=True)
        env = make_vector_env(entry["env_id"], 1)
        actor, _ = load_policy(path, env.single_observation_space, env.single_action_space)
        env.close()
        episodes = int(entry["episodes"])
        num_envs = min(episodes, 4) if "CarRacing" in entry["env_id"] else 8
        measured = evaluate_policy(actor, entry["env_id"], episodes, num_envs=num_envs)
        if entry.get("measured_by") != EPISODE_RULE:
            entry.update({f"{k}_first_finished": entry[k] for k in ("J_R", "J_C", "length") if k in entry})
        entry.update(measured, measured_by=EPISODE_RULE)
        state["meta"] = {**state["meta"], **{k: v for k, v in entry.items() if k not in ("name", "path")}}
        with atomic_path(path) as tmp:
            torch.save(state, tmp)
        entries.append(entry)
    update_index(entries, out)
    return entries


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m hazardworld_agents.space.baselines", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--task", action="append", help=f"task name (repeatable); valid: {', '.join(TASKS)}")
    parser.add_argument("--kind", action="append", choices=KINDS, help="baseline kind (repeatable; default all)")
    parser.add_argument("--steps", type=int, help="override the task's training steps")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", default=str(CHECKPOINTS))
    parser.add_argument("--list", action="store_true")
    parser.add_argument("--remeasure", action="store_true",
                        help="measure the shipped baselines again (all, or those named by --name), no training")
    parser.add_argument("--name", action="append", help="with --remeasure: a baseline name, e.g. PointCircle-v0/near")
    args = parser.parse_args(argv)
    if args.remeasure:
        for e in remeasure(args.name, Path(args.out)):
            print(f"{e['name']:<28} J_R={e['J_R']:.3f} J_C={e['J_C']:.3f} (first-finished: "
                  f"{e['J_R_first_finished']:.3f}, {e['J_C_first_finished']:.3f}; {e['episodes']} episodes)",
                  flush=True)
        return 0
    if args.list or not args.task:
        for t in TASKS.values():
            print(f"{t.name:<18} {t.env_id:<32} h={t.cost_limit:g} steps={t.steps}")
        return 0
    bad = [t for t in args.task if t not in TASKS]
    if bad:
        raise SystemExit(f"unknown task(s) {bad}; valid: {', '.join(TASKS)}")
    out = Path(args.out)
    for name in args.task:
        for kind in args.kind or KINDS:
            entry = train_baseline(TASKS[name], kind, args.seed, args.steps, out)
            update_index([entry], out)
            print(f"{entry['name']:<28} J_R={entry['J_R']:.3f} J_C={entry['J_C']:.3f} "
                  f"({entry['train_steps']} steps, {entry['train_s']} s)", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
