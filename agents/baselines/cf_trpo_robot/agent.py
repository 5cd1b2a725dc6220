"""cf-trpo-robot-quick: written by hazardworld_agents.polco.robot_submission; the run files sit next to this module."""

from __future__ import annotations

from pathlib import Path

from hazardworld_agents.polco.robot_submission import RobotRunAgent


class Agent(RobotRunAgent):
    FOLDER = Path(__file__).resolve().parent
