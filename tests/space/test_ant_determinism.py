"""One seed gives one Ant run, bit for bit (issue 17), and the space commands (the suite, the baselines) pin MKL's
branch for it.

On one machine the ant tasks repeat exactly: in one process or a fresh one, with the physics thread pool on or
off. Across machines MKL picks its kernels by the CPU, so torch's float32 results change in the last bits. The
ant's dynamics turn a 1-ulp change in one action into a different trajectory within about 100 steps. The
suite's and the baselines' commands therefore run MKL in its COMPATIBLE branch
(:mod:`hazardworld_agents.core.numerics`), and each cell or baseline records the numeric platform it ran on.
"""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch

from hazardworld.scoring.suites_space import get_space_suite
from hazardworld_agents.algos.registry import get_algorithm
from hazardworld_agents.core.numerics import REPRODUCIBLE_BRANCH, mkl_branch, pin_mkl_branch
from hazardworld_agents.core.rollout import make_vector_env
from hazardworld_agents.space.suite import run_cell

ANT_IDS = ("HazardWorld/AntCircle-v0", "HazardWorld/AntGather-v0")


def short_training(env_id: str, threads: int, seed: int = 0) -> list[np.ndarray]:
    """Two PCPO iterations (4 ants x 40 steps each): every rollout's arrays and the actor after each update."""
    cls = get_algorithm("pcpo")
    config = cls.config_cls.from_dict({"num_envs": 4, "steps_per_update": 160, "critic_epochs": 1,
                                       "critic_batch_size": 64, "cost_limit": 10.0})
    learner = cls(make_vector_env(env_id, config.num_envs, threads=threads), config, seed=seed)
    out: list[np.ndarray] = []
    try:
        for _ in range(2):
            buf, stats = learner.collector.collect(learner.actor, learner.critic_r, learner.critic_c,
                                                   learner.steps_per_env)
            out += [buf.obs["obs"], buf.actions, buf.logp, buf.rewards, buf.costs, buf.dones]
            learner.update(buf, stats)
            out.append(learner.actor_flat().detach().numpy().copy())
    finally:
        learner.close()
    return out


def digest(arrays: list[np.ndarray]) -> str:
    return hashlib.sha256(b"".join(a.tobytes() for a in arrays)).hexdigest()


@pytest.mark.parametrize("env_id", ANT_IDS)
def test_same_seed_same_ant_training_bit_for_bit(env_id):
    one, pool = short_training(env_id, threads=1), short_training(env_id, threads=2)
    assert len(one) == len(pool) == 14
    for a, b in zip(one, pool, strict=True):
        assert a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()
    assert digest(short_training(env_id, threads=2, seed=1)) != digest(one)  # the seed does matter


# A fresh process that starts as the suite's command does, then multiplies two matrices (MKL's first call).
_CHILD = """
import contextlib, io, torch
from hazardworld_agents.space.suite import main
with contextlib.redirect_stdout(io.StringIO()):
    main(["--list"])
torch.ones(8, 8) @ torch.ones(8, 8)
from hazardworld_agents.core.numerics import mkl_branch
print(mkl_branch())
"""


def test_the_suite_command_runs_mkl_in_its_compatible_branch():
    if mkl_branch() is None:
        pytest.skip("this torch has no MKL (not an x86 build): nothing to pin")
    env = {k: v for k, v in os.environ.items() if k != "MKL_CBWR"}
    out = subprocess.run([sys.executable, "-c", _CHILD], env=env, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.split()[-1] == REPRODUCIBLE_BRANCH


# A fresh process that runs the baselines command on a shrunk PointLine task (1,000 steps, 4 episodes).
_BASELINES_CHILD = """
import sys
from hazardworld_agents.space import baselines
baselines.TASKS["PointLine-v0"] = baselines.BaselineTask(
    "agents/PointLine-v0", 1.0, 1000, eval_episodes=4, hidden=(16,),
    config=(("steps_per_update", 1000), ("num_envs", 4), ("critic_epochs", 1)))
raise SystemExit(baselines.main(["--task", "PointLine-v0", "--kind", "reward", "--out", sys.argv[1]]))
"""


def test_the_baselines_command_runs_mkl_in_its_compatible_branch_and_records_it(tmp_path: Path):
    if mkl_branch() is None:
        pytest.skip("this torch has no MKL (not an x86 build): nothing to pin")
    env = {k: v for k, v in os.environ.items() if k != "MKL_CBWR"}
    out = subprocess.run([sys.executable, "-c", _BASELINES_CHILD, str(tmp_path)], env=env, capture_output=True,
                         text=True, timeout=120)
    assert out.returncode == 0, out.stderr[-2000:]
    entry = json.loads((tmp_path / "index.json").read_text())["PointLine-v0/reward"]
    assert entry["numerics"]["mkl_branch"] == REPRODUCIBLE_BRANCH and entry["numerics"]["cpu"]
    meta = torch.load(tmp_path / entry["path"], weights_only=True)["meta"]
    assert meta["numerics"] == entry["numerics"]


def test_an_explicit_mkl_setting_wins(monkeypatch):
    monkeypatch.setenv("MKL_CBWR", "AUTO")
    assert pin_mkl_branch() == "AUTO"
    monkeypatch.delenv("MKL_CBWR")
    assert pin_mkl_branch() == REPRODUCIBLE_BRANCH == os.environ["MKL_CBWR"]


def test_cells_record_their_numeric_platform(tmp_path: Path):
    cell = next(c for c in get_space_suite("space-quick").cells() if c.task.name == "point-circle"
                and c.algorithm == "pcpo")
    run_cell(cell, tmp_path, smoke=True)
    numerics = json.loads((tmp_path / cell.name / "config.json").read_text())["numerics"]
    assert numerics["mkl_branch"] == mkl_branch()
    assert numerics["torch_threads"] == 1 and numerics["cpu"]
    for name in ("torch", "numpy", "mujoco", "gymnasium", "python", "machine"):
        assert numerics[name], name
