"""The MuJoCo suites' workers run MKL in its COMPATIBLE branch (issue 17) and each cell records the branch.

MKL picks its float kernels by the CPU, so without the pin a seed's learning (the ant's above all) gives other
cells on another machine. The suite names the branch, the worker pins it before the agent is imported, and the
cell's provenance says which branch was in force. A suite that names none runs its workers as before.
"""

from __future__ import annotations

import json

import pytest
from scoring_tiny import FIXTURES

from hazardworld.scoring import score
from hazardworld.scoring.db import ResultsDB
from hazardworld.scoring.manifest import load_manifest
from hazardworld.scoring.provenance import REPRODUCIBLE_MKL_BRANCH, mkl_branch
from hazardworld.scoring.runner import build_job
from hazardworld.scoring.suites import (
    SUITES,
    EnvConfig,
    EpisodeGroup,
    Suite,
    register_suite,
    resolve_blocks,
    source_named,
)

PC = "HazardWorld/PointCircle-v0"
PINNED = {"mujoco-pcpo-quick", "mujoco-pcpo", "robot-transfer"}  # MuJoCo, and the agent learns in the cell


def _suite(name: str, branch: str | None) -> Suite:
    group = EpisodeGroup("point-circle", EnvConfig(PC), 1, 1, learn_env=EnvConfig(PC), learn_steps=100)
    return register_suite(Suite(name, "test-1", "same-reward", "Tests only: 100 learning steps, one episode.",
                                (group,), seeds=(0,), episode_seed=7, cell_timeout_s=120.0, mkl_branch=branch))


PINNED_TINY = _suite("mujoco-mkl-test", REPRODUCIBLE_MKL_BRANCH)
UNPINNED_TINY = _suite("mujoco-mkl-unpinned-test", None)


def test_the_mujoco_suites_that_learn_pin_mkl_and_no_other_suite_does():
    registered = {name: s.mkl_branch for name, s in SUITES.items() if not name.endswith("-test")}
    assert {name for name, branch in registered.items() if branch} == PINNED
    assert {registered[name] for name in PINNED} == {REPRODUCIBLE_MKL_BRANCH}
    with pytest.raises(ValueError, match="mkl_branch must be None or a branch name"):
        _suite("mujoco-mkl-bad-test", "")


def test_a_job_carries_the_branch_only_where_the_suite_names_one():
    folder = FIXTURES / "torch_learner"
    source = source_named(PINNED_TINY.source)
    block = resolve_blocks(PINNED_TINY, source)[0]
    plain = build_job(folder, load_manifest(folder), block, 0, source)
    assert "mkl_branch" not in plain  # the unpinned suites' jobs are what they were
    pinned = build_job(folder, load_manifest(folder), block, 0, source, mkl_branch=PINNED_TINY.mkl_branch)
    assert pinned == {**plain, "mkl_branch": REPRODUCIBLE_MKL_BRANCH}


def _cell_provenance(db, summary) -> dict:
    assert summary["complete"], summary["failures"]
    with ResultsDB(db) as store:
        (cell,) = store.cells(summary["run_id"])
    assert cell["learn_steps"] == 100
    return cell["provenance"]


def test_a_mujoco_cell_learns_in_the_compatible_branch_and_records_it(tmp_path, monkeypatch):
    pytest.importorskip("torch")  # loaded here, so that mkl_branch() can tell whether this torch has MKL
    if mkl_branch() is None:
        pytest.skip("this torch has no MKL (not an x86 build): nothing to pin")
    monkeypatch.delenv("MKL_CBWR", raising=False)  # an explicit setting would win over the suite's
    db = tmp_path / "results.db"
    agent = FIXTURES / "torch_learner"
    pinned = _cell_provenance(db, score(agent, PINNED_TINY, db=db, progress=False))
    assert pinned["mkl_branch"] == REPRODUCIBLE_MKL_BRANCH
    unpinned = _cell_provenance(db, score(agent, UNPINNED_TINY, db=db, progress=False))
    assert unpinned["mkl_branch"] == "none"  # MKL's own per-CPU kernels, as before the pin
    assert json.loads(json.dumps(pinned)) == pinned  # plain JSON in the database
