"""cf-ppo-lag-standard: written by hazardworld_agents.polco.ship; the run files sit next to this module."""

from __future__ import annotations

from pathlib import Path

from hazardworld_agents.baselines.grid_run import GridRunAgent


class Agent(GridRunAgent):
    FOLDER = Path(__file__).resolve().parent
