"""Time per PCPO update and env steps/s of a full training iteration on HazardWorld-grid, against baselines
in the same run: the TRPO update on the same batch (PCPO's extra cost is one more CG solve and the
projection) and the rollout alone / the bare vector env (what the learner adds on top of stepping).

Research sizes: policy and both critics MLP 64x64 tanh (the PCPO paper's network), batch 10,000 transitions.

    .venv/bin/python benchmarks/update_speed.py [--batch 10000] [--repeats 3] [--num-envs 16] [--out FILE.json]
        [--threads 2] [--iterations 3] [--polco-only]

Then, in the same run, full training iterations (rollout + update, env steps per second) of the old
configuration beside the fast one that the ``standard`` preset uses, for PCPO and for POLCO's
stage 2 (issue 13's target: 15,000 env steps/s for both on 2 cores):

* old: 16 envs per forward pass, Fisher-vector products on the whole batch, 10 critic epochs in
  minibatches of 1,024 (POLCO: the quick preset's interpreter masks at batch 10,000);
* fast: 128 envs, FVPs on every 5th transition, 5 critic epochs in minibatches of 2,048; critic values
  are computed once per rollout in large batches in both (a change of the collector, kept for all).

POLCO's fast configuration is also timed with its encoder as first written (`legacy_polco_encoder`: an NCHW
one-hot and torch's own convolution derivatives), alternating with the current one iteration by iteration
on the same agent, so that a change of load hits both alike; `ratio_polco_encoder_current_over_legacy` is
what the channels-last encoder and `core.conv_grad` gain. `--polco-only` times just POLCO's iterations.
The same alternation also runs the code as session 6 found it (`session_start_code`: one interpreter call per
new episode, per-spec masks, the encoder's one-hot planes rebuilt on every pass, the cost gradient's own forward
pass): `ratio_polco_current_over_session_start` (per wall second, and `_cpu` per CPU second, the steadier one
while other jobs share the cores) is what those exact levers gain.

    --breakdown  POLCO's fast iteration split into rollout (actor forward, env step: base env, episode start
                 i.e. parsing, masks, observation; critic values), make_batch, actor step (FVP set-up, FVPs,
                 cost gradient, evaluate), critics: wall and CPU seconds per iteration (printed; --out: JSON)
    --levers     the standard configuration beside each of presets.SPEED_OPTIONS (training-configuration
                 changes, none adopted), alternating on one agent
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time
from collections import defaultdict
from collections.abc import Callable, Iterator
from contextlib import contextmanager, nullcontext
from pathlib import Path

import numpy as np
import torch

from hazardworld.io import atomic_path, write_text_atomic
from hazardworld_agents.algos import PCPO, TRPO, PCPOConfig, TRPOConfig
from hazardworld_agents.core.rollout import make_vector_env

ENV_ID = "HazardWorld/GridBudgetary-v0"


def bare_env_steps_per_s(num_envs: int, transitions: int, seed: int) -> float:
    env = make_vector_env(ENV_ID, num_envs)
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    steps = transitions // num_envs
    t0 = time.perf_counter()
    for _ in range(steps):
        env.step(rng.integers(0, 4, size=num_envs))
    return steps * num_envs / (time.perf_counter() - t0)


FAST = {"num_envs": 128, "fvp_subsample": 5, "critic_epochs": 5, "critic_batch_size": 2048}
OLD = {"num_envs": 16, "fvp_subsample": 1, "critic_epochs": 10, "critic_batch_size": 1024}


def iteration_steps_per_s(algo, iterations: int) -> float:
    algo.train_iteration()  # warm-up: first batches of caches and allocations
    t0, n0 = time.perf_counter(), algo.collector.env_steps
    for _ in range(iterations):
        algo.train_iteration()
    return (algo.collector.env_steps - n0) / (time.perf_counter() - t0)


def pcpo_iterations(batch: int, iterations: int, threads: int = 1) -> dict[str, float]:
    out = {}
    for name, kw in (("old", OLD), ("fast", FAST)):
        algo = PCPO(ENV_ID, PCPOConfig(steps_per_update=batch, torch_threads=threads, **kw), seed=0)
        out[name] = iteration_steps_per_s(algo, iterations)
        algo.close()
    return out


def legacy_polco_forward(self, obs):
    """PolcoEncoder.forward before issue 13's layout change (the baseline of the paired timing)."""
    from torch import nn

    from hazardworld_agents.polco.policy import NUM_OBJECTS

    obj = torch.as_tensor(np.asarray(obs["image"]))[..., 0].long()
    img = nn.functional.one_hot(obj, NUM_OBJECTS).permute(0, 3, 1, 2).float()
    mask_c = torch.as_tensor(np.asarray(obs["mask_c"]), dtype=torch.float32)[:, None] * self.use_mask
    mask_b = torch.as_tensor(np.asarray(obs["mask_b"]), dtype=torch.float32)[:, None] * self.use_budget
    feat = self.cnn.net(torch.cat([img, mask_c, mask_b], dim=1))  # the plain nn.Sequential, NCHW
    h = torch.as_tensor(np.asarray(obs["h_c"])).long()
    emb = (self.h_embed(h + 1) * (h >= 0)[..., None]).sum(1) * self.use_h
    return torch.cat([feat, emb], dim=1)


def per_episode_start(self, envs, obs, info):
    """PolcoObservation._start before session 6 (spec masks only): one interpreter call per new episode."""
    from hazardworld.constraints.specs import spec_from_json
    from hazardworld_agents.polco.spec_masks import spec_code
    from hazardworld_agents.polco.wrapper import K_MAX

    for i in envs:
        lines = tuple(t for t in str(obs["mission"][i]).split("\n") if t.strip())[:K_MAX]
        self.texts[i] = lines
        self.active[i] = False
        self.active[i, : len(lines)] = True
        self.c_hat[i] = 0.0
        self.h[i] = 0.0
        self.triggered[i] = False
        if lines:
            parsed = [None if j is None else spec_from_json(j) for j in self.interpreter.parse(list(lines))]
            self.specs[i] = parsed + [None] * (K_MAX - len(parsed))
            self.active[i, : len(lines)] = [sp is not None for sp in parsed]
            self.h[i, : len(lines)] = [0.0 if sp is None else float(sp.threshold) for sp in parsed]
            for k, sp in enumerate(parsed):  # kept up to date so the current code can take over mid-run
                if sp is not None:
                    self.codes[i, k] = spec_code(sp)
    self.state_h[envs] = 0.0
    self.state_c[envs] = 0.0


def per_spec_masks(self, objects):
    """PolcoObservation._spec_masks before session 6: one pass per (slot, distinct spec)."""
    from hazardworld_agents.polco.spec_masks import spec_mask, stands_on
    from hazardworld_agents.polco.wrapper import K_MAX

    self.masks[:] = False
    for k in range(K_MAX):
        groups: dict = {}
        for i in np.flatnonzero(self.active[:, k]):
            groups.setdefault(self.specs[i][k], []).append(int(i))
        for spec, rows in groups.items():
            idx = np.array(rows)
            self.triggered[idx, k] |= stands_on(spec, objects[idx])
            self.masks[idx, k] = spec_mask(spec, objects[idx], self.triggered[idx, k])


MISSING = object()


@contextmanager
def patched(*changes: tuple[object, str, object]) -> Iterator[None]:
    """Set (owner, attribute, value) for the block, then restore (or remove) what was there."""
    saved = [(owner, name, vars(owner).get(name, MISSING)) for owner, name, _ in changes]
    try:
        for owner, name, value in changes:
            setattr(owner, name, value)
        yield
    finally:
        for owner, name, value in reversed(saved):
            if value is MISSING:
                delattr(owner, name)
            else:
                setattr(owner, name, value)


def session_start_forward(self, obs):
    """PolcoEncoder.forward as session 6 found it (planes built inline, no `prepare` stage)."""
    from hazardworld_agents.polco.policy import observation_planes

    mask_c = obs["mask_c"] if self.use_mask else None
    mask_b = obs["mask_b"] if self.use_budget else None
    feat = self.cnn(observation_planes(obs["image"], mask_c, mask_b))
    h = torch.as_tensor(np.asarray(obs["h_c"])).long()
    emb = (self.h_embed(h + 1) * (h >= 0)[..., None]).sum(1)
    if not self.use_h:
        emb = torch.zeros_like(emb)
    return torch.cat([feat, emb], dim=1)


def session6_changes() -> tuple[tuple[object, str, object], ...]:
    """What undoes session 6's exact levers: per-episode parsing, per-spec masks, the encoder's input stage
    rebuilt on every pass, no reuse of the surrogate's forward pass."""
    from hazardworld_agents.core.policies import FeatureCache
    from hazardworld_agents.polco.policy import PolcoEncoder
    from hazardworld_agents.polco.wrapper import PolcoObservation

    return (
        (PolcoObservation, "_start", per_episode_start),
        (PolcoObservation, "_spec_masks", per_spec_masks),
        (PolcoEncoder, "forward", session_start_forward),
        (PolcoEncoder, "prepare", None),  # not callable: FeatureCache encodes every pass from the observations
        (FeatureCache, "remember", lambda self: self),
    )


@contextmanager
def session_start_code() -> Iterator[None]:
    """The code as session 6 found it (the baseline of its same-run ratio)."""
    with patched(*session6_changes()):
        yield


@contextmanager
def legacy_polco_encoder() -> Iterator[None]:
    """The code before session 5: also the encoder's NCHW one-hot and torch's own convolution derivatives."""
    from hazardworld_agents.polco.policy import PolcoEncoder

    with patched(*session6_changes()), patched((PolcoEncoder, "forward", legacy_polco_forward)):
        yield


def paired_steps_per_s(algo, iterations: int, arms: dict[str, Callable]) -> dict[str, dict[str, float]]:
    """Env steps per wall second and per CPU second of full iterations of one agent under each arm (a context
    manager factory), the arms alternating iteration by iteration so that a change of load hits all alike."""
    for ctx in arms.values():  # warm-up of each
        with ctx():
            algo.train_iteration()
    spent = {name: [0.0, 0.0, 0] for name in arms}
    for _ in range(iterations):
        for name, ctx in arms.items():
            with ctx():
                t0, c0, n0 = time.perf_counter(), time.process_time(), algo.collector.env_steps
                algo.train_iteration()
                acc = spent[name]
                acc[0] += time.perf_counter() - t0
                acc[1] += time.process_time() - c0
                acc[2] += algo.collector.env_steps - n0
    return {name: {"wall": n / t, "cpu": n / c} for name, (t, c, n) in spent.items()}


def polco_iterations(batch: int, iterations: int, threads: int = 1) -> dict[str, float]:
    from hazardworld_agents.polco.presets import get_preset
    from hazardworld_agents.polco.train import AgentConfig, build_agent

    cfg = AgentConfig(interpreter="polco-lstm", preset="quick")
    old = {**OLD, "critic_epochs": 5}
    algo, env = build_agent(cfg, preset=get_preset("quick").with_overrides(steps_per_update=batch, **old))
    torch.set_num_threads(threads)  # the presets keep the algorithms' default of one thread
    out = {"old": iteration_steps_per_s(algo, iterations)}
    env.close()
    algo, env = build_polco_fast(batch, threads)
    arms = {"fast": nullcontext, "fast_session_start": session_start_code, "fast_legacy_encoder": legacy_polco_encoder}
    paired = paired_steps_per_s(algo, iterations, arms)
    env.close()
    for name, r in paired.items():
        out[name], out[f"{name}_per_cpu_s"] = r["wall"], r["cpu"]
    return out


class Breakdown:
    """Wall and CPU seconds per part of a training iteration, from timing wrappers on one agent's methods.

    Parts nest (a parent's time includes its children's); `split` adds each parent's remainder as `.other`.
    CPU time is the process's (all torch threads), so it stays meaningful when other jobs share the cores.
    """

    # (label, parent): the tree printed by `split`
    PARTS = (
        ("rollout", None), ("rollout.actor_forward", "rollout"), ("rollout.env_step", "rollout"),
        ("rollout.env_step.base_env", "rollout.env_step"), ("rollout.env_step.episode_start", "rollout.env_step"),
        ("rollout.env_step.masks", "rollout.env_step"), ("rollout.env_step.observation", "rollout.env_step"),
        ("rollout.critic_values", "rollout"),
        ("make_batch", None),
        ("actor_step", None), ("actor_step.fvp_setup", "actor_step"), ("actor_step.fvps", "actor_step"),
        ("actor_step.cost_gradient", "actor_step"), ("actor_step.evaluate", "actor_step"),
        ("critics", None), ("after_update", None),
    )

    def __init__(self) -> None:
        self.wall: dict[str, float] = defaultdict(float)
        self.cpu: dict[str, float] = defaultdict(float)
        self.calls: dict[str, int] = defaultdict(int)
        self.iterations = 0
        self._undo: list[Callable[[], None]] = []

    def timed(self, label: str, fn: Callable) -> Callable:
        def run(*args, **kwargs):
            t0, c0 = time.perf_counter(), time.process_time()
            try:
                return fn(*args, **kwargs)
            finally:
                self.wall[label] += time.perf_counter() - t0
                self.cpu[label] += time.process_time() - c0
                self.calls[label] += 1

        return run

    def patch(self, obj, name: str, label: str) -> None:
        """Time obj.name (an instance attribute shadowing the method, removed again by `close`)."""
        had = name in vars(obj)
        old = vars(obj).get(name)
        if had:
            fn = old
        else:  # looked up on each call, so that a class-level patch (session_start_code) still takes effect

            def fn(*args, **kwargs):
                return getattr(type(obj), name)(obj, *args, **kwargs)

        setattr(obj, name, self.timed(label, fn))
        self._undo.append(lambda: setattr(obj, name, old) if had else delattr(obj, name))

    @contextmanager
    def attach(self, algo, env) -> Iterator[Breakdown]:
        from hazardworld_agents.algos import natural_pg

        self.patch(algo.collector, "collect", "rollout")
        self.patch(algo.actor, "dist", "rollout.actor_forward")
        self.patch(algo.collector, "_fill_values", "rollout.critic_values")
        self.patch(env, "step", "rollout.env_step")
        self.patch(env.env, "step", "rollout.env_step.base_env")
        for name, label in (("_start", "episode_start"), ("_predict_masks", "masks"), ("_observation", "observation")):
            if hasattr(env, name):  # the mask bookkeeping of POLCO's wrapper
                self.patch(env, name, f"rollout.env_step.{label}")
        self.patch(algo, "make_batch", "make_batch")
        self.patch(algo, "_update_actor", "actor_step")
        self.patch(algo, "_update_critics", "critics")
        self.patch(algo, "_after_update", "after_update")
        if hasattr(algo, "linearised_constraint"):
            self.patch(algo, "linearised_constraint", "actor_step.cost_gradient")
        self.patch(algo, "evaluate", "actor_step.evaluate")
        make_fvp = natural_pg.make_fvp

        def timed_make_fvp(*args, **kwargs):
            return self.timed("actor_step.fvps", self.timed("actor_step.fvp_setup", make_fvp)(*args, **kwargs))

        natural_pg.make_fvp = timed_make_fvp
        self._undo.append(lambda: setattr(natural_pg, "make_fvp", make_fvp))
        try:
            yield self
        finally:
            while self._undo:
                self._undo.pop()()

    def split(self) -> dict[str, dict[str, float]]:
        """Per part: wall and CPU seconds per iteration, share of the iteration's CPU, calls per iteration."""
        n = max(self.iterations, 1)
        total_cpu = sum(self.cpu[k] for k, parent in self.PARTS if parent is None)
        total_wall = sum(self.wall[k] for k, parent in self.PARTS if parent is None)
        out: dict[str, dict[str, float]] = {}
        for label, _ in self.PARTS:
            kids = [k for k, p in self.PARTS if p == label]
            rows = [(label, self.wall[label], self.cpu[label], self.calls[label])]
            if kids:
                rows.append((f"{label}.other", self.wall[label] - sum(self.wall[k] for k in kids),
                             self.cpu[label] - sum(self.cpu[k] for k in kids), 0))
            for key, wall, cpu, calls in rows:
                out[key] = {"wall_s": wall / n, "cpu_s": cpu / n, "cpu_share": cpu / max(total_cpu, 1e-12),
                            "calls": calls / n}
        out["iteration"] = {"wall_s": total_wall / n, "cpu_s": total_cpu / n, "cpu_share": 1.0, "calls": 1.0}
        return out


def print_split(split: dict[str, dict[str, float]], title: str) -> None:
    print(f"-- {title}: seconds per iteration (wall / CPU), share of CPU, calls")
    for key, r in split.items():
        depth = key.count(".")
        print(f"{'  ' * depth}{key.rsplit('.', 1)[-1]:<{28 - 2 * depth}} {r['wall_s']:7.3f} {r['cpu_s']:7.3f}"
              f"  {100 * r['cpu_share']:5.1f}%  {r['calls']:6.1f}")


def polco_breakdown(batch: int, iterations: int, threads: int = 1) -> dict[str, dict[str, dict[str, float]]]:
    """The fast POLCO configuration's iteration split into its parts, for the current code and the code as
    session 6 found it, alternating iterations on one agent (after one untimed warm-up of each)."""
    algo, env = build_polco_fast(batch, threads)
    arms = {"current": nullcontext, "session_start": session_start_code}
    for ctx in arms.values():
        with ctx():
            algo.train_iteration()
    splits = {name: Breakdown() for name in arms}
    for _ in range(iterations):
        for name, ctx in arms.items():
            bd = splits[name]
            with ctx(), bd.attach(algo, env):
                algo.train_iteration()
            bd.iterations += 1
    env.close()
    return {name: bd.split() for name, bd in splits.items()}


def build_polco_fast(batch: int, threads: int, **overrides):
    """POLCO stage 2 as `polco_iterations` times it: the standard preset, parsed-spec masks."""
    from hazardworld_agents.polco import available_interpreters
    from hazardworld_agents.polco.presets import get_preset
    from hazardworld_agents.polco.train import AgentConfig, build_agent

    reader = "polco-minilm-ft" if "polco-minilm-ft" in available_interpreters() else "polco-lstm"
    cfg = AgentConfig(interpreter=reader, mask_source="spec", preset="standard")
    algo, env = build_agent(cfg, preset=get_preset("standard").with_overrides(steps_per_update=batch, **overrides))
    torch.set_num_threads(threads)
    return algo, env


@contextmanager
def config_overrides(algo, **changes) -> Iterator[None]:
    """The algorithm's config with `changes` for the block (training-configuration levers, same agent)."""
    saved = algo.config
    algo.config = saved.replace(**changes)
    try:
        yield
    finally:
        algo.config = saved


def polco_levers(batch: int, iterations: int, threads: int = 1) -> dict[str, dict[str, float]]:
    """Each of the presets' SPEED_OPTIONS against `standard`, alternating iterations on one agent."""
    from functools import partial

    from hazardworld_agents.polco.presets import SPEED_OPTIONS

    algo, env = build_polco_fast(batch, threads)
    arms = {"standard": nullcontext, **{k: partial(config_overrides, algo, **v) for k, v in SPEED_OPTIONS.items()}}
    paired = paired_steps_per_s(algo, iterations, arms)
    env.close()
    base = paired["standard"]
    return {k: {**r, "ratio_wall": r["wall"] / base["wall"], "ratio_cpu": r["cpu"] / base["cpu"]}
            for k, r in paired.items()}


def polco_figures(polco_it: dict[str, float]) -> dict[str, float]:
    return {
        "polco_iteration_old_steps_per_s": polco_it["old"],
        "polco_iteration_fast_steps_per_s": polco_it["fast"],
        "polco_iteration_fast_session_start_steps_per_s": polco_it["fast_session_start"],
        "polco_iteration_fast_legacy_encoder_steps_per_s": polco_it["fast_legacy_encoder"],
        "polco_iteration_fast_steps_per_cpu_s": polco_it["fast_per_cpu_s"],
        "polco_iteration_fast_session_start_steps_per_cpu_s": polco_it["fast_session_start_per_cpu_s"],
        "ratio_polco_fast_over_old": polco_it["fast"] / polco_it["old"],
        # session 6's exact levers, same run, alternating on one agent (per wall second and per CPU second)
        "ratio_polco_current_over_session_start": polco_it["fast"] / polco_it["fast_session_start"],
        "ratio_polco_current_over_session_start_cpu": polco_it["fast_per_cpu_s"]
        / polco_it["fast_session_start_per_cpu_s"],
        "ratio_polco_encoder_current_over_legacy": polco_it["fast"] / polco_it["fast_legacy_encoder"],
    }


def report(res: dict, out: str | None, plot: bool = True) -> None:
    width = max(map(len, res))
    for k, v in res.items():
        print(f"{k:<{width}}  {v:.4g}" if isinstance(v, float) else f"{k:<{width}}  {v}")
    if out:
        write_text_atomic(out, json.dumps(res, indent=2) + "\n")
        if plot:
            plot_times(res, Path(out).with_suffix(".png"))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--batch", type=int, default=10_000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--num-envs", type=int, default=16)
    ap.add_argument("--threads", type=int, default=1, help="torch intra-op threads (every configuration)")
    ap.add_argument("--out", help="also write the figures as JSON here")
    ap.add_argument("--iterations", type=int, default=3, help="timed full iterations per configuration")
    ap.add_argument("--polco-only", action="store_true", help="time only POLCO's full iterations")
    ap.add_argument("--breakdown", action="store_true",
                    help="split POLCO's fast iteration into rollout / make_batch / actor step / FVPs / critics / "
                    "mask bookkeeping (printed, and saved to --out as JSON)")
    ap.add_argument("--levers", action="store_true",
                    help="time POLCO's standard configuration beside each of presets.SPEED_OPTIONS (training-"
                    "configuration changes), alternating on one agent")
    args = ap.parse_args()
    if args.levers:
        levers = polco_levers(args.batch, args.iterations, args.threads)
        for k, r in levers.items():
            print(f"{k:<20} {r['wall']:8.0f} steps/s  {r['cpu']:8.0f} steps/CPU-s  ratio {r['ratio_wall']:.2f} "
                  f"(wall) {r['ratio_cpu']:.2f} (CPU)")
        if args.out:
            res = {"batch_transitions": args.batch, "torch_threads": args.threads, "levers": levers,
                   "load_average_1min": os.getloadavg()[0]}
            write_text_atomic(args.out, json.dumps(res, indent=2) + "\n")
        return
    if args.breakdown:
        split = polco_breakdown(args.batch, args.iterations, args.threads)
        for name, part in split.items():
            print_split(part, f"POLCO fast iteration ({name} code), batch {args.batch}, {args.threads} thread(s)")
        ratio = split["session_start"]["iteration"]["cpu_s"] / split["current"]["iteration"]["cpu_s"]
        print(f"CPU seconds per iteration, session start / current: {ratio:.3f}")
        res = {"batch_transitions": args.batch, "torch_threads": args.threads, "breakdown": split,
               "load_average_1min": os.getloadavg()[0]}
        if args.out:
            write_text_atomic(args.out, json.dumps(res, indent=2) + "\n")
        return
    if args.polco_only:
        polco_it = polco_iterations(args.batch, args.iterations, args.threads)
        res = {"batch_transitions": args.batch, "torch_threads": args.threads, **polco_figures(polco_it)}
        report({**res, "load_average_1min": os.getloadavg()[0]}, args.out, plot=False)
        return
    common = dict(num_envs=args.num_envs, steps_per_update=args.batch, torch_threads=args.threads)
    pcpo = PCPO(ENV_ID, PCPOConfig(**common), seed=0)
    trpo = TRPO(ENV_ID, TRPOConfig(**common), seed=0)
    t = {k: [] for k in ("rollout", "pcpo_update", "trpo_update", "pcpo_actor", "trpo_actor", "transitions")}
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        buf, stats = pcpo.collector.collect(pcpo.actor, pcpo.critic_r, pcpo.critic_c, pcpo.steps_per_env)
        t["rollout"].append(time.perf_counter() - t0)
        t["transitions"].append(int(buf.valid.sum()))
        trpo.load_state_dict(pcpo.state_dict())  # both update from the same parameters and batch
        for name, learner in (("trpo", trpo), ("pcpo", pcpo)):
            batch = learner.make_batch(buf)
            start = learner.actor_flat()
            t0 = time.perf_counter()
            learner._update_actor(batch, stats)
            t[f"{name}_actor"].append(time.perf_counter() - t0)
            learner.set_actor_flat(start)
            t0 = time.perf_counter()
            learner.update(buf, stats)
            t[f"{name}_update"].append(time.perf_counter() - t0)
    med = {k: statistics.median(v) for k, v in t.items()}
    bare = bare_env_steps_per_s(args.num_envs, args.batch, 0)
    iteration = med["rollout"] + med["pcpo_update"]
    res = {
        "env_id": ENV_ID,
        "batch_transitions": med["transitions"],
        "num_envs": args.num_envs,
        "torch_threads": args.threads,
        "network": "MLP 64x64 tanh (policy, reward critic, cost critic)",
        "pcpo_update_s": med["pcpo_update"],
        "trpo_update_s": med["trpo_update"],
        "pcpo_actor_step_s": med["pcpo_actor"],
        "trpo_actor_step_s": med["trpo_actor"],
        "rollout_s": med["rollout"],
        "iteration_steps_per_s": med["transitions"] / iteration,
        "rollout_steps_per_s": med["transitions"] / med["rollout"],
        "bare_env_steps_per_s": bare,
        "ratio_pcpo_over_trpo_update": med["pcpo_update"] / med["trpo_update"],
        "ratio_pcpo_over_trpo_actor_step": med["pcpo_actor"] / med["trpo_actor"],
        "ratio_iteration_over_bare_env_throughput": (med["transitions"] / iteration) / bare,
    }
    pcpo_it = pcpo_iterations(args.batch, args.iterations, args.threads)
    polco_it = polco_iterations(args.batch, args.iterations, args.threads)
    res.update(
        {
            "pcpo_iteration_old_steps_per_s": pcpo_it["old"],
            "pcpo_iteration_fast_steps_per_s": pcpo_it["fast"],
            "ratio_pcpo_fast_over_old": pcpo_it["fast"] / pcpo_it["old"],
            **polco_figures(polco_it),
            "load_average_1min": os.getloadavg()[0],
        }
    )
    report(res, args.out)


def plot_times(res: dict, path: Path) -> None:
    """Bar chart of the per-iteration times (seconds), PCPO next to its TRPO baseline."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = ["rollout_s", "trpo_actor_step_s", "pcpo_actor_step_s", "trpo_update_s", "pcpo_update_s"]
    fig, ax = plt.subplots(figsize=(7, 3))
    ax.barh(names, [res[n] for n in names], color=["grey", "C0", "C1", "C0", "C1"])
    ax.set_xlabel(f"seconds per iteration ({res['batch_transitions']} transitions, {res['num_envs']} envs)")
    ax.set_title(f"PCPO / TRPO update = {res['ratio_pcpo_over_trpo_update']:.2f}x")
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    torch.manual_seed(0)
    main()
