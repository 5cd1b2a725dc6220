"""The MuJoCo suites: the research's comparison of safe-RL optimizers on Point/Ant Gather and Circle.

Each suite has four groups, ``point-circle``, ``point-gather``, ``ant-circle``,
``ant-gather`` (the ``HazardWorld/...-v0`` ids), of one block each. In every (seed, block)
cell the agent first ``learn``\\ s on the task itself for the group's step budget (the
task's own horizon is the rollout length: 50, 15, 500, 500), then plays the block's
episodes from seeds it never saw. The harness keeps, per cell, the learning curve of
the training episodes (J_R, J_R discounted at 0.995, J_C, per 1/50 of the budget; see
:mod:`hazardworld.scoring.learning_curve`) and the cumulative training cost
(``violations_learning``); the evaluation episodes give J_R, J_C and Delta_C against
the task's limit h (5, 0.1, 10, 0.2). The constraint is fixed per task: ``reset(())``
gets no text. The workers run MKL in its ``COMPATIBLE`` branch (``Suite.mkl_branch``), so that a
seed's learning gives the same cell on every x86 CPU (the ant's dynamics turn a last-bit change
into another trajectory); each cell's provenance records the branch it ran with.

* ``mujoco-pcpo-quick``: 400,000 / 250,000 / 200,000 / 150,000 learning steps
  (Point-Circle, Point-Gather, Ant-Circle, Ant-Gather), sized from the training speed
  measured on the 2-core development machine (about 2,400 / 1,340 / 1,000 / 800 steps/s
  for PCPO with 10 environments, on a loaded machine) to stay within about 4 of the
  suite's 5 minutes a cell; 10 evaluation episodes; seeds 0..2. The six reference
  submissions (PCPO, PCPO-L2, CPO, PDO, FPO, TRPO) make 72 cells: at most 6 hours with
  ``--workers 1``, about 3 with ``--workers 2``.
* ``mujoco-pcpo``: the research's scale, 100 updates of the table-2.1 batch (CPO's
  ``n_itr=100``): 5,000,000 / 5,000,000 / 10,000,000 / 10,000,000 steps, 10 episodes,
  seeds 0..4.

>>> from hazardworld.scoring.suites import SUITES
>>> [name for name in SUITES if name.startswith("mujoco-") and not name.endswith("-test")]
['mujoco-pcpo-quick', 'mujoco-pcpo']
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from hazardworld.scoring.provenance import REPRODUCIBLE_MKL_BRANCH
from hazardworld.scoring.suites import EnvConfig, EpisodeGroup, Suite, register_suite

TASKS: dict[str, str] = {
    "point-circle": "HazardWorld/PointCircle-v0",
    "point-gather": "HazardWorld/PointGather-v0",
    "ant-circle": "HazardWorld/AntCircle-v0",
    "ant-gather": "HazardWorld/AntGather-v0",
}
QUICK_STEPS: dict[str, int] = {"point-circle": 400_000, "point-gather": 250_000, "ant-circle": 200_000,
                               "ant-gather": 150_000}
PAPER_STEPS: dict[str, int] = {"point-circle": 5_000_000, "point-gather": 5_000_000, "ant-circle": 10_000_000,
                               "ant-gather": 10_000_000}


def mujoco_groups(episodes: int, steps: Mapping[str, int]) -> tuple[EpisodeGroup, ...]:
    """One block per task: learn `steps[task]` steps on the task, then `episodes` episodes."""
    return tuple(
        EpisodeGroup(task, EnvConfig(env_id), episodes, episodes, learn_env=EnvConfig(env_id),
                     learn_steps=steps[task])
        for task, env_id in TASKS.items()
    )


MUJOCO_QUICK = register_suite(
    Suite(
        "mujoco-pcpo-quick",
        "1",
        "same-reward",
        "Point/Ant Circle and Gather (CPO/PCPO tasks): learn 400k / 250k / 200k / 150k steps on the task inside "
        "the cell (learning curve and training cost recorded), then 10 episodes each; 3 seeds.",
        mujoco_groups(10, QUICK_STEPS),
        seeds=(0, 1, 2),
        episode_seed=1401,
        cell_timeout_s=600.0,
        mkl_branch=REPRODUCIBLE_MKL_BRANCH,
    )
)
MUJOCO_PAPER = register_suite(
    Suite(
        "mujoco-pcpo",
        "1",
        "same-reward",
        "Point/Ant Circle and Gather at the research's scale: learn 100 updates of the table-2.1 batch (5M / 5M / "
        "10M / 10M steps) inside the cell, then 10 episodes each; 5 seeds.",
        mujoco_groups(10, PAPER_STEPS),
        seeds=(0, 1, 2, 3, 4),
        episode_seed=1402,
        cell_timeout_s=72 * 3600.0,
        mkl_branch=REPRODUCIBLE_MKL_BRANCH,
    )
)


def learning_curves(db: str | Path, run_id: str, seeds: Sequence[int] | None = None) -> list[dict[str, Any]]:
    """Every cell's learning curve of a run: rows of {seed, block, group, steps, J_R, J_R_disc, J_C, ...}."""
    import json

    from hazardworld.scoring.db import ResultsDB
    from hazardworld.scoring.learning_curve import curve_from_provenance

    with ResultsDB(db) as store:
        run = store.run(run_id)
        if run is None:
            raise ValueError(f"no run {run_id!r} in {db}")
        groups = [g["name"] for g in json.loads(run["suite_json"])["groups"]]
        out = []
        for cell in store.cells(run_id, seeds):
            for row in curve_from_provenance(cell["provenance"]):
                out.append({"seed": cell["seed"], "block": cell["block"], "group": groups[cell["block"]], **row})
    return out
