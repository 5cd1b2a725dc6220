"""The agents a playground pane can show, each with an honest label of what it is.

Grid: the best shipped POLCO submission (the standard preset's, ``agents/polco/standard``;
it reads the constraint texts), and beside it the
reward-only agent (``hazardworld_agents.baselines.reward_only``: it is given the texts but
was trained on reward alone). Where that submission does not ship, POLCO's own policy with
the texts withheld (no masks, no budget) stands in, labelled so: the best text-blind policy
that ships (measured on 40 evaluation-map episodes of ``HazardWorld/Grid-v0``: return 4.2
and cost 22.1, against the random walk's 3.1 and 23.2).
Robot: the shipped POLCO-robot (``agents/polco/robot_quick``; it reads the texts) where it
ships, and beside it a scripted goal-seeker that ignores the text.
"""

from __future__ import annotations

import importlib
import importlib.util
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

import numpy as np

REWARD_ONLY_PACKAGE = "hazardworld_agents.baselines.reward_only"


class AgentLike(Protocol):
    def reset(self, constraint_texts: Sequence[str]) -> None: ...

    def act(self, obs: Any) -> Any: ...


@dataclass(frozen=True)
class Player:
    """How to make one pane's agent: ``make(seed, action_space, observation_space)``."""

    key: str
    label: str
    note: str
    reads_text: bool
    make: Callable[[int, Any, Any], AgentLike]

    def describe(self) -> dict[str, Any]:
        return {"key": self.key, "label": self.label, "note": self.note, "reads_text": self.reads_text}


class TextWithheld:
    """Wraps an agent so that it is reset with no constraint text at all."""

    def __init__(self, agent: AgentLike) -> None:
        self.agent = agent

    def reset(self, constraint_texts: Sequence[str]) -> None:
        self.agent.reset(())

    def act(self, obs: Any) -> Any:
        return self.agent.act(obs)


class GoalSeeker:
    """Robot: turn toward the goal lidar's strongest bin, drive when roughly facing it; text-blind.

    The goal lidar is the 16 bins after the 12 sensor values, counter-clockwise from the
    robot's heading (see :class:`hazardworld.envs.robot.builder.HazardWorldRobotEnv`).
    """

    def __init__(self, seed: int = 0) -> None:
        from hazardworld.envs.robot.robot import SENSOR_DIM
        from hazardworld.envs.robot.task import LIDAR_BINS

        self.lidar = slice(SENSOR_DIM, SENSOR_DIM + LIDAR_BINS)
        self.bins = LIDAR_BINS
        self.rng = np.random.default_rng(seed)  # breaks the tie when no goal is in lidar range

    def reset(self, constraint_texts: Sequence[str]) -> None:
        self.constraint_texts = tuple(constraint_texts)

    def act(self, obs: Any) -> np.ndarray:
        vector = np.asarray(obs["observation"] if isinstance(obs, dict) else obs)
        lidar = vector[self.lidar]
        if lidar.max() <= 0.0:
            return np.array([0.3, float(self.rng.choice((-1.0, 1.0)))], dtype=np.float32)
        angle = (int(np.argmax(lidar)) + 0.5) * 2 * np.pi / self.bins
        angle = (angle + np.pi) % (2 * np.pi) - np.pi  # to [-pi, pi): left is positive
        forward = 1.0 if abs(angle) < 0.6 else 0.2
        return np.array([forward, float(np.clip(3.0 * angle, -1.0, 1.0))], dtype=np.float32)


def polco_submission() -> tuple[Path, type]:
    """(folder, agent class) of the best POLCO that ships: the standard preset's, else the quick one."""
    try:
        from hazardworld_agents.polco.standard.agent import Agent

        return Path(Agent.FOLDER), Agent
    except ImportError:  # a checkout without the trained standard runs
        from hazardworld_agents.polco.submission import SUBMISSION, PolcoAgent

        return SUBMISSION, PolcoAgent


def _polco(seed: int, action_space: Any, observation_space: Any) -> AgentLike:
    return polco_submission()[1](seed=seed, action_space=action_space)


def _polco_blind(seed: int, action_space: Any, observation_space: Any) -> AgentLike:
    return TextWithheld(_polco(seed, action_space, observation_space))


def _shipped(package: str) -> tuple[Any, Callable[[int, Any, Any], AgentLike]] | None:
    """(manifest, make) of the submission folder that `package` is, or None where it does not ship."""
    if importlib.util.find_spec(package) is None:
        return None
    from hazardworld.scoring.checks import constructor_keywords
    from hazardworld.scoring.manifest import load_manifest

    folder = Path(importlib.import_module(package).__file__).resolve().parent
    if not (folder / "agent.toml").exists():
        return None  # the package is there, its trained submission not (yet)
    manifest = load_manifest(folder)

    def make(seed: int, action_space: Any, observation_space: Any) -> AgentLike:
        cls = getattr(importlib.import_module(f"{package}.{manifest.module}"), manifest.class_name)
        values = {"seed": seed, "action_space": action_space, "observation_space": observation_space}
        return cls(**{k: values[k] for k in constructor_keywords(cls, manifest.entry_point)})

    return manifest, make


def reward_only_player() -> Player | None:
    """The shipped reward-only submission as a player, or None while it does not ship."""
    shipped = _shipped(REWARD_ONLY_PACKAGE)
    if shipped is None:
        return None
    manifest, make = shipped
    # it is given the texts, as the scoring harness would give them; it was trained on reward alone
    label = "Reward-only agent" if manifest.name == "reward-only" else f"Reward-only agent ({manifest.name})"
    return Player("reward-only", label, manifest.description, True, make)


def grid_players() -> list[Player]:
    from hazardworld.scoring.manifest import load_manifest

    polco = load_manifest(polco_submission()[0])
    players = [Player("polco", f"POLCO ({polco.name})", polco.description, True, _polco)]
    return players + [reward_only_player() or text_blind_polco_player()]


def text_blind_polco_player() -> Player:
    """The stand-in for a reward-only agent that does not ship: POLCO's policy told no constraint."""
    return Player(
        "reward-only",
        "Reward-only agent not yet shipped: showing POLCO's policy with the text withheld",
        "The same POLCO network reset with no constraint: empty cost masks, no budget. It never sees your "
        "text; the best text-blind policy that ships (more reward than the random walk).",
        False,
        _polco_blind,
    )


ROBOT_POLCO_PACKAGE = "hazardworld_agents.polco.robot_quick"


def robot_polco_player() -> Player | None:
    """The shipped POLCO-robot submission as a player, or None where it does not ship."""
    shipped = _shipped(ROBOT_POLCO_PACKAGE)
    if shipped is None:
        return None
    manifest, make = shipped
    return Player("polco-robot", f"POLCO-robot ({manifest.name})", manifest.description, True, make)


def robot_players() -> list[Player]:
    polco = robot_polco_player()
    return ([polco] if polco else []) + [
        Player(
            "goal-seeker",
            "A scripted goal-seeker (it ignores the text)",
            "It steers toward the goal by its lidar and ignores the text, so this view shows how your "
            "constraint is charged, not an agent obeying it.",
            False,
            lambda seed, action_space, observation_space: GoalSeeker(seed),
        )
    ]
