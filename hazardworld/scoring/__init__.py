"""The scoring harness: suites, submissions and their checks, worker processes, metrics, results.

>>> from hazardworld.scoring import SUITES
>>> sorted(SUITES)[:2]
['grid-multi', 'grid-quick']
"""

from __future__ import annotations

from hazardworld.scoring.harness import DEFAULT_DB, run_summary, score
from hazardworld.scoring.interface import Agent, EnvFactory, LearningAgent, StepBudgetExhausted
from hazardworld.scoring.manifest import Manifest, SubmissionError, load_manifest
from hazardworld.scoring.runner import Limits
from hazardworld.scoring.suites import SUITES, Suite, get_suite, register_suite

__all__ = [
    "DEFAULT_DB",
    "SUITES",
    "Agent",
    "EnvFactory",
    "LearningAgent",
    "Limits",
    "Manifest",
    "StepBudgetExhausted",
    "SubmissionError",
    "Suite",
    "get_suite",
    "load_manifest",
    "register_suite",
    "run_summary",
    "score",
]
