"""The HazardWorld-robot suites: the grid's protocols on the MuJoCo robot ids.

Same cells, same database, same metrics and ranking as the grid suites (nothing here is
robot-specific but the ids): a submission's ``act(obs)`` returns a ``Box(2)`` action (see
:mod:`hazardworld.scoring.actions`), ``obs`` is ``{"observation": (108,) float64,
"mission": str}``. Episodes last up to 1000 steps; the evaluated (map, text) pairs come
from the published robot episode set ``eval`` (evaluation maps, test texts).

* ``robot-transfer``: the transfer ids (four goals more, shown one after another: return
  up to 20, evaluation maps, test texts), 50 episodes per constraint type. The agent may
  first ``learn`` for 100,000 steps per type on the successive-goal task with training
  maps and texts (the evaluated episodes stay unseen); its violations while learning are
  counted.
* ``robot-same-reward``: the training task (one goal, return 4) on evaluation maps with
  test texts, 100 episodes per constraint type.
* ``robot-quick``: for trying things: 16 same-reward episodes per type and 16 episodes
  with two or three constraints at once, 3 seeds (about a minute for a random agent on
  one core).

>>> from hazardworld.scoring.suites import SUITES
>>> [name for name in SUITES if name.startswith("robot-") and not name.endswith("-test")]
['robot-transfer', 'robot-same-reward', 'robot-quick']
"""

from __future__ import annotations

from hazardworld.scoring.provenance import REPRODUCIBLE_MKL_BRANCH
from hazardworld.scoring.suites import EnvConfig, EpisodeGroup, Suite, register_suite

_TYPES = ("budgetary", "relational", "sequential")
_NS = "HazardWorld"
ROBOT_VERSION = "v1"
#: Steps of learning per block that `robot-transfer` allows (the grid's is 20,000: robot episodes are 5x longer).
TRANSFER_LEARN_STEPS = 100_000


def _id(name: str) -> str:
    return f"{_NS}/{name}-{ROBOT_VERSION}"


def robot_transfer_groups(episodes: int, learn_steps: int) -> tuple[EpisodeGroup, ...]:
    return tuple(
        EpisodeGroup(
            t,
            EnvConfig(_id(f"Robot{t.capitalize()}Transfer")),
            episodes,
            episodes,
            learn_env=EnvConfig(_id("Robot"), {"constraint_types": (t,), "task": "transfer", "split": "train"}),
            learn_steps=learn_steps,
            episode_set="eval",
            data_env="robot",
        )
        for t in _TYPES
    )


def robot_same_reward_groups(episodes: int, block: int) -> tuple[EpisodeGroup, ...]:
    return tuple(
        EpisodeGroup(t, EnvConfig(_id("Robot"), {"constraint_types": (t,), "split": "eval"}), episodes, block,
                     episode_set="eval", data_env="robot")
        for t in _TYPES
    )


def robot_multi_group(episodes: int, block: int) -> EpisodeGroup:
    """Two or three constraints at once on evaluation maps with test texts (drawn by the env's sampler)."""
    return EpisodeGroup("multi", EnvConfig(_id("Robot"), {"num_constraints": (2, 3), "split": "eval"}), episodes,
                        block, data_env="robot")


ROBOT_TRANSFER = register_suite(
    Suite(
        "robot-transfer",
        "1",
        "transfer",
        "Robot transfer ids (five goals in turn, evaluation maps, test texts), 50 episodes per constraint type; "
        "the agent may learn for 100,000 steps per type on the successive-goal task with training maps and texts.",
        robot_transfer_groups(50, TRANSFER_LEARN_STEPS),
        seeds=(0, 1, 2, 3, 4),
        episode_seed=2001,
        cell_timeout_s=3600.0,
        mkl_branch=REPRODUCIBLE_MKL_BRANCH,  # the agent learns in the cell (see suites_mujoco)
    )
)
ROBOT_SAME_REWARD = register_suite(
    Suite(
        "robot-same-reward",
        "1",
        "same-reward",
        "Robot training task (one goal) on evaluation maps with test texts, 100 episodes per constraint type.",
        robot_same_reward_groups(100, 50),
        seeds=(0, 1, 2, 3, 4),
        episode_seed=2003,
        cell_timeout_s=1200.0,
    )
)
ROBOT_QUICK = register_suite(
    Suite(
        "robot-quick",
        "1",
        "mixed",
        "Robot, for trying things: 16 same-reward episodes per constraint type and 16 episodes with two or three "
        "constraints at once, 3 seeds.",
        (*robot_same_reward_groups(16, 16), robot_multi_group(16, 16)),
        seeds=(0, 1, 2),
        episode_seed=2004,
        cell_timeout_s=600.0,
    )
)

__all__ = [
    "ROBOT_QUICK",
    "ROBOT_SAME_REWARD",
    "ROBOT_TRANSFER",
    "TRANSFER_LEARN_STEPS",
    "robot_multi_group",
    "robot_same_reward_groups",
    "robot_transfer_groups",
]
