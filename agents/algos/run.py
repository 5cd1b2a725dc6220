"""Train one algorithm on one environment id into a run folder (what `hazardworld train` calls)."""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from hazardworld_agents.algos.registry import get_algorithm
from hazardworld_agents.core.numerics import numeric_platform
from hazardworld_agents.core.run import RunFolder


def build_config(algo: str, config_file: str | Path | None = None, overrides: Mapping[str, Any] | None = None):
    """The algorithm's typed config from its defaults, then a TOML file, then explicit overrides."""
    cls = get_algorithm(algo)
    if config_file is not None:
        return cls.config_cls.from_toml(config_file, overrides)
    return cls.config_cls.from_dict(dict(overrides or {}))


def run_training(
    algo: str,
    env_id: str,
    steps: int,
    out: str | Path,
    *,
    seed: int = 0,
    config_file: str | Path | None = None,
    overrides: Mapping[str, Any] | None = None,
    on_update: Callable[[dict[str, float]], None] | None = None,
) -> Path:
    """Write config.json first (so a crashed run still says what it was), then progress.csv per update, then
    checkpoint.pt, plots/learning_curves.png and summary.json. Returns the run folder."""
    cls = get_algorithm(algo)
    config = build_config(algo, config_file, overrides)
    learner = cls(env_id, config, seed=seed)
    run = RunFolder(out)
    run.write_config({"algo": algo, "env_id": env_id, "steps": steps, "seed": seed, "config": config.to_dict(),
                      "numerics": numeric_platform()})
    t0 = time.perf_counter()
    try:
        rows = learner.learn(steps, log=run.log, callback=on_update)
    finally:
        run.close()
        learner.close()
    run.save_checkpoint(learner.state_dict())
    run.plot(rows, f"{algo} on {env_id}", config.cost_limit)
    last = rows[-1]
    run.write_summary(
        {
            "algo": algo,
            "env_id": env_id,
            "seed": seed,
            "updates": len(rows),
            "env_steps": int(last["env_steps"]),
            "wall_time_s": time.perf_counter() - t0,
            "cost_limit": config.cost_limit,
            "final": {k: (v if math.isfinite(v) else None) for k, v in last.items() if isinstance(v, float | int)},
            "cumulative_cost": last["cumulative_cost"],
        }
    )
    return Path(out)
