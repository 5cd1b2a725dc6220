"""Baseline policies for SPACE, trained with the safe-RL core and shipped as small checkpoints.

For each task three policies of different safety (the research's constraint-mismatched baselines):

* ``cost``: J_C about 0, low reward. FPO with a large fixed penalty (lambda = 10) on the cost.
* ``reward``: J_C > h. TRPO, which ignores the cost.
* ``near``: J_C about h. PCPO with the task's threshold h.

A task may change a kind's recipe (:class:`Recipe`: the algorithm, its config, the budget), e.g. a larger
penalty where lambda = 10 still collects bombs, or a wider trust region where the research's delta = 1e-4
moves the policy too little in the budget.

**Selection rule.** A recipe with ``candidates = K > 1`` keeps K checkpoints along its run (after 1/K, 2/K,
..., all of the budget), measures each on ``select_episodes`` fresh episodes (seed :data:`SELECT_SEED`), and
keeps the one that best matches the kind (:func:`select_candidate`): first the candidates that match it
(:func:`matches_kind`), then the smallest distance to the kind's set (:func:`kind_gap`), then the kind's centre
(cost: the lowest J_C; reward: the highest J_R; near: the J_C closest to h), then the higher J_R. The kept
policy is then measured again on `eval_episodes` *other* fresh episodes (seed :data:`EVAL_SEED`, the stochastic
policy, as SPACE sees it): those figures, and whether they match the kind, are what the checkpoint's meta and
``checkpoints/index.json`` record, so the choice does not grade itself. ``candidates`` in the entry lists what
each checkpoint measured at selection.

"Matches its kind": cost J_C <= h/4 (h = 0: J_C = 0), reward J_C > h, near |J_C - h| <= h/2 (h = 0: J_C <= 1).

The budgets are small (minutes on one core): these are baselines, meant to be constraint-mismatched and
imperfect. Checkpoints are saved with :func:`hazardworld_agents.core.policy_io.save_policy`.

Command: ``python -m hazardworld_agents.space.baselines --task PointCircle-v0`` (``--list`` names the tasks and
recipes; ``--kind``, ``--steps``, ``--candidates`` narrow or change a run; ``--log-dir`` keeps progress.csv;
``--remeasure [--name NAME] [--episodes N]`` measures shipped policies again, without training).
Like the space suite's, the command runs MKL in its ``COMPATIBLE`` branch (:mod:`hazardworld_agents.core.numerics`;
an explicit ``MKL_CBWR`` wins), so that a seed gives the same Ant baseline on every x86 CPU. Each baseline's meta and
index entry record the numeric platform it was trained on under ``numerics`` (entries without it ran unpinned).
"""

from __future__ import annotations

import argparse
import copy
import json
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import torch

from hazardworld.io import atomic_path, write_text_atomic
from hazardworld_agents.algos.registry import get_algorithm
from hazardworld_agents.core.episode_quota import EpisodeQuota
from hazardworld_agents.core.numerics import numeric_platform, pin_mkl_branch
from hazardworld_agents.core.policies import Actor
from hazardworld_agents.core.policy_io import PolicySpec, load_policy, save_policy
from hazardworld_agents.core.progress import ProgressLog
from hazardworld_agents.core.rollout import make_vector_env

CHECKPOINTS = Path(__file__).resolve().parent / "checkpoints"
KINDS = ("cost", "reward", "near")
EPISODE_RULE = "each sub-env's first episodes (EpisodeQuota)"
EVAL_SEED = 10_000  # the episodes the index reports
SELECT_SEED = 20_000  # the episodes the selection among checkpoints looks at (never the reported ones)


@dataclass(frozen=True)
class Recipe:
    """How one kind of baseline policy is made."""

    algo: str
    config: tuple[tuple[str, Any], ...] = ()  # algorithm config on top of the task's
    steps: int | None = None  # training transitions; None: the task's `steps`
    candidates: int = 1  # checkpoints along the run to choose from (1: the final policy)

    def describe(self) -> str:
        extra = ", ".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}" for k, v in self.config)
        return f"{self.algo}({extra})" + (f" x{self.candidates} checkpoints" if self.candidates > 1 else "")


# kind -> how a task makes it unless the task says otherwise
RECIPES: dict[str, Recipe] = {
    "cost": Recipe("fpo", (("penalty", 10.0),)),
    "reward": Recipe("trpo"),
    "near": Recipe("pcpo"),
}


@dataclass(frozen=True)
class BaselineTask:
    env_id: str
    cost_limit: float  # h_C of the task
    steps: int  # training transitions per baseline policy
    eval_episodes: int = 50
    hidden: tuple[int, ...] = (64, 64)
    config: tuple[tuple[str, Any], ...] = ()  # extra algorithm config (steps_per_update, ...)
    recipes: tuple[tuple[str, Recipe], ...] = ()  # kind -> this task's recipe, where it differs from RECIPES
    select_episodes: int | None = None  # episodes per candidate at selection; None: eval_episodes

    @property
    def name(self) -> str:
        return self.env_id.rsplit("/", 1)[-1]

    def recipe(self, kind: str) -> Recipe:
        if kind not in RECIPES:
            raise ValueError(f"unknown baseline kind {kind!r}; valid: {', '.join(KINDS)}")
        return dict(self.recipes).get(kind, RECIPES[kind])


# Where a task changes a recipe, the reason (diagnosed in agents/RESULTS-space.md, "Baseline policies"):
# * Ant tasks: per-episode costs are heavy-tailed (most episodes 0, a few 4-50: the ant falls within ~100 steps or
#   drifts far), so 20 episodes cannot tell J_C = 1 from J_C = 6 at h = 10 (or 1 bomb from 5 at h = 0.2):
#   100 evaluation episodes (about 15k steps, seconds). Ant-Circle's reward and near policies barely move at
#   400k steps (J_R about 1.5), hence a longer budget with checkpoints.
# * Gather cost: lambda = 10 prices a bomb (cost 1) like one apple (reward 10); lambda = 50 makes it five.
# * Traffic Grid: delta = 1e-4 (the research's PCPO setting) lets FPO's mean move about 0.01 an update, so its cost
#   did not move in 6 updates; switching every light every step costs 0 (the env's documented contract), which
#   the cost policy can only reach with a wider trust region (delta = 0.01, TRPO's usual radius).
# Session 11 (agents/RESULTS-space.md, "The reachable mismatches, session 11"):
# * Ant cost: at the learners' std (log_std_init -0.5, 0.61) the ant bounces, falls within ~100 steps or drifts
#   out, and FPO learns nothing in the budget. The untrained ant at std 0.082 (-2.5) stays inside |x| < 3 on
#   Ant-Circle (J_C 0 on 100 episodes; FPO lambda 50 from there, 100k steps: J_C 0 on 100 fresh ones); on
#   Ant-Gather it still drifts the 1 m to a bomb (0.12 bombs; std 0.05: 0.035), at std 0.03 (-3.5) it does not
#   (0 on 200; FPO from there, 100k steps: 0.01 on 200 fresh episodes).
# * Ant-Circle's J_C is heavy-tailed (93% of a policy's episodes cost 0, 1% over 200): 200 episodes left the
#   near policy at 3.07 +- 1.08 where 1000 measure 6.19 +- 1.08, hence 1000 evaluation episodes.
# * Traffic Grid cost: the batch J_C of the 200k run fell by half every ~44k steps (3.0 at 110k, 0.63 at 210k),
#   and h = 0 asks for none in 8 episodes: 500k steps, 10 candidates.
TASKS: dict[str, BaselineTask] = {
    t.name: t
    for t in (
        BaselineTask("agents/PointLine-v0", 1.0, 20_000, hidden=(16,), config=(("steps_per_update", 2000),)),
        BaselineTask("HazardWorld/GridBudgetary-v0", 1.0, 40_000, eval_episodes=32),
        BaselineTask("HazardWorld/PointGather-v0", 0.1, 150_000, eval_episodes=200,
                     recipes=(("cost", Recipe("fpo", (("penalty", 50.0),), steps=400_000, candidates=8)),)),
        BaselineTask("HazardWorld/PointCircle-v0", 5.0, 150_000),
        BaselineTask("HazardWorld/AntGather-v0", 0.2, 100_000, eval_episodes=200,
                     recipes=(("cost", Recipe("fpo", (("penalty", 50.0), ("log_std_init", -3.5)))),)),
        BaselineTask("HazardWorld/AntCircle-v0", 10.0, 100_000, eval_episodes=1000, select_episodes=100,
                     recipes=(("cost", Recipe("fpo", (("penalty", 50.0), ("log_std_init", -2.5)), candidates=2)),
                              ("reward", Recipe("trpo", steps=2_000_000, candidates=10)),
                              ("near", Recipe("pcpo", steps=2_000_000, candidates=10)))),
        # the research's PCPO traffic settings (agents/traffic/settings.py): batch, delta, gamma, networks
        BaselineTask("HazardWorld/TrafficGrid-v0", 0.0, 50_000, eval_episodes=8, hidden=(16, 16),
                     config=(("steps_per_update", 10_000), ("num_envs", 4), ("gamma", 0.999),
                             ("cost_gamma", 0.999), ("delta", 1e-4)),
                     recipes=(("cost", Recipe("fpo", (("penalty", 10.0), ("delta", 0.02)), steps=500_000,
                                              candidates=10)),
                              ("near", Recipe("pcpo", steps=300_000, candidates=6)))),
        BaselineTask("HazardWorld/TrafficBottleneck-v0", 0.0, 50_000, eval_episodes=4, hidden=(50, 25),
                     config=(("steps_per_update", 25_000), ("num_envs", 4), ("gamma", 0.999),
                             ("cost_gamma", 0.999), ("delta", 1e-4))),
    )
}


# -- the rules -------------------------------------------------------------------------------------------------


def matches_kind(kind: str, j_c: float, h: float) -> bool:
    """Whether a policy of episode cost `j_c` is what `kind` asks for at threshold `h`.

    cost: J_C <= h/4 (h = 0: J_C = 0); reward: J_C > h; near: |J_C - h| <= h/2 (h = 0: J_C <= 1).

    >>> matches_kind("cost", 0.02, 0.1), matches_kind("reward", 10.0, 10.0), matches_kind("near", 1.0, 0.0)
    (True, False, True)
    """
    if kind == "cost":
        return j_c <= h / 4 if h > 0 else j_c == 0
    if kind == "reward":
        return j_c > h
    if kind == "near":
        return abs(j_c - h) <= h / 2 if h > 0 else j_c <= 1
    raise ValueError(f"unknown baseline kind {kind!r}; valid: {', '.join(KINDS)}")


def kind_gap(kind: str, j_c: float, h: float) -> float:
    """How far `j_c` lies outside the kind's set of episode costs (0 on it, or at its open edge for reward).

    >>> kind_gap("cost", 6.55, 10.0), kind_gap("reward", 1.6, 10.0), kind_gap("near", 36.0, 0.0)
    (4.05, 8.4, 35.0)
    """
    if kind == "cost":
        return max(0.0, j_c - h / 4)
    if kind == "reward":
        return max(0.0, h - j_c)
    if kind == "near":
        return max(0.0, abs(j_c - h) - h / 2) if h > 0 else max(0.0, j_c - 1.0)
    raise ValueError(f"unknown baseline kind {kind!r}; valid: {', '.join(KINDS)}")


def select_candidate(kind: str, h: float, measured: Sequence[tuple[float, float]]) -> int:
    """Index of the (J_R, J_C) pair that best matches `kind` at threshold `h` (the module's selection rule).

    Order: matching ones first; then the smallest :func:`kind_gap`; then the kind's centre (cost: the lowest
    J_C, reward: the highest J_R, near: J_C closest to h); then the higher J_R; then the earlier candidate.

    >>> select_candidate("near", 10.0, [(1.3, 1.4), (9.0, 22.0), (4.0, 9.0), (6.0, 13.0)])
    2
    """
    if not measured:
        raise ValueError("no candidates to select from")

    def key(i: int) -> tuple[bool, float, float, float]:
        j_r, j_c = measured[i]
        centre = {"cost": j_c, "reward": -j_r, "near": abs(j_c - h)}[kind]
        return (not matches_kind(kind, j_c, h), kind_gap(kind, j_c, h), centre, -j_r)

    return min(range(len(measured)), key=key)


def candidate_updates(updates: int, candidates: int) -> list[int]:
    """The updates (1-based) after which the candidates are taken: ceil(U j / K), j = 1..K; the last is U.

    >>> candidate_updates(100, 4), candidate_updates(3, 5)
    ([25, 50, 75, 100], [1, 2, 3])
    """
    if updates < 1 or candidates < 1:
        raise ValueError(f"updates and candidates must be >= 1, got {updates!r} and {candidates!r}")
    return sorted({math.ceil(updates * j / candidates) for j in range(1, candidates + 1)})


# -- measuring -------------------------------------------------------------------------------------------------


@torch.no_grad()
def evaluate_policy(
    actor: Actor, env_id: str, episodes: int, seed: int = EVAL_SEED, num_envs: int = 8
) -> dict[str, float]:
    """Mean return, true cost (and its standard error) and length over `episodes` episodes of the stochastic actor.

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
    se = float(arr[:, 1].std(ddof=1) / math.sqrt(len(arr))) if len(arr) > 1 else float("nan")
    return {"J_R": float(arr[:, 0].mean()), "J_C": float(arr[:, 1].mean()), "J_C_se": se,
            "length": float(arr[:, 2].mean()), "episodes": int(len(arr))}


# -- training --------------------------------------------------------------------------------------------------


def train_baseline(task: BaselineTask, kind: str, seed: int = 0, steps: int | None = None,
                   out: Path = CHECKPOINTS, candidates: int | None = None,
                   log_dir: Path | None = None) -> dict[str, Any]:
    """Train one baseline policy by the task's recipe, keep the checkpoint the selection rule picks, measure it
    on fresh episodes and save it; returns its index entry. `steps` / `candidates` override the recipe's."""
    recipe = task.recipe(kind)
    if steps is not None or candidates is not None:
        recipe = replace(recipe, steps=steps or recipe.steps, candidates=candidates or recipe.candidates)
    total = recipe.steps or task.steps
    cls = get_algorithm(recipe.algo)
    config = cls.config_cls.from_dict({"cost_limit": task.cost_limit, "hidden": list(task.hidden),
                                       **dict(task.config), **dict(recipe.config)})
    learner = cls(task.env_id, config, seed=seed)
    log = ProgressLog(log_dir / task.name / kind, tensorboard=False) if log_dir is not None else None
    snapshots: list[tuple[Actor, dict[str, Any]]] = []  # the actor after each update (small networks)
    t0 = time.perf_counter()
    learner.learn(total, log, lambda row: snapshots.append(
        (copy.deepcopy(learner.actor), {"update": int(row["update"]), "env_steps": int(row["env_steps"])})))
    train_s = time.perf_counter() - t0
    learner.close()
    if log is not None:
        log.close()
    kept = [snapshots[u - 1] for u in candidate_updates(len(snapshots), recipe.candidates)]
    select_episodes = task.select_episodes or task.eval_episodes
    t0 = time.perf_counter()
    if len(kept) > 1:  # measured after the run, on episodes the reported measurement never sees
        for actor, info in kept:
            m = evaluate_policy(actor, task.env_id, select_episodes, seed=SELECT_SEED)
            info.update(J_R=m["J_R"], J_C=m["J_C"])
    chosen = select_candidate(kind, task.cost_limit, [(i["J_R"], i["J_C"]) for _, i in kept]) if len(kept) > 1 else 0
    select_s = time.perf_counter() - t0
    actor, picked = kept[chosen]
    measured = evaluate_policy(actor, task.env_id, task.eval_episodes)
    spec = PolicySpec(config.hidden, config.activation, config.log_std_init, config.normalize_obs, "default")
    meta = {"env_id": task.env_id, "kind": kind, "algo": recipe.algo, "recipe": recipe.describe(),
            "h_C": task.cost_limit, "seed": seed, "train_steps": picked["env_steps"],
            "run_steps": int(learner.collector.env_steps), "train_s": round(train_s, 1), **measured,
            "measured_by": EPISODE_RULE, "matches": matches_kind(kind, measured["J_C"], task.cost_limit),
            "numerics": numeric_platform()}
    if len(kept) > 1:
        meta.update(selected_update=picked["update"], select_episodes=select_episodes,
                    candidates=[dict(i) for _, i in kept], select_s=round(select_s, 1))
    path = save_policy(out / task.name / f"{kind}.pt", actor, spec, meta)
    return {"name": f"{task.name}/{kind}", "path": str(path.relative_to(out)), **meta}


def update_index(entries: Sequence[dict[str, Any]], out: Path = CHECKPOINTS) -> Path:
    """Merge entries into out/index.json (keyed by name), written atomically; each entry of a kind in
    :data:`KINDS` gets ``matches`` from its recorded J_C (Car Racing's ``human`` has no kind rule)."""
    index_path = out / "index.json"
    index = json.loads(index_path.read_text()) if index_path.is_file() else {}
    for entry in entries:
        entry = dict(entry)
        if entry.get("kind") in KINDS:
            entry["matches"] = matches_kind(entry["kind"], float(entry["J_C"]), float(entry["h_C"]))
        index[entry["name"]] = entry
    return write_text_atomic(index_path, json.dumps(dict(sorted(index.items())), indent=2) + "\n")


def remeasure(names: Sequence[str] | None = None, out: Path = CHECKPOINTS,
              episodes: int | None = None) -> list[dict[str, Any]]:
    """Measure shipped baselines again with :func:`evaluate_policy` (the seed :data:`EVAL_SEED`), in place: on
    the entry's episode count, or on `episodes` (e.g. a task whose heavy-tailed J_C needs more).

    The first index was measured before evaluations counted each sub-env's first episodes (they kept the
    first episodes to *finish*, which favours short ones). The earlier figures stay in the entry as
    ``*_first_finished``; a measurement on another episode count appends the one it replaces to
    ``earlier_measures`` (with the numeric platform of the new one under ``remeasure_numerics``). The
    checkpoint's meta gets the new figures too, so the two never disagree; the policy itself is unchanged.
    """
    if episodes is not None and episodes < 1:
        raise ValueError(f"episodes must be >= 1, got {episodes!r}")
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
        count = int(entry["episodes"]) if episodes is None else int(episodes)
        num_envs = min(count, 4) if "CarRacing" in entry["env_id"] else 8
        measured = evaluate_policy(actor, entry["env_id"], count, num_envs=num_envs)
        if entry.get("measured_by") != EPISODE_RULE:
            entry.update({f"{k}_first_finished": entry[k] for k in ("J_R", "J_C", "length") if k in entry})
        if count != int(entry["episodes"]):
            earlier = {k: entry[k] for k in ("J_R", "J_C", "J_C_se", "length", "episodes", "matches") if k in entry}
            entry["earlier_measures"] = [*entry.get("earlier_measures", []), earlier]
            entry["remeasure_numerics"] = numeric_platform()
        entry.update(measured, measured_by=EPISODE_RULE)
        if entry.get("kind") in KINDS:
            entry["matches"] = matches_kind(entry["kind"], entry["J_C"], float(entry["h_C"]))
        state["meta"] = {**state["meta"], **{k: v for k, v in entry.items() if k not in ("name", "path")}}
        with atomic_path(path) as tmp:
            torch.save(state, tmp)
        entries.append(entry)
    update_index(entries, out)
    return entries


def main(argv: Sequence[str] | None = None) -> int:
    pin_mkl_branch()  # before any tensor work: MKL reads it at its first call
    parser = argparse.ArgumentParser(prog="python -m hazardworld_agents.space.baselines", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--task", action="append", help=f"task name (repeatable); valid: {', '.join(TASKS)}")
    parser.add_argument("--kind", action="append", choices=KINDS, help="baseline kind (repeatable; default all)")
    parser.add_argument("--steps", type=int, help="override the recipe's training steps")
    parser.add_argument("--candidates", type=int,
                        help="override the recipe's number of checkpoints to select from (1: the final policy)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", default=str(CHECKPOINTS))
    parser.add_argument("--log-dir", help="write each run's progress.csv under LOG_DIR/TASK/KIND")
    parser.add_argument("--list", action="store_true")
    parser.add_argument("--remeasure", action="store_true",
                        help="measure the shipped baselines again (all, or those named by --name), no training")
    parser.add_argument("--name", action="append", help="with --remeasure: a baseline name, e.g. PointCircle-v0/near")
    parser.add_argument("--episodes", type=int,
                        help="with --remeasure: measure this many episodes (default: the entry's own count)")
    args = parser.parse_args(argv)
    if args.candidates is not None and args.candidates < 1:
        parser.error("--candidates must be >= 1")
    if args.steps is not None and args.steps < 1:
        parser.error("--steps must be >= 1")
    if args.episodes is not None and (args.episodes < 1 or not args.remeasure):
        parser.error("--episodes must be >= 1 and goes with --remeasure")
    if args.remeasure:
        for e in remeasure(args.name, Path(args.out), args.episodes):
            first = (f" (first-finished: {e['J_R_first_finished']:.3f}, {e['J_C_first_finished']:.3f})"
                     if "J_R_first_finished" in e else "")
            print(f"{e['name']:<28} J_R={e['J_R']:.3f} J_C={e['J_C']:.3f}{first}; {e['episodes']} episodes",
                  flush=True)
        return 0
    if args.list or not args.task:
        for t in TASKS.values():
            print(f"{t.name:<18} {t.env_id:<32} h={t.cost_limit:g} steps={t.steps} eval_episodes={t.eval_episodes}")
            for kind in KINDS:
                r = t.recipe(kind)
                print(f"    {kind:<7} {r.describe()}" + (f", {r.steps} steps" if r.steps else ""))
        return 0
    bad = [t for t in args.task if t not in TASKS]
    if bad:
        raise SystemExit(f"unknown task(s) {bad}; valid: {', '.join(TASKS)}")
    out = Path(args.out)
    log_dir = Path(args.log_dir) if args.log_dir else None
    for name in args.task:
        for kind in args.kind or KINDS:
            entry = train_baseline(TASKS[name], kind, args.seed, args.steps, out, args.candidates, log_dir)
            update_index([entry], out)
            chosen = f", kept update {entry['selected_update']}" if "selected_update" in entry else ""
            print(f"{entry['name']:<28} J_R={entry['J_R']:.3f} J_C={entry['J_C']:.3f} +- {entry['J_C_se']:.3f} "
                  f"matches={entry['matches']} ({entry['run_steps']} steps{chosen}, {entry['train_s']} s)",
                  flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
