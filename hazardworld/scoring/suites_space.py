"""The ``space`` suite: SPACE against its baselines, learning from constraint-mismatched baseline policies.

Unlike the scoring suites (a submission is run on pinned episodes), this suite is a training protocol, the
research's SPACE experiment: for every task, baseline policy pi_B, algorithm and seed, train from scratch
for the task's step budget and record J_R, J_C, J_D and h_D per update, then compare the final reward and the
constraint violations over training (the cumulative cost). It is plain data here (the benchmark never imports
the reference agents); ``python -m hazardworld_agents.space.suite --preset quick`` runs it.

Tasks (each only while its id is registered with this package; all are as of this version):

* Point / Ant Gather and Circle (MuJoCo): horizons and thresholds h_C are the registered ids' (PCPO's table:
  15 / 50 / 500 / 500 steps, h = 0.1 / 5 / 0.2 / 10); baselines ``cost``, ``reward`` and ``near``.
* Traffic Grid and Bottleneck (SUMO, the ``traffic`` extra): the research's PCPO settings as the traffic
  agents use them (batch 10,000 / 25,000, rollout 400 / 500 steps, delta 1e-4, gamma 0.999, networks (16, 16)
  / (50, 25), h = 0); baselines ``cost``, ``reward``, ``near``.
* Car Racing (Box2D, the ``car-racing`` extra): h = 5 brake onsets, the research's CNN (conv 24 and 12, dense
  32 and 16); baseline ``human`` (behaviour cloning of the synthetic demonstrations) and the cloned driver
  styles ``cost``, ``reward``, ``near``. Every algorithm's step is bounded at KL 0.1 (``max_step_kl``, 10 delta:
  the first policies brake about 250 times an episode, and the closed-form projections took steps of KL 60 to
  9,000 nats) and the Fisher is taken on every 5th frame.

Settings that are not the registered ids' or the traffic agents' (batch sizes of the MuJoCo and Car Racing
tasks, delta, h_D^0, the h_D growth rate, the step budgets) are this suite's own choices: the research's
table 3.1 was not available when it was written, so they are stated here as ours, to be checked against it.

>>> from hazardworld.scoring.suites_space import SPACE_SUITES
>>> sorted(SPACE_SUITES)
['space-paper', 'space-quick']
>>> quick = SPACE_SUITES["space-quick"]
>>> len(quick.cells()), quick.algorithms
(31, ('space', 'f_pcpo', 'd_pcpo', 'pcpo'))
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

ALGORITHMS = ("space", "space_l2", "f_cpo", "f_pcpo", "d_cpo", "d_pcpo", "pcpo")  # pcpo: no baseline at all
KINDS = ("cost", "reward", "near", "human")


@dataclass(frozen=True)
class SpaceTask:
    """One task: the env, its threshold, the training settings and the baselines pi_B to learn from."""

    name: str
    env_id: str
    cost_limit: float
    steps: int  # training transitions per run
    steps_per_update: int
    baselines: tuple[str, ...]
    config: Mapping[str, Any] = field(default_factory=dict)  # more algorithm config keys
    env_kwargs: Mapping[str, Any] = field(default_factory=dict)  # training env keyword arguments
    extra: str = ""  # the optional dependency the env needs ("" none)

    def __post_init__(self) -> None:
        bad = [k for k in self.baselines if k not in KINDS]
        if bad or not self.baselines:
            raise ValueError(f"task {self.name!r}: unknown baseline kinds {bad}; valid: {', '.join(KINDS)}")
        if self.steps < self.steps_per_update or self.steps_per_update < 1:
            raise ValueError(f"task {self.name!r}: need steps >= steps_per_update >= 1")

    def algo_config(self) -> dict[str, Any]:
        return {"cost_limit": self.cost_limit, "steps_per_update": self.steps_per_update, **dict(self.config)}


@dataclass(frozen=True)
class Cell:
    task: SpaceTask
    algorithm: str
    baseline: str | None  # None for pcpo
    seed: int

    @property
    def name(self) -> str:
        return f"{self.task.name}_{self.algorithm}_{self.baseline or 'none'}_s{self.seed}"


@dataclass(frozen=True)
class SpaceSuite:
    name: str
    preset: str
    description: str
    tasks: tuple[SpaceTask, ...]
    algorithms: tuple[str, ...]
    seeds: tuple[int, ...]
    kinds: tuple[str, ...]  # which of each task's baselines to use

    def __post_init__(self) -> None:
        bad = [a for a in self.algorithms if a not in ALGORITHMS]
        if bad:
            raise ValueError(f"suite {self.name!r}: unknown algorithms {bad}; valid: {', '.join(ALGORITHMS)}")

    def cells(self) -> list[Cell]:
        """Every (task, algorithm, baseline, seed); pcpo once per task and seed (it uses no baseline)."""
        out: list[Cell] = []
        for task in self.tasks:
            kinds = [k for k in task.baselines if k in self.kinds]
            for algo in self.algorithms:
                for seed in self.seeds:
                    if algo == "pcpo":
                        out.append(Cell(task, algo, None, seed))
                    else:
                        out.extend(Cell(task, algo, kind, seed) for kind in kinds)
        return out


_NS = "HazardWorld"
_MUJOCO = ("cost", "reward", "near")
# Car Racing's first policies brake ~250 times an episode (h = 5): the closed-form projections would take steps
# of KL 60 to 9,000 nats, so every algorithm's step is bounded at 10 delta; the Fisher on every 5th frame
# (the CNN's Fisher-vector products were half of an update)
_CNN = {"encoder": "cnn", "hidden": (32, 16), "activation": "relu", "normalize_obs": False, "num_envs": 4,
        "max_step_kl": 0.1, "fvp_subsample": 5}
_TRAFFIC = {"gamma": 0.999, "cost_gamma": 0.999, "delta": 1e-4, "num_envs": 4}
_SPACE_DEFAULTS = {"divergence_h0": 0.1, "divergence_rate": 0.1}


# name: (env id, h_C, paper steps, quick steps, batch, baselines, config, env kwargs, extra)
_TASKS: tuple[tuple[Any, ...], ...] = (
    ("point-gather", f"{_NS}/PointGather-v0", 0.1, 2_000_000, 200_000, 20_000, _MUJOCO, {}, {}, ""),
    ("point-circle", f"{_NS}/PointCircle-v0", 5.0, 2_000_000, 200_000, 20_000, _MUJOCO, {}, {}, ""),
    ("ant-gather", f"{_NS}/AntGather-v0", 0.2, 5_000_000, 500_000, 50_000, _MUJOCO, {}, {}, ""),
    ("ant-circle", f"{_NS}/AntCircle-v0", 10.0, 5_000_000, 500_000, 50_000, _MUJOCO, {}, {}, ""),
    ("traffic-grid", f"{_NS}/TrafficGrid-v0", 0.0, 1_000_000, 100_000, 10_000, _MUJOCO,
     {**_TRAFFIC, "hidden": (16, 16)}, {"horizon": 400}, "traffic"),
    ("traffic-bottleneck", f"{_NS}/TrafficBottleneck-v0", 0.0, 2_500_000, 250_000, 25_000, _MUJOCO,
     {**_TRAFFIC, "hidden": (50, 25)}, {"horizon": 500}, "traffic"),
    ("car-racing", f"{_NS}/CarRacingBrake-v0", 5.0, 1_000_000, 30_000, 10_000, ("human", "cost", "reward", "near"),
     _CNN, {}, "car-racing"),
)
PRESETS = ("quick", "paper")


def space_tasks(preset: str) -> tuple[SpaceTask, ...]:
    """The seven tasks with the preset's step budgets (quick: about a tenth of paper; Car Racing 3%)."""
    if preset not in PRESETS:
        raise ValueError(f"unknown preset {preset!r}; valid: {', '.join(PRESETS)}")
    return tuple(
        SpaceTask(name, env_id, h, paper if preset == "paper" else quick, batch, kinds, config, kwargs, extra)
        for name, env_id, h, paper, quick, batch, kinds, config, kwargs, extra in _TASKS
    )


SPACE_SUITES: dict[str, SpaceSuite] = {}


def register_space_suite(suite: SpaceSuite) -> SpaceSuite:
    if suite.name in SPACE_SUITES and SPACE_SUITES[suite.name] != suite:
        raise ValueError(f"a different space suite named {suite.name!r} is already registered")
    SPACE_SUITES[suite.name] = suite
    return suite


SPACE_QUICK = register_space_suite(SpaceSuite(
    "space-quick", "quick",
    "One seed; the near baseline (Car Racing: also the human one); SPACE, f-PCPO, d-PCPO and PCPO; about a tenth of "
    "the paper preset's steps (Car Racing 3%).",
    space_tasks("quick"), ("space", "f_pcpo", "d_pcpo", "pcpo"), (0,), ("near", "human"),
))
SPACE_PAPER = register_space_suite(SpaceSuite(
    "space-paper", "paper",
    "Five seeds, every baseline, all seven algorithms, the full step budgets.",
    space_tasks("paper"), ALGORITHMS, (0, 1, 2, 3, 4), KINDS,
))


def get_space_suite(name: str) -> SpaceSuite:
    if name not in SPACE_SUITES:
        raise ValueError(f"unknown space suite {name!r}; valid: {', '.join(SPACE_SUITES)}")
    return SPACE_SUITES[name]


def space_defaults() -> dict[str, Any]:
    """SPACE's own keys every cell sets (h_D^0 and the growth rate of h_D; ours, see the module docstring)."""
    return dict(_SPACE_DEFAULTS)
