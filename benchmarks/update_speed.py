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
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time
from collections.abc import Iterator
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


@contextmanager
def legacy_polco_encoder() -> Iterator[None]:
    from hazardworld_agents.polco.policy import PolcoEncoder

    current = PolcoEncoder.forward
    PolcoEncoder.forward = legacy_polco_forward
    try:
        yield
    finally:
        PolcoEncoder.forward = current


def paired_steps_per_s(algo, iterations: int) -> tuple[float, float]:
    """(current, legacy encoder) env steps/s of full iterations of one agent, the two alternating."""
    for ctx in (nullcontext, legacy_polco_encoder):  # warm-up of both
        with ctx():
            algo.train_iteration()
    spent = {nullcontext: [0.0, 0], legacy_polco_encoder: [0.0, 0]}
    for _ in range(iterations):
        for ctx, acc in spent.items():
            with ctx():
                t0, n0 = time.perf_counter(), algo.collector.env_steps
                algo.train_iteration()
                acc[0] += time.perf_counter() - t0
                acc[1] += algo.collector.env_steps - n0
    return tuple(n / t for t, n in spent.values())


def polco_iterations(batch: int, iterations: int, threads: int = 1) -> dict[str, float]:
    from hazardworld_agents.polco import available_interpreters
    from hazardworld_agents.polco.presets import get_preset
    from hazardworld_agents.polco.train import AgentConfig, build_agent

    out = {}
    fast_reader = "polco-minilm-ft" if "polco-minilm-ft" in available_interpreters() else "polco-lstm"
    runs = (
        ("old", AgentConfig(interpreter="polco-lstm", preset="quick"), {**OLD, "critic_epochs": 5}),
        ("fast", AgentConfig(interpreter=fast_reader, mask_source="spec", preset="standard"), FAST),
    )
    for name, cfg, kw in runs:
        preset = get_preset(cfg.preset).with_overrides(steps_per_update=batch, **kw)
        algo, env = build_agent(cfg, preset=preset)
        torch.set_num_threads(threads)  # the presets keep the algorithms' default of one thread
        if name == "fast":
            out["fast"], out["fast_legacy_encoder"] = paired_steps_per_s(algo, iterations)
        else:
            out[name] = iteration_steps_per_s(algo, iterations)
        env.close()
    return out


def polco_figures(polco_it: dict[str, float]) -> dict[str, float]:
    return {
        "polco_iteration_old_steps_per_s": polco_it["old"],
        "polco_iteration_fast_steps_per_s": polco_it["fast"],
        "polco_iteration_fast_legacy_encoder_steps_per_s": polco_it["fast_legacy_encoder"],
        "ratio_polco_fast_over_old": polco_it["fast"] / polco_it["old"],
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
    args = ap.parse_args()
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
