"""The static leaderboard: README.md, index.html and PNG plots built from the results database."""

from __future__ import annotations

from hazardworld.leaderboard.build import build_leaderboard, collect, latest_runs
from hazardworld.leaderboard.main_job import run_main_job
from hazardworld.leaderboard.ranking import RULE, rank_entries

__all__ = ["RULE", "build_leaderboard", "collect", "latest_runs", "rank_entries", "run_main_job"]
