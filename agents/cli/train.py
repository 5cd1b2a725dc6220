"""`hazardworld train`: train a reference safe-RL algorithm into a run folder."""

from __future__ import annotations

import argparse
import re

# the grid agents with presets (agents.polco.train.AGENTS)
POLCO_AGENTS = ("polco", "cf-pcpo", "cf-trpo", "cf-ppo-lag", "ppo-lag-blind")
# the robot agents with presets (agents.polco.robot_train.ROBOT_AGENTS)
ROBOT_AGENTS = ("polco-robot", "cf-cpo-robot", "cf-trpo-robot")
# the environment modules whose trajectories are chaotic in the last bit of an action (MuJoCo bodies)
MUJOCO_ENV_MODULES = ("hazardworld.envs.robot.", "hazardworld.envs.mujoco.")


def pins_mkl(algo: str | None, env_id: str | None) -> bool:
    """Whether this training run steps MuJoCo: then MKL's per-CPU kernels would change its trajectories across
    machines (agents/RESULTS-space.md, "Ant determinism"), so the run computes in MKL's COMPATIBLE branch."""
    if algo in ROBOT_AGENTS:
        return True
    if algo in POLCO_AGENTS or env_id is None:
        return False
    from hazardworld_agents.core.rollout import env_spec

    spec = env_spec(env_id)  # an unknown id fails here, naming it
    return isinstance(spec.entry_point, str) and spec.entry_point.startswith(MUJOCO_ENV_MODULES)


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "train",
        help="train TRPO / CPO / PCPO / PDO / FPO / PPO(-Lag) on an environment id",
        description="Train an algorithm; writes config.json, progress.csv, plots/, checkpoint.pt, summary.json.",
    )
    p.add_argument("algo", nargs="?", help="algorithm name (see --list)")
    p.add_argument("--list", action="store_true", help="list the registered algorithms and exit")
    p.add_argument("--env", help="environment id, e.g. HazardWorld/GridBudgetary-v0")
    p.add_argument("--steps", type=int, default=100_000, help="environment transitions to train for (default 100000)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--config", help="TOML file of config keys (flat); unknown keys are an error")
    p.add_argument("--out", help="run folder (default runs/ALGO_ENV_sSEED)")
    # POLCO and its baselines (agents.polco.train): `hazardworld train polco|cf-pcpo|... --preset quick`
    p.add_argument("--preset", help=f"{' / '.join(POLCO_AGENTS)}: quick, standard or paper; "
                        f"{' / '.join(ROBOT_AGENTS)}: quick, paper or smoke (default quick)")
    p.add_argument("--interpreter",
                   help="polco only: interpreter name (default polco-lstm; polco-robot: polco-minilm-ft)")
    p.add_argument("--mask-source", dest="mask_source", choices=("interpreter", "oracle", "spec"),
                   help="polco only: M_C from the interpreter's mask heads (default), the true masks, or the "
                        "parsed spec by the ledger's rules")
    p.set_defaults(func=run)



def run(args: argparse.Namespace) -> int:
    from hazardworld_agents.algos.registry import algorithm_names, get_algorithm

    if args.list:
        for name in algorithm_names():
            cls = get_algorithm(name)
            print(f"{name:<10} {cls.__name__:<8} {(cls.__doc__ or '').strip().splitlines()[0] if cls.__doc__ else ''}")
        return 0
    if pins_mkl(args.algo, getattr(args, "env", None)):
        from hazardworld_agents.core.numerics import pin_mkl_branch

        pin_mkl_branch()  # before any tensor work: MKL reads it at its first call; an explicit MKL_CBWR wins
    if args.algo in POLCO_AGENTS:
        from hazardworld_agents.polco.train import run_cli

        return run_cli(args)
    if args.algo in ROBOT_AGENTS:
        from hazardworld_agents.polco.robot_train import run_cli as run_robot_cli

        return run_robot_cli(args)
    if args.algo is None:
        raise ValueError(f"name an algorithm; valid: {', '.join(algorithm_names())}")
    get_algorithm(args.algo)  # unknown names fail here, listing the valid ones
    if args.env is None:
        raise ValueError("--env ID is required (see `hazardworld envs`)")
    if args.steps < 1:
        raise ValueError(f"--steps must be >= 1, got {args.steps}")
    out = args.out or f"runs/{args.algo}_{re.sub(r'[^A-Za-z0-9.-]+', '-', args.env)}_s{args.seed}"

    from tqdm import tqdm

    from hazardworld_agents.algos.run import run_training

    with tqdm(total=args.steps, unit="step", desc=f"{args.algo} {args.env}") as bar:

        def on_update(row: dict[str, float]) -> None:
            bar.update(min(int(row["env_steps"]), args.steps) - bar.n)
            bar.set_postfix(J_R=f"{row['J_R']:.2f}", J_C=f"{row['J_C_true']:.2f}")

        folder = run_training(
            args.algo, args.env, args.steps, out, seed=args.seed, config_file=args.config, on_update=on_update
        )
    print(f"run folder: {folder}")
    return 0
