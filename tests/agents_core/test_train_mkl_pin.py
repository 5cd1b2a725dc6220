"""`hazardworld train` computes MuJoCo runs in MKL's COMPATIBLE branch and records the numerics of every run."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from hazardworld.scoring.provenance import REPRODUCIBLE_MKL_BRANCH, mkl_branch
from hazardworld_agents.cli.train import pins_mkl


@pytest.mark.parametrize(("algo", "env_id", "expected"), [
    ("pcpo", "HazardWorld/PointCircle-v0", True),
    ("cpo", "HazardWorld/AntGather-v0", True),
    ("trpo", "HazardWorld/RobotBudgetary-v1", True),
    ("polco-robot", None, True),
    ("cf-cpo-robot", None, True),
    ("pcpo", "HazardWorld/GridBudgetary-v0", False),
    ("pcpo", "HazardWorld/TrafficGrid-v0", False),
    ("polco", None, False),
])
def test_which_runs_pin(algo, env_id, expected):
    assert pins_mkl(algo, env_id) is expected


def test_an_unknown_env_id_is_named():
    with pytest.raises(ValueError, match="unknown environment id .HazardWorld/Nope-v0."):
        pins_mkl("pcpo", "HazardWorld/Nope-v0")


def _train(tmp_path: Path, env_id: str) -> dict:
    """One tiny `hazardworld train pcpo` in a fresh process (MKL reads its branch once, at its first call)."""
    toml = tmp_path / "tiny.toml"
    toml.write_text("num_envs = 2\nsteps_per_update = 200\nhidden = [16]\ncritic_epochs = 1\n")
    out = tmp_path / env_id.split("/")[1]
    env = {k: v for k, v in os.environ.items() if k != "MKL_CBWR"}
    code = "import sys; from hazardworld.cli.main import main; raise SystemExit(main(sys.argv[1:]))"
    done = subprocess.run([sys.executable, "-c", code, "train", "pcpo", "--env", env_id, "--steps", "200",
                           "--config", str(toml), "--out", str(out)], env=env, capture_output=True, text=True,
                          timeout=240)
    assert done.returncode == 0, done.stderr[-2000:]
    return json.loads((out / "config.json").read_text())["numerics"]


def test_a_mujoco_run_computes_in_the_compatible_branch_and_a_grid_run_is_left_alone(tmp_path: Path):
    if mkl_branch() is None:
        pytest.skip("this torch has no MKL (not an x86 build): nothing to pin")
    point = _train(tmp_path, "HazardWorld/PointCircle-v0")
    assert point["mkl_branch"] == REPRODUCIBLE_MKL_BRANCH and point["cpu"] and point["mujoco"]
    assert _train(tmp_path, "HazardWorld/GridBudgetary-v0")["mkl_branch"] == "none"
