"""The random-walk submission (agent.toml + agent.py); importable as ``agents.baselines.random_walk``."""

from __future__ import annotations

from pathlib import Path

from agents.baselines.random_walk.agent import RandomWalk

SUBMISSION = Path(__file__).resolve().parent

__all__ = ["SUBMISSION", "RandomWalk"]
