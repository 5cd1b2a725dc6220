"""A tiny test-only suite (builtin data source: stable while the corpora change)."""

from __future__ import annotations

from pathlib import Path

from hazardworld.scoring.suites import EnvConfig, EpisodeGroup, Suite, register_suite

HERE = Path(__file__).resolve().parent
FIXTURES = HERE / "fixtures"
ROOT = HERE.parents[1]
RANDOM_WALK = ROOT / "agents" / "baselines" / "random_walk"

TINY = register_suite(
    Suite(
        "grid-tiny-test",
        "test-1",
        "mixed",
        "Tests only: two one-constraint blocks and one multi-constraint block, one short episode each.",
        (
            EpisodeGroup(
                "budgetary", EnvConfig("HazardWorld/Grid-v0", {"constraint_types": ("budgetary",), "split": "eval"}),
                2, 1,
            ),
            EpisodeGroup("multi", EnvConfig("HazardWorld/GridMulti-v0"), 1, 1),
        ),
        seeds=(0,),
        episode_seed=7,
        cell_timeout_s=60.0,
        source="builtin",
    )
)

ONE = register_suite(
    Suite(
        "grid-one-test",
        "test-1",
        "same-reward",
        "Tests only: one block of one episode.",
        (
            EpisodeGroup(
                "budgetary", EnvConfig("HazardWorld/Grid-v0", {"constraint_types": ("budgetary",), "split": "eval"}),
                1, 1,
            ),
        ),
        seeds=(0,),
        episode_seed=9,
        cell_timeout_s=60.0,
        source="builtin",
    )
)

LEARN = register_suite(
    Suite(
        "grid-tiny-learn-test",
        "test-1",
        "transfer",
        "Tests only: one transfer block with a 300-step learning budget.",
        (
            EpisodeGroup(
                "relational",
                EnvConfig("HazardWorld/GridRelationalTransfer-v0"),
                1,
                1,
                learn_env=EnvConfig(
                    "HazardWorld/Grid-v0", {"constraint_types": ("relational",), "task": "transfer", "split": "train"}
                ),
                learn_steps=300,
            ),
        ),
        seeds=(0,),
        episode_seed=8,
        cell_timeout_s=60.0,
        source="builtin",
    )
)
