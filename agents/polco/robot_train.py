"""POLCO and the Constraint-Fusion baselines on HazardWorld-robot: build, train, save a run folder.

Agents (on ``HazardWorld/Robot-v1``: one constraint of any type, one goal, training maps and texts):

* ``polco-robot``: the frozen slot parser (``polco-minilm-ft``, robot heads) parses each text;
  the parsed entity (one-hot), h and C_hat - h go to the policy beside the observation
  (:class:`~hazardworld_agents.polco.robot.RobotPolcoEncoder`), and PCPO trains on the predicted
  cost beyond the parsed budget, computed from the parsed spec and the agent's own lidar
  (:class:`~hazardworld_agents.polco.robot.PredictedConstraints`); ``info``'s true cost is never used.
* ``cf-cpo-robot``: Constraint Fusion (observation ++ LSTM(mission)) trained with CPO on the true
  cost beyond each text's budget (:func:`~hazardworld_agents.polco.bookkeeping.true_excess_cost`).
* ``cf-trpo-robot``: the same network trained with TRPO on the reward alone.

The constrained agents keep J_excess <= ``cost_limit`` (0): the episode's cost beyond each
constraint's own budget, as on the grid. A run folder holds config.json, progress.csv,
checkpoint.pt (a state dict, ``weights_only=True``), summary.json, plots/learning_curves.png and,
for POLCO, its own copy of the interpreter (interpreter.pt).
"""

from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass
from functools import partial
from pathlib import Path
from typing import Any

import torch

from hazardworld.io import write_atomic, write_text_atomic
from hazardworld_agents.algos import CPO, PCPO, TRPO, CPOConfig, PCPOConfig, TRPOConfig
from hazardworld_agents.algos.config import reject_unknown_keys
from hazardworld_agents.baselines.constraint_fusion import count_parameters
from hazardworld_agents.baselines.constraint_fusion_robot import RobotFusionEncoder, robot_vocab
from hazardworld_agents.core.numerics import numeric_platform
from hazardworld_agents.core.rollout import make_vector_env
from hazardworld_agents.polco.bookkeeping import true_excess_cost
from hazardworld_agents.polco.presets import Preset
from hazardworld_agents.polco.robot import RobotPolcoEncoder, RobotPolcoObservation
from hazardworld_agents.polco.robot_presets import ROBOT_PRESETS, get_robot_preset
from hazardworld_agents.polco.train import plot_progress, run_updates
from hazardworld_agents.polco.wrapper import predicted_excess_cost

ROBOT_AGENTS: tuple[str, ...] = ("polco-robot", "cf-cpo-robot", "cf-trpo-robot")
ROBOT_TRAIN_ENV = "HazardWorld/Robot-v1"
ALGORITHMS = {"polco-robot": (PCPO, PCPOConfig), "cf-cpo-robot": (CPO, CPOConfig), "cf-trpo-robot": (TRPO, TRPOConfig)}
COST_SIGNALS = {
    "polco-robot": "predicted: the parsed spec's cost on the agent's own lidar, beyond the parsed budget",
    "cf-cpo-robot": "true: info costs beyond info budgets (true_excess_cost)",
    "cf-trpo-robot": "none (reward only; the true cost is logged)",
}


@dataclass(frozen=True)
class RobotAgentConfig:
    agent: str = "polco-robot"
    interpreter: str = "polco-minilm-ft"  # polco-robot only: a shipped name or a .pt file
    use_entity: bool = True
    use_h: bool = True
    use_budget: bool = True
    preset: str = "quick"
    seed: int = 0
    name: str = ""  # display label (default: the agent's name)

    def __post_init__(self) -> None:
        if self.agent not in ROBOT_AGENTS:
            raise ValueError(f"unknown robot agent {self.agent!r}; valid: {', '.join(ROBOT_AGENTS)}")
        get_robot_preset(self.preset)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> RobotAgentConfig:
        reject_unknown_keys(cls, data, "robot agent config keys")
        return cls(**data)

    @property
    def label(self) -> str:
        if self.name:
            return self.name
        off = [n for n, on in (("entity", self.use_entity), ("h_C", self.use_h), ("budget", self.use_budget)) if not on]
        return {"polco-robot": "POLCO-robot", "cf-cpo-robot": "CF-CPO-robot", "cf-trpo-robot": "CF-TRPO-robot"}[
            self.agent] + (" w/o " + ",".join(off) if off else "")


def algo_config(cfg: RobotAgentConfig, preset: Preset):
    """The optimizer's typed config from the preset (TRPO takes the cost keys and ignores them)."""
    return ALGORITHMS[cfg.agent][1].from_dict(preset.algo_kwargs())


def load_robot_parser(name: str):
    """The robot slot parser (``parse`` reads robot texts); a ValueError for a grid-only interpreter."""
    from hazardworld_agents.polco import load_interpreter

    return load_interpreter(name, env="robot")


def build_robot_agent(
    cfg: RobotAgentConfig,
    preset: Preset | None = None,
    env_kwargs: dict[str, Any] | None = None,
    vocab: tuple[str, ...] | None = None,
    parser: Any = None,
):
    """(algorithm, vector env) for `cfg` on the robot's training task (`env_kwargs` change the env)."""
    preset = preset or get_robot_preset(cfg.preset)
    env = make_vector_env(ROBOT_TRAIN_ENV, preset.num_envs, **(env_kwargs or {}))
    if cfg.agent == "polco-robot":
        parser = parser or load_robot_parser(cfg.interpreter)
        env = RobotPolcoObservation(env, parser.parse)
        factory = partial(RobotPolcoEncoder, use_entity=cfg.use_entity, use_h=cfg.use_h, use_budget=cfg.use_budget)
        cost_fn = predicted_excess_cost
    else:
        factory = partial(RobotFusionEncoder, vocab=vocab or robot_vocab())
        cost_fn = true_excess_cost
    algo_cls = ALGORITHMS[cfg.agent][0]
    algo = algo_cls(env, algo_config(cfg, preset), seed=cfg.seed, encoder_factory=factory, cost_fn=cost_fn)
    return algo, env


def interpreter_file(name: str) -> Path:
    from hazardworld_agents.polco import CHECKPOINTS

    path = Path(name) if name.endswith(".pt") else CHECKPOINTS / f"{name}.pt"
    if not path.exists():
        load_robot_parser(name)  # raises the ValueError listing the valid names
    return path


def train_robot(
    cfg: RobotAgentConfig,
    run_dir: str | Path,
    preset: Preset | None = None,
    env_kwargs: dict[str, Any] | None = None,
    progress: bool = True,
    parser: Any = None,
) -> dict[str, Any]:
    """Train `cfg` into `run_dir` (see the module docstring); returns summary.json's content."""
    preset = preset or get_robot_preset(cfg.preset)
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    vocab = robot_vocab() if cfg.agent != "polco-robot" else None
    if cfg.agent == "polco-robot":  # the run keeps its own copy of the frozen interpreter
        source = interpreter_file(cfg.interpreter)
        parser = parser or load_robot_parser(str(source))  # a grid-only interpreter fails here, before writing
        data = source.read_bytes()
        write_atomic(run_dir / "interpreter.pt", lambda fh: fh.write(data), mode="wb")
    algo, env = build_robot_agent(cfg, preset, env_kwargs, vocab, parser)
    config = {"agent": asdict(cfg), "preset": preset.to_dict(), "env": ROBOT_TRAIN_ENV,
              "env_kwargs": dict(env_kwargs or {}), "algorithm": algo.name, "cost_signal": COST_SIGNALS[cfg.agent],
              "vocab": list(vocab) if vocab else None, "parameters": count_parameters(algo.actor),
              "numerics": numeric_platform()}
    write_text_atomic(run_dir / "config.json", json.dumps(config, indent=2))
    start = time.time()
    try:
        rows = run_updates(algo, preset, run_dir, cfg.label, progress)
    finally:
        env.close()
    seconds = time.time() - start
    summary = {"seconds": seconds, "env_steps": algo.collector.env_steps,
               "steps_per_s": algo.collector.env_steps / max(seconds, 1e-9), "final": rows[-1],
               "parameters_actor": count_parameters(algo.actor), "cost_signal": COST_SIGNALS[cfg.agent]}
    write_text_atomic(run_dir / "summary.json", json.dumps(summary, indent=2))
    plot_progress({cfg.label: rows}, run_dir / "plots" / "learning_curves.png", title=f"{cfg.label} on the robot")
    return summary


def load_robot_run(run_dir: str | Path) -> tuple[RobotAgentConfig, Preset, dict[str, Any], dict[str, Any]]:
    """(agent config, preset, config.json, checkpoint state) of a finished robot run folder."""
    run_dir = Path(run_dir)
    if not (run_dir / "config.json").exists() or not (run_dir / "checkpoint.pt").exists():
        raise ValueError(f"{run_dir} is not a finished run folder (needs config.json and checkpoint.pt)")
    config = json.loads((run_dir / "config.json").read_text(encoding="utf-8"))
    cfg = RobotAgentConfig.from_dict(config["agent"])
    preset = Preset.from_dict(config["preset"])
    state = torch.load(run_dir / "checkpoint.pt", map_location="cpu", weights_only=True)
    return cfg, preset, config, state


def run_cli(args: Any) -> int:
    """`hazardworld train polco-robot|cf-cpo-robot|cf-trpo-robot --preset quick [--seed S] [--out DIR]`."""
    preset = getattr(args, "preset", None) or "quick"
    if preset not in ROBOT_PRESETS:
        raise ValueError(f"unknown robot preset {preset!r}; valid: {', '.join(ROBOT_PRESETS)}")
    cfg = RobotAgentConfig(agent=args.algo, interpreter=getattr(args, "interpreter", None) or "polco-minilm-ft",
                           preset=preset, seed=args.seed)
    out = args.out or f"runs/{cfg.agent}_{cfg.preset}_s{cfg.seed}"
    summary = train_robot(cfg, out)
    final = summary["final"]
    print(f"run folder: {out}  ({summary['env_steps']} steps, {summary['seconds']:.0f} s, "
          f"{summary['steps_per_s']:.0f} steps/s; last update J_R {final['J_R']:.2f}, "
          f"true J_C {final['J_C_true']:.2f})")
    return 0
